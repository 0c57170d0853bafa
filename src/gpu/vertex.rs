//! Vertex formats the shaders read.

use std::mem::{offset_of, size_of};

use ash::vk;
use bytemuck::{Pod, Zeroable};

/// Texture units a vertex carries coordinates for (GL_MAX_TEXTURE_UNITS of the vertex
/// format; the texturing issue binds them).
pub const MAX_TEXTURE_UNITS: usize = 2;

/// The one vertex format every draw path streams and buffer objects hold: GL's per-vertex
/// attributes, interleaved.
///
/// Each field is what GL attaches to a glVertex call: the current colour, normal, fog
/// coordinate and texture coordinates. Paths whose source lacks an attribute (a draw
/// without a normal array) write GL's current value into every vertex, so the shaders read
/// one layout. `flags`: bit 0 says the edge from this vertex to the next of its triangle is a
/// polygon boundary edge, bit 1 that this triangle draws the vertex in point mode (both read
/// by the polygon-mode path, `shaders/polygon_modes.*`, and written by its assembly); bits
/// 2–3 are the vertex's material slot ([`MATERIAL_SLOT_SHIFT`], read by lit programs: 0 unless
/// glMaterial changed the material between glBegin and glEnd).
///
/// Shader locations: 0 position, 1 colour, 2 flags, 3 normal, 4 fog coordinate, 5 and 6 the
/// texture coordinates of units 0 and 1.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Object-space position (glVertex3f).
    pub position: [f32; 3],
    /// RGBA colour in [0, 1] (glColor4f).
    pub color: [f32; 4],
    /// Polygon flags (see above).
    pub flags: u32,
    /// Object-space normal (glNormal3f); GL's initial normal is (0, 0, 1).
    pub normal: [f32; 3],
    /// Fog coordinate (glFogCoordf), read when fog takes its distance from it.
    pub fog_coord: f32,
    /// Texture coordinates (s, t, r, q) per unit (glMultiTexCoord4f); GL's initial value is
    /// (0, 0, 0, 1).
    pub tex_coords: [[f32; 4]; MAX_TEXTURE_UNITS],
}

/// Flag: the edge starting at this vertex is a boundary edge.
pub const FLAG_EDGE: u32 = 1;
/// Flag: draw this vertex in point mode.
pub const FLAG_POINT: u32 = 2;

/// First bit of the material slot (0..[`crate::gpu::shader::MATERIAL_SLOTS`]) in the flags.
pub const MATERIAL_SLOT_SHIFT: u32 = 2;
/// The material slot's bits in the flags.
pub const MATERIAL_SLOT_MASK: u32 = 0b11 << MATERIAL_SLOT_SHIFT;
const _: () = assert!(
    (MATERIAL_SLOT_MASK >> MATERIAL_SLOT_SHIFT) as usize + 1 == crate::gpu::shader::MATERIAL_SLOTS
);

/// GL's initial current normal.
pub const INITIAL_NORMAL: [f32; 3] = [0.0, 0.0, 1.0];
/// GL's initial current texture coordinate.
pub const INITIAL_TEX_COORD: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

impl Default for Vertex {
    /// GL's initial current attributes (opaque white, normal +z) at the origin.
    fn default() -> Self {
        Self::new([0.0; 3], [1.0; 4])
    }
}

impl Vertex {
    /// A vertex with GL's initial normal, fog coordinate and texture coordinates and no
    /// polygon flags.
    pub fn new(position: [f32; 3], color: [f32; 4]) -> Self {
        Self {
            position,
            color,
            flags: 0,
            normal: INITIAL_NORMAL,
            fog_coord: 0.0,
            tex_coords: [INITIAL_TEX_COORD; MAX_TEXTURE_UNITS],
        }
    }

    /// The vertex with `normal`.
    pub fn with_normal(self, normal: [f32; 3]) -> Self {
        Self { normal, ..self }
    }

    /// The vertex with fog coordinate `fog_coord`.
    pub fn with_fog_coord(self, fog_coord: f32) -> Self {
        Self { fog_coord, ..self }
    }

    /// Binding description for binding 0.
    pub fn binding() -> vk::VertexInputBindingDescription {
        vk::VertexInputBindingDescription {
            binding: 0,
            stride: size_of::<Self>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }
    }

    /// Attribute descriptions of what a vertex stage reads: position and colour always; the
    /// normal and fog coordinate (`inputs.shading`), the polygon flags (`inputs.flags`) and
    /// the texture coordinates of the first `inputs.tex_units` units when asked. Declaring
    /// only what the shader consumes keeps the validation layer quiet and the fetch small.
    pub fn attributes(inputs: VertexInputs) -> Vec<vk::VertexInputAttributeDescription> {
        let attribute = |location, format, offset: usize| vk::VertexInputAttributeDescription {
            location,
            binding: 0,
            format,
            offset: offset as u32,
        };
        let vec4 = vk::Format::R32G32B32A32_SFLOAT;
        let mut attributes = vec![
            attribute(0, vk::Format::R32G32B32_SFLOAT, offset_of!(Self, position)),
            attribute(1, vec4, offset_of!(Self, color)),
        ];
        if inputs.shading {
            attributes.push(attribute(
                3,
                vk::Format::R32G32B32_SFLOAT,
                offset_of!(Self, normal),
            ));
            attributes.push(attribute(
                4,
                vk::Format::R32_SFLOAT,
                offset_of!(Self, fog_coord),
            ));
        }
        for unit in 0..inputs.tex_units.min(MAX_TEXTURE_UNITS) {
            let offset = offset_of!(Self, tex_coords) + unit * size_of::<[f32; 4]>();
            attributes.push(attribute(5 + unit as u32, vec4, offset));
        }
        if inputs.flags {
            attributes.push(attribute(2, vk::Format::R32_UINT, offset_of!(Self, flags)));
        }
        attributes
    }
}

/// Which of [`Vertex`]'s attributes a program's vertex stage reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct VertexInputs {
    /// The normal and the fog coordinate (lighting and fog).
    pub shading: bool,
    /// The flags (the polygon-mode path; lit programs, for the material slot).
    pub flags: bool,
    /// Texture units whose coordinates are read.
    pub tex_units: usize,
}

const _: () = assert!(size_of::<Vertex>() == 80);

/// Per-vertex stipple data of the line-stipple shader path (`Program::ColorStipple`), vertex
/// binding 1, location 12. Both vertices of a segment carry the same values.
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

    /// The one attribute, location 12.
    pub fn attribute() -> vk::VertexInputAttributeDescription {
        vk::VertexInputAttributeDescription {
            location: 12,
            binding: 1,
            format: vk::Format::R32G32B32A32_SFLOAT,
            offset: 0,
        }
    }
}

const _: () = assert!(size_of::<StippleVertex>() == 16);
