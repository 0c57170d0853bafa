//! Descriptor set layouts, pools and sets: how shaders reach buffers beyond push constants.
//!
//! The GL-state pipelines of the cache need none; techniques that read uniform or storage
//! buffers (vertex blending's bone matrices, later textures and depth peeling) own a
//! [`DescriptorSetLayout`] and a [`DescriptorPool`] whose sets die with the pool.

use std::sync::Arc;

use ash::vk;

use super::buffer::Buffer;
use super::device::Device;
use super::error::{Error, Result, VkResultExt};
use super::image::Image;
use super::sampler::Sampler;

/// One binding of a set layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    /// Binding number.
    pub binding: u32,
    /// Descriptor type.
    pub kind: vk::DescriptorType,
    /// Stages that read it.
    pub stages: vk::ShaderStageFlags,
}

/// A `VkDescriptorSetLayout`, destroyed in `Drop`. Pipelines created with it must be
/// destroyed first (their owners hold an `Arc` of it).
pub struct DescriptorSetLayout {
    device: Arc<Device>,
    raw: vk::DescriptorSetLayout,
    bindings: Vec<Binding>,
}

impl DescriptorSetLayout {
    /// A layout of `bindings`, each one descriptor.
    pub fn new(device: &Arc<Device>, name: &str, bindings: &[Binding]) -> Result<Self> {
        let raw_bindings: Vec<vk::DescriptorSetLayoutBinding> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind)
                    .descriptor_count(1)
                    .stage_flags(b.stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&raw_bindings);
        // SAFETY: valid device and create info; the layout is destroyed in Drop.
        let raw = unsafe { device.handle().create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        device.set_name(raw, name);
        Ok(Self {
            device: Arc::clone(device),
            raw,
            bindings: bindings.to_vec(),
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::DescriptorSetLayout {
        self.raw
    }

    /// Its bindings.
    pub fn bindings(&self) -> &[Binding] {
        &self.bindings
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: no pipeline layout being created uses it; pipelines made with it are owned
        // by holders of this layout's Arc and gone before it.
        unsafe {
            self.device
                .handle()
                .destroy_descriptor_set_layout(self.raw, None)
        };
    }
}

/// A `VkDescriptorPool` and the sets allocated from it, freed together in `Drop`. Holders keep
/// it alive (e.g. through `Commands::keep_alive`) while submitted work uses its sets.
pub struct DescriptorPool {
    device: Arc<Device>,
    raw: vk::DescriptorPool,
}

impl DescriptorPool {
    /// A pool for `max_sets` sets of `layout`.
    pub fn for_layout(
        device: &Arc<Device>,
        layout: &DescriptorSetLayout,
        max_sets: u32,
    ) -> Result<Self> {
        let kinds = layout.bindings().iter().map(|b| (b.kind, max_sets));
        Self::with_descriptors(device, kinds, max_sets)
    }

    /// A pool for one set of each of `layouts`.
    pub fn for_layouts(device: &Arc<Device>, layouts: &[&DescriptorSetLayout]) -> Result<Self> {
        let kinds = layouts
            .iter()
            .flat_map(|l| l.bindings())
            .map(|b| (b.kind, 1));
        Self::with_descriptors(device, kinds, layouts.len() as u32)
    }

    /// A pool for `max_sets` sets holding `kinds` descriptors (type, count) in all.
    fn with_descriptors(
        device: &Arc<Device>,
        kinds: impl Iterator<Item = (vk::DescriptorType, u32)>,
        max_sets: u32,
    ) -> Result<Self> {
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for (ty, count) in kinds {
            match sizes.iter_mut().find(|s| s.ty == ty) {
                Some(size) => size.descriptor_count += count,
                None => sizes.push(vk::DescriptorPoolSize {
                    ty,
                    descriptor_count: count,
                }),
            }
        }
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(max_sets)
            .pool_sizes(&sizes);
        // SAFETY: valid device and create info; destroyed in Drop.
        let raw = unsafe { device.handle().create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        Ok(Self {
            device: Arc::clone(device),
            raw,
        })
    }

    /// Allocates one set of `layout`.
    pub fn allocate(&self, layout: &DescriptorSetLayout) -> Result<vk::DescriptorSet> {
        let layouts = [layout.raw()];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.raw)
            .set_layouts(&layouts);
        // SAFETY: the pool and layout belong to this device; the pool is used by one owner.
        unsafe { self.device.handle().allocate_descriptor_sets(&info) }
            .vk("vkAllocateDescriptorSets")?
            .into_iter()
            .next()
            .ok_or_else(|| Error::Usage("vkAllocateDescriptorSets returned no set".into()))
    }

    /// Points binding `binding` of `set` (allocated from this pool) at the whole of `buffer`.
    pub fn write_buffer(
        &self,
        set: vk::DescriptorSet,
        binding: u32,
        kind: vk::DescriptorType,
        buffer: &Buffer,
    ) {
        self.write_buffer_range(set, binding, kind, buffer, vk::WHOLE_SIZE);
    }

    /// Points binding `binding` of `set` at the first `range` bytes of `buffer` (for dynamic
    /// buffers: the window a dynamic offset moves).
    pub fn write_buffer_range(
        &self,
        set: vk::DescriptorSet,
        binding: u32,
        kind: vk::DescriptorType,
        buffer: &Buffer,
        range: u64,
    ) {
        let info = vk::DescriptorBufferInfo {
            buffer: buffer.raw(),
            offset: 0,
            range,
        };
        let write = vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(binding)
            .descriptor_type(kind)
            .buffer_info(std::slice::from_ref(&info));
        // SAFETY: the set is not in use by pending work (callers write before recording) and
        // the buffer was created with the usage `kind` needs.
        unsafe {
            self.device
                .handle()
                .update_descriptor_sets(std::slice::from_ref(&write), &[])
        };
    }
}

impl DescriptorPool {
    /// Points combined-image-sampler binding `binding` of `set` (allocated from this pool) at
    /// `image` read through `sampler`, in SHADER_READ_ONLY_OPTIMAL when the set is used.
    pub fn write_sampled_image(
        &self,
        set: vk::DescriptorSet,
        binding: u32,
        sampler: &Sampler,
        image: &Image,
    ) {
        let info = vk::DescriptorImageInfo {
            sampler: sampler.raw(),
            image_view: image.view(),
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        };
        let write = vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(binding)
            .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
            .image_info(std::slice::from_ref(&info));
        // SAFETY: the set is not in use by pending work (callers write before recording); the
        // image was created with SAMPLED usage and its view covers one aspect.
        unsafe {
            self.device
                .handle()
                .update_descriptor_sets(std::slice::from_ref(&write), &[])
        };
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: work using the pool's sets has completed (holders keep the pool alive until
        // then); destroying the pool frees its sets.
        unsafe { self.device.handle().destroy_descriptor_pool(self.raw, None) };
    }
}
