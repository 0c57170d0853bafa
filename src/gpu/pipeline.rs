//! Pipeline descriptions as hashable values, and the cache that makes equal descriptions share
//! one `VkPipeline`.
//!
//! A [`PipelineDesc`] holds the fixed-function state of a draw. Some of it is dynamic state,
//! recorded per draw so it does not multiply pipelines: line width, stencil reference and
//! masks, blend constants ([`DynamicState`]); the cache keys on the rest
//! ([`PipelineDesc::baked`]). Viewport (with glDepthRange), scissor and point size (a push
//! constant) are per-draw values outside the description.

use std::collections::HashMap;
use std::ffi::CStr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, PoisonError, RwLock};

use ash::vk;

use super::conv;
use super::descriptor::{Binding, DescriptorSetLayout};
use super::device::Device;
use super::error::{Error, Result, VkResultExt};
use super::render_pass::{RenderPass, RenderPassDesc};
use super::shader::{spirv, PushConstants, ShaderModule, DRAW_SET, LIGHTING_SET};
use super::state::{
    BlendEquation, BlendFactor, BlendState, ColorMask, CompareFunc, CullFace, F32Bits, FrontFace,
    LineStipple, PolygonMode, StencilState, Topology,
};
use super::vertex::{StippleVertex, Vertex, VertexInputs};

/// How a program applies user clip planes (GL: glClipPlane).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ClipMode {
    /// No clip planes.
    #[default]
    Off,
    /// `gl_ClipDistance`: the rasterizer clips each primitive (`shaderClipDistance`).
    Rasterizer,
    /// The distances are interpolated and the fragment shader discards fragments outside:
    /// the same pixels (distances are exact per fragment) on devices without
    /// `shaderClipDistance`.
    Fragment,
}

/// The shaders of a pipeline and the vertex layout they read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Program {
    /// Per-vertex colour: interpolated (GL_SMOOTH) or the provoking vertex's (GL_FLAT).
    Color {
        /// GL_FLAT.
        flat: bool,
        /// User clip planes.
        clip: ClipMode,
        /// Depth peeling: fragments at or behind the opaque depth, and (after the first layer)
        /// at or in front of the previous layer's depth, are discarded (both read from
        /// [`TECHNIQUE_SET`]).
        peel: Peel,
    },
    /// Per-vertex colour with the modelview-projection read per instance from vertex binding
    /// 1 (four vec4 columns): draws recorded once into secondary command buffers.
    ColorInstanced {
        /// GL_FLAT.
        flat: bool,
    },
    /// GL polygon modes per face with edge flags, through `shaders/polygon_modes.geom`;
    /// needs `geometryShader`.
    PolygonModes {
        /// GL_FLAT: the colour of each triangle's last vertex.
        flat: bool,
    },
    /// Line segments with per-segment stipple data in vertex binding 1 (`StippleVertex`),
    /// tested per fragment: GL line stipple where the device cannot stipple lines.
    ColorStipple {
        /// GL_FLAT: the first vertex's colours (the assembly puts GL's provoking vertex
        /// first where it matters: lit segments).
        flat: bool,
    },
}

/// Which depth-peeling layer a vertex-colour program's fragments belong to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Peel {
    /// Not peeling.
    #[default]
    Off,
    /// The first layer: only the opaque depth bounds it (a "previous depth" of 0 would
    /// discard fragments at depth exactly 0).
    First,
    /// A later layer: behind the previous layer's depth, in front of the opaque depth.
    Next,
}

/// The descriptor set every pipeline of the cache may read (set 0): the technique inputs.
/// Binding 0 and 1 are combined image samplers read by the fragment stage (depth peeling:
/// the previous layer's depth and the opaque depth). Pipelines that do not read it need
/// nothing bound.
pub const TECHNIQUE_SET: u32 = 0;

type Stage = (vk::ShaderStageFlags, &'static str, &'static [u8]);

fn stage(kind: vk::ShaderStageFlags, name: &'static str) -> Result<Stage> {
    spirv::ALL
        .iter()
        .find(|(file, _)| *file == name)
        .map(|&(_, bytes)| (kind, name, bytes))
        .ok_or_else(|| Error::Usage(format!("shader {name} was not compiled into this build")))
}

impl Program {
    /// The plain vertex-colour program.
    pub fn color(flat: bool) -> Self {
        Self::Color {
            flat,
            clip: ClipMode::Off,
            peel: Peel::Off,
        }
    }

    fn stages(self) -> Result<Vec<Stage>> {
        const VERTEX: vk::ShaderStageFlags = vk::ShaderStageFlags::VERTEX;
        const FRAGMENT: vk::ShaderStageFlags = vk::ShaderStageFlags::FRAGMENT;
        Ok(match self {
            Self::Color { flat, clip, peel } => {
                let vertex = match (flat, clip) {
                    (false, ClipMode::Off) => "color.vert",
                    (true, ClipMode::Off) => "color_flat.vert",
                    (false, ClipMode::Rasterizer) => "color_clip.vert",
                    (true, ClipMode::Rasterizer) => "color_flat_clip.vert",
                    (false, ClipMode::Fragment) => "color_clip_varying.vert",
                    (true, ClipMode::Fragment) => "color_flat_clip_varying.vert",
                };
                let fragment = match (flat, clip == ClipMode::Fragment, peel != Peel::Off) {
                    (false, false, false) => "color.frag",
                    (true, false, false) => "color_flat.frag",
                    (false, true, false) => "color_clip.frag",
                    (true, true, false) => "color_flat_clip.frag",
                    (false, false, true) => "color_peel.frag",
                    (true, false, true) => "color_flat_peel.frag",
                    (false, true, true) => "color_clip_peel.frag",
                    (true, true, true) => "color_flat_clip_peel.frag",
                };
                vec![stage(VERTEX, vertex)?, stage(FRAGMENT, fragment)?]
            }
            Self::ColorInstanced { flat: false } => vec![
                stage(VERTEX, "color_instanced.vert")?,
                stage(FRAGMENT, "color.frag")?,
            ],
            Self::ColorInstanced { flat: true } => vec![
                stage(VERTEX, "color_instanced_flat.vert")?,
                stage(FRAGMENT, "color_flat.frag")?,
            ],
            Self::PolygonModes { .. } => vec![
                stage(VERTEX, "polygon_modes.vert")?,
                stage(vk::ShaderStageFlags::GEOMETRY, "polygon_modes.geom")?,
                stage(FRAGMENT, "polygon_modes.frag")?,
            ],
            Self::ColorStipple { flat: false } => vec![
                stage(VERTEX, "color_stipple.vert")?,
                stage(FRAGMENT, "color_stipple.frag")?,
            ],
            Self::ColorStipple { flat: true } => vec![
                stage(VERTEX, "color_stipple_flat.vert")?,
                stage(FRAGMENT, "color_stipple_flat.frag")?,
            ],
        })
    }

    /// User clip planes of the program.
    pub fn clip(self) -> ClipMode {
        match self {
            Self::Color { clip, .. } => clip,
            _ => ClipMode::Off,
        }
    }

    /// The vertex attributes its vertex stage reads (every program but the instanced one of
    /// list secondaries, which are never lit or fogged, reads the normal, the fog coordinate
    /// and the flags with the material slot; no program reads texture coordinates yet).
    fn vertex_inputs(self) -> VertexInputs {
        let shading = !matches!(self, Self::ColorInstanced { .. });
        VertexInputs {
            shading,
            flags: shading,
            tex_units: 0,
        }
    }

    /// Whether the program has a geometry stage.
    pub fn uses_geometry_shader(self) -> bool {
        matches!(self, Self::PolygonModes { .. })
    }
}

/// Every baked fixed-function state of a graphics pipeline. `Hash + Eq`: the cache key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineDesc {
    /// Shaders and vertex layout.
    pub program: Program,
    /// Native topology.
    pub topology: Topology,
    /// Primitive restart for strip topologies with an index buffer.
    pub primitive_restart: bool,
    /// Vulkan polygon mode (both faces).
    pub polygon_mode: PolygonMode,
    /// Culled faces.
    pub cull_face: CullFace,
    /// Front-face winding.
    pub front_face: FrontFace,
    /// GL_DEPTH_TEST.
    pub depth_test: bool,
    /// glDepthMask.
    pub depth_write: bool,
    /// glDepthFunc.
    pub depth_func: CompareFunc,
    /// GL_STENCIL_TEST and its state.
    pub stencil: StencilState,
    /// GL_BLEND and glBlendFunc/glBlendEquation, when enabled.
    pub blend: Option<BlendState>,
    /// glColorMask.
    pub color_mask: ColorMask,
    /// glLineWidth for native lines.
    pub line_width: F32Bits,
    /// GL's last-vertex provoking rule (VK_EXT_provoking_vertex).
    pub provoking_last: bool,
    /// Native line rasterization rule.
    pub line_rasterization: LineRasterization,
    /// Line stipple by the rasterizer (`stippledBresenhamLines`; Bresenham lines only).
    pub line_stipple: Option<LineStipple>,
    /// Polygon stipple rows indexed by framebuffer row mod 32 (see
    /// [`super::state::PolygonStipple::framebuffer_rows`]), tested in the fragment shader of filled
    /// triangles.
    pub polygon_stipple: Option<[u32; 32]>,
    /// GL_POINT_SMOOTH: point fragments outside the inscribed disc are discarded and the
    /// coverage of the rim scales alpha.
    pub point_smooth: bool,
    /// Lighting and fog variant of the vertex-colour programs.
    pub shading: ShadingKey,
    /// glAlphaFunc's function while GL_ALPHA_TEST is enabled, [`CompareFunc::Always`] when it
    /// is not: specialization constant 44 of `shaders/fragment_ops.glsl` (ALWAYS compiles no
    /// test in). The reference is per draw ([`super::shader::DrawBlock::alpha_params`]).
    pub alpha_func: CompareFunc,
    /// Attachment formats (load operations ignored).
    pub targets: RenderPassDesc,
}

/// The fixed-function lighting and fog state a pipeline specializes its shaders to
/// (specialization constants 40–43 of `shaders/shading.glsl`), as Mesa builds a program from
/// a state key: only what changes the code is here; lights, materials and fog parameters are
/// uniforms ([`super::shader::LightingBlock`], [`super::shader::DrawBlock`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ShadingKey {
    /// GL_LIGHTING.
    pub lighting: bool,
    /// Lighting per fragment (Ashlar's phong shade model) instead of per vertex.
    pub per_fragment: bool,
    /// GL_FOG's mode: 0 off, 1 linear, 2 exp, 3 exp².
    pub fog_mode: u32,
    /// The fog factor per fragment (GL_NICEST / GL_DONT_CARE) instead of per vertex.
    pub fog_per_fragment: bool,
}

/// How native lines are rasterized.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LineRasterization {
    /// The device's default (rectangular when `strictLines`, else implementation-defined).
    #[default]
    Default,
    /// VK_EXT_line_rasterization's Bresenham lines: GL's aliased-line diamond-exit rule, with
    /// wide lines as minor-axis spans as GL 1.x draws them.
    Bresenham,
}

/// The dynamic part of a [`PipelineDesc`], recorded with vkCmdSet* per draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DynamicState {
    /// vkCmdSetLineWidth.
    pub line_width: F32Bits,
    /// Front and back stencil reference (clamped to the stencil range).
    pub stencil_reference: [u32; 2],
    /// Front and back stencil compare masks.
    pub stencil_compare_mask: [u32; 2],
    /// Front and back stencil write masks.
    pub stencil_write_mask: [u32; 2],
    /// vkCmdSetBlendConstants, as f32 bits.
    pub blend_constants: [u32; 4],
}

/// The dynamic states every pipeline of the cache declares.
const DYNAMIC_STATES: [vk::DynamicState; 7] = [
    vk::DynamicState::VIEWPORT,
    vk::DynamicState::SCISSOR,
    vk::DynamicState::LINE_WIDTH,
    vk::DynamicState::STENCIL_COMPARE_MASK,
    vk::DynamicState::STENCIL_WRITE_MASK,
    vk::DynamicState::STENCIL_REFERENCE,
    vk::DynamicState::BLEND_CONSTANTS,
];

impl PipelineDesc {
    /// GL's initial state for `program`/`topology` rendering into `targets`.
    pub fn new(program: Program, topology: Topology, targets: RenderPassDesc) -> Self {
        Self {
            program,
            topology,
            primitive_restart: false,
            polygon_mode: PolygonMode::Fill,
            cull_face: CullFace::None,
            front_face: FrontFace::Ccw,
            depth_test: false,
            depth_write: true,
            depth_func: CompareFunc::Less,
            stencil: StencilState::default(),
            blend: None,
            color_mask: ColorMask::default(),
            line_width: F32Bits::new(1.0),
            provoking_last: false,
            line_rasterization: LineRasterization::Default,
            line_stipple: None,
            polygon_stipple: None,
            point_smooth: false,
            shading: ShadingKey::default(),
            alpha_func: CompareFunc::Always,
            targets: targets.compatible(),
        }
    }

    /// The description with its dynamic state zeroed: the cache key.
    pub fn baked(&self) -> Self {
        let mut key = *self;
        key.line_width = F32Bits::new(1.0);
        for face in [&mut key.stencil.front, &mut key.stencil.back] {
            face.reference = 0;
            face.value_mask = 0;
            face.write_mask = 0;
        }
        if let Some(blend) = &mut key.blend {
            blend.constant_bits = [0; 4];
            // GL_MIN and GL_MAX ignore the factors: one pipeline whatever they are.
            let ignores_factors = |e| matches!(e, BlendEquation::Min | BlendEquation::Max);
            if ignores_factors(blend.equation_color) {
                (blend.src_color, blend.dst_color) = (BlendFactor::One, BlendFactor::One);
            }
            if ignores_factors(blend.equation_alpha) {
                (blend.src_alpha, blend.dst_alpha) = (BlendFactor::One, BlendFactor::One);
            }
        }
        key
    }

    /// The dynamic state to record with the pipeline.
    pub fn dynamic(&self) -> DynamicState {
        let max_reference = (1 << conv::STENCIL_BITS) - 1;
        let (front, back) = (&self.stencil.front, &self.stencil.back);
        DynamicState {
            line_width: self.line_width,
            stencil_reference: [
                front.reference.min(max_reference),
                back.reference.min(max_reference),
            ],
            stencil_compare_mask: [front.value_mask, back.value_mask],
            stencil_write_mask: [front.write_mask, back.write_mask],
            blend_constants: self.blend.map_or([0; 4], |b| b.constant_bits),
        }
    }
}

/// Counters of the cache, for tests and benchmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// `VkPipeline`s created.
    pub created: u64,
    /// Lookups answered from the cache.
    pub hits: u64,
}

/// Owner of pipelines, their layout and shader modules. It must outlive every command buffer
/// that binds its pipelines: `render::Renderer` waits for its submissions before dropping it.
///
/// Lookups take a read lock and a miss the write lock, so threads recording secondary command
/// buffers share one cache.
pub struct PipelineCache {
    device: Arc<Device>,
    layout: vk::PipelineLayout,
    technique_set: Arc<DescriptorSetLayout>,
    draw_set: DescriptorSetLayout,
    lighting_set: DescriptorSetLayout,
    inner: RwLock<CacheInner>,
    hits: AtomicU64,
    created: AtomicU64,
}

/// What creating a pipeline needs and what it adds to.
struct CacheInner {
    device: Arc<Device>,
    layout: vk::PipelineLayout,
    vk_cache: vk::PipelineCache,
    modules: HashMap<&'static str, ShaderModule>,
    passes: HashMap<RenderPassDesc, RenderPass>,
    pipelines: HashMap<PipelineDesc, vk::Pipeline>,
}

const ENTRY: &CStr = c"main";

impl PipelineCache {
    /// Creates the shared pipeline layout: the push constants and the technique-input set.
    pub fn new(device: &Arc<Device>) -> Result<Self> {
        let sampled = |binding| Binding {
            binding,
            kind: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            stages: vk::ShaderStageFlags::FRAGMENT,
        };
        let technique_set = Arc::new(DescriptorSetLayout::new(
            device,
            "technique inputs",
            &[sampled(0), sampled(1)],
        )?);
        let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        if device.features().geometry_shader {
            stages |= vk::ShaderStageFlags::GEOMETRY;
        }
        let block = |name| {
            DescriptorSetLayout::new(
                device,
                name,
                &[Binding {
                    binding: 0,
                    kind: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                    stages,
                }],
            )
        };
        let draw_set = block("draw block")?;
        let lighting_set = block("lighting block")?;
        let range = vk::PushConstantRange {
            stage_flags: stages,
            offset: 0,
            size: std::mem::size_of::<PushConstants>() as u32,
        };
        // Set numbers: TECHNIQUE_SET, DRAW_SET, LIGHTING_SET.
        const _: () = assert!(TECHNIQUE_SET == 0 && DRAW_SET == 1 && LIGHTING_SET == 2);
        let set_layouts = [technique_set.raw(), draw_set.raw(), lighting_set.raw()];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(std::slice::from_ref(&range));
        let vkd = device.handle();
        // SAFETY: the range fits the 128 bytes every device supports; the set layout is alive.
        let layout =
            unsafe { vkd.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
        // SAFETY: an empty pipeline cache, owned by `Self`.
        let vk_cache = match unsafe {
            vkd.create_pipeline_cache(&vk::PipelineCacheCreateInfo::default(), None)
        } {
            Ok(cache) => cache,
            Err(result) => {
                // SAFETY: unused.
                unsafe { vkd.destroy_pipeline_layout(layout, None) };
                return Err(Error::Vulkan {
                    call: "vkCreatePipelineCache",
                    result,
                });
            }
        };
        Ok(Self {
            device: Arc::clone(device),
            layout,
            technique_set,
            draw_set,
            lighting_set,
            inner: RwLock::new(CacheInner {
                device: Arc::clone(device),
                layout,
                vk_cache,
                modules: HashMap::new(),
                passes: HashMap::new(),
                pipelines: HashMap::new(),
            }),
            hits: AtomicU64::new(0),
            created: AtomicU64::new(0),
        })
    }

    /// The layout every pipeline of this cache uses.
    pub fn layout(&self) -> vk::PipelineLayout {
        self.layout
    }

    /// The layout of set [`TECHNIQUE_SET`], for techniques that allocate sets of it.
    pub fn technique_set_layout(&self) -> &Arc<DescriptorSetLayout> {
        &self.technique_set
    }

    /// The layouts of sets [`DRAW_SET`] and [`LIGHTING_SET`] (one dynamic uniform buffer
    /// each).
    pub fn block_set_layouts(&self) -> [&DescriptorSetLayout; 2] {
        [&self.draw_set, &self.lighting_set]
    }

    /// Push-constant stages of the layout.
    pub fn push_constant_stages(&self) -> vk::ShaderStageFlags {
        let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        if self.device.features().geometry_shader {
            stages |= vk::ShaderStageFlags::GEOMETRY;
        }
        stages
    }

    /// Counters.
    pub fn stats(&self) -> CacheStats {
        CacheStats {
            created: self.created.load(Ordering::Relaxed),
            hits: self.hits.load(Ordering::Relaxed),
        }
    }

    /// Number of distinct pipelines.
    pub fn len(&self) -> usize {
        self.read().pipelines.len()
    }

    /// Whether no pipeline was created yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    // A thread that panicked while holding the lock left the maps consistent (an insert either
    // happened or not), so a poisoned lock is still usable.
    fn read(&self) -> std::sync::RwLockReadGuard<'_, CacheInner> {
        self.inner.read().unwrap_or_else(PoisonError::into_inner)
    }

    /// Checks `desc` against the device's features and limits.
    pub fn check(&self, desc: &PipelineDesc) -> Result<()> {
        let features = self.device.features();
        let limits = &self.device.info().limits;
        let width = desc.line_width.get();
        let draws_native_lines = matches!(desc.topology, Topology::LineList | Topology::LineStrip)
            || (desc.topology.is_triangles() && desc.polygon_mode == PolygonMode::Line);
        if !(width.is_finite() && width > 0.0) {
            return Err(Error::OutOfRange {
                what: "line_width".into(),
                value: width.to_string(),
                expected: "a finite width greater than 0".into(),
            });
        }
        if draws_native_lines && !desc.program.uses_geometry_shader() && width != 1.0 {
            if !features.wide_lines {
                return Err(self
                    .device
                    .unsupported("wideLines", format!("line_width = {width}")));
            }
            let [lo, hi] = limits.line_width_range;
            if width < lo || width > hi {
                return Err(Error::OutOfRange {
                    what: "line_width".into(),
                    value: width.to_string(),
                    expected: format!(
                        "{lo}..={hi} (lineWidthRange of {})",
                        self.device.info().name
                    ),
                });
            }
        }
        if desc.topology.is_triangles()
            && desc.polygon_mode != PolygonMode::Fill
            && !features.fill_mode_non_solid
        {
            return Err(self.device.unsupported(
                "fillModeNonSolid",
                format!("polygon mode {:?}", desc.polygon_mode).to_lowercase(),
            ));
        }
        if desc.program.clip() == ClipMode::Rasterizer && !features.shader_clip_distance {
            return Err(self.device.unsupported(
                "shaderClipDistance",
                "clip planes clipped by the rasterizer",
            ));
        }
        if desc.program.uses_geometry_shader() && !features.geometry_shader {
            return Err(self.device.unsupported(
                "geometryShader",
                "different polygon modes per face, edge flags, or polygon-mode lines on quads and polygons",
            ));
        }
        if let (Some(_), Some((format, _))) = (desc.blend, desc.targets.color) {
            if !self
                .device
                .format_supports(format, vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND)
            {
                return Err(self
                    .device
                    .unsupported(format!("blending into {format:?}"), "blend"));
            }
        }
        if desc.line_rasterization == LineRasterization::Bresenham && !features.bresenham_lines {
            return Err(self.device.unsupported(
                "VK_EXT_line_rasterization (bresenhamLines)",
                "GL's aliased line rule",
            ));
        }
        if desc.line_stipple.is_some()
            && (desc.line_rasterization != LineRasterization::Bresenham
                || !features.stippled_bresenham_lines)
        {
            return Err(self.device.unsupported(
                "VK_EXT_line_rasterization (stippledBresenhamLines)",
                "line stipple by the rasterizer",
            ));
        }
        if let Some(LineStipple { factor, .. }) = desc.line_stipple {
            if !LineStipple::FACTORS.contains(&factor) {
                return Err(Error::OutOfRange {
                    what: "line stipple factor".into(),
                    value: factor.to_string(),
                    expected: "1..=256".into(),
                });
            }
        }
        if desc.provoking_last && !features.provoking_vertex_last {
            return Err(self.device.unsupported(
                "VK_EXT_provoking_vertex (provokingVertexLast)",
                "last-vertex flat shading",
            ));
        }
        if desc.program.uses_geometry_shader() && !desc.topology.is_triangles() {
            return Err(Error::Usage(format!(
                "{:?} needs a triangle topology",
                desc.program
            )));
        }
        Ok(())
    }

    /// The pipeline for `desc`, created on first use.
    pub fn get(&self, desc: &PipelineDesc) -> Result<vk::Pipeline> {
        // Dynamic values are checked on every lookup: they are not part of the key.
        self.check(desc)?;
        let key = desc.baked();
        if let Some(&pipeline) = self.read().pipelines.get(&key) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(pipeline);
        }
        let mut inner = self.inner.write().unwrap_or_else(PoisonError::into_inner);
        // Another thread may have created it between the two locks.
        if let Some(&pipeline) = inner.pipelines.get(&key) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(pipeline);
        }
        let pipeline = inner.create(&key)?;
        inner.pipelines.insert(key, pipeline);
        self.created.fetch_add(1, Ordering::Relaxed);
        Ok(pipeline)
    }
}

impl CacheInner {
    fn module(&mut self, name: &'static str, bytes: &'static [u8]) -> Result<vk::ShaderModule> {
        if let Some(module) = self.modules.get(name) {
            return Ok(module.raw());
        }
        let module = ShaderModule::new(&self.device, name, bytes)?;
        let raw = module.raw();
        self.modules.insert(name, module);
        Ok(raw)
    }

    fn compatible_pass(&mut self, targets: RenderPassDesc) -> Result<vk::RenderPass> {
        let key = targets.compatible();
        if let Some(pass) = self.passes.get(&key) {
            return Ok(pass.raw());
        }
        let pass = RenderPass::new(&self.device, key)?;
        let raw = pass.raw();
        self.passes.insert(key, pass);
        Ok(raw)
    }

    fn create(&mut self, desc: &PipelineDesc) -> Result<vk::Pipeline> {
        let render_pass = self.compatible_pass(desc.targets)?;
        let entry = |constant_id: u32, offset: u32| vk::SpecializationMapEntry {
            constant_id,
            offset,
            size: 4,
        };
        let sub_pixel_step = self.device.info().limits.sub_pixel_step();
        // Geometry stage (shaders/polygon_modes.geom): constant 0 flat shading, 2 point smooth,
        // 3 the sub-pixel step (f32: where aliased points snap, how far edges move for GL's
        // line tie-break).
        let geometry_spec = [
            u32::from(matches!(desc.program, Program::PolygonModes { flat: true })),
            u32::from(desc.point_smooth),
            sub_pixel_step.to_bits(),
        ];
        let geometry_entries = [entry(0, 0), entry(2, 4), entry(3, 8)];
        let geometry_spec_info = vk::SpecializationInfo::default()
            .map_entries(&geometry_entries)
            .data(bytemuck::cast_slice(&geometry_spec));
        // Vertex stage (shaders/color*.vert): constant 0 moves aliased points' centres to GL's
        // pixel grid. Only point lists: polygons in point mode keep their vertices, on which
        // their facing depends. Constant 1 the sub-pixel step (f32).
        // Shading (shaders/shading.glsl, vertex and fragment stage): 40 lighting, 41 lighting
        // per fragment, 42 the fog mode, 43 fog per fragment.
        let shading = [
            u32::from(desc.shading.lighting),
            u32::from(desc.shading.per_fragment),
            desc.shading.fog_mode,
            u32::from(desc.shading.fog_per_fragment),
        ];
        let vertex_spec = [
            u32::from(desc.topology == Topology::PointList && !desc.point_smooth),
            sub_pixel_step.to_bits(),
            shading[0],
            shading[1],
            shading[2],
            shading[3],
        ];
        let vertex_entries = [
            entry(0, 0),
            entry(1, 4),
            entry(40, 8),
            entry(41, 12),
            entry(42, 16),
            entry(43, 20),
        ];
        let vertex_spec_info = vk::SpecializationInfo::default()
            .map_entries(&vertex_entries)
            .data(bytemuck::cast_slice(&vertex_spec));
        // Fragment stage (shaders/fragment_ops.glsl): constant 1 polygon stipple on, 2 point
        // smooth on, 3..=34 the stipple rows by framebuffer row mod 32, 35 the first peeled
        // layer (shaders/color.frag.glsl), 44 the alpha function, 45 the largest alpha the
        // colour attachment stores (f32; 0: compared in floating point).
        let mut fragment_spec = [0u32; 46];
        fragment_spec[40..44].copy_from_slice(&shading);
        fragment_spec[44] = conv::compare_code(desc.alpha_func);
        fragment_spec[45] = desc
            .targets
            .color
            .and_then(|(format, _)| conv::alpha_unorm_max(format))
            .map_or(0.0f32, |max| max as f32)
            .to_bits();
        if let Some(rows) = desc.polygon_stipple {
            fragment_spec[1] = 1;
            fragment_spec[3..35].copy_from_slice(&rows);
        }
        fragment_spec[2] = u32::from(desc.point_smooth);
        fragment_spec[35] = u32::from(matches!(
            desc.program,
            Program::Color {
                peel: Peel::First,
                ..
            }
        ));
        let fragment_entries: Vec<vk::SpecializationMapEntry> = (1..36u32)
            .chain(40..46)
            .map(|id| vk::SpecializationMapEntry {
                constant_id: id,
                offset: 4 * id,
                size: 4,
            })
            .collect();
        let fragment_spec_info = vk::SpecializationInfo::default()
            .map_entries(&fragment_entries)
            .data(bytemuck::cast_slice(&fragment_spec));
        let mut stages = Vec::new();
        for (stage, name, bytes) in desc.program.stages()? {
            let module = self.module(name, bytes)?;
            let mut info = vk::PipelineShaderStageCreateInfo::default()
                .stage(stage)
                .module(module)
                .name(ENTRY);
            if stage == vk::ShaderStageFlags::GEOMETRY {
                info = info.specialization_info(&geometry_spec_info);
            }
            if stage == vk::ShaderStageFlags::VERTEX {
                info = info.specialization_info(&vertex_spec_info);
            }
            if stage == vk::ShaderStageFlags::FRAGMENT {
                info = info.specialization_info(&fragment_spec_info);
            }
            stages.push(info);
        }

        let mut bindings = vec![Vertex::binding()];
        let mut attributes = Vertex::attributes(desc.program.vertex_inputs());
        if matches!(desc.program, Program::ColorInstanced { .. }) {
            bindings.push(vk::VertexInputBindingDescription {
                binding: 1,
                stride: 64,
                input_rate: vk::VertexInputRate::INSTANCE,
            });
            attributes.extend((0..4).map(|column| vk::VertexInputAttributeDescription {
                location: 8 + column,
                binding: 1,
                format: vk::Format::R32G32B32A32_SFLOAT,
                offset: 16 * column,
            }));
        }
        if matches!(desc.program, Program::ColorStipple { .. }) {
            bindings.push(StippleVertex::binding());
            attributes.push(StippleVertex::attribute());
        }
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(conv::map_topology(desc.topology))
            .primitive_restart_enable(desc.primitive_restart);
        let viewport_state = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let mut provoking = vk::PipelineRasterizationProvokingVertexStateCreateInfoEXT::default()
            .provoking_vertex_mode(vk::ProvokingVertexModeEXT::LAST_VERTEX);
        let mut rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(conv::map_polygon_mode(desc.polygon_mode))
            .cull_mode(conv::map_cull(desc.cull_face))
            .front_face(conv::map_front_face(desc.front_face))
            .line_width(desc.line_width.get());
        if desc.provoking_last {
            rasterization = rasterization.push_next(&mut provoking);
        }
        let mut line_state = vk::PipelineRasterizationLineStateCreateInfoEXT::default()
            .line_rasterization_mode(vk::LineRasterizationModeEXT::BRESENHAM);
        if let Some(stipple) = desc.line_stipple {
            line_state = line_state
                .stippled_line_enable(true)
                .line_stipple_factor(stipple.factor)
                .line_stipple_pattern(stipple.pattern);
        }
        if desc.line_rasterization == LineRasterization::Bresenham {
            rasterization = rasterization.push_next(&mut line_state);
        }
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth_stencil = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test)
            .depth_write_enable(desc.depth_test && desc.depth_write)
            .depth_compare_op(conv::map_compare(desc.depth_func))
            .stencil_test_enable(desc.stencil.enabled)
            .front(conv::map_stencil_face(&desc.stencil.front))
            .back(conv::map_stencil_face(&desc.stencil.back))
            .min_depth_bounds(0.0)
            .max_depth_bounds(1.0);
        let blend_attachment = conv::map_blend_attachment(desc.blend, desc.color_mask.0);
        let blend_constants = desc.blend.map_or([0.0; 4], |b| b.constant());
        let attachments: Vec<_> = desc
            .targets
            .color
            .map(|_| blend_attachment)
            .into_iter()
            .collect();
        let color_blend = vk::PipelineColorBlendStateCreateInfo::default()
            .attachments(&attachments)
            .blend_constants(blend_constants);
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&DYNAMIC_STATES);
        let mut info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport_state)
            .rasterization_state(&rasterization)
            .multisample_state(&multisample)
            .color_blend_state(&color_blend)
            .dynamic_state(&dynamic)
            .layout(self.layout)
            .render_pass(render_pass)
            .subpass(0);
        if desc.targets.depth_stencil.is_some() {
            info = info.depth_stencil_state(&depth_stencil);
        }
        // SAFETY: every state struct referenced by `info` is a local that outlives the call;
        // features used were checked by `check`.
        let pipelines = unsafe {
            self.device.handle().create_graphics_pipelines(
                self.vk_cache,
                std::slice::from_ref(&info),
                None,
            )
        };
        let pipeline = match pipelines {
            Ok(pipelines) => pipelines.into_iter().next(),
            Err((_, result)) => {
                return Err(Error::Vulkan {
                    call: "vkCreateGraphicsPipelines",
                    result,
                })
            }
        };
        let pipeline = pipeline
            .ok_or_else(|| Error::Usage("vkCreateGraphicsPipelines returned no pipeline".into()))?;
        self.device
            .set_name(pipeline, &format!("{:?} {:?}", desc.program, desc.topology));
        Ok(pipeline)
    }
}

impl Drop for CacheInner {
    fn drop(&mut self) {
        let vkd = self.device.handle();
        for (_, pipeline) in self.pipelines.drain() {
            // SAFETY: the owner waited for every command buffer that bound these pipelines.
            unsafe { vkd.destroy_pipeline(pipeline, None) };
        }
        // SAFETY: no pipeline is being created; no command buffer uses the layout any more.
        unsafe { vkd.destroy_pipeline_layout(self.layout, None) };
        // SAFETY: owned by this cache only.
        unsafe { vkd.destroy_pipeline_cache(self.vk_cache, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pipelines_declare_the_attributes_their_vertex_stage_reads() {
        let locations = |program: Program| -> Vec<u32> {
            let mut l: Vec<u32> = Vertex::attributes(program.vertex_inputs())
                .iter()
                .map(|a| a.location)
                .collect();
            l.sort_unstable();
            l
        };
        assert_eq!(locations(Program::color(false)), [0, 1, 2, 3, 4]);
        assert_eq!(
            locations(Program::PolygonModes { flat: true }),
            [0, 1, 2, 3, 4]
        );
        assert_eq!(locations(Program::ColorInstanced { flat: false }), [0, 1]);
    }

    #[test]
    fn every_program_names_compiled_stages() {
        let mut programs = vec![
            Program::ColorStipple { flat: false },
            Program::ColorStipple { flat: true },
            Program::ColorInstanced { flat: false },
            Program::ColorInstanced { flat: true },
            Program::PolygonModes { flat: false },
        ];
        for flat in [false, true] {
            for clip in [ClipMode::Off, ClipMode::Rasterizer, ClipMode::Fragment] {
                for peel in [Peel::Off, Peel::First, Peel::Next] {
                    programs.push(Program::Color { flat, clip, peel });
                }
            }
        }
        for program in programs {
            let stages = program.stages().expect("stages");
            assert!(stages.len() >= 2, "{program:?}");
            assert!(stages.iter().all(|(_, _, bytes)| !bytes.is_empty()));
        }
    }
}
