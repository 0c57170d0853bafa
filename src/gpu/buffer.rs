//! Buffers and their memory.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// Where a buffer's memory lives, which decides how data gets into it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MemoryKind {
    /// Device-local; filled through a staging buffer and a copy.
    DeviceLocal,
    /// Host-visible and coherent, preferably device-local too; written through a mapping.
    Upload,
    /// Host-visible, cached where possible; for reading results back.
    Readback,
}

impl MemoryKind {
    fn location(self) -> MemoryLocation {
        match self {
            Self::DeviceLocal => MemoryLocation::GpuOnly,
            Self::Upload => MemoryLocation::CpuToGpu,
            Self::Readback => MemoryLocation::GpuToCpu,
        }
    }
}

/// A buffer's description; also its debug name.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct BufferDesc {
    /// Debug name, shown by validation messages and the allocator's reports.
    pub name: String,
    /// Size in bytes (> 0).
    pub size: u64,
    /// How it is used (vertex, index, uniform, storage, transfer...).
    pub usage: vk::BufferUsageFlags,
    /// Where its memory lives.
    pub memory: MemoryKind,
}

impl BufferDesc {
    /// A device-local buffer that is filled by a transfer.
    pub fn device_local(name: impl Into<String>, size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self {
            name: name.into(),
            size,
            usage: usage | vk::BufferUsageFlags::TRANSFER_DST,
            memory: MemoryKind::DeviceLocal,
        }
    }

    /// A host-visible buffer the CPU writes through a mapping.
    pub fn upload(name: impl Into<String>, size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self {
            name: name.into(),
            size,
            usage,
            memory: MemoryKind::Upload,
        }
    }

    /// A staging buffer: host-visible source of a transfer.
    pub fn staging(name: impl Into<String>, size: u64) -> Self {
        Self::upload(name, size, vk::BufferUsageFlags::TRANSFER_SRC)
    }

    /// A host-visible destination of a transfer, read by the CPU.
    pub fn readback(name: impl Into<String>, size: u64) -> Self {
        Self {
            name: name.into(),
            size,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            memory: MemoryKind::Readback,
        }
    }
}

/// A `VkBuffer` with its memory. Destroyed in `Drop`; callers that submitted work using it keep
/// it alive until that work completes (see `Commands::keep_alive`).
pub struct Buffer {
    device: Arc<Device>,
    raw: vk::Buffer,
    allocation: Option<Allocation>,
    desc: BufferDesc,
}

impl Buffer {
    /// Creates the buffer and binds memory to it.
    pub fn new(device: &Arc<Device>, desc: BufferDesc) -> Result<Self> {
        if desc.size == 0 {
            return Err(Error::OutOfRange {
                what: format!("size of buffer {:?}", desc.name),
                value: "0".into(),
                expected: "at least 1 byte".into(),
            });
        }
        let info = vk::BufferCreateInfo::default()
            .size(desc.size)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let vkd = device.handle();
        // SAFETY: valid device and create info.
        let raw = unsafe { vkd.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        // SAFETY: `raw` was just created from this device.
        let requirements = unsafe { vkd.get_buffer_memory_requirements(raw) };
        let allocation =
            match device.allocate(&desc.name, requirements, desc.memory.location(), true) {
                Ok(allocation) => allocation,
                Err(error) => {
                    // SAFETY: the buffer has no memory and was never used.
                    unsafe { vkd.destroy_buffer(raw, None) };
                    return Err(error);
                }
            };
        // SAFETY: the allocation satisfies `requirements`; the memory outlives the buffer
        // (freed after destroy_buffer in Drop).
        let bound =
            unsafe { vkd.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        if let Err(result) = bound {
            // SAFETY: unbound and unused.
            unsafe { vkd.destroy_buffer(raw, None) };
            device.free(allocation);
            return Err(Error::Vulkan {
                call: "vkBindBufferMemory",
                result,
            });
        }
        device.set_name(raw, &desc.name);
        Ok(Self {
            device: Arc::clone(device),
            raw,
            allocation: Some(allocation),
            desc,
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::Buffer {
        self.raw
    }

    /// The device it belongs to.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// Its description.
    pub fn desc(&self) -> &BufferDesc {
        &self.desc
    }

    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.desc.size
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.allocation.as_ref()?.mapped_slice()
    }

    /// Writes through the mapping while other owners may hold the buffer (an `Arc` kept alive
    /// by submissions).
    ///
    /// # Safety
    /// No submitted or recorded GPU work may read `offset..offset + bytes.len()` until the
    /// write is done, and no `&[u8]` from [`Buffer::mapped`] may be alive during the call.
    pub unsafe fn write_shared(&self, offset: u64, bytes: &[u8]) -> Result<()> {
        let size = self.desc.size;
        let end = offset
            .checked_add(bytes.len() as u64)
            .filter(|&end| end <= size);
        if end.is_none() {
            return Err(Error::OutOfRange {
                what: format!("write to buffer {:?}", self.desc.name),
                value: format!("{} bytes at offset {offset}", bytes.len()),
                expected: format!("a range inside its {size} bytes"),
            });
        }
        let ptr = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_ptr())
            .ok_or_else(|| {
                Error::Usage(format!("buffer {:?} is not host-visible", self.desc.name))
            })?;
        // SAFETY: the range is inside the mapped allocation (checked above); the caller
        // guarantees no concurrent reader on the GPU or the host.
        unsafe {
            std::ptr::copy_nonoverlapping(
                bytes.as_ptr(),
                (ptr.as_ptr() as *mut u8).add(offset as usize),
                bytes.len(),
            )
        };
        Ok(())
    }

    /// The mapped bytes of a host-visible buffer, writable.
    pub fn mapped_mut(&mut self) -> Option<&mut [u8]> {
        self.allocation.as_mut()?.mapped_slice_mut()
    }

    /// Copies `bytes` to `offset` through the mapping (the mapped path). The caller makes sure
    /// the GPU is not reading the range (a frame in flight); host-coherent memory needs no
    /// flush, and queue submission makes the write visible.
    pub fn write(&mut self, offset: u64, bytes: &[u8]) -> Result<()> {
        let size = self.desc.size;
        let end = offset
            .checked_add(bytes.len() as u64)
            .filter(|&end| end <= size);
        let Some(end) = end else {
            return Err(Error::OutOfRange {
                what: format!("write to buffer {:?}", self.desc.name),
                value: format!("{} bytes at offset {offset}", bytes.len()),
                expected: format!("a range inside its {size} bytes"),
            });
        };
        // Borrow the mapping and the name separately: no allocation on the hot path.
        let Some(mapped) = self.allocation.as_mut().and_then(|a| a.mapped_slice_mut()) else {
            return Err(Error::Usage(format!(
                "buffer {:?} is not host-visible",
                self.desc.name
            )));
        };
        mapped[offset as usize..end as usize].copy_from_slice(bytes);
        Ok(())
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: whoever submitted work with this buffer kept it alive until that work
        // completed, so the GPU no longer uses it.
        unsafe { self.device.handle().destroy_buffer(self.raw, None) };
        if let Some(allocation) = self.allocation.take() {
            self.device.free(allocation);
        }
    }
}
