//! The technique layer: multi-pass algorithms over a whole frame (textbook 5.4, 9.3.1,
//! 9.4.1).
//!
//! A [`Frame`] is what every technique reads: objects (GL draws with a model matrix and GL
//! state), the camera and the clear values. [`render_frame`] records it into a target:
//!
//! 1. The main pass begins on the target with the frame's clears.
//! 2. Each technique of [`Stage::BeforeOpaque`] records its draws into it (planar mirrors,
//!    projected shadows: they need the stencil buffer before anything else is drawn).
//! 3. Every object no technique claimed is drawn as the scene says.
//! 4. Each technique of [`Stage::AfterOpaque`] records its draws (sorted transparency).
//! 5. The main pass ends; each technique's [`Technique::after_main_pass`] runs its own passes
//!    into its own attachments and composites onto the target (depth peeling).
//!
//! A technique declares which objects it draws itself ([`Technique::claims`]; the first
//! technique to claim an object owns it), records through the GL draw model
//! ([`draw_object`] with an [`ObjectDraw`]: an extra world transform, a projection applied
//! after the view (planar shadows), replaced state and colour), and keeps its attachments and
//! pipelines in [`FrameResources`], which outlive one frame so repeated frames (benchmarks)
//! reuse them. Stencil bits are shared out: [`MIRROR_STENCIL_BIT`],
//! [`SHADOW_STENCIL_BIT`]; a technique replaces the stencil state of the objects it draws.

pub mod mirror;
pub mod peel;
pub mod shadow;
pub mod transparency;

use std::borrow::Cow;

use glam::{Mat4, Vec4};

use super::pass::{Draw, Pass};
use super::raster::RasterState;
use super::renderer::{Clear, Renderer};
use super::target::Target;
use crate::geometry::Primitive;
use crate::gpu::state::FrontFace;
use crate::gpu::state::{CompareFunc, StencilFace, StencilOp, StencilState};
use crate::gpu::Vertex;

/// A frame that could not be recorded: which technique (empty for the plain objects) and
/// which object it was drawing, and the device's complaint.
#[derive(Debug, thiserror::Error)]
#[error("{}{}{source}", technique_prefix(technique), object.map(|i| format!("object[{i}]: ")).unwrap_or_default())]
pub struct FrameError {
    /// The technique's name, empty for the plain pass.
    pub technique: &'static str,
    /// The object being drawn, when one was.
    pub object: Option<usize>,
    /// What failed.
    pub source: crate::gpu::Error,
}

fn technique_prefix(technique: &str) -> String {
    if technique.is_empty() {
        String::new()
    } else {
        format!("{technique}: ")
    }
}

impl FrameError {
    /// Maps a device error of drawing object `index` (the technique is named by
    /// `render_frame`).
    pub(crate) fn on_object(index: usize) -> impl FnOnce(crate::gpu::Error) -> Self {
        move |source| Self {
            technique: "",
            object: Some(index),
            source,
        }
    }
}

/// The stencil state that sets `bit` wherever the draw passes the depth test.
pub(crate) fn stencil_mark(bit: u32) -> StencilState {
    StencilState::both(StencilFace {
        func: CompareFunc::Always,
        reference: bit,
        write_mask: bit,
        pass: StencilOp::Replace,
        ..StencilFace::default()
    })
}

/// The stencil state that passes only where `bit` is set, applying `pass` to the bit.
pub(crate) fn stencil_where(bit: u32, pass: StencilOp) -> StencilState {
    StencilState::both(StencilFace {
        func: CompareFunc::Equal,
        reference: bit,
        value_mask: bit,
        write_mask: bit,
        pass,
        ..StencilFace::default()
    })
}

impl From<crate::gpu::Error> for FrameError {
    fn from(source: crate::gpu::Error) -> Self {
        Self {
            technique: "",
            object: None,
            source,
        }
    }
}

/// Result of the technique layer.
pub type Result<T, E = FrameError> = std::result::Result<T, E>;

pub use mirror::Reflection;
pub use peel::{DepthPeeling, PeelResources};
pub use shadow::PlanarShadow;
pub use transparency::{is_transparent, sort_back_to_front, SortedTransparency, Transparency};

/// The stencil bit planar mirrors mark their polygon with.
pub const MIRROR_STENCIL_BIT: u32 = 1;
/// The stencil bit projected shadows mark their receiver with.
pub const SHADOW_STENCIL_BIT: u32 = 2;

/// One GL draw of an object.
#[derive(Clone, Copy, Debug)]
pub struct Shape<'a> {
    /// GL primitive.
    pub primitive: Primitive,
    /// Vertices with colours.
    pub vertices: &'a [Vertex],
    /// glEdgeFlag per vertex.
    pub edge_flags: Option<&'a [bool]>,
    /// glFrontFace the shape is drawn under, when it differs from the object's state.
    pub front_face: Option<FrontFace>,
}

/// An object of a frame: its draws, modelling transform and GL state.
#[derive(Clone, Debug)]
pub struct Object<'a> {
    /// Draws in order.
    pub shapes: Vec<Shape<'a>>,
    /// Object → world.
    pub model: Mat4,
    /// GL state of its draws.
    pub state: RasterState,
}

/// What a frame is: objects in drawing order, seen through one camera.
#[derive(Clone, Debug)]
pub struct Frame<'a> {
    /// Objects; techniques refer to them by index.
    pub objects: Vec<Object<'a>>,
    /// World → eye (gluLookAt).
    pub view: Mat4,
    /// GL_PROJECTION.
    pub projection: Mat4,
    /// What the main pass clears.
    pub clear: Clear,
}

impl Frame<'_> {
    /// The centre of projection in homogeneous world coordinates: the eye point of a
    /// perspective projection (w ≠ 0), or for a parallel one the direction towards the viewer
    /// (w = 0). It is what the projection maps to clip x = y = w = 0.
    pub fn viewer(&self) -> Vec4 {
        // P · c = (0, 0, z, 0) for the centre c; GL's projections map the viewer side to
        // z < 0 there, hence the sign.
        let eye_space = -(self.projection.inverse() * Vec4::Z);
        let eye_space = if eye_space.w.abs() > f32::EPSILON * eye_space.abs().max_element() {
            eye_space / eye_space.w
        } else {
            eye_space.truncate().extend(0.0)
        };
        self.view.inverse() * eye_space
    }

    /// A world-space plane in eye coordinates (what `RasterState::clip_planes` holds).
    pub fn eye_plane(&self, world_plane: Vec4) -> [f32; 4] {
        crate::math::plane_in(world_plane, self.view.inverse()).to_array()
    }
}

/// Where in the frame a technique records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Inside the main pass, before the unclaimed objects.
    BeforeOpaque,
    /// Inside the main pass, after them.
    AfterOpaque,
}

/// What a frame did, for tests and benchmarks.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FrameReport {
    /// Depth-peeling layers rendered (the last may have been empty: the early end).
    pub peel_layers: u32,
    /// Samples each peeled layer drew (from its occlusion query), when peeling waited for
    /// them.
    pub peel_samples: Vec<u64>,
}

/// Attachments and pipelines techniques keep between frames.
#[derive(Default)]
pub struct FrameResources {
    /// Depth peeling's layers, accumulation target and composites.
    pub peel: Option<PeelResources>,
}

/// A multi-pass technique. See the module documentation for the order of a frame.
pub trait Technique {
    /// Short name, for errors.
    fn name(&self) -> &'static str;

    /// Whether the technique draws object `index` itself (the plain pass then skips it).
    fn claims(&self, frame: &Frame<'_>, index: usize) -> bool;

    /// Where [`Technique::record`] runs.
    fn stage(&self) -> Stage;

    /// Records the technique's draws into the main pass.
    fn record(&self, pass: &mut Pass<'_>, frame: &Frame<'_>, owned: &[usize]) -> Result<()>;

    /// Runs after the main pass ended: the technique's own passes (extra attachments from
    /// `resources`) and its composite onto `target`.
    fn after_main_pass(
        &self,
        _renderer: &mut Renderer,
        _target: &Target,
        _frame: &Frame<'_>,
        _owned: &[usize],
        _resources: &mut FrameResources,
        _report: &mut FrameReport,
    ) -> Result<()> {
        Ok(())
    }
}

/// How [`draw_object`] draws an object in a technique's pass.
#[derive(Clone, Copy, Debug)]
pub struct ObjectDraw {
    /// Applied in world space after the object's model matrix (a mirror's reflection).
    pub world: Mat4,
    /// Applied in world space after everything else but, unlike `world`, after the eye-space
    /// clip planes: folded into the projection (a planar shadow's projection, whose clip
    /// planes must see the unprojected occluder).
    pub post_clip: Option<Mat4>,
    /// The state the object is drawn with.
    pub state: RasterState,
    /// Every vertex's colour replaced (a shadow's colour), or only alpha (a mirror's).
    pub color: ColorOverride,
    /// glFrontFace of every shape reversed (a reflection flips the winding on screen).
    pub flip_winding: bool,
}

/// What happens to an object's vertex colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColorOverride {
    /// Kept.
    Keep,
    /// Replaced by one colour.
    All([f32; 4]),
    /// Alpha replaced.
    Alpha(f32),
}

impl ObjectDraw {
    /// The object as the scene says, under `state`.
    pub fn plain(state: RasterState) -> Self {
        Self {
            world: Mat4::IDENTITY,
            post_clip: None,
            state,
            color: ColorOverride::Keep,
            flip_winding: false,
        }
    }
}

fn flipped(front_face: FrontFace) -> FrontFace {
    match front_face {
        FrontFace::Ccw => FrontFace::Cw,
        FrontFace::Cw => FrontFace::Ccw,
    }
}

/// Draws every shape of object `index` of `frame` in `pass` as `how` says; errors name the
/// object.
pub fn draw_object(
    pass: &mut Pass<'_>,
    frame: &Frame<'_>,
    index: usize,
    how: &ObjectDraw,
) -> Result<()> {
    let object = frame
        .objects
        .get(index)
        .ok_or_else(|| object_out_of_range("object", index, frame.objects.len()))?;
    draw_shapes(pass, frame, object, how).map_err(FrameError::on_object(index))
}

fn draw_shapes(
    pass: &mut Pass<'_>,
    frame: &Frame<'_>,
    object: &Object<'_>,
    how: &ObjectDraw,
) -> crate::gpu::Result<()> {
    let modelview = frame.view * how.world * object.model;
    // A projection after the view: P · V · S · V⁻¹ applied to eye coordinates V · x.
    let projection = match how.post_clip {
        Some(matrix) => frame.projection * frame.view * matrix * frame.view.inverse(),
        None => frame.projection,
    };
    let mut base = how.state;
    if how.world != Mat4::IDENTITY {
        // R3: the reflected scene is lit as the real one would be: its lights move with it.
        base.shading = base.shading.moved_lights(frame.view, how.world);
    }
    match how.color {
        // One colour for everything (a projected shadow): drawn unlit, as R5 says, or the
        // colour would be lit instead of drawn.
        ColorOverride::All(_) => base.shading.lighting = false,
        // A lit surface's alpha is its diffuse material's.
        ColorOverride::Alpha(alpha) => {
            for material in &mut base.shading.materials {
                material.diffuse[3] = alpha;
            }
        }
        ColorOverride::Keep => {}
    }
    // Lighting and fog see the eye coordinates of the projected shape.
    let eye_transform = how
        .post_clip
        .map_or(Mat4::IDENTITY, |m| frame.view * m * frame.view.inverse());
    pass.set_eye_transform(eye_transform);
    let result = draw_each_shape(pass, object, &base, how, modelview, projection);
    pass.set_eye_transform(Mat4::IDENTITY);
    result
}

fn draw_each_shape(
    pass: &mut Pass<'_>,
    object: &Object<'_>,
    base: &RasterState,
    how: &ObjectDraw,
    modelview: Mat4,
    projection: Mat4,
) -> crate::gpu::Result<()> {
    for shape in &object.shapes {
        let mut state = *base;
        if let Some(front_face) = shape.front_face {
            state.front_face = front_face;
        }
        if how.flip_winding {
            state.front_face = flipped(state.front_face);
        }
        let vertices: Cow<'_, [Vertex]> = match how.color {
            ColorOverride::Keep => Cow::Borrowed(shape.vertices),
            ColorOverride::All(color) => Cow::Owned(
                shape
                    .vertices
                    .iter()
                    .map(|v| Vertex { color, ..*v })
                    .collect(),
            ),
            ColorOverride::Alpha(alpha) => Cow::Owned(
                shape
                    .vertices
                    .iter()
                    .map(|v| {
                        let [r, g, b, _] = v.color;
                        Vertex {
                            color: [r, g, b, alpha],
                            ..*v
                        }
                    })
                    .collect(),
            ),
        };
        pass.draw(&Draw {
            primitive: shape.primitive,
            vertices: &vertices,
            edge_flags: shape.edge_flags,
            modelview,
            projection,
            state: &state,
        })?;
    }
    Ok(())
}

/// The clip planes of a technique's draw: the technique's own (eye space) followed by the
/// object's, each of those mapped by `user_transform` (eye space of the object as the scene
/// draws it → eye space of the technique's draw: identity when the modelview is unchanged).
/// An error when they do not fit the two planes there are.
pub(crate) fn compose_clip_planes(
    state: &RasterState,
    technique_planes: &[[f32; 4]],
    user_transform: Mat4,
) -> crate::gpu::Result<[Option<[f32; 4]>; crate::render::raster::MAX_CLIP_PLANES]> {
    let inverse_transpose = user_transform.inverse().transpose();
    let planes: Vec<[f32; 4]> = technique_planes
        .iter()
        .copied()
        .chain(
            state
                .clip_planes
                .iter()
                .flatten()
                .map(|&p| (inverse_transpose * Vec4::from(p)).to_array()),
        )
        .collect();
    let mut out = [None; crate::render::raster::MAX_CLIP_PLANES];
    if planes.len() > out.len() {
        return Err(crate::gpu::Error::Usage(format!(
            "the technique needs {} clip plane(s) and the object has {}: more than the {} there are",
            technique_planes.len(),
            planes.len() - technique_planes.len(),
            out.len()
        )));
    }
    for (slot, plane) in out.iter_mut().zip(planes) {
        *slot = Some(plane);
    }
    Ok(out)
}

/// An error unless `pass`'s target has a stencil aspect (`what` names the setting that needs
/// it): without one the stencil test always passes and the technique would silently draw
/// what the stencil was for.
pub(crate) fn require_stencil(pass: &Pass<'_>, what: &str) -> crate::gpu::Result<()> {
    let has_stencil = pass
        .target()
        .formats()
        .depth_stencil
        .is_some_and(|(format, _, _)| {
            crate::gpu::conv::format_aspect(format).contains(ash::vk::ImageAspectFlags::STENCIL)
        });
    if has_stencil {
        Ok(())
    } else {
        Err(crate::gpu::Error::Usage(format!(
            "{what} = true needs a target with a stencil buffer; this one has {:?}",
            pass.target()
                .formats()
                .depth_stencil
                .map(|(format, _, _)| format)
        )))
    }
}

/// An error naming the technique and the object index it was given.
pub(crate) fn object_out_of_range(what: &str, index: usize, count: usize) -> crate::gpu::Error {
    crate::gpu::Error::OutOfRange {
        what: what.into(),
        value: index.to_string(),
        expected: format!("an object index below {count}"),
    }
}

/// Records `frame` into `target` with `techniques` (see the module documentation), reusing
/// and filling `resources`. The target keeps the result; nothing is submitted here except
/// where a technique waits for its own queries (depth peeling's early end).
pub fn render_frame(
    renderer: &mut Renderer,
    target: &Target,
    frame: &Frame<'_>,
    techniques: &[&dyn Technique],
    resources: &mut FrameResources,
) -> Result<FrameReport> {
    // A technique that draws before the opaque objects owns what it claims (a transparent
    // mirror polygon stays the mirror's, whatever the order of `techniques`), else the first
    // claimer does. Two techniques that both draw an object before the opaque ones (a floor
    // that is both mirror and shadow receiver) would leave one of them undone: an error.
    let mut owned: Vec<Vec<usize>> = vec![Vec::new(); techniques.len()];
    let mut plain = Vec::new();
    for index in 0..frame.objects.len() {
        let claimers: Vec<usize> = (0..techniques.len())
            .filter(|&t| techniques[t].claims(frame, index))
            .collect();
        let early: Vec<&str> = claimers
            .iter()
            .filter(|&&t| techniques[t].stage() == Stage::BeforeOpaque)
            .map(|&t| techniques[t].name())
            .collect();
        if early.len() > 1 {
            return Err(FrameError {
                technique: "",
                object: Some(index),
                source: crate::gpu::Error::Usage(format!(
                    "claimed by {}: one object cannot play both parts",
                    early.join(" and ")
                )),
            });
        }
        let owner = claimers
            .iter()
            .find(|&&t| techniques[t].stage() == Stage::BeforeOpaque)
            .or(claimers.first());
        match owner {
            Some(&t) => owned[t].push(index),
            None => plain.push(index),
        }
    }
    let named = |technique: &dyn Technique| {
        let name = technique.name();
        move |mut e: FrameError| {
            if e.technique.is_empty() {
                e.technique = name;
            }
            e
        }
    };
    {
        let mut pass = renderer.begin_pass(target, &frame.clear)?;
        for (t, technique) in techniques.iter().enumerate() {
            if technique.stage() == Stage::BeforeOpaque {
                technique
                    .record(&mut pass, frame, &owned[t])
                    .map_err(named(*technique))?;
            }
        }
        for &index in &plain {
            let state = frame.objects[index].state;
            draw_object(&mut pass, frame, index, &ObjectDraw::plain(state))?;
        }
        for (t, technique) in techniques.iter().enumerate() {
            if technique.stage() == Stage::AfterOpaque {
                technique
                    .record(&mut pass, frame, &owned[t])
                    .map_err(named(*technique))?;
            }
        }
        pass.end()?;
    }
    let mut report = FrameReport::default();
    for (t, technique) in techniques.iter().enumerate() {
        technique
            .after_main_pass(renderer, target, frame, &owned[t], resources, &mut report)
            .map_err(named(*technique))?;
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn frame(projection: Mat4) -> Frame<'static> {
        Frame {
            objects: Vec::new(),
            view: crate::math::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y),
            projection,
            clear: Clear::default(),
        }
    }

    #[test]
    fn the_viewer_is_the_eye_or_the_direction_it_looks_from() {
        let perspective = frame(crate::math::perspective(50.0, 1.5, 0.5, 20.0));
        let viewer = perspective.viewer();
        assert!(
            (viewer - Vec4::new(1.0, 2.0, 3.0, 1.0)).length() < 1e-4,
            "{viewer}"
        );
        // A parallel projection whose near plane lies behind the view's origin: the viewer is
        // the direction towards the eye, whatever the origin.
        let ortho = frame(crate::math::ortho(-1.0, 1.0, -1.0, 1.0, -5.0, 5.0));
        let viewer = ortho.viewer();
        assert_eq!(viewer.w, 0.0);
        let towards_eye = Vec3::new(1.0, 2.0, 3.0).normalize();
        assert!(
            (viewer.truncate().normalize() - towards_eye).length() < 1e-5,
            "{viewer}"
        );
    }
}
