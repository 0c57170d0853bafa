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

/// A synchronization scope: pipeline stages and the accesses made in them.
pub(crate) type Scope = (vk::PipelineStageFlags, vk::AccessFlags);

/// Records a barrier on `size` bytes of `buffer` at `offset`: every `src` access before every
/// `dst` access. Outside a render pass only.
pub(crate) fn buffer_barrier(
    commands: &mut Commands,
    buffer: vk::Buffer,
    offset: u64,
    size: u64,
    src: Scope,
    dst: Scope,
) -> Result<()> {
    let cmd = commands.cmd()?;
    let barrier = vk::BufferMemoryBarrier::default()
        .src_access_mask(src.1)
        .dst_access_mask(dst.1)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .offset(offset)
        .size(size);
    // SAFETY: `cmd` records outside a render pass (callers never transfer inside one); the
    // barrier names a live buffer of this device; every stage named is supported (geometry
    // only with the feature, see buffer_use_scope).
    unsafe {
        commands.device().handle().cmd_pipeline_barrier(
            cmd,
            src.0,
            dst.0,
            vk::DependencyFlags::empty(),
            &[],
            std::slice::from_ref(&barrier),
            &[],
        )
    };
    Ok(())
}

/// The tail of every readback: make the staging buffer's transfer write visible to the host,
/// submit, wait, and copy `len` bytes out.
pub(crate) fn finish_readback(
    commands: &mut Commands,
    staging: &Buffer,
    len: u64,
) -> Result<Vec<u8>> {
    buffer_barrier(
        commands,
        staging.raw(),
        0,
        vk::WHOLE_SIZE,
        (
            vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_WRITE,
        ),
        (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ),
    )?;
    commands.finish()?;
    let bytes = staging.mapped().ok_or_else(|| {
        Error::Usage(format!(
            "readback buffer {:?} is not mapped",
            staging.desc().name
        ))
    })?;
    Ok(bytes[..len as usize].to_vec())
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
    let size = data.len() as u64;
    let uses = buffer_use_scope(device.features().geometry_shader);
    let transfer_write = (
        vk::PipelineStageFlags::TRANSFER,
        vk::AccessFlags::TRANSFER_WRITE,
    );
    buffer_barrier(commands, dst.raw(), offset, size, uses, transfer_write)?;
    let cmd = commands.cmd()?;
    let region = vk::BufferCopy {
        src_offset: 0,
        dst_offset: offset,
        size,
    };
    // SAFETY: both buffers are live, the region is in range, `cmd` records outside a pass.
    unsafe {
        device
            .handle()
            .cmd_copy_buffer(cmd, staging.raw(), dst.raw(), &[region])
    };
    buffer_barrier(commands, dst.raw(), offset, size, transfer_write, uses)?;
    commands.keep_alive(staging)?;
    commands.keep_alive(Arc::clone(dst))
}

/// Copies all of `src` into host memory through a readback buffer. Submits and waits. The
/// barrier before the copy orders every earlier use of the buffer before it.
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
    let uses = buffer_use_scope(device.features().geometry_shader);
    let transfer_read = (
        vk::PipelineStageFlags::TRANSFER,
        vk::AccessFlags::TRANSFER_READ,
    );
    buffer_barrier(commands, src.raw(), 0, vk::WHOLE_SIZE, uses, transfer_read)?;
    let cmd = commands.cmd()?;
    let region = vk::BufferCopy {
        src_offset: 0,
        dst_offset: 0,
        size: src.size(),
    };
    // SAFETY: both buffers are live and `size` bytes long; `cmd` records outside a pass.
    unsafe {
        device
            .handle()
            .cmd_copy_buffer(cmd, src.raw(), staging.raw(), &[region])
    };
    finish_readback(commands, &staging, src.size())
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
    finish_readback(commands, &staging, size)
}
