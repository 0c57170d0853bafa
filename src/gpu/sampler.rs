//! `VkSampler` objects: GL's texture parameters (wrap modes, filters, LOD bias, anisotropy,
//! border colour) as a [`SamplerDesc`], mapped to Vulkan by the pure [`map_sampler`], and a
//! [`SamplerCache`] so equal descriptions share one sampler. Techniques that read an earlier
//! pass's attachments texel by texel (`texelFetch`) use [`Sampler::nearest`].

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use ash::vk;

use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// GL_TEXTURE_WRAP_S/T/R.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// GL_REPEAT (GL's default).
    #[default]
    Repeat,
    /// GL_MIRRORED_REPEAT.
    MirroredRepeat,
    /// GL_CLAMP_TO_EDGE.
    ClampToEdge,
    /// GL_CLAMP_TO_BORDER: outside [0, 1] the texture's border colour.
    ClampToBorder,
}

/// GL_TEXTURE_MAG_FILTER.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MagFilter {
    /// GL_NEAREST.
    Nearest,
    /// GL_LINEAR (GL's default).
    #[default]
    Linear,
}

/// GL_TEXTURE_MIN_FILTER: GL's six minification filters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MinFilter {
    /// GL_NEAREST: level 0 only.
    Nearest,
    /// GL_LINEAR: level 0 only.
    Linear,
    /// GL_NEAREST_MIPMAP_NEAREST.
    NearestMipmapNearest,
    /// GL_LINEAR_MIPMAP_NEAREST.
    LinearMipmapNearest,
    /// GL_NEAREST_MIPMAP_LINEAR (GL's default).
    #[default]
    NearestMipmapLinear,
    /// GL_LINEAR_MIPMAP_LINEAR (trilinear).
    LinearMipmapLinear,
}

impl MinFilter {
    /// All six, in GL's order.
    pub const ALL: [MinFilter; 6] = [
        MinFilter::Nearest,
        MinFilter::Linear,
        MinFilter::NearestMipmapNearest,
        MinFilter::LinearMipmapNearest,
        MinFilter::NearestMipmapLinear,
        MinFilter::LinearMipmapLinear,
    ];

    /// Whether it reads mip levels beyond level 0 (and so needs a complete chain).
    pub fn is_mipmapped(self) -> bool {
        !matches!(self, MinFilter::Nearest | MinFilter::Linear)
    }
}

/// A texture's sampling parameters, in GL's terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerDesc {
    /// GL_TEXTURE_WRAP_S, _T, _R.
    pub wrap: [Wrap; 3],
    /// GL_TEXTURE_MAG_FILTER.
    pub mag: MagFilter,
    /// GL_TEXTURE_MIN_FILTER.
    pub min: MinFilter,
    /// GL_TEXTURE_LOD_BIAS, added to λ; clamped to ±`maxSamplerLodBias` as GL clamps it to
    /// ±GL_MAX_TEXTURE_LOD_BIAS.
    pub lod_bias: f32,
    /// GL_TEXTURE_MAX_ANISOTROPY_EXT: 1 is off; more needs `samplerAnisotropy`.
    pub max_anisotropy: f32,
    /// GL_TEXTURE_BORDER_COLOR (clamped to [0, 1], as GL does), used by
    /// [`Wrap::ClampToBorder`].
    pub border_color: [f32; 4],
}

impl Default for SamplerDesc {
    /// GL's initial texture parameters.
    fn default() -> Self {
        Self {
            wrap: [Wrap::Repeat; 3],
            mag: MagFilter::Linear,
            min: MinFilter::NearestMipmapLinear,
            lod_bias: 0.0,
            max_anisotropy: 1.0,
            border_color: [0.0; 4],
        }
    }
}

impl SamplerDesc {
    /// Exact bits of every field: equal keys, equal samplers.
    fn key(&self) -> SamplerKey {
        SamplerKey {
            wrap: self.wrap,
            mag: self.mag,
            min: self.min,
            bits: [
                self.lod_bias.to_bits(),
                self.max_anisotropy.to_bits(),
                self.border_color[0].to_bits(),
                self.border_color[1].to_bits(),
                self.border_color[2].to_bits(),
                self.border_color[3].to_bits(),
            ],
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct SamplerKey {
    wrap: [Wrap; 3],
    mag: MagFilter,
    min: MinFilter,
    bits: [u32; 6],
}

/// What a device offers samplers, read from its features and limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerCaps {
    /// `maxSamplerAnisotropy` when `samplerAnisotropy` is enabled, else `None`.
    pub max_anisotropy: Option<f32>,
    /// `VK_EXT_custom_border_color` (with `customBorderColorWithoutFormat`) is enabled.
    pub custom_border_colors: bool,
    /// `maxSamplerLodBias`.
    pub max_lod_bias: f32,
}

impl SamplerCaps {
    /// The device's.
    pub fn of(device: &Device) -> Self {
        let info = device.info();
        Self {
            max_anisotropy: info
                .features
                .sampler_anisotropy
                .then_some(info.limits.max_sampler_anisotropy),
            custom_border_colors: info.features.custom_border_colors,
            max_lod_bias: info.limits.max_sampler_lod_bias,
        }
    }
}

/// A sampler's border colour in Vulkan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BorderColor {
    /// One of the core colours.
    Core(vk::BorderColor),
    /// `VkSamplerCustomBorderColorCreateInfoEXT` with this colour and no format.
    Custom([f32; 4]),
}

/// `maxLod` of a sampler whose GL minification filter reads level 0 only.
///
/// Not 0: Vulkan chooses between magFilter and minFilter by the λ it has already clamped to
/// [minLod, maxLod] (magnification where λ ≤ 0), so with maxLod = 0 every sample would be
/// magnified and GL_TEXTURE_MIN_FILTER ignored. With 0.25 λ can exceed 0 and pick minFilter,
/// while mipmapMode NEAREST rounds any λ ≤ 0.25 to level 0 (level = ⌈λ + ½⌉ − 1). This is the
/// mapping the Vulkan specification gives for GL's non-mipmapped filters, and what GL-on-Vulkan
/// layers (Zink, ANGLE) use.
pub const NON_MIPMAPPED_MAX_LOD: f32 = 0.25;

/// A [`SamplerDesc`] in Vulkan's terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerInfo {
    /// `magFilter`.
    pub mag_filter: vk::Filter,
    /// `minFilter`.
    pub min_filter: vk::Filter,
    /// `mipmapMode`.
    pub mipmap_mode: vk::SamplerMipmapMode,
    /// `addressModeU`, `V`, `W`.
    pub address_modes: [vk::SamplerAddressMode; 3],
    /// `mipLodBias`.
    pub mip_lod_bias: f32,
    /// `minLod`.
    pub min_lod: f32,
    /// `maxLod`.
    pub max_lod: f32,
    /// `maxAnisotropy` when `anisotropyEnable`.
    pub anisotropy: Option<f32>,
    /// `borderColor`.
    pub border: BorderColor,
}

/// GL wrap mode → Vulkan address mode.
pub fn map_wrap(wrap: Wrap) -> vk::SamplerAddressMode {
    match wrap {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::ClampToBorder => vk::SamplerAddressMode::CLAMP_TO_BORDER,
    }
}

/// GL filter → Vulkan filter.
fn filter(linear: bool) -> vk::Filter {
    if linear {
        vk::Filter::LINEAR
    } else {
        vk::Filter::NEAREST
    }
}

/// GL minification filter → (minFilter, mipmapMode, maxLod).
pub fn map_min_filter(min: MinFilter) -> (vk::Filter, vk::SamplerMipmapMode, f32) {
    use vk::SamplerMipmapMode as Mip;
    match min {
        MinFilter::Nearest => (vk::Filter::NEAREST, Mip::NEAREST, NON_MIPMAPPED_MAX_LOD),
        MinFilter::Linear => (vk::Filter::LINEAR, Mip::NEAREST, NON_MIPMAPPED_MAX_LOD),
        MinFilter::NearestMipmapNearest => (vk::Filter::NEAREST, Mip::NEAREST, vk::LOD_CLAMP_NONE),
        MinFilter::LinearMipmapNearest => (vk::Filter::LINEAR, Mip::NEAREST, vk::LOD_CLAMP_NONE),
        MinFilter::NearestMipmapLinear => (vk::Filter::NEAREST, Mip::LINEAR, vk::LOD_CLAMP_NONE),
        MinFilter::LinearMipmapLinear => (vk::Filter::LINEAR, Mip::LINEAR, vk::LOD_CLAMP_NONE),
    }
}

/// The border colour: a core one when the (clamped) colour is one of them, else a custom one
/// where the device has them, else an error naming the colour.
pub fn map_border_color(color: [f32; 4], custom_border_colors: bool) -> Result<BorderColor> {
    let clamped = color.map(|c| c.clamp(0.0, 1.0));
    let core = [
        (
            [0.0, 0.0, 0.0, 0.0],
            vk::BorderColor::FLOAT_TRANSPARENT_BLACK,
        ),
        ([0.0, 0.0, 0.0, 1.0], vk::BorderColor::FLOAT_OPAQUE_BLACK),
        ([1.0, 1.0, 1.0, 1.0], vk::BorderColor::FLOAT_OPAQUE_WHITE),
    ];
    if let Some((_, border)) = core.iter().find(|(rgba, _)| *rgba == clamped) {
        return Ok(BorderColor::Core(*border));
    }
    if custom_border_colors && color.iter().all(|c| !c.is_nan()) {
        return Ok(BorderColor::Custom(clamped));
    }
    Err(Error::OutOfRange {
        what: "GL_TEXTURE_BORDER_COLOR".into(),
        value: format!("{color:?}"),
        expected: if custom_border_colors {
            "four numbers".into()
        } else {
            "(0, 0, 0, 0), (0, 0, 0, 1) or (1, 1, 1, 1): the device has no \
             VK_EXT_custom_border_color (customBorderColors + customBorderColorWithoutFormat)"
                .into()
        },
    })
}

/// The pure GL → Vulkan mapping of a sampler. Errors: anisotropy below 1, above the device's
/// `maxSamplerAnisotropy` or above 1 without `samplerAnisotropy`; a border colour the device
/// cannot express (only checked when a wrap mode uses it); a NaN LOD bias.
pub fn map_sampler(desc: &SamplerDesc, caps: &SamplerCaps) -> Result<SamplerInfo> {
    let (min_filter, mipmap_mode, max_lod) = map_min_filter(desc.min);
    let aniso = desc.max_anisotropy;
    let anisotropy = match caps.max_anisotropy {
        _ if aniso.is_nan() || aniso < 1.0 => {
            return Err(Error::OutOfRange {
                what: "GL_TEXTURE_MAX_ANISOTROPY".into(),
                value: aniso.to_string(),
                expected: "at least 1".into(),
            })
        }
        _ if aniso == 1.0 => None,
        Some(max) if aniso <= max => Some(aniso),
        max => {
            return Err(Error::OutOfRange {
                what: "GL_TEXTURE_MAX_ANISOTROPY".into(),
                value: aniso.to_string(),
                expected: match max {
                    Some(max) => format!("1..={max} (maxSamplerAnisotropy)"),
                    None => "1: the device has no samplerAnisotropy".into(),
                },
            })
        }
    };
    if desc.lod_bias.is_nan() {
        return Err(Error::OutOfRange {
            what: "GL_TEXTURE_LOD_BIAS".into(),
            value: "NaN".into(),
            expected: "a number".into(),
        });
    }
    let border = if desc.wrap.contains(&Wrap::ClampToBorder) {
        map_border_color(desc.border_color, caps.custom_border_colors)?
    } else {
        BorderColor::Core(vk::BorderColor::FLOAT_TRANSPARENT_BLACK)
    };
    Ok(SamplerInfo {
        mag_filter: filter(desc.mag == MagFilter::Linear),
        min_filter,
        mipmap_mode,
        address_modes: desc.wrap.map(map_wrap),
        mip_lod_bias: desc.lod_bias.clamp(-caps.max_lod_bias, caps.max_lod_bias),
        min_lod: 0.0,
        max_lod,
        anisotropy,
        border,
    })
}

/// A `VkSampler`, destroyed in `Drop`. Owners keep it alive while submitted work reads
/// descriptor sets that name it.
pub struct Sampler {
    device: Arc<Device>,
    raw: vk::Sampler,
}

impl Sampler {
    /// Nearest filtering, no mipmaps, clamped to the edge: exact texel reads.
    pub fn nearest(device: &Arc<Device>, name: &str) -> Result<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        Self::create(device, &info, name)
    }

    /// A sampler with GL's texture parameters `desc` (errors: see [`map_sampler`]).
    pub fn new(device: &Arc<Device>, desc: &SamplerDesc) -> Result<Self> {
        let mapped = map_sampler(desc, &SamplerCaps::of(device))?;
        let [u, v, w] = mapped.address_modes;
        let mut info = vk::SamplerCreateInfo::default()
            .mag_filter(mapped.mag_filter)
            .min_filter(mapped.min_filter)
            .mipmap_mode(mapped.mipmap_mode)
            .address_mode_u(u)
            .address_mode_v(v)
            .address_mode_w(w)
            .mip_lod_bias(mapped.mip_lod_bias)
            .anisotropy_enable(mapped.anisotropy.is_some())
            .max_anisotropy(mapped.anisotropy.unwrap_or(1.0))
            .min_lod(mapped.min_lod)
            .max_lod(mapped.max_lod);
        let mut custom = vk::SamplerCustomBorderColorCreateInfoEXT::default();
        match mapped.border {
            BorderColor::Core(border) => info = info.border_color(border),
            BorderColor::Custom(float32) => {
                custom = custom
                    .custom_border_color(vk::ClearColorValue { float32 })
                    .format(vk::Format::UNDEFINED);
                info = info
                    .border_color(vk::BorderColor::FLOAT_CUSTOM_EXT)
                    .push_next(&mut custom);
            }
        }
        Self::create(device, &info, &format!("{desc:?}"))
    }

    fn create(device: &Arc<Device>, info: &vk::SamplerCreateInfo<'_>, name: &str) -> Result<Self> {
        // SAFETY: valid device and create info: anisotropy only with samplerAnisotropy and
        // within its limit, a custom border colour only with the extension and its
        // format-less feature enabled (map_sampler); destroyed in Drop.
        let raw = unsafe { device.handle().create_sampler(info, None) }.vk("vkCreateSampler")?;
        device.set_name(raw, name);
        Ok(Self {
            device: Arc::clone(device),
            raw,
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::Sampler {
        self.raw
    }

    /// The device it belongs to.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: owners keep the sampler alive past the work that reads sets naming it.
        unsafe { self.device.handle().destroy_sampler(self.raw, None) };
    }
}

/// Samplers by description: equal [`SamplerDesc`]s (bit for bit) share one `VkSampler`,
/// which also keeps the device's count of custom-border-colour samplers low.
pub struct SamplerCache {
    device: Arc<Device>,
    samplers: Mutex<HashMap<SamplerKey, Arc<Sampler>>>,
}

impl SamplerCache {
    /// An empty cache.
    pub fn new(device: &Arc<Device>) -> Self {
        Self {
            device: Arc::clone(device),
            samplers: Mutex::new(HashMap::new()),
        }
    }

    /// The sampler of `desc`, made on first use.
    pub fn get(&self, desc: &SamplerDesc) -> Result<Arc<Sampler>> {
        let mut samplers = match self.samplers.lock() {
            Ok(guard) => guard,
            Err(poisoned) => poisoned.into_inner(),
        };
        if let Some(sampler) = samplers.get(&desc.key()) {
            return Ok(Arc::clone(sampler));
        }
        let sampler = Arc::new(Sampler::new(&self.device, desc)?);
        samplers.insert(desc.key(), Arc::clone(&sampler));
        Ok(sampler)
    }

    /// Distinct samplers made so far.
    pub fn len(&self) -> usize {
        match self.samplers.lock() {
            Ok(guard) => guard.len(),
            Err(poisoned) => poisoned.into_inner().len(),
        }
    }

    /// Whether no sampler was made yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
