//! Transfers between host and device: the staging upload path for device-local buffers, and
//! readback of any attachment aspect to host memory.

use std::sync::Arc;

use ash::vk;

use super::buffer::{Buffer, BufferDesc};
use super::command::Commands;
use super::conv;
use super::error::{Error, Result};
use super::image::Image;

/// Every way a buffer filled by a transfer is used later (read, or overwritten by another
/// transfer): the destination scope of the barrier after an upload, and the source scope of
/// the barrier before the next one. The geometry stage is included only where the device has
/// geometry shaders (naming it otherwise is invalid).
fn buffer_use_scope(geometry_shader: bool) -> (vk::PipelineStageFlags, vk::AccessFlags) {
    let mut stages = vk::PipelineStageFlags::VERTEX_INPUT
        | vk::PipelineStageFlags::DRAW_INDIRECT
        | vk::PipelineStageFlags::VERTEX_SHADER
        | vk::PipelineStageFlags::FRAGMENT_SHADER
        | vk::PipelineStageFlags::TRANSFER;
    if geometry_shader {
        stages |= vk::PipelineStageFlags::GEOMETRY_SHADER;
    }
    let access = vk::AccessFlags::VERTEX_ATTRIBUTE_READ
        | vk::AccessFlags::INDEX_READ
        | vk::AccessFlags::INDIRECT_COMMAND_READ
        | vk::AccessFlags::UNIFORM_READ
        | vk::AccessFlags::SHADER_READ
        | vk::AccessFlags::SHADER_WRITE
        | vk::AccessFlags::TRANSFER_READ
        | vk::AccessFlags::TRANSFER_WRITE;
    (stages, access)
}

fn same_device(commands: &Commands, device: &Arc<super::Device>, what: &str) -> Result<()> {
    if Arc::ptr_eq(commands.device(), device) {
        Ok(())
    } else {
        Err(Error::Usage(format!(
            "{what} belongs to another device than these commands"
        )))
    }
}

/// Records the upload of `data` to `dst` at `offset` through a staging buffer (the upload
/// path of device-local buffers): a barrier after every earlier use of the range (write after
/// read, write after write), the copy, and a barrier making the write visible to every later
/// use. Must be recorded outside a render pass. `dst` and the staging buffer are kept alive
/// until the submission completes.
pub fn upload_to_buffer(
    commands: &mut Commands,
    dst: &Arc<Buffer>,
    offset: u64,
    data: &[u8],
) -> Result<()> {
    if data.is_empty() {
        return Ok(());
    }
    same_device(
        commands,
        dst.device(),
        &format!("buffer {:?}", dst.desc().name),
    )?;
    let end = offset.checked_add(data.len() as u64);
    if end.is_none_or(|end| end > dst.size()) {
        return Err(Error::OutOfRange {
            what: format!("upload to buffer {:?}", dst.desc().name),
            value: format!("{} bytes at offset {offset}", data.len()),
            expected: format!("a range inside its {} bytes", dst.size()),
        });
    }
    let device = Arc::clone(commands.device());
    let mut staging = Buffer::new(
        &device,
        BufferDesc::staging(
            format!("staging for {}", dst.desc().name),
            data.len() as u64,
        ),
    )?;
    staging.write(0, data)?;
    let cmd = commands.cmd()?;
    let (use_stages, use_access) = buffer_use_scope(device.features().geometry_shader);
    let range_barrier = |src: vk::AccessFlags, dst_access: vk::AccessFlags| {
        vk::BufferMemoryBarrier::default()
            .src_access_mask(src)
            .dst_access_mask(dst_access)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .buffer(dst.raw())
            .offset(offset)
            .size(data.len() as u64)
    };
    let before = range_barrier(
        vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE,
        vk::AccessFlags::TRANSFER_WRITE,
    );
    // SAFETY: `cmd` records outside a render pass; the barrier names a live buffer of this
    // device; every stage named is supported (geometry only with the feature).
    unsafe {
        device.handle().cmd_pipeline_barrier(
            cmd,
            use_stages,
            vk::PipelineStageFlags::TRANSFER,
            vk::DependencyFlags::empty(),
            &[],
            std::slice::from_ref(&before),
            &[],
        )
    };
    let region = vk::BufferCopy {
        src_offset: 0,
        dst_offset: offset,
        size: data.len() as u64,
    };
    // SAFETY: both buffers are live, the region is in range, `cmd` records outside a pass.
    unsafe {
        device
            .handle()
            .cmd_copy_buffer(cmd, staging.raw(), dst.raw(), &[region])
    };
    let after = range_barrier(vk::AccessFlags::TRANSFER_WRITE, use_access);
    // SAFETY: as for the first barrier.
    unsafe {
        device.handle().cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            use_stages,
            vk::DependencyFlags::empty(),
            &[],
            std::slice::from_ref(&after),
            &[],
        )
    };
    commands.keep_alive(staging)?;
    commands.keep_alive(Arc::clone(dst))
}

/// Copies all of `src` into host memory through a readback buffer. Submits and waits. The
/// barrier before the copy orders every earlier write of the buffer (transfer or shader)
/// before it.
pub fn read_buffer(commands: &mut Commands, src: &Buffer) -> Result<Vec<u8>> {
    same_device(
        commands,
        src.device(),
        &format!("buffer {:?}", src.desc().name),
    )?;
    let device = Arc::clone(commands.device());
    let staging = Buffer::new(
        &device,
        BufferDesc::readback(format!("readback of {}", src.desc().name), src.size()),
    )?;
    let cmd = commands.cmd()?;
    let before = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE | vk::AccessFlags::SHADER_WRITE)
        .dst_access_mask(vk::AccessFlags::TRANSFER_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(src.raw())
        .offset(0)
        .size(vk::WHOLE_SIZE);
    // SAFETY: `cmd` records outside a render pass; the barrier names a live buffer.
    unsafe {
        device.handle().cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER
                | vk::PipelineStageFlags::VERTEX_SHADER
                | vk::PipelineStageFlags::FRAGMENT_SHADER,
            vk::PipelineStageFlags::TRANSFER,
            vk::DependencyFlags::empty(),
            &[],
            std::slice::from_ref(&before),
            &[],
        )
    };
    let region = vk::BufferCopy {
        src_offset: 0,
        dst_offset: 0,
        size: src.size(),
    };
    // SAFETY: both buffers are live and `size` bytes long.
    unsafe {
        device
            .handle()
            .cmd_copy_buffer(cmd, src.raw(), staging.raw(), &[region])
    };
    let after = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(staging.raw())
        .offset(0)
        .size(vk::WHOLE_SIZE);
    // SAFETY: as above.
    unsafe {
        device.handle().cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            std::slice::from_ref(&after),
            &[],
        )
    };
    commands.finish()?;
    let bytes = staging.mapped().ok_or_else(|| {
        Error::Usage(format!(
            "readback buffer for {:?} is not mapped",
            src.desc().name
        ))
    })?;
    Ok(bytes[..src.size() as usize].to_vec())
}

/// Copies one aspect of `image` to host memory, tightly packed rows, row 0 first (the top row
/// of the framebuffer). Submits and waits. Leaves the image in TRANSFER_SRC_OPTIMAL.
pub fn read_image(
    commands: &mut Commands,
    image: &Image,
    aspect: vk::ImageAspectFlags,
) -> Result<Vec<u8>> {
    same_device(
        commands,
        image.device(),
        &format!("image {:?}", image.desc().name),
    )?;
    let desc = image.desc();
    if !image.aspect().contains(aspect) || aspect.as_raw().count_ones() != 1 {
        return Err(Error::Usage(format!(
            "image {:?} ({:?}) has no single aspect {aspect:?} to read",
            desc.name, desc.format
        )));
    }
    let texel = conv::copy_texel_size(desc.format, aspect).ok_or_else(|| {
        Error::Usage(format!(
            "reading back {:?} of format {:?} is not supported",
            aspect, desc.format
        ))
    })?;
    let size = u64::from(desc.width) * u64::from(desc.height) * u64::from(texel);
    let device = Arc::clone(commands.device());
    let staging = Buffer::new(
        &device,
        BufferDesc::readback(format!("readback of {}", desc.name), size),
    )?;
    let cmd = commands.cmd()?;
    image.transition(cmd, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
    let region = vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: aspect,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D {
            width: desc.width,
            height: desc.height,
            depth: 1,
        },
    };
    // SAFETY: the image is in TRANSFER_SRC_OPTIMAL (barrier above); the buffer holds the
    // whole aspect.
    unsafe {
        device.handle().cmd_copy_image_to_buffer(
            cmd,
            image.raw(),
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            staging.raw(),
            &[region],
        )
    };
    let barrier = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(staging.raw())
        .offset(0)
        .size(size);
    // SAFETY: as above.
    unsafe {
        device.handle().cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            std::slice::from_ref(&barrier),
            &[],
        )
    };
    commands.finish()?;
    let bytes = staging.mapped().ok_or_else(|| {
        Error::Usage(format!("readback buffer for {:?} is not mapped", desc.name))
    })?;
    Ok(bytes[..size as usize].to_vec())
}
