//! Embedded SPIR-V, shader modules and the push-constant block the shaders share.

use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, Zeroable};

use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// SPIR-V compiled from `shaders/` by `build.rs`, one constant per stage.
pub mod spirv {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}

/// A `VkShaderModule`, destroyed in `Drop`.
pub struct ShaderModule {
    device: Arc<Device>,
    raw: vk::ShaderModule,
}

impl ShaderModule {
    /// Creates a module from SPIR-V bytes. Crate-only: callers pass SPIR-V compiled by
    /// `build.rs`, which is what makes the module valid.
    pub(crate) fn new(device: &Arc<Device>, name: &str, bytes: &[u8]) -> Result<Self> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(bytes))
            .map_err(|e| Error::Usage(format!("shader {name} is not valid SPIR-V: {e}")))?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: `words` is SPIR-V that build.rs compiled with shaderc for Vulkan 1.1 (the only
        // callers pass `spirv::*` constants).
        let raw = unsafe { device.handle().create_shader_module(&info, None) }
            .vk("vkCreateShaderModule")?;
        device.set_name(raw, name);
        Ok(Self {
            device: Arc::clone(device),
            raw,
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::ShaderModule {
        self.raw
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: modules are only needed while pipelines are created; none is being created.
        unsafe { self.device.handle().destroy_shader_module(self.raw, None) };
    }
}

/// The push-constant block of `shaders/common.glsl`, byte for byte.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PushConstants {
    /// Modelview-projection in Vulkan clip space, column-major.
    pub mvp: [f32; 16],
    /// Viewport x, y, width, height in framebuffer pixels.
    pub viewport: [f32; 4],
    /// Side of the point squares in pixels: GL's point size, rounded for aliased points
    /// (`RasterState::rasterized_point_size`).
    pub point_size: f32,
    /// GL line width in pixels (used by the polygon-mode geometry shader).
    pub line_width: f32,
    /// Face modes for the polygon-mode geometry shader; see [`face_modes`].
    pub face_modes: u32,
    /// Line stipple for `shaders/color_stipple.frag` ([`super::state::LineStipple::packed`]),
    /// 0 otherwise.
    pub line_stipple: u32,
}

/// A clip plane that keeps every vertex of finite w = 1 (distance 1).
pub const NO_CLIP_PLANE: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

// Within the 128 bytes of maxPushConstantsSize every Vulkan device offers; what does not fit
// lives in the per-draw uniform blocks.
const _: () = assert!(std::mem::size_of::<PushConstants>() == 96);

/// Mode codes of `shaders/common.glsl` (MODE_*).
pub mod face_mode {
    /// Filled.
    pub const FILL: u32 = 0;
    /// Boundary edges as lines.
    pub const LINE: u32 = 1;
    /// Boundary vertices as points.
    pub const POINT: u32 = 2;
    /// Not drawn.
    pub const CULLED: u32 = 3;
}

/// Packs the face modes word: front mode, back mode, and whether CCW is front.
pub fn face_modes(front: u32, back: u32, front_is_ccw: bool) -> u32 {
    (front & 3) | ((back & 3) << 2) | (u32::from(front_is_ccw) << 4)
}

/// Descriptor set of the per-draw block ([`DrawBlock`], one dynamic uniform buffer).
pub const DRAW_SET: u32 = 1;
/// Descriptor set of the lighting block ([`LightingBlock`], one dynamic uniform buffer).
pub const LIGHTING_SET: u32 = 2;

/// `DrawBlock` of `shaders/common.glsl` (std140, set [`DRAW_SET`]): what a draw needs beyond
/// the push constants: the eye-space transforms that lighting and fog use, GL's six user clip
/// planes, fog parameters, the alpha test's reference. Streamed per draw into a uniform ring
/// and bound with a dynamic offset, so changing it never costs a pipeline; draws with nothing
/// to say share one.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DrawBlock {
    /// GL_MODELVIEW, column-major.
    pub modelview: [f32; 16],
    /// Inverse transpose of the modelview's upper 3×3, as three std140 columns.
    pub normal_matrix: [[f32; 4]; 3],
    /// User clip planes in object coordinates ([`NO_CLIP_PLANE`] when disabled).
    pub clip_planes: [[f32; 4]; 6],
    /// GL_FOG_COLOR.
    pub fog_color: [f32; 4],
    /// GL_FOG_START, GL_FOG_END, GL_FOG_DENSITY, 1 / (end − start).
    pub fog_params: [f32; 4],
    /// x: GL_RESCALE_NORMAL's factor (1 when off), y: 1 with GL_NORMALIZE.
    pub normal_params: [f32; 4],
    /// x: where fog takes its distance ([`crate::render::shading::FogCoord::code`]).
    pub codes: [u32; 4],
    /// x: glAlphaFunc's reference, clamped to [0, 1] (the function is a pipeline
    /// specialization, [`super::pipeline::PipelineDesc::alpha_func`]).
    pub alpha_params: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<DrawBlock>() == 288);

/// One light of [`LightingBlock`] (std140).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LightBlock {
    /// GL_AMBIENT.
    pub ambient: [f32; 4],
    /// GL_DIFFUSE.
    pub diffuse: [f32; 4],
    /// GL_SPECULAR.
    pub specular: [f32; 4],
    /// GL_POSITION, eye coordinates.
    pub position: [f32; 4],
    /// GL_SPOT_DIRECTION (eye coordinates, normalized) and GL_SPOT_EXPONENT.
    pub spot: [f32; 4],
    /// Constant, linear, quadratic attenuation and cos(GL_SPOT_CUTOFF) (−2 for 180: no spot).
    pub attenuation: [f32; 4],
}

/// One face's material of [`LightingBlock`] (std140).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct MaterialBlock {
    /// GL_AMBIENT.
    pub ambient: [f32; 4],
    /// GL_DIFFUSE.
    pub diffuse: [f32; 4],
    /// GL_SPECULAR.
    pub specular: [f32; 4],
    /// GL_EMISSION.
    pub emission: [f32; 4],
    /// x: GL_SHININESS, y: the specular model's code.
    pub params: [f32; 4],
}

/// Materials one draw can light its vertices with (`shaders/shading.glsl`): slot 0 is the
/// draw's material, slots 1… the materials set by glMaterial between glBegin and glEnd
/// (each vertex names its slot in [`crate::gpu::vertex::Vertex::flags`]). Four, so that every
/// vertex of one quad can have its own.
pub const MATERIAL_SLOTS: usize = 4;

/// `LightingBlock` of `shaders/shading.glsl` (std140, set [`LIGHTING_SET`]): GL's lights,
/// light model and the front and back material of each material slot. Streamed only when it
/// changes between draws.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct LightingBlock {
    /// GL_LIGHT0 …
    pub lights: [LightBlock; 8],
    /// Front and back material of each slot: `materials[2 * slot + face]`.
    pub materials: [MaterialBlock; 2 * MATERIAL_SLOTS],
    /// GL_LIGHT_MODEL_AMBIENT.
    pub global_ambient: [f32; 4],
    /// x: the number of enabled lights (packed first in `lights`), y: two-sided, z: local
    /// viewer, w: separate specular colour.
    pub model: [u32; 4],
    /// x: glColorMaterial's mode code (0: off), y: its faces (bit 0 front, bit 1 back).
    pub color_material: [u32; 4],
}

const _: () =
    assert!(std::mem::size_of::<LightingBlock>() == 8 * 96 + 2 * MATERIAL_SLOTS * 80 + 48);
