//! A ring of host-visible uniform buffers that per-draw blocks ([`DrawBlock`],
//! [`LightingBlock`]) are streamed into, each chunk with its own descriptor sets.
//!
//! A draw binds its blocks as dynamic uniform buffers: one descriptor set per block kind per
//! chunk, written once when the chunk is made, and a dynamic offset per draw. So streaming a
//! block costs a copy and a `vkCmdBindDescriptorSets`, never a descriptor write or a
//! pipeline. Chunks are reused only once the submission that last read them completed, as
//! in [`super::stream::StreamArena`].

use std::sync::Arc;

use ash::vk;

use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::command::Serial;
use crate::gpu::descriptor::{DescriptorPool, DescriptorSetLayout};
use crate::gpu::shader::{DrawBlock, LightingBlock};
use crate::gpu::{Device, Result};

const CHUNK_SIZE: u64 = 1 << 20;

/// The two kinds of streamed block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BlockKind {
    /// [`DrawBlock`], set `DRAW_SET`.
    Draw,
    /// [`LightingBlock`], set `LIGHTING_SET`.
    Lighting,
}

impl BlockKind {
    fn size(self) -> u64 {
        match self {
            Self::Draw => std::mem::size_of::<DrawBlock>() as u64,
            Self::Lighting => std::mem::size_of::<LightingBlock>() as u64,
        }
    }
}

struct Chunk {
    buffer: Buffer,
    /// Owns the sets below.
    _pool: DescriptorPool,
    draw_set: vk::DescriptorSet,
    lighting_set: vk::DescriptorSet,
    cursor: u64,
    last_use: Serial,
}

/// Where a streamed block landed: the set to bind and its dynamic offset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BlockSlice {
    pub(crate) set: vk::DescriptorSet,
    pub(crate) offset: u32,
}

/// Host-visible streaming memory for uniform blocks.
pub(crate) struct UniformArena {
    device: Arc<Device>,
    alignment: u64,
    chunks: Vec<Chunk>,
    open: Option<usize>,
    /// The last block of each kind, where it went and for which submission: a draw with the
    /// same block in the same submission binds it again instead of streaming a copy.
    last: [Option<(Vec<u8>, BlockSlice, Serial)>; 2],
    bytes_streamed: u64,
}

impl UniformArena {
    pub(crate) fn new(device: &Arc<Device>) -> Self {
        let alignment = device
            .info()
            .limits
            .min_uniform_buffer_offset_alignment
            .max(16);
        Self {
            device: Arc::clone(device),
            alignment,
            chunks: Vec::new(),
            open: None,
            last: [None, None],
            bytes_streamed: 0,
        }
    }

    /// Bytes of blocks streamed so far (repeats bound again not counted).
    pub(crate) fn bytes_streamed(&self) -> u64 {
        self.bytes_streamed
    }

    /// Copies `bytes` (a block of `kind`) for submission `serial`; `completed` is the highest
    /// serial known complete. `layouts` are the pipeline cache's set layouts.
    pub(crate) fn push(
        &mut self,
        kind: BlockKind,
        bytes: &[u8],
        serial: Serial,
        completed: Serial,
        layouts: [&DescriptorSetLayout; 2],
    ) -> Result<BlockSlice> {
        let size = kind.size();
        debug_assert_eq!(bytes.len() as u64, size);
        let slot = kind as usize;
        if let Some((last, slice, last_serial)) = &self.last[slot] {
            if *last_serial == serial && last.as_slice() == bytes {
                return Ok(*slice);
            }
        }
        let alignment = self.alignment;
        let fits = |c: &Chunk| c.cursor.next_multiple_of(alignment) + size <= c.buffer.size();
        let index = match self.open {
            Some(i) if fits(&self.chunks[i]) => i,
            _ => match self.chunks.iter().position(|c| c.last_use <= completed) {
                Some(i) => {
                    self.chunks[i].cursor = 0;
                    i
                }
                None => {
                    let chunk = self.new_chunk(layouts)?;
                    self.chunks.push(chunk);
                    self.chunks.len() - 1
                }
            },
        };
        self.open = Some(index);
        let chunk = &mut self.chunks[index];
        let offset = chunk.cursor.next_multiple_of(alignment);
        chunk.buffer.write(offset, bytes)?;
        chunk.cursor = offset + size;
        chunk.last_use = chunk.last_use.max(serial);
        let slice = BlockSlice {
            set: match kind {
                BlockKind::Draw => chunk.draw_set,
                BlockKind::Lighting => chunk.lighting_set,
            },
            // A chunk is 1 MiB: offsets fit u32.
            offset: offset as u32,
        };
        self.bytes_streamed += size;
        // The previous copy's allocation is reused: no heap allocation per draw.
        let mut copy = self.last[slot]
            .take()
            .map(|(v, _, _)| v)
            .unwrap_or_default();
        copy.clear();
        copy.extend_from_slice(bytes);
        self.last[slot] = Some((copy, slice, serial));
        Ok(slice)
    }

    fn new_chunk(
        &self,
        [draw_layout, lighting_layout]: [&DescriptorSetLayout; 2],
    ) -> Result<Chunk> {
        let buffer = Buffer::new(
            &self.device,
            BufferDesc::upload(
                format!("uniform chunk {}", self.chunks.len()),
                CHUNK_SIZE,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            ),
        )?;
        let pool = DescriptorPool::for_layouts(&self.device, &[draw_layout, lighting_layout])?;
        let draw_set = pool.allocate(draw_layout)?;
        let lighting_set = pool.allocate(lighting_layout)?;
        for (set, kind) in [
            (draw_set, BlockKind::Draw),
            (lighting_set, BlockKind::Lighting),
        ] {
            pool.write_buffer_range(
                set,
                0,
                vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                &buffer,
                kind.size(),
            );
        }
        Ok(Chunk {
            buffer,
            _pool: pool,
            draw_set,
            lighting_set,
            cursor: 0,
            last_use: 0,
        })
    }
}

/// The blocks of draws that neither light, fog nor clip (and of pre-recorded secondaries):
/// one persistent copy, bound at fixed offsets, never streamed.
pub(crate) struct DefaultBlocks {
    _buffer: Buffer,
    _pool: DescriptorPool,
    /// Draw block, lighting block.
    pub(crate) slices: [BlockSlice; 2],
}

impl DefaultBlocks {
    pub(crate) fn new(
        device: &Arc<Device>,
        [draw_layout, lighting_layout]: [&DescriptorSetLayout; 2],
    ) -> Result<Self> {
        let alignment = device
            .info()
            .limits
            .min_uniform_buffer_offset_alignment
            .max(16);
        let lighting_offset = BlockKind::Draw.size().next_multiple_of(alignment);
        let mut buffer = Buffer::new(
            device,
            BufferDesc::upload(
                "default blocks",
                lighting_offset + BlockKind::Lighting.size(),
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            ),
        )?;
        let shading = crate::render::shading::Shading::default();
        let draw = crate::render::shading::draw_block(
            &shading,
            glam::Mat4::IDENTITY,
            [crate::gpu::shader::NO_CLIP_PLANE; 6],
        );
        let lighting = crate::render::shading::lighting_block(&shading);
        buffer.write(0, bytemuck::bytes_of(&draw))?;
        buffer.write(lighting_offset, bytemuck::bytes_of(&lighting))?;
        let pool = DescriptorPool::for_layouts(device, &[draw_layout, lighting_layout])?;
        let draw_set = pool.allocate(draw_layout)?;
        let lighting_set = pool.allocate(lighting_layout)?;
        for (set, kind) in [
            (draw_set, BlockKind::Draw),
            (lighting_set, BlockKind::Lighting),
        ] {
            pool.write_buffer_range(
                set,
                0,
                vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                &buffer,
                kind.size(),
            );
        }
        Ok(Self {
            _buffer: buffer,
            _pool: pool,
            slices: [
                BlockSlice {
                    set: draw_set,
                    offset: 0,
                },
                BlockSlice {
                    set: lighting_set,
                    offset: lighting_offset as u32,
                },
            ],
        })
    }
}
