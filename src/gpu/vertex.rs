//! Vertex formats the shaders read.

use std::mem::{offset_of, size_of};

use ash::vk;
use bytemuck::{Pod, Zeroable};

/// A vertex of the vertex-colour programs: position, RGBA colour, polygon flags.
///
/// `flags` is only read by the polygon-mode path (`shaders/polygon_modes.*`): bit 0 says the
/// edge from this vertex to the next of its triangle is a polygon boundary edge, bit 1 that
/// this triangle draws the vertex in point mode.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ColorVertex {
    /// Object-space position.
    pub position: [f32; 3],
    /// RGBA colour in [0, 1].
    pub color: [f32; 4],
    /// Polygon flags (see above).
    pub flags: u32,
}

/// Flag: the edge starting at this vertex is a boundary edge.
pub const FLAG_EDGE: u32 = 1;
/// Flag: draw this vertex in point mode.
pub const FLAG_POINT: u32 = 2;

impl ColorVertex {
    /// A vertex with no polygon flags.
    pub fn new(position: [f32; 3], color: [f32; 4]) -> Self {
        Self {
            position,
            color,
            flags: 0,
        }
    }

    /// Binding description for binding 0.
    pub fn binding() -> vk::VertexInputBindingDescription {
        vk::VertexInputBindingDescription {
            binding: 0,
            stride: size_of::<Self>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }
    }

    /// Attribute descriptions: position, colour and, with `with_flags`, the flags.
    pub fn attributes(with_flags: bool) -> Vec<vk::VertexInputAttributeDescription> {
        let mut attributes = vec![
            vk::VertexInputAttributeDescription {
                location: 0,
                binding: 0,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: offset_of!(Self, position) as u32,
            },
            vk::VertexInputAttributeDescription {
                location: 1,
                binding: 0,
                format: vk::Format::R32G32B32A32_SFLOAT,
                offset: offset_of!(Self, color) as u32,
            },
        ];
        if with_flags {
            attributes.push(vk::VertexInputAttributeDescription {
                location: 2,
                binding: 0,
                format: vk::Format::R32_UINT,
                offset: offset_of!(Self, flags) as u32,
            });
        }
        attributes
    }
}

const _: () = assert!(size_of::<ColorVertex>() == 32);

/// Per-vertex stipple data of the line-stipple shader path (`Program::ColorStipple`), vertex
/// binding 1, location 3. Both vertices of a segment carry the same values.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct StippleVertex {
    /// Window-space (Vulkan framebuffer) x and y of the segment's first drawn point.
    pub origin: [f32; 2],
    /// Stipple counter at that point: the fragments of the strip before this segment.
    pub counter: f32,
    /// 0: x-major segment (the counter follows x); 1: y-major.
    pub y_major: f32,
}

impl StippleVertex {
    /// Binding description for binding 1.
    pub fn binding() -> vk::VertexInputBindingDescription {
        vk::VertexInputBindingDescription {
            binding: 1,
            stride: size_of::<Self>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }
    }

    /// The one attribute, location 3.
    pub fn attribute() -> vk::VertexInputAttributeDescription {
        vk::VertexInputAttributeDescription {
            location: 3,
            binding: 1,
            format: vk::Format::R32G32B32A32_SFLOAT,
            offset: 0,
        }
    }
}

const _: () = assert!(size_of::<StippleVertex>() == 16);
