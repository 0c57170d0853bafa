//! Scenes: the TOML file format (`format`, `load`), built-in scenes (`builtin`) and rendering
//! a scene with GL semantics. The format is documented in the README ("Scene format").

pub mod builtin;
pub mod format;
pub mod load;

use std::path::PathBuf;

use glam::Mat4;

use crate::geometry::Primitive;
use crate::gpu::state::FrontFace;
use crate::gpu::ColorVertex;
use crate::render::{Clear, Draw, RasterState, Renderer};

pub use load::{load, parse};

/// A scene that cannot be read, is malformed, or cannot be rendered on this device.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file breaks a rule of the format.
    #[error("{}: {message}", location(file, *line, key))]
    Invalid {
        /// The file.
        file: PathBuf,
        /// 1-based line, when known.
        line: Option<usize>,
        /// Key path, e.g. `object[2].colors[1]`.
        key: String,
        /// What was expected.
        message: String,
    },
    /// The scene is valid but this device cannot render it (or the GPU failed).
    #[error("{}: {source}", location(file, *line, key))]
    Render {
        /// The file.
        file: PathBuf,
        /// 1-based line of the object, when known.
        line: Option<usize>,
        /// What was being rendered, e.g. `object[1]` or `output`.
        key: String,
        /// The device's complaint.
        source: Box<crate::gpu::Error>,
    },
}

fn location(file: &std::path::Path, line: Option<usize>, key: &str) -> String {
    let mut s = file.display().to_string();
    if let Some(line) = line {
        s.push_str(&format!(":{line}"));
    }
    if !key.is_empty() {
        s.push_str(&format!(": {key}"));
    }
    s
}

/// One glBegin/glEnd of an object: listed vertices, or one draw of a generated shape.
#[derive(Clone, Debug)]
pub struct SceneDraw {
    /// GL primitive.
    pub primitive: Primitive,
    /// Vertices with colours.
    pub vertices: Vec<ColorVertex>,
    /// glEdgeFlag per vertex, when the shape sets them (the textbook's gear).
    pub edge_flags: Option<Vec<bool>>,
    /// glFrontFace the generator draws under (GLUT's teapot, the glass's inner wall).
    pub front_face: Option<FrontFace>,
}

/// One `[[object]]`, validated.
#[derive(Clone, Debug)]
pub struct SceneObject {
    /// Position in the file.
    pub index: usize,
    /// Line of its `[[object]]` table.
    pub line: Option<usize>,
    /// Its draws, in order.
    pub draws: Vec<SceneDraw>,
    /// The object's modelling transform (its `transform` list, in GL order).
    pub model: Mat4,
    /// Its state: `[state]` with the object's overrides.
    pub state: RasterState,
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from.
    pub source: PathBuf,
    /// Output width.
    pub width: u32,
    /// Output height.
    pub height: u32,
    /// Clear values.
    pub clear: Clear,
    /// Viewing transform (gluLookAt), the start of GL_MODELVIEW.
    pub view: Mat4,
    /// GL_PROJECTION.
    pub projection: Mat4,
    /// Objects in drawing order.
    pub objects: Vec<SceneObject>,
}

impl Scene {
    /// Renders the scene into a new target and reads the colour buffer back.
    pub fn render(&self, renderer: &mut Renderer) -> Result<image::RgbaImage, Error> {
        let fail = |line, key: String| {
            let file = self.source.clone();
            move |source: crate::gpu::Error| Error::Render {
                file,
                line,
                key,
                source: Box::new(source),
            }
        };
        let target = renderer
            .create_target(self.width, self.height)
            .map_err(fail(None, "output".into()))?;
        {
            let mut pass = renderer
                .begin_pass(&target, &self.clear)
                .map_err(fail(None, String::new()))?;
            for object in &self.objects {
                for draw in &object.draws {
                    let mut state = object.state;
                    if let Some(front_face) = draw.front_face {
                        state.front_face = front_face;
                    }
                    pass.draw(&Draw {
                        primitive: draw.primitive,
                        vertices: &draw.vertices,
                        edge_flags: draw.edge_flags.as_deref(),
                        modelview: self.view * object.model,
                        projection: self.projection,
                        state: &state,
                    })
                    .map_err(fail(object.line, format!("object[{}]", object.index)))?;
                }
            }
            pass.end().map_err(fail(None, String::new()))?;
        }
        renderer
            .read_color(&target)
            .map_err(fail(None, "readback".into()))
    }
}
