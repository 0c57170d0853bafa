//! GL's fixed-function raster and fragment state, and how one GL draw of it becomes Vulkan
//! pipeline state. Pure: no device, unit-tested.

use crate::geometry::Primitive;
use crate::gpu::pipeline::{ClipMode, PipelineDesc, Program, ShadingKey};
use crate::gpu::render_pass::RenderPassDesc;
use crate::gpu::shader::{face_mode, face_modes};
use crate::gpu::state::{
    BlendState, ColorMask, CompareFunc, CullFace, F32Bits, FrontFace, LineStipple, PolygonMode,
    PolygonStipple, ShadeModel, StencilState,
};
use crate::gpu::Features;
use crate::render::shading::Shading;

/// Polygon mode of each face (GL: glPolygonMode(GL_FRONT / GL_BACK, mode)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FacePolygonModes {
    /// Front faces.
    pub front: PolygonMode,
    /// Back faces.
    pub back: PolygonMode,
}

impl FacePolygonModes {
    /// The same mode for both faces (GL_FRONT_AND_BACK).
    pub fn both(mode: PolygonMode) -> Self {
        Self {
            front: mode,
            back: mode,
        }
    }
}

/// GL state that affects a draw, with GL's initial values as the default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterState {
    /// glEnable(GL_DEPTH_TEST).
    pub depth_test: bool,
    /// glDepthFunc.
    pub depth_func: CompareFunc,
    /// glDepthMask.
    pub depth_mask: bool,
    /// glDepthRange(near, far), each in [0, 1].
    pub depth_range: [f32; 2],
    /// glEnable(GL_CULL_FACE) + glCullFace.
    pub cull_face: CullFace,
    /// glFrontFace.
    pub front_face: FrontFace,
    /// glPolygonMode per face.
    pub polygon_mode: FacePolygonModes,
    /// glShadeModel.
    pub shade_model: ShadeModel,
    /// glLineWidth.
    pub line_width: f32,
    /// glPointSize.
    pub point_size: f32,
    /// glEnable(GL_SCISSOR_TEST) + glScissor(x, y, w, h), GL window coordinates.
    pub scissor: Option<[i32; 4]>,
    /// glViewport(x, y, w, h), GL window coordinates; `None` is the whole target.
    pub viewport: Option<[i32; 4]>,
    /// glEnable(GL_BLEND) + glBlendFunc.
    pub blend: Option<BlendState>,
    /// glColorMask.
    pub color_mask: ColorMask,
    /// glEnable(GL_STENCIL_TEST) + glStencilFunc/Op/Mask.
    pub stencil: StencilState,
    /// glEnable(GL_LINE_STIPPLE) + glLineStipple, for line primitives.
    pub line_stipple: Option<LineStipple>,
    /// glEnable(GL_POLYGON_STIPPLE) + glPolygonStipple, for filled polygons.
    pub polygon_stipple: Option<PolygonStipple>,
    /// glEnable(GL_POINT_SMOOTH): points are discs instead of squares.
    pub point_smooth: bool,
    /// glEnable(GL_CLIP_PLANEi) + glClipPlane, in eye coordinates (GL transforms the plane
    /// by the inverse of the modelview current at glClipPlane; this is the result): a
    /// point is kept where `plane · eye_position >= 0`. GL's six planes (see
    /// [`MAX_CLIP_PLANES`]).
    pub clip_planes: [Option<[f32; 4]>; MAX_CLIP_PLANES],
    /// Lighting and fog (glLight, glMaterial, glFog, …).
    pub shading: Shading,
    /// glEnable(GL_ALPHA_TEST).
    pub alpha_test: bool,
    /// glAlphaFunc: kept while the test is disabled, as GL keeps it.
    pub alpha_func: AlphaFunc,
}

/// glAlphaFunc(func, ref): fragments pass where `alpha func ref` (GL 1.x §4.1.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaFunc {
    /// The comparison, GL's depth-function names (GL's initial GL_ALWAYS).
    pub func: CompareFunc,
    /// The reference, in [0, 1] (GL clamps it at the call: [`AlphaFunc::clamped`]; GL's
    /// initial 0).
    pub reference: f32,
}

impl Default for AlphaFunc {
    fn default() -> Self {
        Self {
            func: CompareFunc::Always,
            reference: 0.0,
        }
    }
}

impl AlphaFunc {
    /// glAlphaFunc's function with the reference clamped to [0, 1] as GL clamps it; `None`
    /// for a NaN reference, which has no place in [0, 1].
    pub fn clamped(func: CompareFunc, reference: f32) -> Option<Self> {
        (!reference.is_nan()).then(|| Self {
            func,
            reference: reference.clamp(0.0, 1.0),
        })
    }
}

/// GL_MAX_CLIP_PLANES: GL 1.x's minimum, six; the planes live in the per-draw uniform block.
pub const MAX_CLIP_PLANES: usize = 6;

impl RasterState {
    /// Whether any user clip plane is enabled.
    pub fn clips(&self) -> bool {
        self.clip_planes.iter().any(Option::is_some)
    }

    /// Whether draws under this state read their own draw block (lighting, fog, clip planes,
    /// the alpha test's reference) rather than the default one: what the uniform ring
    /// streams, and what keeps list calls out of pre-recorded secondaries, which read the
    /// default blocks.
    pub fn needs_own_draw_block(&self) -> bool {
        self.shading.is_active() || self.clips() || self.active_alpha_test().is_some()
    }

    /// The alpha test a draw runs: glAlphaFunc's while GL_ALPHA_TEST is enabled and its
    /// function can discard (GL_ALWAYS tests nothing).
    pub fn active_alpha_test(&self) -> Option<AlphaFunc> {
        (self.alpha_test && self.alpha_func.func != CompareFunc::Always).then_some(self.alpha_func)
    }

    /// The side of the squares points are drawn as: GL's aliased points (GL 2.1 §3.4) round
    /// the point size to the nearest integer, at least 1; smooth points keep it.
    pub fn rasterized_point_size(&self) -> f32 {
        if self.point_smooth {
            self.point_size
        } else {
            self.point_size.round().max(1.0)
        }
    }
}

impl Default for RasterState {
    fn default() -> Self {
        Self {
            depth_test: false,
            depth_func: CompareFunc::Less,
            depth_mask: true,
            depth_range: [0.0, 1.0],
            cull_face: CullFace::None,
            front_face: FrontFace::Ccw,
            polygon_mode: FacePolygonModes::default(),
            shade_model: ShadeModel::Smooth,
            line_width: 1.0,
            point_size: 1.0,
            scissor: None,
            viewport: None,
            blend: None,
            color_mask: ColorMask::default(),
            stencil: StencilState::default(),
            line_stipple: None,
            polygon_stipple: None,
            point_smooth: false,
            clip_planes: [None; MAX_CLIP_PLANES],
            shading: Shading::default(),
            alpha_test: false,
            alpha_func: AlphaFunc::default(),
        }
    }
}

/// A change to some fields of [`RasterState`] (GL: the glEnable/glDepthFunc/… calls a display
/// list records). Unset fields keep the state current when the patch is applied.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StatePatch {
    /// glEnable/glDisable(GL_DEPTH_TEST).
    pub depth_test: Option<bool>,
    /// glDepthFunc.
    pub depth_func: Option<CompareFunc>,
    /// glDepthMask.
    pub depth_mask: Option<bool>,
    /// glDepthRange.
    pub depth_range: Option<[f32; 2]>,
    /// glCullFace with GL_CULL_FACE.
    pub cull_face: Option<CullFace>,
    /// glFrontFace.
    pub front_face: Option<FrontFace>,
    /// glPolygonMode.
    pub polygon_mode: Option<FacePolygonModes>,
    /// glShadeModel.
    pub shade_model: Option<ShadeModel>,
    /// glLineWidth.
    pub line_width: Option<f32>,
    /// glPointSize.
    pub point_size: Option<f32>,
    /// glScissor with GL_SCISSOR_TEST (`Some(None)` disables it).
    pub scissor: Option<Option<[i32; 4]>>,
    /// glBlendFunc with GL_BLEND (`Some(None)` disables it).
    pub blend: Option<Option<BlendState>>,
    /// glColorMask.
    pub color_mask: Option<ColorMask>,
    /// The stencil test and its state.
    pub stencil: Option<StencilState>,
    /// Line stipple on (`Some(Some(..))`) or off (`Some(None)`).
    pub line_stipple: Option<Option<LineStipple>>,
    /// Polygon stipple on or off.
    pub polygon_stipple: Option<Option<PolygonStipple>>,
    /// GL_POINT_SMOOTH.
    pub point_smooth: Option<bool>,
    /// The user clip planes.
    pub clip_planes: Option<[Option<[f32; 4]>; MAX_CLIP_PLANES]>,
    /// glEnable/glDisable(GL_ALPHA_TEST).
    pub alpha_test: Option<bool>,
    /// glAlphaFunc.
    pub alpha_func: Option<AlphaFunc>,
}

impl StatePatch {
    /// Applies the set fields to `state`.
    pub fn apply(&self, state: &mut RasterState) {
        macro_rules! set {
            ($($field:ident),*) => {$(
                if let Some(v) = self.$field {
                    state.$field = v;
                }
            )*};
        }
        set!(
            depth_test,
            depth_func,
            depth_mask,
            depth_range,
            cull_face,
            front_face,
            polygon_mode,
            shade_model,
            line_width,
            point_size,
            scissor,
            blend,
            color_mask,
            stencil,
            line_stipple,
            polygon_stipple,
            point_smooth,
            clip_planes,
            alpha_test,
            alpha_func
        );
    }
}

/// How a draw's vertices reach the GPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryPath {
    /// GL vertices with indices from `geometry::primitive::to_native`.
    Native,
    /// Independent triangles with boundary flags, through the polygon-mode geometry shader.
    PolygonModes,
    /// Independent primitives, every vertex carrying its primitive's provoking colour: flat
    /// shading on devices without `VK_EXT_provoking_vertex`.
    FlatExpanded,
    /// Stippled lines without `stippledBresenhamLines`: independent segments (flat colours
    /// copied as in `FlatExpanded`) with each segment's window-space start and stipple
    /// counter computed on the CPU, tested per fragment by `shaders/color_stipple.frag`.
    StippledLines,
}

/// What one GL draw becomes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawPlan {
    /// Vertex path.
    pub path: GeometryPath,
    /// Pipeline state; its topology is set by the caller from the path's geometry.
    pub pipeline: PipelineDesc,
    /// Face-mode word for the polygon-mode geometry shader.
    pub face_modes: u32,
}

/// Options that force a path, so tests can cover fallbacks on devices that have the fast
/// path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathOverrides {
    /// Use the polygon-mode geometry shader even where native polygon modes would do.
    pub force_polygon_mode_shader: bool,
    /// Ignore `VK_EXT_provoking_vertex` and expand flat-shaded primitives instead.
    pub force_flat_expansion: bool,
    /// Stipple lines in the fragment shader even where the device stipples Bresenham lines.
    pub force_line_stipple_shader: bool,
    /// Test user clip planes per fragment even where the rasterizer could clip.
    pub force_fragment_clip: bool,
}

/// Why a draw of `primitive` under `state` cannot be drawn as GL would, if it cannot: states
/// whose combination neither a Vulkan feature nor a shader path here covers.
pub fn unsupported(primitive: Primitive, state: &RasterState) -> Option<String> {
    let line_faces =
        [state.polygon_mode.front, state.polygon_mode.back].contains(&PolygonMode::Line);
    if state.line_stipple.is_some() && primitive.is_polygonal() && line_faces {
        return Some(format!(
            "line_stipple on {primitive:?} drawn with polygon_mode line: stippled polygon edges are not supported (stipple line primitives instead)"
        ));
    }
    if let Some(LineStipple { factor, .. }) = state.line_stipple {
        if !LineStipple::FACTORS.contains(&factor) {
            return Some(format!(
                "line_stipple factor {factor}: expected 1..=256 (GL's range)"
            ));
        }
    }
    None
}

/// GL clamps stencil references to the stencil range before use; doing it here keeps equal
/// effective states on one cached pipeline.
fn clamp_stencil_references(mut stencil: StencilState) -> StencilState {
    let max = (1 << crate::gpu::conv::STENCIL_BITS) - 1;
    stencil.front.reference = stencil.front.reference.min(max);
    stencil.back.reference = stencil.back.reference.min(max);
    stencil
}

fn mode_code(mode: PolygonMode) -> u32 {
    match mode {
        PolygonMode::Fill => face_mode::FILL,
        PolygonMode::Line => face_mode::LINE,
        PolygonMode::Point => face_mode::POINT,
    }
}

/// The shader variant of `state`'s lighting and fog.
pub fn shading_key(state: &RasterState) -> ShadingKey {
    let shading = &state.shading;
    let fog = shading.active_fog();
    ShadingKey {
        lighting: shading.lighting,
        per_fragment: shading.lighting && state.shade_model == ShadeModel::Phong,
        fog_mode: fog.map_or(0, |f| f.mode.code()),
        fog_per_fragment: fog.is_some_and(|f| !f.per_vertex()),
    }
}

/// Plans a GL draw of `primitive` under `state`. Returns `None` when GL would draw nothing
/// (polygons with both faces culled).
pub fn plan(
    primitive: Primitive,
    state: &RasterState,
    targets: RenderPassDesc,
    features: &Features,
    overrides: PathOverrides,
) -> Option<DrawPlan> {
    plan_with_edge_flags(primitive, false, state, targets, features, overrides)
}

/// [`plan`] for a draw whose edge flags (GL: glEdgeFlag) hide some boundary edges when
/// `hides_edges` is true. Native polygon modes draw every edge and vertex, so such draws in
/// line or point mode take the polygon-mode shader.
pub fn plan_with_edge_flags(
    primitive: Primitive,
    hides_edges: bool,
    state: &RasterState,
    targets: RenderPassDesc,
    features: &Features,
    overrides: PathOverrides,
) -> Option<DrawPlan> {
    let flat = state.shade_model == ShadeModel::Flat;
    let provoking_ext = features.provoking_vertex_last && !overrides.force_flat_expansion;
    let clip = if !state.clips() {
        ClipMode::Off
    } else if features.shader_clip_distance && !overrides.force_fragment_clip {
        ClipMode::Rasterizer
    } else {
        ClipMode::Fragment
    };
    let mut pipeline = PipelineDesc::new(
        Program::Color {
            flat,
            clip,
            peel: crate::gpu::Peel::Off,
        },
        crate::gpu::state::Topology::TriangleList,
        targets,
    );
    pipeline.depth_test = state.depth_test;
    pipeline.depth_write = state.depth_mask;
    pipeline.depth_func = state.depth_func;
    pipeline.stencil = clamp_stencil_references(state.stencil);
    pipeline.blend = state.blend;
    pipeline.color_mask = state.color_mask;
    pipeline.line_width = F32Bits::new(state.line_width);
    pipeline.shading = shading_key(state);
    pipeline.alpha_func = state
        .active_alpha_test()
        .map_or(CompareFunc::Always, |alpha| alpha.func);

    let mut path = if flat && !provoking_ext {
        GeometryPath::FlatExpanded
    } else {
        GeometryPath::Native
    };
    let mut face_word = 0;
    if primitive.is_polygonal() {
        if state.cull_face == CullFace::FrontAndBack {
            return None;
        }
        let modes = state.polygon_mode;
        let front_visible = state.cull_face.keeps_front();
        let back_visible = state.cull_face.keeps_back();
        let visible: Vec<PolygonMode> = [(front_visible, modes.front), (back_visible, modes.back)]
            .into_iter()
            .filter_map(|(visible, mode)| visible.then_some(mode))
            .collect();
        let uniform_mode = visible.windows(2).all(|w| w[0] == w[1]);
        let non_fill = visible.iter().any(|&m| m != PolygonMode::Fill);
        let draws_lines = visible.contains(&PolygonMode::Line);
        let needs_shader = !uniform_mode
            || (non_fill && primitive.has_hidden_diagonals())
            || (non_fill && hides_edges && primitive.honours_edge_flags())
            // Native wide lines need wideLines; the shader's lines are rectangles of any width.
            || (draws_lines && state.line_width != 1.0 && !features.wide_lines)
            // Portability devices may not rasterize polygons as points.
            || (visible.contains(&PolygonMode::Point) && !features.point_polygons)
            || (non_fill && !features.fill_mode_non_solid)
            || (non_fill && overrides.force_polygon_mode_shader)
            // Whether native point mode honours the point size differs between devices
            // (VK_KHR_maintenance5 polygonModePointSize); the shader always does.
            || (visible.contains(&PolygonMode::Point) && state.rasterized_point_size() != 1.0)
            // GL's aliased points snap their centres to the pixel grid; the shader does, while
            // native point mode cannot (the same vertices decide the polygon's facing).
            || (visible.contains(&PolygonMode::Point) && features.geometry_shader)
            // gl_PointCoord is only defined for point primitives, not for polygons rasterized
            // as points; the shader's points carry their own coordinate.
            || (visible.contains(&PolygonMode::Point) && state.point_smooth);
        if needs_shader {
            path = GeometryPath::PolygonModes;
            pipeline.program = Program::PolygonModes { flat };
            face_word = face_modes(
                if front_visible {
                    mode_code(modes.front)
                } else {
                    face_mode::CULLED
                },
                if back_visible {
                    mode_code(modes.back)
                } else {
                    face_mode::CULLED
                },
                state.front_face == FrontFace::Ccw,
            );
            // The shader decides facing itself and emits only triangles, counter-clockwise
            // exactly for front-facing polygons.
            pipeline.cull_face = CullFace::None;
            pipeline.front_face = FrontFace::Ccw;
            pipeline.polygon_mode = PolygonMode::Fill;
        } else {
            pipeline.cull_face = state.cull_face;
            pipeline.front_face = state.front_face;
            pipeline.polygon_mode = visible.first().copied().unwrap_or(PolygonMode::Fill);
        }
    }
    if let (Some(stipple), true) = (state.line_stipple, primitive.is_line()) {
        if features.stippled_bresenham_lines
            && features.bresenham_lines
            && !overrides.force_line_stipple_shader
        {
            pipeline.line_stipple = Some(stipple);
        } else {
            path = GeometryPath::StippledLines;
            pipeline.program = Program::ColorStipple { flat };
        }
    }
    pipeline.provoking_last = flat && path == GeometryPath::Native;
    Some(DrawPlan {
        path,
        pipeline,
        face_modes: face_word,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ash::vk;

    fn targets() -> RenderPassDesc {
        RenderPassDesc {
            color: Some((vk::Format::R8G8B8A8_UNORM, crate::gpu::Load::Keep)),
            depth_stencil: Some((
                vk::Format::D32_SFLOAT_S8_UINT,
                crate::gpu::Load::Keep,
                crate::gpu::Load::Keep,
            )),
        }
    }

    fn all_features() -> Features {
        Features {
            fill_mode_non_solid: true,
            geometry_shader: true,
            provoking_vertex_last: true,
            bresenham_lines: true,
            stippled_bresenham_lines: true,
            ..Features::default()
        }
    }

    #[test]
    fn uniform_line_mode_on_triangles_is_native() {
        let state = RasterState {
            polygon_mode: FacePolygonModes::both(PolygonMode::Line),
            ..Default::default()
        };
        let plan = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default(),
        );
        let plan = plan.expect("drawn");
        assert_eq!(plan.path, GeometryPath::Native);
        assert_eq!(plan.pipeline.polygon_mode, PolygonMode::Line);
    }

    #[test]
    fn line_mode_on_quads_hides_diagonals_in_the_shader() {
        let state = RasterState {
            polygon_mode: FacePolygonModes::both(PolygonMode::Line),
            ..Default::default()
        };
        let plan = plan(
            Primitive::QuadStrip,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default(),
        );
        assert_eq!(plan.map(|p| p.path), Some(GeometryPath::PolygonModes));
    }

    #[test]
    fn mixed_modes_use_the_shader_with_culled_faces_marked() {
        let state = RasterState {
            polygon_mode: FacePolygonModes {
                front: PolygonMode::Fill,
                back: PolygonMode::Line,
            },
            cull_face: CullFace::Front,
            ..Default::default()
        };
        // Front culled: only back faces, all in line mode: uniform, but triangles → native.
        let p = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default(),
        );
        let p = p.expect("drawn");
        assert_eq!(p.path, GeometryPath::Native);
        assert_eq!(p.pipeline.cull_face, CullFace::Front);
        let state = RasterState {
            cull_face: CullFace::None,
            ..state
        };
        let p = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default(),
        );
        let p = p.expect("drawn");
        assert_eq!(p.path, GeometryPath::PolygonModes);
        assert_eq!(
            p.face_modes,
            face_modes(face_mode::FILL, face_mode::LINE, true)
        );
        assert_eq!(p.pipeline.cull_face, CullFace::None);
    }

    #[test]
    fn point_mode_takes_the_shader_that_snaps_points_where_there_is_one() {
        let state = RasterState {
            polygon_mode: FacePolygonModes::both(PolygonMode::Point),
            ..Default::default()
        };
        let features = Features {
            point_polygons: true,
            ..all_features()
        };
        let with_shader = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &features,
            PathOverrides::default(),
        );
        assert_eq!(
            with_shader.map(|p| p.path),
            Some(GeometryPath::PolygonModes)
        );
        let without = Features {
            geometry_shader: false,
            ..features
        };
        let native = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &without,
            PathOverrides::default(),
        );
        let native = native.expect("drawn");
        assert_eq!(native.path, GeometryPath::Native);
        assert_eq!(native.pipeline.polygon_mode, PolygonMode::Point);
        let clipped = RasterState {
            clip_planes: [Some([1.0, 0.0, 0.0, 0.0]), None, None, None, None, None],
            ..state
        };
        let clipped = plan(
            Primitive::Triangles,
            &clipped,
            targets(),
            &features,
            PathOverrides::default(),
        );
        assert_eq!(clipped.map(|p| p.path), Some(GeometryPath::PolygonModes));
    }

    #[test]
    fn both_faces_culled_draws_no_polygons_but_still_lines() {
        let state = RasterState {
            cull_face: CullFace::FrontAndBack,
            ..Default::default()
        };
        assert!(plan(
            Primitive::Quads,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default()
        )
        .is_none());
        assert!(plan(
            Primitive::LineLoop,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default()
        )
        .is_some());
    }

    #[test]
    fn flat_shading_uses_the_extension_or_expands() {
        let state = RasterState {
            shade_model: ShadeModel::Flat,
            ..Default::default()
        };
        let with = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default(),
        );
        assert!(with.is_some_and(|p| p.pipeline.provoking_last && p.path == GeometryPath::Native));
        let without = Features {
            provoking_vertex_last: false,
            ..all_features()
        };
        let p = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &without,
            PathOverrides::default(),
        );
        assert!(
            p.is_some_and(|p| !p.pipeline.provoking_last && p.path == GeometryPath::FlatExpanded)
        );
    }

    #[test]
    fn line_stipple_uses_the_rasterizer_or_the_shader() {
        let stipple = LineStipple {
            factor: 3,
            pattern: 0x00ff,
        };
        let state = RasterState {
            line_stipple: Some(stipple),
            ..Default::default()
        };
        let rasterizer = plan(
            Primitive::LineStrip,
            &state,
            targets(),
            &all_features(),
            PathOverrides::default(),
        )
        .expect("drawn");
        assert_eq!(rasterizer.path, GeometryPath::Native);
        assert_eq!(rasterizer.pipeline.line_stipple, Some(stipple));
        let without = Features {
            stippled_bresenham_lines: false,
            ..all_features()
        };
        let shader = plan(
            Primitive::LineStrip,
            &state,
            targets(),
            &without,
            PathOverrides::default(),
        )
        .expect("drawn");
        assert_eq!(shader.path, GeometryPath::StippledLines);
        assert_eq!(
            shader.pipeline.program,
            Program::ColorStipple { flat: false }
        );
        assert_eq!(shader.pipeline.line_stipple, None);
        // Stipple does not apply to filled polygons or points.
        let fill = plan(
            Primitive::Triangles,
            &state,
            targets(),
            &without,
            PathOverrides::default(),
        )
        .expect("drawn");
        assert_eq!(fill.path, GeometryPath::Native);
        assert!(unsupported(Primitive::Triangles, &state).is_none());
        let line_mode = RasterState {
            polygon_mode: FacePolygonModes::both(PolygonMode::Line),
            ..state
        };
        assert!(unsupported(Primitive::Triangles, &line_mode).is_some());
    }
}
