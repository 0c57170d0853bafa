//! Scenes: the TOML file format (`format`, `load`), built-in scenes (`builtin`) and rendering
//! a scene with GL semantics. The format is documented in the README ("Scene format").

pub mod builtin;
pub mod format;
pub mod load;

use std::path::PathBuf;

use glam::Mat4;

use crate::geometry::Primitive;
use crate::gpu::state::FrontFace;
use crate::gpu::Vertex;
use crate::render::technique::{self, Frame, FrameReport, FrameResources, Technique};
use crate::render::{Clear, RasterState, Renderer, Target};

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
    pub vertices: Vec<Vertex>,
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
    /// `[reflection]`.
    pub reflection: Option<technique::Reflection>,
    /// `[shadow]`.
    pub shadow: Option<technique::PlanarShadow>,
    /// `[transparency]`.
    pub transparency: technique::Transparency,
}

impl Scene {
    /// The scene as the technique layer sees it.
    pub fn frame(&self) -> Frame<'_> {
        Frame {
            objects: self
                .objects
                .iter()
                .map(|object| technique::Object {
                    shapes: object
                        .draws
                        .iter()
                        .map(|draw| technique::Shape {
                            primitive: draw.primitive,
                            vertices: &draw.vertices,
                            edge_flags: draw.edge_flags.as_deref(),
                            front_face: draw.front_face,
                        })
                        .collect(),
                    model: object.model,
                    state: object.state,
                })
                .collect(),
            view: self.view,
            projection: self.projection,
            clear: self.clear,
        }
    }

    /// Renders the scene with its techniques into `target` (of the scene's size or any
    /// other), reusing `resources` between calls.
    pub fn render_into(
        &self,
        renderer: &mut Renderer,
        target: &Target,
        resources: &mut FrameResources,
    ) -> Result<FrameReport, Error> {
        let frame = self.frame();
        let sorted = technique::SortedTransparency;
        let peeling = match self.transparency {
            technique::Transparency::DepthPeeling { layers } => Some(technique::DepthPeeling {
                layers,
                early_end: true,
            }),
            _ => None,
        };
        let mut techniques: Vec<&dyn Technique> = Vec::new();
        if let Some(reflection) = &self.reflection {
            techniques.push(reflection);
        }
        if let Some(shadow) = &self.shadow {
            techniques.push(shadow);
        }
        match (&self.transparency, &peeling) {
            (technique::Transparency::Sorted, _) => techniques.push(&sorted),
            (_, Some(peeling)) => techniques.push(peeling),
            _ => {}
        }
        technique::render_frame(renderer, target, &frame, &techniques, resources).map_err(|e| {
            // The file's words: `object[i]` (and its line) when a draw failed, the
            // technique's table otherwise.
            let object = e.object.and_then(|i| self.objects.get(i));
            let key = match (object, e.technique) {
                (Some(object), "") => format!("object[{}]", object.index),
                (Some(object), technique) => format!("object[{}] ({technique})", object.index),
                (None, technique) => technique.to_owned(),
            };
            Error::Render {
                file: self.source.clone(),
                line: object.and_then(|o| o.line),
                key,
                source: Box::new(e.source),
            }
        })
    }

    /// Renders the scene into a new target and reads the colour buffer back.
    pub fn render(&self, renderer: &mut Renderer) -> Result<image::RgbaImage, Error> {
        let fail = |key: &str| {
            let file = self.source.clone();
            let key = key.to_owned();
            move |source: crate::gpu::Error| Error::Render {
                file,
                line: None,
                key,
                source: Box::new(source),
            }
        };
        let target = renderer
            .create_target(self.width, self.height)
            .map_err(fail("output"))?;
        self.render_into(renderer, &target, &mut FrameResources::default())?;
        renderer.read_color(&target).map_err(fail("readback"))
    }
}
