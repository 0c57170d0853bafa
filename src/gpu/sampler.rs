//! `VkSampler` objects. Techniques that read an earlier pass's attachments texel by texel
//! (`texelFetch`) still need a sampler for a combined image sampler; filtering never applies.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::error::{Result, VkResultExt};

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
        // SAFETY: valid device and create info; destroyed in Drop.
        let raw = unsafe { device.handle().create_sampler(&info, None) }.vk("vkCreateSampler")?;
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
