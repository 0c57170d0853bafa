//! Per-draw uniform blocks ([`DrawBlock`], [`LightingBlock`]) streamed into a ring of
//! host-visible uniform buffers, each ring chunk with its own descriptor sets.
//!
//! A draw binds its blocks as dynamic uniform buffers: one descriptor set per block kind per
//! chunk, written once when the chunk first holds a block, and a dynamic offset per draw. So
//! streaming a block costs a copy and a `vkCmdBindDescriptorSets`, never a descriptor write
//! or a pipeline. The ring itself is a [`StreamArena`] of uniform buffers (chunks reused only
//! once the submission that last read them completed).

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use super::stream::StreamArena;
use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::command::Serial;
use crate::gpu::descriptor::{DescriptorPool, DescriptorSetLayout};
use crate::gpu::shader::{DrawBlock, LightingBlock};
use crate::gpu::{Device, Error, Result};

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

/// Where a streamed block landed: the set to bind and its dynamic offset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BlockSlice {
    pub(crate) set: vk::DescriptorSet,
    pub(crate) offset: u32,
}

/// Where dynamic uniform offsets may start on `device`.
fn offset_alignment(device: &Device) -> u64 {
    device
        .info()
        .limits
        .min_uniform_buffer_offset_alignment
        .max(16)
}

/// A pool with one set per block kind over `buffer`, each binding the block's size from the
/// start of the buffer (dynamic offsets move the window): (pool, [draw set, lighting set]).
fn block_sets(
    device: &Arc<Device>,
    [draw_layout, lighting_layout]: [&DescriptorSetLayout; 2],
    buffer: &Buffer,
) -> Result<(DescriptorPool, [vk::DescriptorSet; 2])> {
    let pool = DescriptorPool::for_layouts(device, &[draw_layout, lighting_layout])?;
    let sets = [pool.allocate(draw_layout)?, pool.allocate(lighting_layout)?];
    for (set, kind) in sets.into_iter().zip([BlockKind::Draw, BlockKind::Lighting]) {
        pool.write_buffer_range(
            set,
            0,
            vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
            buffer,
            kind.size(),
        );
    }
    Ok((pool, sets))
}

/// Host-visible streaming memory for uniform blocks.
pub(crate) struct UniformArena {
    device: Arc<Device>,
    ring: StreamArena,
    /// Per ring chunk: the pool owning its sets and the sets (draw, lighting).
    sets: HashMap<vk::Buffer, (DescriptorPool, [vk::DescriptorSet; 2])>,
    /// The last block of each kind, where it went and for which submission: a draw with the
    /// same block in the same submission binds it again instead of streaming a copy.
    last: [Option<(Vec<u8>, BlockSlice, Serial)>; 2],
}

impl UniformArena {
    pub(crate) fn new(device: &Arc<Device>) -> Self {
        Self {
            device: Arc::clone(device),
            ring: StreamArena::with_usage(
                device,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                offset_alignment(device),
                CHUNK_SIZE,
            ),
            sets: HashMap::new(),
            last: [None, None],
        }
    }

    /// Bytes of blocks streamed so far (repeats bound again not counted).
    pub(crate) fn bytes_streamed(&self) -> u64 {
        self.ring.bytes_streamed()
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
        debug_assert_eq!(bytes.len() as u64, kind.size());
        let slot = kind as usize;
        if let Some((last, slice, last_serial)) = &self.last[slot] {
            if *last_serial == serial && last.as_slice() == bytes {
                return Ok(*slice);
            }
        }
        let streamed = self.ring.push(bytes, serial, completed)?;
        if !self.sets.contains_key(&streamed.buffer) {
            let buffer = self
                .ring
                .chunk_buffer(streamed.buffer)
                .ok_or_else(|| Error::Usage("uniform ring chunk not found".into()))?;
            let sets = block_sets(&self.device, layouts, buffer)?;
            self.sets.insert(streamed.buffer, sets);
        }
        let sets = self.sets[&streamed.buffer].1;
        let slice = BlockSlice {
            set: sets[slot],
            // Chunks are 1 MiB: offsets fit u32.
            offset: streamed.offset as u32,
        };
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
}

/// The blocks of draws that neither light, fog, clip nor alpha-test (and of pre-recorded
/// secondaries):
/// one persistent copy, bound at fixed offsets, never streamed.
pub(crate) struct DefaultBlocks {
    _buffer: Buffer,
    _pool: DescriptorPool,
    /// Draw block, lighting block.
    pub(crate) slices: [BlockSlice; 2],
}

impl DefaultBlocks {
    pub(crate) fn new(device: &Arc<Device>, layouts: [&DescriptorSetLayout; 2]) -> Result<Self> {
        let lighting_offset = BlockKind::Draw
            .size()
            .next_multiple_of(offset_alignment(device));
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
            crate::render::AlphaFunc::default().reference,
        );
        let lighting = crate::render::shading::lighting_block(&shading, &[]);
        buffer.write(0, bytemuck::bytes_of(&draw))?;
        buffer.write(lighting_offset, bytemuck::bytes_of(&lighting))?;
        let (pool, [draw_set, lighting_set]) = block_sets(device, layouts, &buffer)?;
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
