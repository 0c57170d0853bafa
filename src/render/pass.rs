//! A render pass being recorded, and GL draws recorded into it: glBegin/glEnd-style vertex
//! lists (`draw`), element-indexed draws (`draw_elements`, glDrawElements and
//! glDrawRangeElements) and multi-draws (glMultiDrawArrays/Elements) through indirect draws.

use ash::vk;
use glam::Mat4;

use super::assemble::{self, Assembled, AssemblyCaps, AssemblyInput, Elements, IndexData};
use std::sync::Arc;

use super::buffer_object::{BufferKind, BufferObject};
use super::quad_pattern::{PatternRange, QuadPatterns};
use super::raster::{self, RasterState, MAX_CLIP_PLANES};
use super::renderer::Renderer;
use super::target::Target;
use super::uniforms::{BlockKind, BlockSlice};
use crate::geometry::primitive::to_native;
use crate::geometry::Primitive;
use crate::gpu::pipeline::{DynamicState, LineRasterization, PipelineCache};
use crate::gpu::query::{QueryKind, QueryPool};
use crate::gpu::render_pass::Load;
use crate::gpu::shader::{DrawBlock, LightingBlock, PushConstants, DRAW_SET, MATERIAL_SLOTS};
use crate::gpu::state::{PolygonMode, ShadeModel, Topology};
use crate::gpu::vertex::{StippleVertex, Vertex};
use crate::gpu::{Error, Result};
use crate::math::projection::{gl_to_vulkan_clip, viewport_to_vulkan};
use crate::render::shading::Material;

/// One GL draw: glBegin(primitive) … glEnd with the current matrices and state.
#[derive(Clone, Copy, Debug)]
pub struct Draw<'a> {
    /// GL primitive type.
    pub primitive: Primitive,
    /// Vertices in GL order (or the vertex array an element draw indexes).
    pub vertices: &'a [Vertex],
    /// GL: glEdgeFlag per vertex; `None` is all true.
    pub edge_flags: Option<&'a [bool]>,
    /// GL_MODELVIEW.
    pub modelview: Mat4,
    /// GL_PROJECTION (GL convention).
    pub projection: Mat4,
    /// Fixed-function state.
    pub state: &'a RasterState,
}

impl<'a> Draw<'a> {
    /// A draw with no vertices and identity matrices: what planning and pipeline setup need
    /// of a draw whose vertices live elsewhere (buffer objects, secondaries).
    pub(crate) fn state_only(primitive: Primitive, state: &'a RasterState) -> Self {
        Self {
            primitive,
            vertices: &[],
            edge_flags: None,
            modelview: Mat4::IDENTITY,
            projection: Mat4::IDENTITY,
            state,
        }
    }
}

/// Size of the indices in an index buffer object (GL: glDrawElements' type).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IndexSize {
    /// GL_UNSIGNED_BYTE.
    U8,
    /// GL_UNSIGNED_SHORT.
    U16,
    /// GL_UNSIGNED_INT.
    U32,
}

impl IndexSize {
    /// Bytes per index.
    pub fn bytes(self) -> usize {
        match self {
            Self::U8 => 1,
            Self::U16 => 2,
            Self::U32 => 4,
        }
    }

    fn vk(self) -> vk::IndexType {
        match self {
            Self::U8 => vk::IndexType::UINT8_EXT,
            Self::U16 => vk::IndexType::UINT16,
            Self::U32 => vk::IndexType::UINT32,
        }
    }
}

/// Where a buffer-object draw takes its vertices.
#[derive(Clone, Copy, Debug)]
pub enum BufferSource<'a> {
    /// glDrawArrays(first, count) from the bound GL_ARRAY_BUFFER.
    Arrays {
        /// First vertex.
        first: u32,
        /// Vertex count.
        count: u32,
    },
    /// glDrawElements(count, type, offset) from the bound GL_ELEMENT_ARRAY_BUFFER.
    Elements {
        /// The index buffer.
        indices: &'a BufferObject,
        /// Index size.
        size: IndexSize,
        /// First index (the GL offset divided by the index size).
        first: u32,
        /// Index count.
        count: u32,
    },
}

/// A draw from buffer objects: vertices (and indices) already in GPU memory.
#[derive(Clone, Copy, Debug)]
pub struct BufferDraw<'a> {
    /// GL primitive type.
    pub primitive: Primitive,
    /// The vertex buffer (GL_ARRAY_BUFFER), holding `Vertex`es.
    pub vertices: &'a BufferObject,
    /// Which vertices.
    pub source: BufferSource<'a>,
    /// GL_MODELVIEW.
    pub modelview: Mat4,
    /// GL_PROJECTION.
    pub projection: Mat4,
    /// Fixed-function state.
    pub state: &'a RasterState,
}

/// One sub-draw of a multi-draw.
#[derive(Clone, Copy, Debug)]
pub enum SubDraw<'e> {
    /// glMultiDrawArrays' (first, count).
    Range {
        /// First vertex.
        first: u32,
        /// Vertex count.
        count: u32,
    },
    /// glMultiDrawElements' index list.
    Elements(Elements<'e>),
}

/// A render pass being recorded. Ends the Vulkan render pass when dropped or on [`Pass::end`].
///
/// Draws are recorded in GL order, each with its own matrices and [`RasterState`]; state that
/// Vulkan bakes into pipelines comes from the renderer's cache.
///
/// # Example
///
/// The depth test keeps the nearer of two overlapping squares, whatever the drawing order
/// (GL: glEnable(GL_DEPTH_TEST), glDepthFunc(GL_LESS)):
///
/// ```
/// use ashlar::geometry::Primitive;
/// use ashlar::gpu::Vertex;
/// use ashlar::render::{Clear, Draw, RasterState, Renderer, RendererOptions};
/// use glam::Mat4;
///
/// // A square over all of NDC x, y at depth `z` (GL's NDC z: -1 near, +1 far).
/// fn square(z: f32, color: [f32; 4]) -> Vec<Vertex> {
///     [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
///         .iter()
///         .map(|&[x, y]| Vertex::new([x, y, z], color))
///         .collect()
/// }
///
/// let mut renderer = Renderer::new(&RendererOptions::default())?;
/// let target = renderer.create_target(4, 4)?;
/// let depth_tested = RasterState { depth_test: true, ..RasterState::default() };
/// let near_green = square(-0.5, [0.0, 1.0, 0.0, 1.0]);
/// let far_blue = square(0.5, [0.0, 0.0, 1.0, 1.0]);
/// let mut pass = renderer.begin_pass(&target, &Clear::default())?;
/// for vertices in [&near_green, &far_blue] {
///     pass.draw(&Draw {
///         primitive: Primitive::Triangles,
///         vertices,
///         edge_flags: None,
///         modelview: Mat4::IDENTITY,
///         projection: Mat4::IDENTITY,
///         state: &depth_tested,
///     })?;
/// }
/// pass.end()?;
/// let image = renderer.read_color(&target)?;
/// assert!(image.pixels().all(|p| p.0 == [0, 255, 0, 255]));
/// # assert_eq!(renderer.validation_errors(), 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Pass<'r> {
    pub(crate) renderer: &'r mut Renderer,
    pub(crate) target: Target,
    pub(crate) cmd: vk::CommandBuffer,
    pub(crate) ended: bool,
    bound: BoundState,
    /// What the current render pass instance records: inline commands or secondaries.
    contents: vk::SubpassContents,
    /// Pipeline-statistics and occlusion queries begun and not yet ended (they may not span
    /// a switch of the render pass instance).
    open_queries: u32,
    /// Which depth-peeling layer draws peel ([`Pass::set_depth_peeling`]).
    peel: crate::gpu::Peel,
    /// Applied after the modelview where lighting and fog see the eye ([`Pass::set_eye_transform`]).
    eye_transform: Mat4,
    /// Material slots 1… of the draws inside [`Pass::with_vertex_materials`] (the first
    /// `vertex_material_count`).
    vertex_materials: [[Material; 2]; MATERIAL_SLOTS - 1],
    vertex_material_count: usize,
}

/// VkDrawIndexedIndirectCommand, byte for byte, as a plain-old-data value to stream.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct IndexedIndirect {
    index_count: u32,
    instance_count: u32,
    first_index: u32,
    vertex_offset: i32,
    first_instance: u32,
}

const _: () = assert!(
    std::mem::size_of::<IndexedIndirect>() == std::mem::size_of::<vk::DrawIndexedIndirectCommand>()
);

/// Pipeline and per-draw state of a draw, ready to bind.
#[derive(Clone, Copy)]
pub(crate) struct Setup {
    pipeline: vk::Pipeline,
    dynamic: DynamicState,
    viewport: vk::Viewport,
    scissor: vk::Rect2D,
    push: PushConstants,
    pub(crate) blocks: DrawBlocks,
}

/// The uniform blocks a draw's shaders read (sets `DRAW_SET` and `LIGHTING_SET`).
#[derive(Clone, Copy)]
pub(crate) struct DrawBlocks {
    /// Whether the program reads them at all.
    pub(crate) read: bool,
    /// The draw's own draw block (lighting, fog or clip planes), else the default one.
    pub(crate) draw: Option<DrawBlock>,
    /// The draw's lighting block (lighting), else the default one.
    pub(crate) lighting: Option<LightingBlock>,
}

impl DrawBlocks {
    /// Whether the blocks must be streamed (the default copies need not).
    pub(crate) fn streamed(&self) -> bool {
        self.read && (self.draw.is_some() || self.lighting.is_some())
    }
}

/// A draw ready to record: its setup and its geometry.
struct Prepared<'a> {
    setup: Setup,
    geometry: Assembled<'a>,
    /// Per-vertex stipple data of the line-stipple shader path (vertex binding 1).
    stipple: Option<Vec<StippleVertex>>,
}

/// Records the dynamic part of a pipeline description (every pipeline of the cache declares
/// these states dynamic, so the values stay valid across pipeline binds in the pass).
fn record_dynamic_state(vkd: &ash::Device, cmd: vk::CommandBuffer, dynamic: &DynamicState) {
    let faces = [vk::StencilFaceFlags::FRONT, vk::StencilFaceFlags::BACK];
    // SAFETY: `cmd` is recording; LINE_WIDTH is dynamic in every pipeline and the width was
    // checked against wideLines and lineWidthRange by the pipeline cache.
    unsafe { vkd.cmd_set_line_width(cmd, dynamic.line_width.get()) };
    for (i, face) in faces.into_iter().enumerate() {
        // SAFETY: the stencil states are dynamic in every pipeline; any u32 is a valid value.
        unsafe { vkd.cmd_set_stencil_reference(cmd, face, dynamic.stencil_reference[i]) };
        // SAFETY: as above.
        unsafe { vkd.cmd_set_stencil_compare_mask(cmd, face, dynamic.stencil_compare_mask[i]) };
        // SAFETY: as above.
        unsafe { vkd.cmd_set_stencil_write_mask(cmd, face, dynamic.stencil_write_mask[i]) };
    }
    // SAFETY: BLEND_CONSTANTS is dynamic in every pipeline.
    unsafe { vkd.cmd_set_blend_constants(cmd, &dynamic.blend_constants.map(f32::from_bits)) };
}

fn check_state(state: &RasterState) -> Result<()> {
    let out_of_range = |what: &str, value: String, expected: &str| Error::OutOfRange {
        what: what.into(),
        value,
        expected: expected.into(),
    };
    for (i, &d) in state.depth_range.iter().enumerate() {
        if !(0.0..=1.0).contains(&d) {
            return Err(out_of_range(
                &format!("depth_range[{i}]"),
                d.to_string(),
                "a value in [0, 1]",
            ));
        }
    }
    if !(state.point_size.is_finite() && state.point_size > 0.0) {
        return Err(out_of_range(
            "point_size",
            state.point_size.to_string(),
            "a finite size greater than 0",
        ));
    }
    if !(state.line_width.is_finite() && state.line_width > 0.0) {
        return Err(out_of_range(
            "line_width",
            state.line_width.to_string(),
            "a finite width greater than 0",
        ));
    }
    for (i, plane) in state.clip_planes.iter().enumerate() {
        if let Some(plane) = plane {
            // GL takes any plane; (0, 0, 0, d) keeps everything or nothing by d's sign.
            if !plane.iter().all(|c| c.is_finite()) {
                return Err(out_of_range(
                    &format!("clip_planes[{i}]"),
                    format!("{plane:?}"),
                    "finite [a, b, c, d]",
                ));
            }
        }
    }
    let alpha_reference = state.alpha_func.reference;
    if !(0.0..=1.0).contains(&alpha_reference) {
        return Err(out_of_range(
            "alpha_func reference",
            alpha_reference.to_string(),
            "a value in [0, 1] (GL clamps it: AlphaFunc::clamped)",
        ));
    }
    super::shading::check(&state.shading).map_err(Error::Usage)?;
    for (name, rect) in [("scissor", state.scissor), ("viewport", state.viewport)] {
        if let Some([_, _, w, h]) = rect {
            if w < 0 || h < 0 {
                return Err(out_of_range(
                    name,
                    format!("{rect:?}"),
                    "a width and height of at least 0",
                ));
            }
        }
    }
    Ok(())
}

/// The eye-space clip planes of `state` in the object coordinates of a draw under
/// `modelview`: `plane · (M v) = (Mᵀ plane) · v`.
fn object_clip_planes(state: &RasterState, modelview: Mat4) -> [[f32; 4]; 6] {
    let transpose = modelview.transpose();
    state.clip_planes.map(|plane| match plane {
        Some(plane) => (transpose * glam::Vec4::from(plane)).to_array(),
        None => crate::gpu::shader::NO_CLIP_PLANE,
    })
}

/// The blocks a draw under `state` and `modelview` reads (every program of the cache does).
/// Lighting and fog see eye coordinates `eye_transform · modelview · v`; clip planes apply
/// to `modelview · v` (a planar shadow: the shadow where it lies, the planes on the
/// occluder).
/// `vertex_materials` fill material slots 1… of the lighting block.
pub(crate) fn draw_blocks(
    state: &RasterState,
    modelview: Mat4,
    eye_transform: Mat4,
    vertex_materials: &[[Material; 2]],
) -> DrawBlocks {
    let read = true;
    let shading = &state.shading;
    let alpha = state.active_alpha_test();
    let own_draw = read && state.needs_own_draw_block();
    DrawBlocks {
        read,
        draw: own_draw.then(|| {
            super::shading::draw_block(
                shading,
                eye_transform * modelview,
                object_clip_planes(state, modelview),
                alpha.unwrap_or_default().reference,
            )
        }),
        lighting: (read && shading.lighting)
            .then(|| super::shading::lighting_block(shading, vertex_materials)),
    }
}

/// What recording a draw reads: the renderer (device, pipeline cache, overrides) and the
/// target. Shared borrows only, so threads recording secondaries can plan draws too.
#[derive(Clone, Copy)]
pub(crate) struct DrawContext<'a> {
    pub(crate) renderer: &'a Renderer,
    pub(crate) target: &'a Target,
    /// Which depth-peeling layer draws peel ([`Pass::set_depth_peeling`]).
    pub(crate) peel: crate::gpu::Peel,
    /// [`Pass::set_eye_transform`].
    pub(crate) eye_transform: Mat4,
    /// [`Pass::with_vertex_materials`].
    pub(crate) vertex_materials: &'a [[Material; 2]],
    /// Whether draws may stream vertices rebuilt on the CPU (not on the threads recording
    /// secondaries, whose streaming arena is the primary's).
    pub(crate) can_stream: bool,
}

/// How a buffer-object draw is recorded.
// Returned once per draw and matched at once: boxing the setup would allocate per draw.
#[allow(clippy::large_enum_variant)]
pub(crate) enum BufferPlan {
    /// GL draws nothing.
    Skip,
    /// Vertices rebuilt on the CPU from the buffers' shadows and streamed.
    OnCpu,
    /// The buffers bound as they are.
    Native {
        setup: Setup,
        native: NativeBufferDraw,
    },
}

/// The GPU side of a native buffer-object draw.
pub(crate) enum NativeBufferDraw {
    /// `count` vertices or indices straight from the buffers.
    Bound { count: u32 },
    /// The vertex buffer with GL's split of smooth quads or quad strips from the renderer's
    /// static pattern (`render::quad_pattern`): nothing streamed.
    Pattern {
        range: PatternRange,
        vertex_offset: i32,
    },
    /// Indices generated for a primitive Vulkan lacks, to be streamed.
    Generated {
        indices: Vec<u32>,
        vertex_offset: i32,
    },
}

impl DrawContext<'_> {
    pub(crate) fn plan(
        &self,
        draw: &Draw<'_>,
        hides_edges: bool,
    ) -> Result<Option<raster::DrawPlan>> {
        check_state(draw.state)?;
        if let Some(why) = raster::unsupported(draw.primitive, draw.state) {
            return Err(Error::Usage(why));
        }
        let mut features = *self.renderer.device.features();
        if self.peel != crate::gpu::Peel::Off || !self.can_stream {
            // Depth peeling has no polygon-mode shader path, and the shader path streams its
            // vertices: plan as without one, so that draws which would take it only by choice
            // (point mode, to snap the points to GL's grid) stay native, with Vulkan's
            // unsnapped points; those that need it are refused (below, or by the caller).
            features.geometry_shader = false;
        }
        if self.renderer.device.info().limits.max_clip_distances < MAX_CLIP_PLANES as u32 {
            // The rasterizer cannot clip GL's six planes: test them per fragment.
            features.shader_clip_distance = false;
        }
        let Some(mut plan) = raster::plan_with_edge_flags(
            draw.primitive,
            hides_edges,
            draw.state,
            self.target.formats(),
            &features,
            self.renderer.overrides,
        ) else {
            return Ok(None);
        };
        let special_path = match plan.path {
            raster::GeometryPath::PolygonModes => Some("the polygon-mode geometry shader"),
            raster::GeometryPath::StippledLines => Some("line stipple in the fragment shader"),
            _ => None,
        };
        if let Some(path) = special_path {
            if self.peel != crate::gpu::Peel::Off {
                return Err(Error::Usage(format!(
                    "depth peeling of {:?} drawn through {path} is not supported",
                    draw.primitive
                )));
            }
        }
        if let crate::gpu::Program::Color { peel, .. } = &mut plan.pipeline.program {
            *peel = self.peel;
        }
        Ok(Some(plan))
    }

    /// Finishes a plan for `topology`: line rasterization, point-size checks, the pipeline
    /// from the cache, and the per-draw state.
    pub(crate) fn setup(
        &self,
        mut plan: raster::DrawPlan,
        topology: Topology,
        draw: &Draw<'_>,
        viewport: [f32; 4],
    ) -> Result<Setup> {
        let state = draw.state;
        let renderer = self.renderer;
        let features = *renderer.device.features();
        plan.pipeline.topology = topology;
        let rasterizes_lines = matches!(topology, Topology::LineList | Topology::LineStrip)
            || (topology.is_triangles() && plan.pipeline.polygon_mode == PolygonMode::Line);
        let fills = topology.is_triangles() && plan.pipeline.polygon_mode == PolygonMode::Fill;
        let polygon_shader = plan.pipeline.program.uses_geometry_shader();
        // The fragment tests only where they apply (the polygon-mode shader tells the
        // fragment shader per primitive).
        plan.pipeline.polygon_stipple = state
            .polygon_stipple
            .filter(|_| fills && draw.primitive.is_polygonal())
            .map(|p| p.framebuffer_rows(self.target.height()));
        plan.pipeline.point_smooth =
            state.point_smooth && (topology == Topology::PointList || polygon_shader);
        if !rasterizes_lines {
            plan.pipeline.line_stipple = None;
            // The width is meaningless there (the polygon-mode shader gets it as a push
            // constant); 1.0 keeps such draws valid without wideLines.
            plan.pipeline.line_width = crate::gpu::state::F32Bits::new(1.0);
        } else if features.bresenham_lines {
            // GL's aliased lines follow the diamond-exit rule, which is Vulkan's Bresenham mode.
            plan.pipeline.line_rasterization = LineRasterization::Bresenham;
        }
        let native_points = topology == Topology::PointList
            || (topology.is_triangles() && plan.pipeline.polygon_mode == PolygonMode::Point);
        let point_size = state.rasterized_point_size();
        if native_points && point_size != 1.0 && !plan.pipeline.program.uses_geometry_shader() {
            if !features.large_points {
                return Err(renderer
                    .device
                    .unsupported("largePoints", format!("point_size = {}", state.point_size)));
            }
            let [lo, hi] = renderer.device.info().limits.point_size_range;
            if point_size < lo || point_size > hi {
                return Err(Error::OutOfRange {
                    what: "point_size".into(),
                    value: state.point_size.to_string(),
                    expected: format!(
                        "{lo}..={hi} (pointSizeRange of {})",
                        renderer.device.info().name
                    ),
                });
            }
        }
        let pipeline = renderer.pipelines.get(&plan.pipeline)?;
        let [vx, vy, vw, vh] = viewport;
        let mvp = gl_to_vulkan_clip() * draw.projection * draw.modelview;
        Ok(Setup {
            pipeline,
            dynamic: plan.pipeline.dynamic(),
            viewport: vk::Viewport {
                x: vx,
                y: vy,
                width: vw,
                height: vh,
                min_depth: state.depth_range[0],
                max_depth: state.depth_range[1],
            },
            scissor: scissor_rect(state.scissor, self.target.width(), self.target.height()),
            push: PushConstants {
                mvp: mvp.to_cols_array(),
                viewport,
                point_size,
                line_width: state.line_width,
                face_modes: plan.face_modes,
                line_stipple: match (plan.pipeline.program, state.line_stipple) {
                    (crate::gpu::Program::ColorStipple { .. }, Some(stipple)) => stipple.packed(),
                    _ => 0,
                },
            },
            blocks: draw_blocks(
                state,
                draw.modelview,
                self.eye_transform,
                self.vertex_materials,
            ),
        })
    }

    /// The Vulkan viewport of a draw's state, `None` when it has no area.
    pub(crate) fn viewport_of(&self, state: &RasterState) -> Option<[f32; 4]> {
        let (width, height) = (self.target.width(), self.target.height());
        let gl_viewport = state
            .viewport
            .unwrap_or([0, 0, width as i32, height as i32]);
        clamp_viewport(gl_viewport, height, &self.renderer.device.info().limits)
    }

    /// Checks a buffer-object draw and decides how it is recorded.
    pub(crate) fn resolve_buffer_draw(
        &self,
        d: &BufferDraw<'_>,
        edge_flags: Option<&[bool]>,
    ) -> Result<BufferPlan> {
        let stride = std::mem::size_of::<Vertex>();
        let vbo = d.vertices;
        if vbo.kind() != BufferKind::Vertices || !vbo.size().is_multiple_of(stride) {
            return Err(Error::Usage(format!(
                "buffer object {:?} is not a vertex buffer of whole {stride}-byte vertices",
                vbo.name()
            )));
        }
        let vertex_count = (vbo.size() / stride) as u64;
        match d.source {
            BufferSource::Arrays { first, count } => {
                if u64::from(first) + u64::from(count) > vertex_count {
                    return Err(Error::OutOfRange {
                        what: format!("vertices of buffer object {:?}", vbo.name()),
                        value: format!("first {first}, count {count}"),
                        expected: format!("a range inside its {vertex_count} vertices"),
                    });
                }
            }
            BufferSource::Elements {
                indices,
                size,
                first,
                count,
            } => {
                let end = (u64::from(first) + u64::from(count)) * size.bytes() as u64;
                if indices.kind() != BufferKind::Indices || end > indices.size() as u64 {
                    return Err(Error::OutOfRange {
                        what: format!("indices of buffer object {:?}", indices.name()),
                        value: format!("first {first}, count {count} of {size:?}"),
                        expected: format!("a range inside its {} bytes", indices.size()),
                    });
                }
                if u64::from(indices.max_element(size.bytes())) >= vertex_count {
                    // Only an error if the drawn range really holds such an index.
                    let bad = IndexData::from_bytes(indices.contents(), size, first, count)
                        .iter_max()
                        .filter(|&m| u64::from(m) >= vertex_count);
                    if let Some(m) = bad {
                        return Err(Error::OutOfRange {
                            what: format!("an index of buffer object {:?}", indices.name()),
                            value: m.to_string(),
                            expected: format!(
                                "below the vertex count {vertex_count} of {:?}",
                                vbo.name()
                            ),
                        });
                    }
                }
            }
        }
        let draw = Draw {
            primitive: d.primitive,
            vertices: &[],
            edge_flags: None,
            modelview: d.modelview,
            projection: d.projection,
            state: d.state,
        };
        let hides_edges = edge_flags.is_some_and(|f| f.contains(&false));
        let Some(plan) = self.plan(&draw, hides_edges)? else {
            return Ok(BufferPlan::Skip);
        };
        let features = *self.renderer.device.features();
        let count = match d.source {
            BufferSource::Arrays { count, .. } | BufferSource::Elements { count, .. } => {
                count as usize
            }
        };
        let direct = d.primitive.draws_all_natively(count);
        let fan_ok = features.triangle_fans
            || d.primitive.native_topology() != Some(Topology::TriangleFan)
                && d.primitive != Primitive::Polygon;
        let index_ok = match d.source {
            BufferSource::Elements {
                size: IndexSize::U8,
                ..
            } => features.index_type_uint8 || !direct,
            _ => true,
        };
        if plan.path != raster::GeometryPath::Native || !fan_ok || !index_ok {
            return Ok(BufferPlan::OnCpu);
        }
        let Some(viewport) = self.viewport_of(d.state) else {
            return Ok(BufferPlan::Skip);
        };
        let flat = d.state.shade_model == ShadeModel::Flat;
        let bound = NativeBufferDraw::Bound {
            count: count as u32,
        };
        let (topology, native) = match d.source {
            BufferSource::Arrays { .. } | BufferSource::Elements { .. } if direct => {
                (d.primitive.native_topology(), bound)
            }
            BufferSource::Arrays { first, .. } => {
                match QuadPatterns::range(d.primitive, count, flat) {
                    // Smooth quads and quad strips: GL's split from the renderer's pattern.
                    Some(range) => (
                        Some(Topology::TriangleList),
                        NativeBufferDraw::Pattern {
                            range,
                            vertex_offset: first as i32,
                        },
                    ),
                    None => {
                        let native = to_native(d.primitive, count, flat);
                        if native.indices.len() == count && assemble::is_identity(&native.indices) {
                            // Smooth polygons (fans) draw their vertices as they are.
                            (Some(native.topology), bound)
                        } else {
                            let indices = native.indices;
                            let vertex_offset = first as i32;
                            let generated = NativeBufferDraw::Generated {
                                indices,
                                vertex_offset,
                            };
                            (Some(native.topology), generated)
                        }
                    }
                }
            }
            BufferSource::Elements {
                indices,
                size,
                first,
                ..
            } => {
                let native = to_native(d.primitive, count, flat);
                let typed = IndexData::from_bytes(indices.contents(), size, first, count as u32);
                let composed = native
                    .indices
                    .iter()
                    .map(|&i| typed.get(i as usize))
                    .collect();
                let generated = NativeBufferDraw::Generated {
                    indices: composed,
                    vertex_offset: 0,
                };
                (Some(native.topology), generated)
            }
        };
        let Some(topology) = topology else {
            return Ok(BufferPlan::Skip);
        };
        if matches!(&native, NativeBufferDraw::Generated { indices, .. } if indices.is_empty()) {
            return Ok(BufferPlan::Skip);
        }
        let setup = self.setup(plan, topology, &draw, viewport)?;
        Ok(BufferPlan::Native { setup, native })
    }
}

/// What a command buffer has bound, so unchanged state is not recorded again. Dynamic state
/// and push constants persist across binds of pipelines that all declare them (every pipeline
/// of the cache shares the layout and dynamic states).
#[derive(Default)]
pub(crate) struct BoundState {
    pipeline: vk::Pipeline,
    viewport: Option<[f32; 6]>,
    scissor: Option<[i32; 4]>,
    push: Option<PushConstants>,
    dynamic: Option<DynamicState>,
    blocks: Option<[BlockSlice; 2]>,
}

impl BoundState {
    /// Binds the pipeline and records the per-draw state that changed since the last draw.
    pub(crate) fn record(
        &mut self,
        vkd: &ash::Device,
        cmd: vk::CommandBuffer,
        pipelines: &PipelineCache,
        p: &Setup,
        blocks: Option<[BlockSlice; 2]>,
    ) {
        if let Some(slices) = blocks.filter(|b| self.blocks != Some(*b)) {
            let sets = slices.map(|s| s.set);
            let offsets = slices.map(|s| s.offset);
            // SAFETY: the sets are of the layout's DRAW_SET and LIGHTING_SET layouts, their
            // buffers alive until the submission completes (arena chunks by serial, the default
            // blocks for the renderer's life); each offset is aligned to
            // minUniformBufferOffsetAlignment and leaves the block inside its buffer.
            unsafe {
                vkd.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    pipelines.layout(),
                    DRAW_SET,
                    &sets,
                    &offsets,
                )
            };
            self.blocks = Some(slices);
        }
        if p.pipeline != self.pipeline {
            // SAFETY: `cmd` is inside a render pass compatible with the pipeline's.
            unsafe { vkd.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, p.pipeline) };
            self.pipeline = p.pipeline;
        }
        if self.dynamic != Some(p.dynamic) {
            record_dynamic_state(vkd, cmd, &p.dynamic);
            self.dynamic = Some(p.dynamic);
        }
        let v = &p.viewport;
        let viewport_key = [v.x, v.y, v.width, v.height, v.min_depth, v.max_depth];
        if self.viewport != Some(viewport_key) {
            // SAFETY: the viewport is dynamic in every pipeline of the cache and was clamped to
            // the device's limits.
            unsafe { vkd.cmd_set_viewport(cmd, 0, std::slice::from_ref(v)) };
            self.viewport = Some(viewport_key);
        }
        let s = &p.scissor;
        let scissor_key = [
            s.offset.x,
            s.offset.y,
            s.extent.width as i32,
            s.extent.height as i32,
        ];
        if self.scissor != Some(scissor_key) {
            // SAFETY: dynamic in every pipeline; the rectangle lies inside the framebuffer.
            unsafe { vkd.cmd_set_scissor(cmd, 0, std::slice::from_ref(s)) };
            self.scissor = Some(scissor_key);
        }
        if self.push != Some(p.push) {
            self.push = Some(p.push);
            // SAFETY: the range matches the layout's push-constant range.
            unsafe {
                vkd.cmd_push_constants(
                    cmd,
                    pipelines.layout(),
                    pipelines.push_constant_stages(),
                    0,
                    bytemuck::bytes_of(&p.push),
                )
            };
        }
    }
}

/// Binds a native buffer-object draw's buffers as they are and records the draw (pipeline and
/// state already bound). The buffers' current copies are pushed to `keep` for the first use in
/// submission `serial`.
/// Records a [`NativeBufferDraw::Pattern`] of `d` from `patterns` into `cmd`: its vertex
/// buffer, the pattern as index buffer, the range with the draw's first vertex as offset.
pub(crate) fn record_pattern_buffer_draw(
    vkd: &ash::Device,
    cmd: vk::CommandBuffer,
    d: &BufferDraw<'_>,
    patterns: &QuadPatterns,
    (range, vertex_offset): (PatternRange, i32),
    serial: crate::gpu::Serial,
    keep: &mut Vec<Arc<crate::gpu::buffer::Buffer>>,
) {
    let (vertex_buffer, kept) = d.vertices.use_in(serial);
    keep.extend(kept);
    // SAFETY: the buffer object's current copy is kept alive by the submission (`keep`) and
    // no update writes it while a recorded draw reads it (see buffer_object); the pattern
    // lives as long as the renderer, which outlives every submission.
    unsafe {
        vkd.cmd_bind_vertex_buffers(cmd, 0, &[vertex_buffer], &[0]);
        vkd.cmd_bind_index_buffer(cmd, patterns.buffer(), 0, QuadPatterns::INDEX_TYPE);
    }
    // SAFETY: the range lies in the pattern, and its largest index plus the first vertex
    // addresses the draw's last vertex, inside the vertex buffer (checked in resolve).
    unsafe {
        vkd.cmd_draw_indexed(
            cmd,
            range.index_count,
            1,
            range.first_index,
            vertex_offset,
            0,
        )
    };
}

pub(crate) fn record_bound_buffer_draw(
    vkd: &ash::Device,
    cmd: vk::CommandBuffer,
    d: &BufferDraw<'_>,
    count: u32,
    serial: crate::gpu::Serial,
    keep: &mut Vec<Arc<crate::gpu::buffer::Buffer>>,
) {
    let (vertex_buffer, kept) = d.vertices.use_in(serial);
    keep.extend(kept);
    // SAFETY: the buffer object's current copy is kept alive by the submission (`keep`) and
    // no update writes it while a recorded draw reads it (see buffer_object).
    unsafe { vkd.cmd_bind_vertex_buffers(cmd, 0, &[vertex_buffer], &[0]) };
    match d.source {
        BufferSource::Arrays { first, .. } => {
            // SAFETY: first + count lies inside the vertex buffer (checked in resolve).
            unsafe { vkd.cmd_draw(cmd, count, 1, first, 0) };
        }
        BufferSource::Elements {
            indices,
            size,
            first,
            ..
        } => {
            let (index_buffer, kept) = indices.use_in(serial);
            keep.extend(kept);
            // SAFETY: as for the vertex buffer; the index type is supported (UINT8 only with
            // its extension, checked in resolve).
            unsafe { vkd.cmd_bind_index_buffer(cmd, index_buffer, 0, size.vk()) };
            // SAFETY: the indices first..first+count lie in the buffer and every index is below
            // the vertex count (checked in resolve).
            unsafe { vkd.cmd_draw_indexed(cmd, count, 1, first, 0, 0) };
        }
    }
}

impl<'r> Pass<'r> {
    pub(crate) fn new(renderer: &'r mut Renderer, target: Target, cmd: vk::CommandBuffer) -> Self {
        Self {
            renderer,
            target,
            cmd,
            ended: false,
            bound: BoundState::default(),
            contents: vk::SubpassContents::INLINE,
            open_queries: 0,
            peel: crate::gpu::Peel::Off,
            eye_transform: Mat4::IDENTITY,
            vertex_materials: [[Material::default(); 2]; MATERIAL_SLOTS - 1],
            vertex_material_count: 0,
        }
    }

    /// The target being rendered.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// The renderer the pass records into.
    pub fn renderer(&self) -> &Renderer {
        self.renderer
    }

    /// Records one GL draw of `draw.vertices` in order (glBegin/glEnd, glDrawArrays).
    pub fn draw(&mut self, draw: &Draw<'_>) -> Result<()> {
        self.draw_indexed(draw, None, None)
    }

    /// Records glDrawElements: the primitive is assembled from `elements`, which index
    /// `draw.vertices`. Only the referenced vertex range is streamed; 8-bit indices are widened
    /// to 16 bits on devices without VK_EXT_index_type_uint8.
    pub fn draw_elements(&mut self, draw: &Draw<'_>, elements: Elements<'_>) -> Result<()> {
        self.draw_indexed(draw, Some(elements), None)
    }

    /// Records glDrawRangeElements: like [`Pass::draw_elements`], with every element promised
    /// (and checked) to lie in `start..=end`, the range that is streamed.
    pub fn draw_range_elements(
        &mut self,
        draw: &Draw<'_>,
        start: u32,
        end: u32,
        elements: Elements<'_>,
    ) -> Result<()> {
        if start > end {
            return Err(Error::OutOfRange {
                what: "draw_range_elements range".into(),
                value: format!("{start}..={end}"),
                expected: "start <= end".into(),
            });
        }
        self.draw_indexed(draw, Some(elements), Some((start, end)))
    }

    fn draw_indexed(
        &mut self,
        draw: &Draw<'_>,
        elements: Option<Elements<'_>>,
        range: Option<(u32, u32)>,
    ) -> Result<()> {
        let Some(prepared) = self.prepare(draw, elements, range)? else {
            self.renderer.skipped_draws += 1;
            return Ok(());
        };
        self.bind_state(&prepared.setup)?;
        let vertex = self.stream(bytemuck::cast_slice(&prepared.geometry.vertices))?;
        if let Some(stipple) = &prepared.stipple {
            let slice = self.stream(bytemuck::cast_slice(stipple))?;
            let vkd = self.renderer.device.handle();
            // SAFETY: as for the vertices below; one StippleVertex per streamed vertex.
            unsafe { vkd.cmd_bind_vertex_buffers(self.cmd, 1, &[slice.buffer], &[slice.offset]) };
        }
        let vkd = self.renderer.device.handle();
        // SAFETY: the stream chunk stays alive and unmodified until this submission completes.
        unsafe { vkd.cmd_bind_vertex_buffers(self.cmd, 0, &[vertex.buffer], &[vertex.offset]) };
        match &prepared.geometry.indices {
            Some(indices) => {
                self.draw_streamed_indices(indices, prepared.geometry.vertex_offset)?
            }
            None => {
                // SAFETY: the vertex buffer holds this many vertices.
                unsafe { vkd.cmd_draw(self.cmd, prepared.geometry.vertices.len() as u32, 1, 0, 0) };
            }
        }
        self.renderer.draws += 1;
        Ok(())
    }

    /// Records glMultiDrawArrays / glMultiDrawElements: the sub-draws of `draw.vertices`, in
    /// order, as one indirect draw where the device has `multiDrawIndirect` and the draws take
    /// the native path, else as a loop of draws. Either way the image is that of the loop.
    pub fn multi_draw(&mut self, draw: &Draw<'_>, sub_draws: &[SubDraw<'_>]) -> Result<()> {
        let n = draw.vertices.len();
        for (i, sub) in sub_draws.iter().enumerate() {
            if let SubDraw::Range { first, count } = *sub {
                if first as usize + count as usize > n {
                    return Err(Error::OutOfRange {
                        what: format!("sub-draw {i}"),
                        value: format!("first {first}, count {count}"),
                        expected: format!("a range inside the {n} vertices"),
                    });
                }
            }
        }
        let features = *self.renderer.device.features();
        let plan = self.plan(draw, false)?;
        let native = plan.is_some_and(|p| p.path == raster::GeometryPath::Native);
        if !(features.multi_draw_indirect && native) || sub_draws.len() < 2 {
            return self.multi_draw_loop(draw, sub_draws);
        }
        // Assemble each sub-draw as an indexed draw over the whole vertex array, then record
        // them as one vkCmdDrawIndexedIndirect over a shared index stream.
        let mut index_data: Vec<u32> = Vec::new();
        let mut commands: Vec<IndexedIndirect> = Vec::new();
        let mut prepared_first = None;
        for sub in sub_draws {
            let owned: Vec<u32>;
            let elements = match *sub {
                SubDraw::Range { first, count } => {
                    owned = (first..first + count).collect();
                    Elements::U32(&owned)
                }
                SubDraw::Elements(e) => e,
            };
            let Some(prepared) =
                self.prepare(draw, Some(elements), Some((0, n.saturating_sub(1) as u32)))?
            else {
                continue;
            };
            let Some(indices) = &prepared.geometry.indices else {
                continue;
            };
            commands.push(IndexedIndirect {
                index_count: indices.count() as u32,
                instance_count: 1,
                first_index: index_data.len() as u32,
                vertex_offset: 0,
                first_instance: 0,
            });
            index_data.extend(indices.to_u32_vec());
            if prepared_first.is_none() {
                prepared_first = Some(prepared.setup);
            }
        }
        let Some(setup) = prepared_first else {
            self.renderer.skipped_draws += 1;
            return Ok(());
        };
        self.bind_state(&setup)?;
        let vertex = self.stream(bytemuck::cast_slice(draw.vertices))?;
        let index = self.stream(bytemuck::cast_slice(&index_data))?;
        // The index stream is bound at offset 0 and its position goes into each command's
        // firstIndex instead: equivalent by the spec, and Mesa 22's lavapipe ignores the bound
        // index-buffer offset in indirect draws (it draws nothing otherwise).
        let index_base = (index.offset / 4) as u32;
        for command in &mut commands {
            command.first_index += index_base;
        }
        let max_count = self
            .renderer
            .device
            .info()
            .limits
            .max_draw_indirect_count
            .max(1) as usize;
        let stride = std::mem::size_of::<IndexedIndirect>() as u32;
        let vkd = self.renderer.device.handle();
        // SAFETY: stream chunks stay alive and unmodified until this submission completes.
        unsafe { vkd.cmd_bind_vertex_buffers(self.cmd, 0, &[vertex.buffer], &[vertex.offset]) };
        // SAFETY: as above; 16-byte aligned u32 indices.
        unsafe { vkd.cmd_bind_index_buffer(self.cmd, index.buffer, 0, vk::IndexType::UINT32) };
        for chunk in commands.chunks(max_count) {
            let indirect = self.stream(bytemuck::cast_slice(chunk))?;
            let vkd = self.renderer.device.handle();
            // SAFETY: `multiDrawIndirect` is enabled, drawCount <= maxDrawIndirectCount, the
            // stride is the command size and the offset a multiple of 4; every command's
            // indices lie in the bound index stream and address streamed vertices.
            unsafe {
                vkd.cmd_draw_indexed_indirect(
                    self.cmd,
                    indirect.buffer,
                    indirect.offset,
                    chunk.len() as u32,
                    stride,
                )
            };
        }
        self.renderer.draws += 1;
        Ok(())
    }

    /// Records a draw from buffer objects. On the native path the vertex (and index) buffers
    /// are bound as they are, nothing is streamed but generated indices for GL's converted
    /// primitives; the paths that rebuild vertices on the CPU read the buffers' shadows.
    pub fn draw_buffers(&mut self, d: &BufferDraw<'_>) -> Result<()> {
        self.draw_buffers_with_flags(d, None)
    }

    /// [`Pass::draw_buffers`] with GL edge flags, one per vertex of the vertex buffer.
    pub(crate) fn draw_buffers_with_flags(
        &mut self,
        d: &BufferDraw<'_>,
        edge_flags: Option<&[bool]>,
    ) -> Result<()> {
        let (setup, native) = match self.context().resolve_buffer_draw(d, edge_flags)? {
            BufferPlan::Skip => {
                self.renderer.skipped_draws += 1;
                return Ok(());
            }
            BufferPlan::OnCpu => return self.draw_buffers_on_cpu(d, edge_flags),
            BufferPlan::Native { setup, native } => (setup, native),
        };
        self.bind_state(&setup)?;
        let serial = self.renderer.commands.open_serial()?;
        let mut keep = Vec::new();
        let vkd = self.renderer.device.handle();
        match native {
            NativeBufferDraw::Bound { count } => {
                record_bound_buffer_draw(vkd, self.cmd, d, count, serial, &mut keep)
            }
            NativeBufferDraw::Pattern {
                range,
                vertex_offset,
            } => record_pattern_buffer_draw(
                vkd,
                self.cmd,
                d,
                &self.renderer.quad_patterns,
                (range, vertex_offset),
                serial,
                &mut keep,
            ),
            NativeBufferDraw::Generated {
                indices,
                vertex_offset,
            } => {
                let (vertex_buffer, kept) = d.vertices.use_in(serial);
                keep.extend(kept);
                // SAFETY: the buffer object's current copy is kept alive by this submission
                // and no update writes it while a recorded draw reads it (see buffer_object).
                unsafe { vkd.cmd_bind_vertex_buffers(self.cmd, 0, &[vertex_buffer], &[0]) };
                self.draw_streamed_indices(&IndexData::U32(indices), vertex_offset)?;
            }
        }
        for buffer in keep {
            self.renderer.commands.keep_alive(buffer)?;
        }
        self.renderer.draws += 1;
        Ok(())
    }

    /// The paths that rebuild vertices on the CPU: read the buffers' shadows and stream them,
    /// like client arrays.
    fn draw_buffers_on_cpu(
        &mut self,
        d: &BufferDraw<'_>,
        edge_flags: Option<&[bool]>,
    ) -> Result<()> {
        let draw = Draw {
            primitive: d.primitive,
            vertices: &[],
            edge_flags: None,
            modelview: d.modelview,
            projection: d.projection,
            state: d.state,
        };
        let vertices: Vec<Vertex> = bytemuck::pod_collect_to_vec(d.vertices.contents());
        match d.source {
            BufferSource::Arrays { first, count } => {
                let range = first as usize..first as usize + count as usize;
                let edge_flags = edge_flags.map(|f| &f[range.clone()]);
                self.draw(&Draw {
                    vertices: &vertices[range],
                    edge_flags,
                    ..draw
                })
            }
            BufferSource::Elements {
                indices,
                size,
                first,
                count,
            } => {
                let typed = IndexData::from_bytes(indices.contents(), size, first, count);
                self.draw_elements(
                    &Draw {
                        vertices: &vertices,
                        edge_flags,
                        ..draw
                    },
                    typed.as_elements(),
                )
            }
        }
    }

    /// Streams `indices`, binds them and records the indexed draw (vertex buffer already
    /// bound). Every index plus `vertex_offset` must address a bound vertex.
    fn draw_streamed_indices(&mut self, indices: &IndexData, vertex_offset: i32) -> Result<()> {
        let slice = self.stream(indices.bytes())?;
        let vkd = self.renderer.device.handle();
        // SAFETY: the stream chunk stays alive and unmodified until this submission
        // completes; offsets are 16-byte aligned (a multiple of every index size) and the
        // index type is supported (UINT8 only with its extension, see `assemble`).
        unsafe {
            vkd.cmd_bind_index_buffer(self.cmd, slice.buffer, slice.offset, indices.index_type())
        };
        // SAFETY: the caller's indices address bound vertices (checked by `assemble`, or a
        // conversion of a checked range).
        unsafe { vkd.cmd_draw_indexed(self.cmd, indices.count() as u32, 1, 0, vertex_offset, 0) };
        Ok(())
    }

    /// Writes GPU timestamp `index` of `pool` once every earlier command has finished
    /// (bottom of pipe). The pool must have been reset before the pass; the submission keeps
    /// it alive.
    pub fn write_timestamp(&mut self, pool: &Arc<QueryPool>, index: u32) -> Result<()> {
        self.ensure_contents(vk::SubpassContents::INLINE)?;
        pool.write_timestamp(self.cmd, index, vk::PipelineStageFlags::BOTTOM_OF_PIPE)?;
        self.renderer.commands.keep_alive(Arc::clone(pool))
    }

    /// Begins pipeline-statistics query `index` (ended by [`Pass::end_statistics`] in the
    /// same pass).
    pub fn begin_statistics(&mut self, pool: &Arc<QueryPool>, index: u32) -> Result<()> {
        if pool.kind() != QueryKind::PipelineStatistics {
            return Err(Error::Usage(
                "begin_statistics needs a pipeline-statistics pool".into(),
            ));
        }
        self.ensure_contents(vk::SubpassContents::INLINE)?;
        pool.begin(self.cmd, index)?;
        self.open_queries += 1;
        self.renderer.commands.keep_alive(Arc::clone(pool))
    }

    /// Begins occlusion query `index` of `pool` (reset beforehand, outside the pass): it
    /// counts the samples of the following draws that pass the depth and stencil tests.
    pub fn begin_occlusion(&mut self, pool: &Arc<QueryPool>, index: u32) -> Result<()> {
        if pool.kind() != QueryKind::Occlusion {
            return Err(Error::Usage(
                "begin_occlusion needs an occlusion pool".into(),
            ));
        }
        self.ensure_contents(vk::SubpassContents::INLINE)?;
        pool.begin(self.cmd, index)?;
        self.open_queries += 1;
        self.renderer.commands.keep_alive(Arc::clone(pool))
    }

    /// Ends occlusion query `index`.
    pub fn end_occlusion(&mut self, pool: &Arc<QueryPool>, index: u32) -> Result<()> {
        self.end_statistics(pool, index)
    }

    /// Ends pipeline-statistics query `index`.
    pub fn end_statistics(&mut self, pool: &Arc<QueryPool>, index: u32) -> Result<()> {
        pool.end(self.cmd, index)?;
        self.open_queries = self.open_queries.saturating_sub(1);
        Ok(())
    }

    fn multi_draw_loop(&mut self, draw: &Draw<'_>, sub_draws: &[SubDraw<'_>]) -> Result<()> {
        for sub in sub_draws {
            match *sub {
                SubDraw::Range { first, count } => {
                    let range = first as usize..first as usize + count as usize;
                    let edge_flags = draw.edge_flags.map(|f| &f[range.clone()]);
                    self.draw(&Draw {
                        vertices: &draw.vertices[range],
                        edge_flags,
                        ..*draw
                    })?;
                }
                SubDraw::Elements(elements) => self.draw_elements(draw, elements)?,
            }
        }
        Ok(())
    }

    fn stream(&mut self, bytes: &[u8]) -> Result<super::stream::StreamSlice> {
        let renderer = &mut *self.renderer;
        let serial = renderer.commands.open_serial()?;
        let completed = renderer.commands.completed_serial();
        renderer.stream.push(bytes, serial, completed)
    }

    /// What planning a draw in this pass reads.
    pub(crate) fn context(&self) -> DrawContext<'_> {
        DrawContext {
            renderer: self.renderer,
            target: &self.target,
            peel: self.peel,
            can_stream: true,
            eye_transform: self.eye_transform,
            vertex_materials: &self.vertex_materials[..self.vertex_material_count],
        }
    }

    fn plan(&self, draw: &Draw<'_>, hides_edges: bool) -> Result<Option<raster::DrawPlan>> {
        self.context().plan(draw, hides_edges)
    }

    /// Plans, assembles and checks one draw; `None` when GL would draw nothing.
    fn prepare<'a>(
        &mut self,
        draw: &Draw<'a>,
        elements: Option<Elements<'_>>,
        range: Option<(u32, u32)>,
    ) -> Result<Option<Prepared<'a>>> {
        let state = draw.state;
        let hides_edges = draw.edge_flags.is_some_and(|flags| flags.contains(&false));
        let Some(plan) = self.plan(draw, hides_edges)? else {
            return Ok(None);
        };
        let features = *self.renderer.device.features();
        let Some([vx, vy, vw, vh]) = self.viewport_of(state) else {
            // A zero-sized viewport (GL: glViewport(x, y, 0, h)) rasterizes nothing.
            return Ok(None);
        };
        let caps = AssemblyCaps {
            triangle_fans: features.triangle_fans,
            index_type_uint8: features.index_type_uint8,
        };
        let input = AssemblyInput {
            primitive: draw.primitive,
            vertices: draw.vertices,
            elements,
            range,
            edge_flags: draw.edge_flags,
            flat: state.shade_model == ShadeModel::Flat,
            lit: state.shading.lighting,
            path: plan.path,
        };
        let Some(geometry) = assemble::assemble(&input, caps)? else {
            return Ok(None);
        };
        let path = plan.path;
        let setup = self.setup(plan, geometry.topology, draw, [vx, vy, vw, vh])?;
        let stipple = (path == raster::GeometryPath::StippledLines).then(|| {
            let mvp = Mat4::from_cols_array(&setup.push.mvp);
            let clip = |v: &Vertex| mvp * glam::Vec3::from(v.position).extend(1.0);
            // In GL's order, also where the assembly drew the segments reversed.
            let reversed = assemble::reversed_lit_segments(&input);
            let segments: Vec<[glam::Vec4; 2]> = geometry
                .vertices
                .chunks_exact(2)
                .map(|s| {
                    if reversed {
                        [clip(&s[1]), clip(&s[0])]
                    } else {
                        [clip(&s[0]), clip(&s[1])]
                    }
                })
                .collect();
            let per_segment = crate::geometry::stipple::segment_stipple(
                &segments,
                draw.primitive == Primitive::Lines,
                [vx, vy, vw, vh],
            );
            per_segment.iter().flat_map(|s| [*s, *s]).collect()
        });
        Ok(Some(Prepared {
            setup,
            geometry,
            stipple,
        }))
    }

    pub(crate) fn setup(
        &self,
        plan: raster::DrawPlan,
        topology: Topology,
        draw: &Draw<'_>,
        viewport: [f32; 4],
    ) -> Result<Setup> {
        self.context().setup(plan, topology, draw, viewport)
    }

    pub(crate) fn viewport_of(&self, state: &RasterState) -> Option<[f32; 4]> {
        self.context().viewport_of(state)
    }

    /// Binds the pipeline and records the per-draw state that changed since the last draw.
    pub(crate) fn bind_state(&mut self, p: &Setup) -> Result<()> {
        self.ensure_contents(vk::SubpassContents::INLINE)?;
        let blocks = self.block_slices(&p.blocks)?;
        let renderer = &*self.renderer;
        self.bound.record(
            renderer.device.handle(),
            self.cmd,
            &renderer.pipelines,
            p,
            blocks,
        );
        Ok(())
    }

    /// Streams a draw's uniform blocks (a block equal to the last one of its kind in this
    /// submission is bound again, not copied) and returns where they are; `None` when the
    /// program reads none.
    pub(crate) fn block_slices(&mut self, blocks: &DrawBlocks) -> Result<Option<[BlockSlice; 2]>> {
        if !blocks.read {
            return Ok(None);
        }
        let renderer = &mut *self.renderer;
        let mut slices = renderer.default_blocks.slices;
        if blocks.streamed() {
            let serial = renderer.commands.open_serial()?;
            let completed = renderer.commands.completed_serial();
            let layouts = renderer.pipelines.block_set_layouts();
            let own = [
                (
                    BlockKind::Draw,
                    blocks.draw.as_ref().map(bytemuck::bytes_of),
                ),
                (
                    BlockKind::Lighting,
                    blocks.lighting.as_ref().map(bytemuck::bytes_of),
                ),
            ];
            for (slice, (kind, bytes)) in slices.iter_mut().zip(own) {
                if let Some(bytes) = bytes {
                    *slice = renderer
                        .uniforms
                        .push(kind, bytes, serial, completed, layouts)?;
                }
            }
        }
        Ok(Some(slices))
    }

    /// Makes the current render pass instance record `contents`. Vulkan 1.0 cannot mix inline
    /// commands and secondary command buffers in one subpass, so switching ends the instance
    /// and begins another that keeps every attachment (load op LOAD). The primary's bound
    /// state is undefined afterwards and is recorded again by the next draw.
    pub(crate) fn ensure_contents(&mut self, contents: vk::SubpassContents) -> Result<()> {
        if self.contents == contents {
            return Ok(());
        }
        if self.peel != crate::gpu::Peel::Off {
            return Err(Error::Usage(
                "a depth-peeling pass records its draws inline; secondaries cannot peel".into(),
            ));
        }
        if self.open_queries > 0 {
            return Err(Error::Usage(
                "a pipeline-statistics or occlusion query cannot span display-list calls replayed from secondary command buffers (nor a switch to threaded recording)".into(),
            ));
        }
        let device = std::sync::Arc::clone(&self.renderer.device);
        let render_pass = self
            .target
            .render_pass(&device, Load::Keep, Load::Keep, Load::Keep)?;
        let inner = &self.target.inner;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(render_pass.raw())
            .framebuffer(inner.framebuffer.raw())
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent: inner.framebuffer.extent(),
            });
        // SAFETY: the previous instance was begun on this command buffer and is ended once.
        unsafe { device.handle().cmd_end_render_pass(self.cmd) };
        // SAFETY: the pass is compatible with the framebuffer, whose attachments stay in their
        // attachment layouts (initial = final layout); LOAD needs no clear values.
        unsafe {
            device
                .handle()
                .cmd_begin_render_pass(self.cmd, &begin, contents)
        };
        self.renderer.commands.keep_alive(render_pass)?;
        self.contents = contents;
        self.forget_bound_state();
        Ok(())
    }

    /// The plan of a draw of `primitive` under `state` in this pass.
    pub(crate) fn plan_for(
        &self,
        primitive: Primitive,
        state: &RasterState,
    ) -> Result<Option<raster::DrawPlan>> {
        self.plan(&Draw::state_only(primitive, state), false)
    }

    /// The serial the pass's commands will be submitted as.
    pub(crate) fn open_serial(&mut self) -> Result<crate::gpu::Serial> {
        self.renderer.commands.open_serial()
    }

    /// Keeps `object` alive until the pass's submission completed.
    pub(crate) fn keep_alive(&mut self, object: impl std::any::Any + Send + Sync) -> Result<()> {
        self.renderer.commands.keep_alive(object)
    }

    /// Records the draws of a display list into a new secondary command buffer that reads
    /// its modelview-projection from `matrices` at `matrix_offset` (one per instance), under
    /// `state` and this target's size and formats. Every draw must be drawable natively
    /// without generated indices, from its vertices or the quad pattern (the caller checks).
    pub(crate) fn record_list_secondary(
        &mut self,
        pool: &super::list_secondary::SecondaryPool,
        draws: &[(Primitive, u32, u32)],
        vertex_buffer: vk::Buffer,
        matrices: vk::Buffer,
        matrix_offset: u64,
        state: &RasterState,
    ) -> Result<vk::CommandBuffer> {
        let device = Arc::clone(&self.renderer.device);
        let render_pass = self
            .target
            .render_pass(&device, Load::Keep, Load::Keep, Load::Keep)?;
        let mut setups = Vec::with_capacity(draws.len());
        for &(primitive, first, count) in draws {
            let draw = Draw::state_only(primitive, state);
            let Some(mut plan) = self.plan(&draw, false)? else {
                continue;
            };
            let Some(viewport) = self.viewport_of(state) else {
                continue;
            };
            let flat = state.shade_model == ShadeModel::Flat;
            let pattern = QuadPatterns::range(primitive, count as usize, flat);
            let topology = match (pattern, primitive.native_topology()) {
                (Some(_), _) => Topology::TriangleList,
                (None, Some(t)) => t,
                (None, None) => to_native(primitive, count as usize, flat).topology,
            };
            plan.pipeline.program = crate::gpu::Program::ColorInstanced { flat };
            let mut setup = self.setup(plan, topology, &draw, viewport)?;
            // The matrix comes from the instance attribute.
            setup.push.mvp = [0.0; 16];
            setups.push((setup, first, count, pattern));
        }
        let cmd = pool.allocate()?;
        let inheritance = vk::CommandBufferInheritanceInfo::default()
            .render_pass(render_pass.raw())
            .subpass(0);
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(
                vk::CommandBufferUsageFlags::RENDER_PASS_CONTINUE
                    | vk::CommandBufferUsageFlags::SIMULTANEOUS_USE,
            )
            .inheritance_info(&inheritance);
        let vkd = device.handle();
        // SAFETY: a fresh secondary of this device; the inherited pass is compatible with the
        // target's, in which it will be executed (subpass 0).
        unsafe { vkd.begin_command_buffer(cmd, &begin) }.map_err(|result| Error::Vulkan {
            call: "vkBeginCommandBuffer",
            result,
        })?;
        // Lists that light, fog or clip are replayed into the primary (the caller checks):
        // these draws read the default blocks.
        let defaults = self.renderer.default_blocks.slices;
        // SAFETY: the default blocks live as long as the renderer, which outlives every
        // submission executing this secondary; offsets are the blocks' own.
        unsafe {
            vkd.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.renderer.pipelines.layout(),
                DRAW_SET,
                &defaults.map(|s| s.set),
                &defaults.map(|s| s.offset),
            )
        };
        for (setup, first, count, pattern) in &setups {
            // SAFETY: recording state of `cmd`, inside the inherited render pass; every
            // pipeline was made for a compatible pass and declares these dynamic states.
            unsafe { vkd.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, setup.pipeline) };
            record_dynamic_state(vkd, cmd, &setup.dynamic);
            // SAFETY: as above; viewport and scissor were clamped to the device limits.
            unsafe { vkd.cmd_set_viewport(cmd, 0, std::slice::from_ref(&setup.viewport)) };
            // SAFETY: as above.
            unsafe { vkd.cmd_set_scissor(cmd, 0, std::slice::from_ref(&setup.scissor)) };
            // SAFETY: the range matches the shared layout's push-constant range.
            unsafe {
                vkd.cmd_push_constants(
                    cmd,
                    self.renderer.pipelines.layout(),
                    self.renderer.pipelines.push_constant_stages(),
                    0,
                    bytemuck::bytes_of(&setup.push),
                )
            };
            // SAFETY: the list's vertex buffer and the matrix ring copy outlive every
            // submission that executes this secondary (kept alive at each execution).
            unsafe {
                vkd.cmd_bind_vertex_buffers(cmd, 0, &[vertex_buffer, matrices], &[0, matrix_offset])
            };
            match pattern {
                Some(range) => {
                    // SAFETY: the pattern lives as long as the renderer, which outlives every
                    // submission executing this secondary; the range's largest index plus
                    // `first` is the draw's last vertex, in the list's buffer; instance 0
                    // reads the slot's matrix.
                    unsafe {
                        vkd.cmd_bind_index_buffer(
                            cmd,
                            self.renderer.quad_patterns.buffer(),
                            0,
                            QuadPatterns::INDEX_TYPE,
                        );
                        vkd.cmd_draw_indexed(
                            cmd,
                            range.index_count,
                            1,
                            range.first_index,
                            *first as i32,
                            0,
                        );
                    }
                }
                // SAFETY: first + count lies in the list's vertex buffer; instance 0 reads the
                // slot's matrix.
                None => unsafe { vkd.cmd_draw(cmd, *count, 1, *first, 0) },
            }
        }
        // SAFETY: `cmd` is recording.
        unsafe { vkd.end_command_buffer(cmd) }.map_err(|result| Error::Vulkan {
            call: "vkEndCommandBuffer",
            result,
        })?;
        self.renderer.commands.keep_alive(render_pass)?;
        Ok(cmd)
    }

    /// Executes a recorded secondary in a render pass instance for secondaries.
    pub(crate) fn execute_secondary(&mut self, secondary: vk::CommandBuffer) -> Result<()> {
        self.ensure_contents(vk::SubpassContents::SECONDARY_COMMAND_BUFFERS)?;
        // SAFETY: the instance records secondaries; the secondary was recorded with
        // SIMULTANEOUS_USE for a compatible pass; what it references is kept alive by the
        // caller for this submission.
        unsafe {
            self.renderer
                .device
                .handle()
                .cmd_execute_commands(self.cmd, &[secondary])
        };
        // The primary's bound state is undefined after vkCmdExecuteCommands.
        self.forget_bound_state();
        self.renderer.draws += 1;
        Ok(())
    }

    /// Records commands of a technique's own pipeline (`gpu::CustomPipeline`): binds it and
    /// `sets` (set 0 first; each matching the pipeline's set layout, fully written, its images
    /// in the layouts it names), sets the viewport and scissor to the whole target, and hands
    /// the command buffer to `record`, which must only record commands valid inside this
    /// render pass for that pipeline. The caller keeps what the commands use alive with
    /// [`Pass::keep_alive`].
    pub(crate) fn record_custom(
        &mut self,
        pipeline: &crate::gpu::CustomPipeline,
        sets: &[vk::DescriptorSet],
        record: impl FnOnce(&ash::Device, vk::CommandBuffer),
    ) -> Result<()> {
        self.ensure_contents(vk::SubpassContents::INLINE)?;
        let (width, height) = (self.target.width(), self.target.height());
        let vkd = self.renderer.device.handle();
        // SAFETY: inside a render pass the pipeline's render pass is compatible with (the
        // caller made it from this target's pass).
        unsafe { vkd.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw()) };
        if !sets.is_empty() {
            // SAFETY: the caller's contract above: the sets match the pipeline's layout from
            // set 0 and what they name is alive and in the named layouts.
            unsafe {
                vkd.cmd_bind_descriptor_sets(
                    self.cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    pipeline.layout(),
                    0,
                    sets,
                    &[],
                )
            };
        }
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: width as f32,
            height: height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: viewport and scissor are dynamic in every custom pipeline; both cover the
        // framebuffer exactly.
        unsafe { vkd.cmd_set_viewport(self.cmd, 0, &[viewport]) };
        // SAFETY: as above.
        unsafe {
            vkd.cmd_set_scissor(
                self.cmd,
                0,
                &[vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent: vk::Extent2D { width, height },
                }],
            )
        };
        record(vkd, self.cmd);
        // The cache's pipelines must be bound again by the next GL draw.
        self.forget_bound_state();
        Ok(())
    }

    /// Makes the following draws peel one depth layer (`Program::Color { peel }`): each
    /// fragment is kept only in front of the depth in binding 1 of `set` and, for
    /// `Peel::Next`, behind the depth in binding 0; `set` is a set of the cache's
    /// technique-input layout whose images stay alive and sampled until the pass's
    /// submission completed (the caller keeps them with [`Pass::keep_alive`]). `None` (or
    /// `Peel::Off`) ends peeling.
    pub(crate) fn set_depth_peeling(
        &mut self,
        peel: Option<(vk::DescriptorSet, crate::gpu::Peel)>,
    ) -> Result<()> {
        self.ensure_contents(vk::SubpassContents::INLINE)?;
        self.peel = peel.map_or(crate::gpu::Peel::Off, |(_, layer)| layer);
        if let Some((set, _)) = peel.filter(|(_, layer)| *layer != crate::gpu::Peel::Off) {
            let vkd = self.renderer.device.handle();
            // SAFETY: the set matches set TECHNIQUE_SET of the cache's layout, is fully
            // written, and its images are in SHADER_READ_ONLY_OPTIMAL (the caller's barrier).
            unsafe {
                vkd.cmd_bind_descriptor_sets(
                    self.cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.renderer.pipelines.layout(),
                    crate::gpu::TECHNIQUE_SET,
                    &[set],
                    &[],
                )
            };
        }
        Ok(())
    }

    /// After secondaries ran (or a new pass instance began) nothing bound is known.
    /// Makes lighting and fog of the following draws see `transform · modelview` as eye
    /// coordinates while clip planes keep the modelview: a technique whose matrix is folded
    /// into the projection (a planar shadow's, so that clip planes see the occluder) still
    /// fogs the shadow where it lies, as GL does with the matrix on GL_MODELVIEW. The
    /// identity restores the default.
    pub(crate) fn set_eye_transform(&mut self, transform: Mat4) {
        self.eye_transform = transform;
    }

    /// Records `draws` with `materials` in material slots 1… of their lighting blocks: the
    /// materials glMaterial set between glBegin and glEnd, which each vertex names in its
    /// flags ([`crate::gpu::vertex::MATERIAL_SLOT_SHIFT`]). At most [`MATERIAL_SLOTS`] − 1.
    pub(crate) fn with_vertex_materials<T>(
        &mut self,
        materials: &[[Material; 2]],
        draws: impl FnOnce(&mut Self) -> T,
    ) -> T {
        let count = materials.len().min(MATERIAL_SLOTS - 1);
        self.vertex_materials[..count].copy_from_slice(&materials[..count]);
        self.vertex_material_count = count;
        let result = draws(self);
        self.vertex_material_count = 0;
        result
    }

    pub(crate) fn forget_bound_state(&mut self) {
        self.bound = BoundState::default();
    }

    /// Ends the render pass.
    pub fn end(mut self) -> Result<()> {
        self.end_render_pass();
        Ok(())
    }

    fn end_render_pass(&mut self) {
        if !self.ended {
            // SAFETY: the pass was begun on this command buffer and not ended yet.
            unsafe { self.renderer.device.handle().cmd_end_render_pass(self.cmd) };
            self.ended = true;
        }
    }
}

impl Drop for Pass<'_> {
    fn drop(&mut self) {
        self.end_render_pass();
    }
}

/// Brings a Vulkan viewport rectangle inside the device's limits: GL clamps the size to
/// GL_MAX_VIEWPORT_DIMS; the origin is kept within viewportBoundsRange (GL leaves such extreme
/// origins implementation-defined). `None` when the viewport has no area.
pub fn clamp_viewport(
    gl: [i32; 4],
    framebuffer_height: u32,
    limits: &crate::gpu::Limits,
) -> Option<[f32; 4]> {
    // The size is clamped in GL's coordinates first, keeping GL's origin (the bottom-left
    // corner), then the rectangle is flipped to Vulkan's top-left origin.
    let [gx, gy, gw, gh] = gl;
    let gw = gw.min(limits.max_viewport_dimensions[0].min(i32::MAX as u32) as i32);
    let gh = gh.min(limits.max_viewport_dimensions[1].min(i32::MAX as u32) as i32);
    if gw <= 0 || gh <= 0 {
        return None;
    }
    let [x, y, w, h] = viewport_to_vulkan([gx, gy, gw, gh], framebuffer_height);
    let [lo, hi] = limits.viewport_bounds_range;
    Some([
        x.clamp(lo, (hi - w).max(lo)),
        y.clamp(lo, (hi - h).max(lo)),
        w,
        h,
    ])
}

/// GL scissor box (origin bottom-left) → Vulkan scissor (origin top-left), clipped to the
/// framebuffer; `None` is the whole framebuffer.
pub fn scissor_rect(scissor: Option<[i32; 4]>, width: u32, height: u32) -> vk::Rect2D {
    let Some([x, y, w, h]) = scissor else {
        return vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: vk::Extent2D { width, height },
        };
    };
    let (fw, fh) = (i64::from(width), i64::from(height));
    let x0 = i64::from(x).clamp(0, fw);
    let x1 = (i64::from(x) + i64::from(w)).clamp(0, fw);
    // GL rows y..y+h counted from the bottom are Vulkan rows fh-(y+h)..fh-y from the top.
    let top = (fh - (i64::from(y) + i64::from(h))).clamp(0, fh);
    let bottom = (fh - i64::from(y)).clamp(0, fh);
    vk::Rect2D {
        offset: vk::Offset2D {
            x: x0 as i32,
            y: top as i32,
        },
        extent: vk::Extent2D {
            width: (x1 - x0).max(0) as u32,
            height: (bottom - top).max(0) as u32,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scissor_flips_to_a_top_left_origin_and_clips() {
        let r = scissor_rect(Some([10, 20, 30, 40]), 100, 100);
        assert_eq!(
            (r.offset.x, r.offset.y, r.extent.width, r.extent.height),
            (10, 40, 30, 40)
        );
        let r = scissor_rect(Some([-10, -10, 50, 50]), 100, 100);
        assert_eq!(
            (r.offset.x, r.offset.y, r.extent.width, r.extent.height),
            (0, 60, 40, 40)
        );
        let r = scissor_rect(Some([200, 0, 10, 10]), 100, 100);
        assert_eq!(r.extent.width, 0);
    }
}
