//! A ring of host-visible buffers that per-frame vertex and index data is streamed into.
//!
//! Data is appended to the open chunk; a chunk is reused only once the submission that last
//! read it has completed (tracked by serial), so the CPU never writes memory the GPU may still
//! read. The owner (`Renderer`) waits for all submissions before dropping the arena.

use std::sync::Arc;

use ash::vk;

use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::command::Serial;
use crate::gpu::{Device, Result};

const CHUNK_SIZE: u64 = 4 << 20;
const ALIGNMENT: u64 = 16;
const VERTEX_USAGE: vk::BufferUsageFlags = vk::BufferUsageFlags::from_raw(
    vk::BufferUsageFlags::VERTEX_BUFFER.as_raw()
        | vk::BufferUsageFlags::INDEX_BUFFER.as_raw()
        | vk::BufferUsageFlags::INDIRECT_BUFFER.as_raw(),
);

struct Chunk {
    buffer: Buffer,
    cursor: u64,
    /// Last submission serial that reads this chunk.
    last_use: Serial,
}

/// Where streamed bytes landed.
#[derive(Clone, Copy, Debug)]
pub struct StreamSlice {
    /// The buffer.
    pub buffer: vk::Buffer,
    /// Byte offset of the data in it.
    pub offset: u64,
}

/// Host-visible streaming memory for vertex and index data.
pub struct StreamArena {
    device: Arc<Device>,
    /// What the chunks are made for, how data in them is aligned, how large they are made.
    usage: vk::BufferUsageFlags,
    alignment: u64,
    chunk_size: u64,
    chunks: Vec<Chunk>,
    open: Option<usize>,
    bytes_streamed: u64,
}

impl StreamArena {
    /// An empty arena for vertex, index and indirect data.
    pub fn new(device: &Arc<Device>) -> Self {
        Self::with_usage(device, VERTEX_USAGE, ALIGNMENT, CHUNK_SIZE)
    }

    /// An empty arena of `chunk_size`-byte chunks for `usage`, every push at a multiple of
    /// `alignment` (at least 16).
    pub fn with_usage(
        device: &Arc<Device>,
        usage: vk::BufferUsageFlags,
        alignment: u64,
        chunk_size: u64,
    ) -> Self {
        Self {
            device: Arc::clone(device),
            usage,
            alignment: alignment.max(ALIGNMENT),
            chunk_size,
            chunks: Vec::new(),
            open: None,
            bytes_streamed: 0,
        }
    }

    /// Total bytes written so far.
    pub fn bytes_streamed(&self) -> u64 {
        self.bytes_streamed
    }

    /// Bytes of memory held.
    pub fn capacity(&self) -> u64 {
        self.chunks.iter().map(|c| c.buffer.size()).sum()
    }

    /// The chunk whose raw handle a [`StreamSlice`] names (chunks live as long as the arena).
    pub(crate) fn chunk_buffer(&self, raw: vk::Buffer) -> Option<&Buffer> {
        self.chunks
            .iter()
            .map(|c| &c.buffer)
            .find(|b| b.raw() == raw)
    }

    /// Copies `bytes` into the arena for use by submission `serial` (the open one) and
    /// returns where they are. `completed` is the highest serial known complete.
    pub fn push(&mut self, bytes: &[u8], serial: Serial, completed: Serial) -> Result<StreamSlice> {
        let size = bytes.len() as u64;
        let alignment = self.alignment;
        let fits = |c: &Chunk| c.cursor.next_multiple_of(alignment) + size <= c.buffer.size();
        let index = match self.open {
            Some(i) if fits(&self.chunks[i]) => i,
            _ => {
                // Recycle a chunk the GPU is done with, or make one.
                let reusable = self
                    .chunks
                    .iter()
                    .position(|c| c.last_use <= completed && c.buffer.size() >= size);
                match reusable {
                    Some(i) => {
                        self.chunks[i].cursor = 0;
                        i
                    }
                    None => {
                        let capacity = self.chunk_size.max(size.next_multiple_of(alignment));
                        let buffer = Buffer::new(
                            &self.device,
                            BufferDesc::upload(
                                format!("stream chunk {}", self.chunks.len()),
                                capacity,
                                self.usage,
                            ),
                        )?;
                        self.chunks.push(Chunk {
                            buffer,
                            cursor: 0,
                            last_use: 0,
                        });
                        self.chunks.len() - 1
                    }
                }
            }
        };
        self.open = Some(index);
        let chunk = &mut self.chunks[index];
        let offset = chunk.cursor.next_multiple_of(alignment);
        chunk.buffer.write(offset, bytes)?;
        chunk.cursor = offset + size;
        chunk.last_use = chunk.last_use.max(serial);
        self.bytes_streamed += size;
        Ok(StreamSlice {
            buffer: chunk.buffer.raw(),
            offset,
        })
    }
}
