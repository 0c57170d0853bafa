//! Images used as attachments and textures, with their view and tracked layout.

use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::conv;
use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// An image's description. Attachments are 2D with one level; textures may be 1D, 2D or 3D
/// with a mip chain and a swizzled view.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ImageDesc {
    /// Debug name.
    pub name: String,
    /// Width in texels (> 0).
    pub width: u32,
    /// Height in texels (> 0; 1 for 1D images).
    pub height: u32,
    /// Depth in texels (> 0; 1 unless 3D).
    pub depth: u32,
    /// Mip levels (level 0 included, > 0).
    pub mip_levels: u32,
    /// 1D, 2D or 3D; the view has the same dimensionality.
    pub image_type: vk::ImageType,
    /// Format.
    pub format: vk::Format,
    /// Usage.
    pub usage: vk::ImageUsageFlags,
    /// The view's component mapping (r, g, b, a), e.g. (R, R, R, ONE) for a luminance texture
    /// stored as R8.
    pub swizzle: [vk::ComponentSwizzle; 4],
}

/// The identity component mapping.
pub const IDENTITY_SWIZZLE: [vk::ComponentSwizzle; 4] = [vk::ComponentSwizzle::IDENTITY; 4];

impl ImageDesc {
    /// A colour attachment that can be read back.
    pub fn color_attachment(
        name: impl Into<String>,
        width: u32,
        height: u32,
        format: vk::Format,
    ) -> Self {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        Self::two_d(name, width, height, format, usage)
    }

    /// A 2D image of one level with an identity view.
    pub fn two_d(
        name: impl Into<String>,
        width: u32,
        height: u32,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> Self {
        Self {
            name: name.into(),
            width,
            height,
            depth: 1,
            mip_levels: 1,
            image_type: vk::ImageType::TYPE_2D,
            format,
            usage,
            swizzle: IDENTITY_SWIZZLE,
        }
    }

    /// A depth/stencil attachment that can be read back.
    pub fn depth_stencil_attachment(
        name: impl Into<String>,
        width: u32,
        height: u32,
        format: vk::Format,
    ) -> Self {
        let usage =
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        Self::two_d(name, width, height, format, usage)
    }

    /// The largest width, height and depth the device accepts for this image type
    /// (`maxImageDimension1D/2D/3D`), with the limit's name.
    fn max_extent(&self, limits: &super::Limits) -> ([u32; 3], &'static str) {
        match self.image_type {
            vk::ImageType::TYPE_1D => {
                ([limits.max_image_dimension_1d, 1, 1], "maxImageDimension1D")
            }
            vk::ImageType::TYPE_3D => ([limits.max_image_dimension_3d; 3], "maxImageDimension3D"),
            _ => (
                [
                    limits.max_image_dimension_2d,
                    limits.max_image_dimension_2d,
                    1,
                ],
                "maxImageDimension2D",
            ),
        }
    }

    /// The view type matching the image type.
    fn view_type(&self) -> vk::ImageViewType {
        match self.image_type {
            vk::ImageType::TYPE_1D => vk::ImageViewType::TYPE_1D,
            vk::ImageType::TYPE_3D => vk::ImageViewType::TYPE_3D,
            _ => vk::ImageViewType::TYPE_2D,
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
        let (max, limit) = desc.max_extent(&device.info().limits);
        let extent = [desc.width, desc.height, desc.depth];
        if extent
            .iter()
            .zip(max)
            .any(|(&size, max)| size == 0 || size > max)
        {
            return Err(Error::OutOfRange {
                what: format!("size of image {:?}", desc.name),
                value: format!("{}x{}x{}", desc.width, desc.height, desc.depth),
                expected: format!(
                    "1..={}x{}x{} ({limit}) on {}",
                    max[0],
                    max[1],
                    max[2],
                    device.info().name
                ),
            });
        }
        let full_chain = 32 - desc.width.max(desc.height).max(desc.depth).leading_zeros();
        if desc.mip_levels == 0 || desc.mip_levels > full_chain {
            return Err(Error::OutOfRange {
                what: format!("mip levels of image {:?}", desc.name),
                value: desc.mip_levels.to_string(),
                expected: format!("1..={full_chain}"),
            });
        }
        let aspect = conv::format_aspect(desc.format);
        let info = vk::ImageCreateInfo::default()
            .image_type(desc.image_type)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.width,
                height: desc.height,
                depth: desc.depth,
            })
            .mip_levels(desc.mip_levels)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let vkd = device.handle();
        // SAFETY: valid create info; the size was checked against the device limit and the
        // level count against the full chain.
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
        let [r, g, b, a] = desc.swizzle;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(desc.view_type())
            .format(desc.format)
            .components(vk::ComponentMapping { r, g, b, a })
            .subresource_range(levels_range(aspect, 0, desc.mip_levels));
        // SAFETY: `raw` is bound; the range covers its levels and its only layer; the view
        // type has the image's dimensionality.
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

    /// The range of all its levels and its layer.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        levels_range(self.aspect, 0, self.desc.mip_levels)
    }

    /// Records a barrier from the tracked layout to `new_layout`, ordering every earlier use
    /// of the image before every later one. A barrier is recorded even when the layout stays
    /// the same, because the accesses may still conflict (write after write).
    pub(crate) fn transition(&self, cmd: vk::CommandBuffer, new_layout: vk::ImageLayout) {
        let old_layout = self.layout();
        self.barrier(
            cmd,
            self.full_range(),
            (old_layout, conv::layout_sync(old_layout)),
            (new_layout, conv::layout_sync(new_layout)),
        );
        self.assume_layout(new_layout);
    }

    /// Records a barrier on `range`: layout and scope (stages, accesses) `from` to `to`. The
    /// caller knows `range` is in layout `from.0`; the tracked layout is not changed.
    pub(crate) fn barrier(
        &self,
        cmd: vk::CommandBuffer,
        range: vk::ImageSubresourceRange,
        from: (vk::ImageLayout, super::transfer::Scope),
        to: (vk::ImageLayout, super::transfer::Scope),
    ) {
        let ((src_stage, src_access), (dst_stage, dst_access)) = (from.1, to.1);
        let barrier = vk::ImageMemoryBarrier::default()
            .src_access_mask(src_access)
            .dst_access_mask(dst_access)
            .old_layout(from.0)
            .new_layout(to.0)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(self.raw)
            .subresource_range(range);
        // SAFETY: `cmd` is recording outside a render pass; the barrier names this image's
        // subresources, which are in `from.0` (the caller's sequence of barriers says so).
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
    }
}

/// `count` mip levels from `base` of the only layer.
pub fn levels_range(
    aspect: vk::ImageAspectFlags,
    base: u32,
    count: u32,
) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        base_mip_level: base,
        level_count: count,
        ..conv::full_range(aspect)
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
