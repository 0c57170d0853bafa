//! Physical devices: what each offers, and the choice of one.

use std::ffi::CStr;

use ash::vk;
use serde::Serialize;

use super::error::{Error, Result, VkResultExt};
use super::instance::Instance;

/// `major.minor.patch` of a Vulkan version number.
pub fn version_string(version: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(version),
        vk::api_version_minor(version),
        vk::api_version_patch(version)
    )
}

/// Kind of physical device, in the order Ashlar prefers them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeviceKind {
    /// A discrete GPU.
    Discrete,
    /// A GPU sharing memory with the CPU.
    Integrated,
    /// A virtualised GPU.
    Virtual,
    /// A CPU implementation such as lavapipe.
    Cpu,
    /// Anything else.
    Other,
}

impl DeviceKind {
    fn from_vk(kind: vk::PhysicalDeviceType) -> Self {
        match kind {
            vk::PhysicalDeviceType::DISCRETE_GPU => Self::Discrete,
            vk::PhysicalDeviceType::INTEGRATED_GPU => Self::Integrated,
            vk::PhysicalDeviceType::VIRTUAL_GPU => Self::Virtual,
            vk::PhysicalDeviceType::CPU => Self::Cpu,
            _ => Self::Other,
        }
    }
}

/// Optional device features Ashlar uses, each enabled only when the device has it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Features {
    /// `wideLines`: native lines wider than one pixel (GL: glLineWidth > 1).
    pub wide_lines: bool,
    /// `largePoints`: native points larger than one pixel (GL: glPointSize > 1).
    pub large_points: bool,
    /// `fillModeNonSolid`: native polygon modes line and point (GL: glPolygonMode).
    pub fill_mode_non_solid: bool,
    /// `geometryShader`: the per-face polygon-mode path.
    pub geometry_shader: bool,
    /// `multiDrawIndirect`.
    pub multi_draw_indirect: bool,
    /// `drawIndirectFirstInstance`.
    pub draw_indirect_first_instance: bool,
    /// `pipelineStatisticsQuery`.
    pub pipeline_statistics_query: bool,
    /// `depthClamp`.
    pub depth_clamp: bool,
    /// `independentBlend`.
    pub independent_blend: bool,
    /// `samplerAnisotropy`.
    pub sampler_anisotropy: bool,
    /// `occlusionQueryPrecise`: occlusion queries count samples exactly.
    pub occlusion_query_precise: bool,
    /// `shaderClipDistance`: user clip planes (GL: glClipPlane) clipped by the rasterizer;
    /// without it they are tested per fragment.
    pub shader_clip_distance: bool,
    /// `VK_EXT_provoking_vertex` with `provokingVertexLast`: GL's last-vertex flat shading.
    pub provoking_vertex_last: bool,
    /// `VK_EXT_index_type_uint8` with `indexTypeUint8`.
    pub index_type_uint8: bool,
    /// `VK_EXT_line_rasterization` with `stippledRectangularLines` (GL: glLineStipple).
    pub stippled_rectangular_lines: bool,
    /// `VK_EXT_line_rasterization` with `bresenhamLines`.
    pub bresenham_lines: bool,
    /// `VK_EXT_line_rasterization` with `stippledBresenhamLines` (GL: glLineStipple on
    /// GL's aliased lines).
    pub stippled_bresenham_lines: bool,
    /// Timestamps on the graphics queue (its `timestampValidBits` > 0).
    pub timestamps: bool,
    /// `VK_KHR_portability_subset` is present (and so enabled): a non-conformant device.
    pub portability_subset: bool,
    /// Native triangle fans (false only on portability devices without `triangleFans`).
    pub triangle_fans: bool,
    /// Native point-mode polygons (false only on portability devices without
    /// `pointPolygons`).
    pub point_polygons: bool,
    /// `VK_EXT_custom_border_color` with `customBorderColors` and
    /// `customBorderColorWithoutFormat`: any GL_TEXTURE_BORDER_COLOR; without it only the three
    /// core border colours (transparent black, opaque black, opaque white).
    pub custom_border_colors: bool,
    /// `VK_EXT_border_color_swizzle` with `borderColorSwizzle` and
    /// `borderColorSwizzleFromImage` (needs [`Features::custom_border_colors`]): border colours
    /// go through a view's swizzle, so luminance textures can be stored as swizzled R8/R8G8;
    /// without it they are expanded to RGBA8 (an opaque-black or custom border with a
    /// swizzled view is undefined).
    pub border_color_swizzle: bool,
}

impl Features {
    /// Vulkan names of the features that can be switched off, with their fields.
    const NAMES: [&'static str; 22] = [
        "wideLines",
        "largePoints",
        "fillModeNonSolid",
        "geometryShader",
        "multiDrawIndirect",
        "drawIndirectFirstInstance",
        "pipelineStatisticsQuery",
        "depthClamp",
        "independentBlend",
        "samplerAnisotropy",
        "shaderClipDistance",
        "occlusionQueryPrecise",
        "provokingVertexLast",
        "indexTypeUint8",
        "stippledRectangularLines",
        "bresenhamLines",
        "stippledBresenhamLines",
        "timestamps",
        "triangleFans",
        "pointPolygons",
        "customBorderColors",
        "borderColorSwizzleFromImage",
    ];

    fn field(&mut self, name: &str) -> Option<&mut bool> {
        Some(match name {
            "wideLines" => &mut self.wide_lines,
            "largePoints" => &mut self.large_points,
            "fillModeNonSolid" => &mut self.fill_mode_non_solid,
            "geometryShader" => &mut self.geometry_shader,
            "multiDrawIndirect" => &mut self.multi_draw_indirect,
            "drawIndirectFirstInstance" => &mut self.draw_indirect_first_instance,
            "pipelineStatisticsQuery" => &mut self.pipeline_statistics_query,
            "depthClamp" => &mut self.depth_clamp,
            "independentBlend" => &mut self.independent_blend,
            "samplerAnisotropy" => &mut self.sampler_anisotropy,
            "shaderClipDistance" => &mut self.shader_clip_distance,
            "occlusionQueryPrecise" => &mut self.occlusion_query_precise,
            "provokingVertexLast" => &mut self.provoking_vertex_last,
            "indexTypeUint8" => &mut self.index_type_uint8,
            "stippledRectangularLines" => &mut self.stippled_rectangular_lines,
            "bresenhamLines" => &mut self.bresenham_lines,
            "stippledBresenhamLines" => &mut self.stippled_bresenham_lines,
            "timestamps" => &mut self.timestamps,
            "triangleFans" => &mut self.triangle_fans,
            "pointPolygons" => &mut self.point_polygons,
            "customBorderColors" => &mut self.custom_border_colors,
            "borderColorSwizzleFromImage" => &mut self.border_color_swizzle,
            _ => return None,
        })
    }

    /// These features with the named ones (Vulkan spelling, e.g. `wideLines`) switched off, as
    /// if the device lacked them: for testing fallbacks and errors on a device that has
    /// everything.
    pub fn without<S: AsRef<str>>(mut self, names: &[S]) -> Result<Self> {
        for name in names {
            let name = name.as_ref().trim();
            if name.is_empty() {
                continue;
            }
            match self.field(name) {
                Some(flag) => *flag = false,
                None => {
                    return Err(Error::Usage(format!(
                        "unknown feature {name:?} to disable; known: {}",
                        Self::NAMES.join(", ")
                    )))
                }
            }
        }
        Ok(self)
    }
}

/// Limits Ashlar checks requests against.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Limits {
    /// `maxImageDimension1D`.
    pub max_image_dimension_1d: u32,
    /// `maxImageDimension2D`.
    pub max_image_dimension_2d: u32,
    /// `maxImageDimension3D`.
    pub max_image_dimension_3d: u32,
    /// `maxSamplerAnisotropy` (meaningful only with `samplerAnisotropy`).
    pub max_sampler_anisotropy: f32,
    /// `maxSamplerLodBias`: the largest |GL_TEXTURE_LOD_BIAS| a sampler may add.
    pub max_sampler_lod_bias: f32,
    /// `maxFramebufferWidth`.
    pub max_framebuffer_width: u32,
    /// `maxFramebufferHeight`.
    pub max_framebuffer_height: u32,
    /// `maxViewportDimensions`.
    pub max_viewport_dimensions: [u32; 2],
    /// `viewportBoundsRange`.
    pub viewport_bounds_range: [f32; 2],
    /// `lineWidthRange` (only [1, 1] is usable without `wideLines`).
    pub line_width_range: [f32; 2],
    /// `lineWidthGranularity`.
    pub line_width_granularity: f32,
    /// `pointSizeRange` (only [1, 1] is usable without `largePoints`).
    pub point_size_range: [f32; 2],
    /// `pointSizeGranularity`.
    pub point_size_granularity: f32,
    /// `strictLines`: lines rasterize as rectangles.
    pub strict_lines: bool,
    /// `subPixelPrecisionBits`: vertex positions snap to 1/2^bits of a pixel.
    pub sub_pixel_precision_bits: u32,
    /// `maxPushConstantsSize`.
    pub max_push_constants_size: u32,
    /// `maxDrawIndirectCount`.
    pub max_draw_indirect_count: u32,
    /// `maxGeometryOutputVertices`.
    pub max_geometry_output_vertices: u32,
    /// `timestampPeriod`: nanoseconds per timestamp tick.
    pub timestamp_period: f32,
    /// `maxMemoryAllocationCount`.
    pub max_memory_allocation_count: u32,
    /// `nonCoherentAtomSize`.
    pub non_coherent_atom_size: u64,
    /// `minUniformBufferOffsetAlignment`: where dynamic uniform offsets may start.
    pub min_uniform_buffer_offset_alignment: u64,
    /// `maxClipDistances`.
    pub max_clip_distances: u32,
}

impl Limits {
    /// One step of the sub-pixel grid window positions snap to, in pixels
    /// (2^-`subPixelPrecisionBits`).
    pub fn sub_pixel_step(&self) -> f32 {
        // Vulkan guarantees at least 4 bits; no device has anywhere near 31.
        0.5f32.powi(self.sub_pixel_precision_bits.min(31) as i32)
    }
}

/// Everything Ashlar knows about one physical device.
#[derive(Clone, Debug, Serialize)]
pub struct AdapterInfo {
    /// Position in `vkEnumeratePhysicalDevices`.
    pub index: usize,
    /// `deviceName`.
    pub name: String,
    /// `deviceType`.
    pub kind: DeviceKind,
    /// `apiVersion` as `major.minor.patch`.
    pub api_version: String,
    /// `driverVersion`, raw (its encoding is vendor-specific).
    pub driver_version: u32,
    /// `driverName` from `VkPhysicalDeviceDriverProperties`, when known.
    pub driver_name: String,
    /// `driverInfo` from `VkPhysicalDeviceDriverProperties`, when known.
    pub driver_info: String,
    /// `vendorID`.
    pub vendor_id: u32,
    /// `deviceID`.
    pub device_id: u32,
    /// The graphics queue family Ashlar uses.
    pub queue_family: u32,
    /// The depth/stencil attachment format Ashlar renders with.
    pub depth_stencil_format: String,
    /// Supported optional features.
    pub features: Features,
    /// Limits.
    pub limits: Limits,
    #[serde(skip)]
    pub(crate) depth_stencil_vk: vk::Format,
}

/// Depth/stencil formats in order of preference; every device supports at least one of the
/// two stencil-capable 32- or 24-bit ones as an attachment.
const DEPTH_STENCIL_CANDIDATES: [vk::Format; 3] = [
    vk::Format::D24_UNORM_S8_UINT,
    vk::Format::D32_SFLOAT_S8_UINT,
    vk::Format::D16_UNORM_S8_UINT,
];

/// A physical device with its description.
#[derive(Clone)]
pub struct Adapter {
    pub(crate) raw: vk::PhysicalDevice,
    /// What it offers.
    pub info: AdapterInfo,
}

fn c_chars_to_string(chars: &[std::ffi::c_char]) -> String {
    let bytes: Vec<u8> = chars
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

fn describe(instance: &Instance, index: usize, raw: vk::PhysicalDevice) -> Result<Option<Adapter>> {
    let vki = instance.handle();
    // SAFETY: `raw` was returned by vkEnumeratePhysicalDevices on this instance.
    let properties = unsafe { vki.get_physical_device_properties(raw) };
    if properties.api_version < vk::API_VERSION_1_1 {
        return Ok(None);
    }
    // SAFETY: as above.
    let queues = unsafe { vki.get_physical_device_queue_family_properties(raw) };
    let Some((queue_family, queue)) = queues
        .iter()
        .enumerate()
        .find(|(_, q)| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))
    else {
        return Ok(None);
    };
    // SAFETY: as above.
    let extensions = unsafe { vki.enumerate_device_extension_properties(raw) }
        .vk("vkEnumerateDeviceExtensionProperties")?;
    let has = |name: &CStr| {
        extensions
            .iter()
            .any(|e| e.extension_name_as_c_str().ok() == Some(name))
    };
    let has_provoking = has(ash::ext::provoking_vertex::NAME);
    let has_uint8 = has(ash::ext::index_type_uint8::NAME);
    let has_lines = has(ash::ext::line_rasterization::NAME);
    // A portability (non-conformant, e.g. MoltenVK) device must have the extension enabled
    // and may lack triangle fans and point-mode polygons.
    let has_portability = has(ash::khr::portability_subset::NAME);
    let has_border = has(ash::ext::custom_border_color::NAME);
    let has_border_swizzle = has_border && has(ash::ext::border_color_swizzle::NAME);

    let mut provoking = vk::PhysicalDeviceProvokingVertexFeaturesEXT::default();
    let mut uint8 = vk::PhysicalDeviceIndexTypeUint8FeaturesEXT::default();
    let mut lines = vk::PhysicalDeviceLineRasterizationFeaturesEXT::default();
    let mut portability = vk::PhysicalDevicePortabilitySubsetFeaturesKHR::default();
    let mut border = vk::PhysicalDeviceCustomBorderColorFeaturesEXT::default();
    let mut border_swizzle = vk::PhysicalDeviceBorderColorSwizzleFeaturesEXT::default();
    let mut features2 = vk::PhysicalDeviceFeatures2::default();
    if has_portability {
        features2 = features2.push_next(&mut portability);
    }
    if has_provoking {
        features2 = features2.push_next(&mut provoking);
    }
    if has_uint8 {
        features2 = features2.push_next(&mut uint8);
    }
    if has_lines {
        features2 = features2.push_next(&mut lines);
    }
    if has_border {
        features2 = features2.push_next(&mut border);
    }
    if has_border_swizzle {
        features2 = features2.push_next(&mut border_swizzle);
    }
    // SAFETY: the chain holds only structures of extensions the device lists; Vulkan 1.1 core.
    unsafe { vki.get_physical_device_features2(raw, &mut features2) };
    let core = features2.features;

    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let (driver_name, driver_info) = if properties.api_version >= vk::API_VERSION_1_2 {
        let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        // SAFETY: VkPhysicalDeviceDriverProperties is core in 1.2, which the device reports.
        unsafe { vki.get_physical_device_properties2(raw, &mut properties2) };
        (
            c_chars_to_string(&driver.driver_name),
            c_chars_to_string(&driver.driver_info),
        )
    } else {
        (String::new(), String::new())
    };

    let required =
        vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT | vk::FormatFeatureFlags::TRANSFER_SRC;
    let depth_stencil = DEPTH_STENCIL_CANDIDATES.into_iter().find(|&format| {
        // SAFETY: plain query on a valid physical device.
        let props = unsafe { vki.get_physical_device_format_properties(raw, format) };
        props.optimal_tiling_features.contains(required)
    });
    let Some(depth_stencil) = depth_stencil else {
        return Ok(None);
    };

    let limits = &properties.limits;
    let features = Features {
        wide_lines: core.wide_lines == vk::TRUE,
        large_points: core.large_points == vk::TRUE,
        fill_mode_non_solid: core.fill_mode_non_solid == vk::TRUE,
        geometry_shader: core.geometry_shader == vk::TRUE,
        multi_draw_indirect: core.multi_draw_indirect == vk::TRUE,
        draw_indirect_first_instance: core.draw_indirect_first_instance == vk::TRUE,
        pipeline_statistics_query: core.pipeline_statistics_query == vk::TRUE,
        depth_clamp: core.depth_clamp == vk::TRUE,
        independent_blend: core.independent_blend == vk::TRUE,
        sampler_anisotropy: core.sampler_anisotropy == vk::TRUE,
        shader_clip_distance: core.shader_clip_distance == vk::TRUE,
        occlusion_query_precise: core.occlusion_query_precise == vk::TRUE,
        provoking_vertex_last: has_provoking && provoking.provoking_vertex_last == vk::TRUE,
        index_type_uint8: has_uint8 && uint8.index_type_uint8 == vk::TRUE,
        stippled_rectangular_lines: has_lines && lines.stippled_rectangular_lines == vk::TRUE,
        bresenham_lines: has_lines && lines.bresenham_lines == vk::TRUE,
        stippled_bresenham_lines: has_lines && lines.stippled_bresenham_lines == vk::TRUE,
        // The graphics queue's valid bits decide; timestampComputeAndGraphics only promises
        // it for every graphics and compute queue.
        timestamps: queue.timestamp_valid_bits > 0,
        portability_subset: has_portability,
        triangle_fans: !has_portability || portability.triangle_fans == vk::TRUE,
        point_polygons: !has_portability || portability.point_polygons == vk::TRUE,
        // Without `customBorderColorWithoutFormat` every sampler would need its texture's
        // format; Ashlar's samplers are shared between textures, so it needs both.
        custom_border_colors: has_border
            && border.custom_border_colors == vk::TRUE
            && border.custom_border_color_without_format == vk::TRUE,
        border_color_swizzle: has_border_swizzle
            && border_swizzle.border_color_swizzle == vk::TRUE
            && border_swizzle.border_color_swizzle_from_image == vk::TRUE,
    };
    let info = AdapterInfo {
        index,
        name: c_chars_to_string(&properties.device_name),
        kind: DeviceKind::from_vk(properties.device_type),
        api_version: version_string(properties.api_version),
        driver_version: properties.driver_version,
        driver_name,
        driver_info,
        vendor_id: properties.vendor_id,
        device_id: properties.device_id,
        queue_family: queue_family as u32,
        depth_stencil_format: format!("{depth_stencil:?}"),
        features,
        limits: Limits {
            max_image_dimension_1d: limits.max_image_dimension1_d,
            max_image_dimension_2d: limits.max_image_dimension2_d,
            max_image_dimension_3d: limits.max_image_dimension3_d,
            max_sampler_anisotropy: limits.max_sampler_anisotropy,
            max_sampler_lod_bias: limits.max_sampler_lod_bias,
            max_framebuffer_width: limits.max_framebuffer_width,
            max_framebuffer_height: limits.max_framebuffer_height,
            max_viewport_dimensions: limits.max_viewport_dimensions,
            viewport_bounds_range: limits.viewport_bounds_range,
            line_width_range: limits.line_width_range,
            line_width_granularity: limits.line_width_granularity,
            point_size_range: limits.point_size_range,
            point_size_granularity: limits.point_size_granularity,
            strict_lines: limits.strict_lines == vk::TRUE,
            sub_pixel_precision_bits: limits.sub_pixel_precision_bits,
            max_push_constants_size: limits.max_push_constants_size,
            max_draw_indirect_count: limits.max_draw_indirect_count,
            max_geometry_output_vertices: limits.max_geometry_output_vertices,
            timestamp_period: limits.timestamp_period,
            max_memory_allocation_count: limits.max_memory_allocation_count,
            non_coherent_atom_size: limits.non_coherent_atom_size,
            min_uniform_buffer_offset_alignment: limits.min_uniform_buffer_offset_alignment,
            max_clip_distances: limits.max_clip_distances,
        },
        depth_stencil_vk: depth_stencil,
    };
    Ok(Some(Adapter { raw, info }))
}

/// Every physical device Ashlar can render with, in enumeration order.
pub fn enumerate(instance: &Instance) -> Result<Vec<Adapter>> {
    // SAFETY: instance-level query on a live instance.
    let devices = unsafe { instance.handle().enumerate_physical_devices() }
        .vk("vkEnumeratePhysicalDevices")?;
    let mut adapters = Vec::new();
    for (index, raw) in devices.into_iter().enumerate() {
        if let Some(adapter) = describe(instance, index, raw)? {
            adapters.push(adapter);
        }
    }
    Ok(adapters)
}

/// Picks a device: the selector (an index or a case-insensitive name substring) when given,
/// else `ASHLAR_DEVICE` when set, else discrete > integrated > virtual > CPU.
pub fn select(instance: &Instance, selector: Option<&str>) -> Result<Adapter> {
    let adapters = enumerate(instance)?;
    if adapters.is_empty() {
        return Err(Error::NoDevice(
            "no physical device with a graphics queue, Vulkan 1.1 and a depth/stencil format \
             (on a machine without a GPU, scripts/install-deps.sh installs lavapipe)"
                .into(),
        ));
    }
    let from_env = std::env::var("ASHLAR_DEVICE")
        .ok()
        .filter(|s| !s.is_empty());
    let selector = selector.map(str::to_owned).or(from_env);
    match selector {
        Some(selector) => {
            let found = match selector.trim().parse::<usize>() {
                Ok(index) => adapters.iter().find(|a| a.info.index == index),
                Err(_) => {
                    let needle = selector.to_lowercase();
                    adapters
                        .iter()
                        .find(|a| a.info.name.to_lowercase().contains(&needle))
                }
            };
            found.cloned().ok_or_else(|| Error::DeviceNotFound {
                available: adapters
                    .iter()
                    .map(|a| format!("{}: {}", a.info.index, a.info.name))
                    .collect::<Vec<_>>()
                    .join(", "),
                selector,
            })
        }
        None => adapters
            .iter()
            .min_by_key(|a| (a.info.kind, a.info.index))
            .cloned()
            .ok_or_else(|| Error::NoDevice("no device".into())),
    }
}
