//! GL's smooth split of quads and quad strips as one static index buffer, so that draws from
//! buffers that already hold the vertices (buffer objects, display lists, their pre-recorded
//! and parallel-recorded secondaries) draw them without streaming generated indices.
//!
//! `geometry::primitive::to_native` turns `count` smooth-shaded vertices of GL_QUADS or
//! GL_QUAD_STRIP into a triangle list whose indices, relative to the draw's first vertex,
//! depend only on the quad number: the list of n quads is the first 6n indices of the list
//! of any more quads. The renderer keeps that longest list for each of the two primitives,
//! [`MAX_QUADS`] quads; a draw binds it and selects its prefix, with its first vertex as
//! vkCmdDrawIndexed's vertexOffset. Longer draws take the generated indices as before.
//! Flat shading splits differently and keeps generated indices.

use std::sync::Arc;

use ash::vk;

use crate::geometry::primitive::{to_native, Primitive};
use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::{Device, Result};

/// Quads per pattern: 16 384 GL_QUADS quads reach vertex 65 535, the most a 16-bit index
/// addresses.
pub(crate) const MAX_QUADS: usize = 16_384;

/// The part of the pattern buffer one draw reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PatternRange {
    /// vkCmdDrawIndexed's firstIndex.
    pub(crate) first_index: u32,
    /// vkCmdDrawIndexed's indexCount.
    pub(crate) index_count: u32,
}

/// The index buffer: GL_QUADS' pattern, then GL_QUAD_STRIP's, 16-bit.
pub(crate) struct QuadPatterns {
    buffer: Buffer,
}

/// Vertices that make `quads` quads of `primitive`.
fn vertices_of(primitive: Primitive, quads: usize) -> usize {
    match primitive {
        Primitive::QuadStrip => 2 * quads + 2,
        _ => 4 * quads,
    }
}

/// Complete quads in `count` vertices of `primitive`, for the two primitives with a pattern.
fn quads_in(primitive: Primitive, count: usize) -> Option<usize> {
    match primitive {
        Primitive::Quads => Some(count / 4),
        Primitive::QuadStrip => Some(count.saturating_sub(2) / 2),
        _ => None,
    }
}

const PRIMITIVES: [Primitive; 2] = [Primitive::Quads, Primitive::QuadStrip];
const INDICES_PER_QUAD: usize = 6;

impl QuadPatterns {
    /// The index type of [`QuadPatterns::buffer`].
    pub(crate) const INDEX_TYPE: vk::IndexType = vk::IndexType::UINT16;

    pub(crate) fn new(device: &Arc<Device>) -> Result<Self> {
        let mut indices: Vec<u16> =
            Vec::with_capacity(PRIMITIVES.len() * MAX_QUADS * INDICES_PER_QUAD);
        for primitive in PRIMITIVES {
            let native = to_native(primitive, vertices_of(primitive, MAX_QUADS), false);
            // Every index is below 4 × MAX_QUADS = 65 536.
            indices.extend(native.indices.iter().map(|&i| i as u16));
        }
        let bytes: &[u8] = bytemuck::cast_slice(&indices);
        // Host-visible and written once here, before any submission reads it (queue
        // submission makes host writes visible), so no transfer is needed inside a pass.
        let mut buffer = Buffer::new(
            device,
            BufferDesc::upload(
                "GL quad split patterns",
                bytes.len() as u64,
                vk::BufferUsageFlags::INDEX_BUFFER,
            ),
        )?;
        buffer.write(0, bytes)?;
        Ok(Self { buffer })
    }

    /// The buffer to bind with [`QuadPatterns::INDEX_TYPE`]. It lives as long as the renderer,
    /// which outlives every submission.
    pub(crate) fn buffer(&self) -> vk::Buffer {
        self.buffer.raw()
    }

    /// Where the pattern holds `to_native(primitive, count, flat)`'s indices (relative to the
    /// draw's first vertex), if it does: smooth GL_QUADS and GL_QUAD_STRIP of 1 to
    /// [`MAX_QUADS`] quads.
    pub(crate) fn range(primitive: Primitive, count: usize, flat: bool) -> Option<PatternRange> {
        if flat {
            return None;
        }
        let slot = PRIMITIVES.iter().position(|&p| p == primitive)?;
        let quads = quads_in(primitive, count)?;
        if quads == 0 || quads > MAX_QUADS {
            return None;
        }
        Some(PatternRange {
            first_index: (slot * MAX_QUADS * INDICES_PER_QUAD) as u32,
            index_count: (quads * INDICES_PER_QUAD) as u32,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern's contents, built as `new` builds them.
    fn pattern() -> Vec<u32> {
        PRIMITIVES
            .iter()
            .flat_map(|&p| to_native(p, vertices_of(p, MAX_QUADS), false).indices)
            .collect()
    }

    #[test]
    fn every_range_holds_exactly_the_draws_conversion() {
        let pattern = pattern();
        assert_eq!(
            pattern.len(),
            PRIMITIVES.len() * MAX_QUADS * INDICES_PER_QUAD
        );
        assert!(pattern.iter().all(|&i| i <= u32::from(u16::MAX)));
        let counts = (0..40).chain([4 * MAX_QUADS - 1, 4 * MAX_QUADS, 2 * MAX_QUADS + 3]);
        for primitive in Primitive::ALL {
            for count in counts.clone() {
                let native = to_native(primitive, count, false);
                match QuadPatterns::range(primitive, count, false) {
                    Some(range) => {
                        let start = range.first_index as usize;
                        let end = start + range.index_count as usize;
                        assert_eq!(
                            pattern[start..end],
                            native.indices[..],
                            "{} {count}",
                            primitive.gl_name()
                        );
                    }
                    None => assert!(
                        !PRIMITIVES.contains(&primitive)
                            || native.indices.is_empty()
                            || count > vertices_of(primitive, MAX_QUADS) + 1,
                        "{} {count} has no range",
                        primitive.gl_name()
                    ),
                }
                assert_eq!(QuadPatterns::range(primitive, count, true), None);
            }
        }
        let too_long = vertices_of(Primitive::Quads, MAX_QUADS + 1);
        assert_eq!(QuadPatterns::range(Primitive::Quads, too_long, false), None);
    }
}
