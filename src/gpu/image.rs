//! Images used as attachments, with their view and tracked layout.

use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::conv;
use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// A 2D image's description.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ImageDesc {
    /// Debug name.
    pub name: String,
    /// Width in texels (> 0).
    pub width: u32,
    /// Height in texels (> 0).
    pub height: u32,
    /// Format.
    pub format: vk::Format,
    /// Usage.
    pub usage: vk::ImageUsageFlags,
}

impl ImageDesc {
    /// A colour attachment that can be read back.
    pub fn color_attachment(
        name: impl Into<String>,
        width: u32,
        height: u32,
        format: vk::Format,
    ) -> Self {
        Self {
            name: name.into(),
            width,
            height,
            format,
            usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        }
    }

    /// A depth/stencil attachment that can be read back.
    pub fn depth_stencil_attachment(
        name: impl Into<String>,
        width: u32,
        height: u32,
        format: vk::Format,
    ) -> Self {
        Self {
            name: name.into(),
            width,
            height,
            format,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::TRANSFER_SRC,
        }
    }
}

/// A `VkImage`, its memory and a view of all of it. The layout the image will be in once the
/// commands recorded so far have executed is tracked here, and every transition goes through
/// `Image::transition`, so barriers are derived from the real old layout.
pub struct Image {
    device: Arc<Device>,
    raw: vk::Image,
    view: vk::ImageView,
    allocation: Option<Allocation>,
    desc: ImageDesc,
    aspect: vk::ImageAspectFlags,
    layout: AtomicI32,
}

impl Image {
    /// Creates the image, binds memory and makes a view.
    pub fn new(device: &Arc<Device>, desc: ImageDesc) -> Result<Self> {
        let limits = &device.info().limits;
        let max = limits.max_image_dimension_2d;
        if desc.width == 0 || desc.height == 0 || desc.width > max || desc.height > max {
            return Err(Error::OutOfRange {
                what: format!("size of image {:?}", desc.name),
                value: format!("{}x{}", desc.width, desc.height),
                expected: format!("1..={max} in each direction on {}", device.info().name),
            });
        }
        let aspect = conv::format_aspect(desc.format);
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.width,
                height: desc.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let vkd = device.handle();
        // SAFETY: valid create info; the size was checked against the device limit.
        let raw = unsafe { vkd.create_image(&info, None) }.vk("vkCreateImage")?;
        // SAFETY: `raw` was just created from this device.
        let requirements = unsafe { vkd.get_image_memory_requirements(raw) };
        let allocation =
            match device.allocate(&desc.name, requirements, MemoryLocation::GpuOnly, false) {
                Ok(allocation) => allocation,
                Err(error) => {
                    // SAFETY: unbound, unused.
                    unsafe { vkd.destroy_image(raw, None) };
                    return Err(error);
                }
            };
        // SAFETY: the allocation satisfies the requirements; memory is freed after the image.
        if let Err(result) =
            unsafe { vkd.bind_image_memory(raw, allocation.memory(), allocation.offset()) }
        {
            // SAFETY: unbound, unused.
            unsafe { vkd.destroy_image(raw, None) };
            device.free(allocation);
            return Err(Error::Vulkan {
                call: "vkBindImageMemory",
                result,
            });
        }
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(desc.format)
            .subresource_range(conv::full_range(aspect));
        // SAFETY: `raw` is bound; the range covers its only level and layer.
        let view = match unsafe { vkd.create_image_view(&view_info, None) } {
            Ok(view) => view,
            Err(result) => {
                // SAFETY: unused.
                unsafe { vkd.destroy_image(raw, None) };
                device.free(allocation);
                return Err(Error::Vulkan {
                    call: "vkCreateImageView",
                    result,
                });
            }
        };
        device.set_name(raw, &desc.name);
        device.set_name(view, &format!("{} view", desc.name));
        Ok(Self {
            device: Arc::clone(device),
            raw,
            view,
            allocation: Some(allocation),
            desc,
            aspect,
            layout: AtomicI32::new(vk::ImageLayout::UNDEFINED.as_raw()),
        })
    }

    /// The raw image.
    pub fn raw(&self) -> vk::Image {
        self.raw
    }

    /// The device it belongs to.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// The view of the whole image.
    pub fn view(&self) -> vk::ImageView {
        self.view
    }

    /// Its description.
    pub fn desc(&self) -> &ImageDesc {
        &self.desc
    }

    /// Every aspect of its format.
    pub fn aspect(&self) -> vk::ImageAspectFlags {
        self.aspect
    }

    /// The layout after the commands recorded so far.
    pub fn layout(&self) -> vk::ImageLayout {
        vk::ImageLayout::from_raw(self.layout.load(Ordering::Relaxed))
    }

    /// Tells the tracker that something else (a render pass's final layout) left the image in
    /// `layout`.
    pub(crate) fn assume_layout(&self, layout: vk::ImageLayout) {
        self.layout.store(layout.as_raw(), Ordering::Relaxed);
    }

    /// Records a barrier from the tracked layout to `new_layout`, ordering every earlier use
    /// of the image before every later one. A barrier is recorded even when the layout stays
    /// the same, because the accesses may still conflict (write after write).
    pub(crate) fn transition(&self, cmd: vk::CommandBuffer, new_layout: vk::ImageLayout) {
        let old_layout = self.layout();
        let (src_stage, src_access) = conv::layout_sync(old_layout);
        let (dst_stage, dst_access) = conv::layout_sync(new_layout);
        let barrier = vk::ImageMemoryBarrier::default()
            .src_access_mask(src_access)
            .dst_access_mask(dst_access)
            .old_layout(old_layout)
            .new_layout(new_layout)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(self.raw)
            .subresource_range(conv::full_range(self.aspect));
        // SAFETY: `cmd` is recording outside a render pass; the barrier names this image.
        unsafe {
            self.device.handle().cmd_pipeline_barrier(
                cmd,
                src_stage,
                dst_stage,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                std::slice::from_ref(&barrier),
            )
        };
        self.assume_layout(new_layout);
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        let vkd = self.device.handle();
        // SAFETY: users of the image keep it alive past the work that uses it.
        unsafe {
            vkd.destroy_image_view(self.view, None);
            vkd.destroy_image(self.raw, None);
        }
        if let Some(allocation) = self.allocation.take() {
            self.device.free(allocation);
        }
    }
}
