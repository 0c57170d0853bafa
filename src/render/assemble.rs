//! From one GL draw (vertices, optional element indices, primitive, path) to what is streamed
//! and drawn: topology, the vertices, an index list and its type. Pure CPU, unit-tested.

use std::borrow::Cow;

use ash::vk;

use super::pass::IndexSize;
use super::raster::GeometryPath;
use crate::geometry::primitive::{self, Primitive};
use crate::gpu::state::Topology;
use crate::gpu::vertex::{Vertex, FLAG_EDGE, FLAG_POINT, MATERIAL_SLOT_MASK};
use crate::gpu::{Error, Result};

/// Element indices of a draw (GL: glDrawElements' type and indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Elements<'a> {
    /// GL_UNSIGNED_BYTE.
    U8(&'a [u8]),
    /// GL_UNSIGNED_SHORT.
    U16(&'a [u16]),
    /// GL_UNSIGNED_INT.
    U32(&'a [u32]),
}

impl Elements<'_> {
    /// Number of indices.
    pub fn len(&self) -> usize {
        match self {
            Self::U8(e) => e.len(),
            Self::U16(e) => e.len(),
            Self::U32(e) => e.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index number `i`.
    pub fn get(&self, i: usize) -> u32 {
        match self {
            Self::U8(e) => u32::from(e[i]),
            Self::U16(e) => u32::from(e[i]),
            Self::U32(e) => e[i],
        }
    }

    fn iter(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

/// Indices owned in their type: what is streamed and drawn, read from an index buffer's
/// bytes, or rebased.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum IndexData {
    /// VK_INDEX_TYPE_UINT8_EXT.
    U8(Vec<u8>),
    /// VK_INDEX_TYPE_UINT16.
    U16(Vec<u16>),
    /// VK_INDEX_TYPE_UINT32.
    U32(Vec<u32>),
}

impl IndexData {
    /// A borrowed view.
    pub(crate) fn as_elements(&self) -> Elements<'_> {
        match self {
            Self::U8(v) => Elements::U8(v),
            Self::U16(v) => Elements::U16(v),
            Self::U32(v) => Elements::U32(v),
        }
    }

    /// Index number `i`.
    pub(crate) fn get(&self, i: usize) -> u32 {
        self.as_elements().get(i)
    }

    /// The largest index.
    pub(crate) fn iter_max(&self) -> Option<u32> {
        let e = self.as_elements();
        (0..e.len()).map(|i| e.get(i)).max()
    }
    /// Indices `first..first + count` of an index buffer's bytes (little-endian), in their type.
    pub(crate) fn from_bytes(bytes: &[u8], size: IndexSize, first: u32, count: u32) -> Self {
        let start = first as usize * size.bytes();
        let end = start + count as usize * size.bytes();
        let bytes = &bytes[start.min(bytes.len())..end.min(bytes.len())];
        match size {
            IndexSize::U8 => Self::U8(bytes.to_vec()),
            IndexSize::U16 => Self::U16(
                bytes
                    .chunks_exact(2)
                    .map(|c| u16::from_le_bytes([c[0], c[1]]))
                    .collect(),
            ),
            IndexSize::U32 => Self::U32(
                bytes
                    .chunks_exact(4)
                    .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect(),
            ),
        }
    }

    /// `elements` minus `lo`, in their own type; an element below `lo` is an error.
    pub(crate) fn rebased(elements: Elements<'_>, lo: u32) -> Result<Self> {
        let sub = |i: usize, e: u32| {
            e.checked_sub(lo).ok_or_else(|| Error::OutOfRange {
                what: format!("element {i}"),
                value: e.to_string(),
                expected: format!("an index in the range starting at {lo}"),
            })
        };
        Ok(match elements {
            Elements::U8(e) => Self::U8(
                e.iter()
                    .enumerate()
                    .map(|(i, &x)| sub(i, u32::from(x)).map(|v| v as u8))
                    .collect::<Result<_>>()?,
            ),
            Elements::U16(e) => Self::U16(
                e.iter()
                    .enumerate()
                    .map(|(i, &x)| sub(i, u32::from(x)).map(|v| v as u16))
                    .collect::<Result<_>>()?,
            ),
            Elements::U32(e) => Self::U32(
                e.iter()
                    .enumerate()
                    .map(|(i, &x)| sub(i, x))
                    .collect::<Result<_>>()?,
            ),
        })
    }

    /// The Vulkan index type.
    pub fn index_type(&self) -> vk::IndexType {
        match self {
            Self::U8(_) => vk::IndexType::UINT8_EXT,
            Self::U16(_) => vk::IndexType::UINT16,
            Self::U32(_) => vk::IndexType::UINT32,
        }
    }

    /// Number of indices.
    pub fn count(&self) -> usize {
        match self {
            Self::U8(v) => v.len(),
            Self::U16(v) => v.len(),
            Self::U32(v) => v.len(),
        }
    }

    /// The bytes to stream.
    pub fn bytes(&self) -> &[u8] {
        match self {
            Self::U8(v) => v,
            Self::U16(v) => bytemuck::cast_slice(v),
            Self::U32(v) => bytemuck::cast_slice(v),
        }
    }

    /// The indices widened to u32.
    pub fn to_u32_vec(&self) -> Vec<u32> {
        match self {
            Self::U8(v) => v.iter().map(|&i| u32::from(i)).collect(),
            Self::U16(v) => v.iter().map(|&i| u32::from(i)).collect(),
            Self::U32(v) => v.clone(),
        }
    }
}

/// What one draw streams and records.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembled<'a> {
    /// Native topology.
    pub topology: Topology,
    /// Vertices to stream (the caller's, a range of them, or expanded copies).
    pub vertices: Cow<'a, [Vertex]>,
    /// Added to every index (vkCmdDrawIndexed's vertexOffset): minus the first streamed
    /// vertex's index, so element values stay as given.
    pub vertex_offset: i32,
    /// Indices, when the draw is indexed.
    pub indices: Option<IndexData>,
}

/// Device properties assembly depends on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AssemblyCaps {
    /// Native triangle fans.
    pub triangle_fans: bool,
    /// VK_EXT_index_type_uint8.
    pub index_type_uint8: bool,
}

/// The request.
#[derive(Clone, Copy, Debug)]
pub struct AssemblyInput<'a, 'e> {
    /// GL primitive.
    pub primitive: Primitive,
    /// The vertex array.
    pub vertices: &'a [Vertex],
    /// Element indices into `vertices`, if indexed.
    pub elements: Option<Elements<'e>>,
    /// glDrawRangeElements' [start, end], if given: every element must lie in it, and only
    /// those vertices are streamed.
    pub range: Option<(u32, u32)>,
    /// glEdgeFlag per vertex.
    pub edge_flags: Option<&'e [bool]>,
    /// GL_FLAT.
    pub flat: bool,
    /// GL_LIGHTING (expanded flat lines are drawn from their provoking vertex then).
    pub lit: bool,
    /// The path chosen by `raster::plan`.
    pub path: GeometryPath,
}

/// Assembles a draw; `Ok(None)` when it has no complete primitive.
pub fn assemble<'a>(
    input: &AssemblyInput<'a, '_>,
    caps: AssemblyCaps,
) -> Result<Option<Assembled<'a>>> {
    let vertices = input.vertices;
    let count = input.elements.map_or(vertices.len(), |e| e.len());
    // Validate indices (GL leaves out-of-range ones undefined; here they are errors).
    let mut bounds = None;
    if let Some(elements) = input.elements {
        let (mut lo, mut hi) = (u32::MAX, 0u32);
        for (i, e) in elements.iter().enumerate() {
            if e as usize >= vertices.len() {
                return Err(Error::OutOfRange {
                    what: format!("element {i}"),
                    value: e.to_string(),
                    expected: format!("an index below the vertex count {}", vertices.len()),
                });
            }
            if let Some((start, end)) = input.range {
                if e < start || e > end {
                    return Err(Error::OutOfRange {
                        what: format!("element {i}"),
                        value: e.to_string(),
                        expected: format!(
                            "an index in the draw_range_elements range {start}..={end}"
                        ),
                    });
                }
            }
            lo = lo.min(e);
            hi = hi.max(e);
        }
        if !elements.is_empty() {
            bounds = Some(input.range.unwrap_or((lo, hi)));
        }
    }
    if let Some(flags) = input.edge_flags {
        if flags.len() != vertices.len() {
            return Err(Error::Usage(format!(
                "{} edge flags for {} vertices",
                flags.len(),
                vertices.len()
            )));
        }
    }
    let element = |i: usize| input.elements.map_or(i as u32, |e| e.get(i));

    let assembled = match input.path {
        GeometryPath::Native => native(input, caps, count, bounds),
        GeometryPath::PolygonModes | GeometryPath::FlatExpanded
            if input.primitive.is_polygonal() =>
        {
            let flags_by_position: Option<Vec<bool>> = input
                .edge_flags
                .map(|flags| (0..count).map(|i| flags[element(i) as usize]).collect());
            let tris = primitive::to_triangles(
                input.primitive,
                count,
                flags_by_position.as_deref(),
                input.flat,
            );
            let mut out = Vec::with_capacity(tris.len() * 3);
            // Flat expansion draws each triangle from its provoking vertex (a rotation keeps
            // the winding): Vulkan's default provoking vertex is the first, so flat
            // interpolation hands on what the shader computed there, as GL lights the
            // provoking vertex itself. The colour is copied too, for the unlit case's sake.
            let order: [usize; 3] = if input.path == GeometryPath::FlatExpanded {
                [2, 0, 1]
            } else {
                [0, 1, 2]
            };
            for t in &tris {
                let provoking = vertices[element(t.vertices[2] as usize) as usize].color;
                for k in order {
                    let mut v = vertices[element(t.vertices[k] as usize) as usize];
                    if input.path == GeometryPath::FlatExpanded {
                        v.color = provoking;
                    }
                    // The material slot stays; the polygon flags are this triangle's.
                    v.flags = (v.flags & MATERIAL_SLOT_MASK)
                        | if t.edges[k] { FLAG_EDGE } else { 0 }
                        | if t.points[k] { FLAG_POINT } else { 0 };
                    out.push(v);
                }
            }
            Some(expanded(Topology::TriangleList, out))
        }
        GeometryPath::StippledLines => Some(expanded(
            Topology::LineList,
            expanded_segments(input, count, &element),
        )),
        GeometryPath::PolygonModes | GeometryPath::FlatExpanded => {
            if input.primitive == Primitive::Points {
                let out: Vec<Vertex> = (0..count).map(|i| vertices[element(i) as usize]).collect();
                Some(expanded(Topology::PointList, out))
            } else {
                Some(expanded(
                    Topology::LineList,
                    expanded_segments(input, count, &element),
                ))
            }
        }
    };
    let Some(mut assembled) = assembled else {
        return Ok(None);
    };
    if assembled.vertices.is_empty() {
        return Ok(None);
    }
    if assembled.topology == Topology::TriangleFan && !caps.triangle_fans {
        // Portability devices may lack fans: the same triangles in a list, provoking vertex
        // kept.
        let fan = match &assembled.indices {
            Some(indices) => indices.to_u32_vec(),
            None => (0..assembled.vertices.len() as u32).collect(),
        };
        assembled.topology = Topology::TriangleList;
        assembled.indices = Some(IndexData::U32(primitive::fan_to_list(&fan, input.flat)));
    }
    Ok(Some(assembled))
}

/// The line primitives of a draw as independent segments (the line-stipple and flat-expansion
/// paths). Flat, every vertex takes the provoking (second) vertex's colour; unlit segments
/// keep their direction (GL's line rule is not symmetric: reversed, a different end fragment
/// may be drawn); lit ones are drawn from their provoking vertex, whose colour the flat
/// programs take from Vulkan's first vertex (`reversed_lit_segments`; the stipple origin is
/// computed in GL's order, so the pattern does not move).
fn expanded_segments(
    input: &AssemblyInput<'_, '_>,
    count: usize,
    element: &impl Fn(usize) -> u32,
) -> Vec<Vertex> {
    let vertex = |i: u32| input.vertices[element(i as usize) as usize];
    let segments = primitive::to_segments(input.primitive, count);
    let mut out = Vec::with_capacity(segments.len() * 2);
    for s in &segments {
        let provoking = vertex(s[1]);
        let order = if reversed_lit_segments(input) {
            [s[1], s[0]]
        } else {
            [s[0], s[1]]
        };
        for i in order {
            let v = vertex(i);
            out.push(if input.flat {
                Vertex {
                    color: provoking.color,
                    ..v
                }
            } else {
                v
            });
        }
    }
    out
}

/// Whether the expanded segments of a draw run from GL's provoking vertex (their second)
/// to the first: flat lit lines on the expansion and line-stipple paths, whose flat programs
/// take Vulkan's first vertex.
pub(crate) fn reversed_lit_segments(input: &AssemblyInput<'_, '_>) -> bool {
    input.flat
        && input.lit
        && matches!(
            input.path,
            GeometryPath::FlatExpanded | GeometryPath::StippledLines
        )
        && input.primitive.is_line()
}

/// Whether indices are 0, 1, 2, … (drawable without an index buffer).
pub(crate) fn is_identity(indices: &[u32]) -> bool {
    indices.iter().enumerate().all(|(i, &v)| v as usize == i)
}

fn expanded(topology: Topology, vertices: Vec<Vertex>) -> Assembled<'static> {
    Assembled {
        topology,
        vertices: Cow::Owned(vertices),
        vertex_offset: 0,
        indices: None,
    }
}

fn native<'a>(
    input: &AssemblyInput<'a, '_>,
    caps: AssemblyCaps,
    count: usize,
    bounds: Option<(u32, u32)>,
) -> Option<Assembled<'a>> {
    let vertices = input.vertices;
    let direct = input.primitive.draws_all_natively(count);
    match (input.elements, bounds) {
        (None, _) => {
            if direct {
                let topology = input.primitive.native_topology()?;
                return Some(Assembled {
                    topology,
                    vertices: Cow::Borrowed(vertices),
                    vertex_offset: 0,
                    indices: None,
                });
            }
            let native = primitive::to_native(input.primitive, count, input.flat);
            if native.indices.is_empty() {
                return None;
            }
            if is_identity(&native.indices) {
                // A smooth polygon is a fan of the same vertices: no index buffer.
                let used = &vertices[..native.indices.len()];
                return Some(Assembled {
                    topology: native.topology,
                    vertices: Cow::Borrowed(used),
                    vertex_offset: 0,
                    indices: None,
                });
            }
            Some(Assembled {
                topology: native.topology,
                vertices: Cow::Borrowed(vertices),
                vertex_offset: 0,
                indices: Some(IndexData::U32(native.indices)),
            })
        }
        (Some(_), None) => None,
        (Some(elements), Some((lo, hi))) => {
            // Only the referenced range is streamed (what glDrawRangeElements tells a driver);
            // vertexOffset = -lo keeps the element values as they are.
            let streamed = &vertices[lo as usize..=hi as usize];
            let vertex_offset = -(lo as i32);
            if direct {
                let topology = input.primitive.native_topology()?;
                let indices = match elements {
                    Elements::U8(e) if caps.index_type_uint8 => IndexData::U8(e.to_vec()),
                    // Devices without VK_EXT_index_type_uint8 read 8-bit indices as 16-bit.
                    Elements::U8(e) => IndexData::U16(e.iter().map(|&i| u16::from(i)).collect()),
                    Elements::U16(e) => IndexData::U16(e.to_vec()),
                    Elements::U32(e) => IndexData::U32(e.to_vec()),
                };
                return Some(Assembled {
                    topology,
                    vertices: Cow::Borrowed(streamed),
                    vertex_offset,
                    indices: Some(indices),
                });
            }
            let native = primitive::to_native(input.primitive, count, input.flat);
            if native.indices.is_empty() {
                return None;
            }
            let indices = native
                .indices
                .iter()
                .map(|&i| elements.get(i as usize))
                .collect();
            Some(Assembled {
                topology: native.topology,
                vertices: Cow::Borrowed(streamed),
                vertex_offset,
                indices: Some(IndexData::U32(indices)),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verts(n: usize) -> Vec<Vertex> {
        (0..n)
            .map(|i| Vertex::new([i as f32, 0.0, 0.0], [1.0; 4]))
            .collect()
    }

    fn input<'a, 'e>(
        primitive: Primitive,
        vertices: &'a [Vertex],
        elements: Option<Elements<'e>>,
    ) -> AssemblyInput<'a, 'e> {
        AssemblyInput {
            primitive,
            vertices,
            elements,
            range: None,
            edge_flags: None,
            flat: false,
            lit: false,
            path: GeometryPath::Native,
        }
    }

    const CAPS: AssemblyCaps = AssemblyCaps {
        triangle_fans: true,
        index_type_uint8: true,
    };

    #[test]
    fn indexed_native_draws_stream_only_the_referenced_range() {
        let v = verts(10);
        let e = [4u16, 6, 5, 6, 7, 5];
        let a = assemble(
            &input(Primitive::Triangles, &v, Some(Elements::U16(&e))),
            CAPS,
        )
        .expect("ok")
        .expect("drawn");
        assert_eq!(a.vertices.len(), 4);
        assert_eq!(a.vertex_offset, -4);
        assert_eq!(a.indices, Some(IndexData::U16(e.to_vec())));
    }

    #[test]
    fn u8_indices_become_u16_without_the_extension() {
        let v = verts(4);
        let e = [0u8, 1, 2, 3, 2, 1];
        let caps = AssemblyCaps {
            index_type_uint8: false,
            ..CAPS
        };
        let a = assemble(
            &input(Primitive::Triangles, &v, Some(Elements::U8(&e))),
            caps,
        )
        .expect("ok")
        .expect("drawn");
        assert_eq!(a.indices, Some(IndexData::U16(vec![0, 1, 2, 3, 2, 1])));
        let a = assemble(
            &input(Primitive::Triangles, &v, Some(Elements::U8(&e))),
            CAPS,
        )
        .expect("ok")
        .expect("drawn");
        assert_eq!(
            a.indices.map(|i| i.index_type()),
            Some(vk::IndexType::UINT8_EXT)
        );
    }

    #[test]
    fn converted_primitives_compose_conversion_and_elements() {
        let v = verts(8);
        let e = [7u32, 6, 5, 4];
        let a = assemble(&input(Primitive::Quads, &v, Some(Elements::U32(&e))), CAPS)
            .expect("ok")
            .expect("drawn");
        // Smooth quad (a, b, c, d) → GL's (a, b, c), (a, c, d), through the elements.
        assert_eq!(a.indices, Some(IndexData::U32(vec![7, 6, 5, 7, 5, 4])));
        assert_eq!(a.vertex_offset, -4);
        // Flat: (a, b, d), (b, c, d), the provoking vertex d last in both.
        let flat = AssemblyInput {
            flat: true,
            ..input(Primitive::Quads, &v, Some(Elements::U32(&e)))
        };
        let a = assemble(&flat, CAPS).expect("ok").expect("drawn");
        assert_eq!(a.indices, Some(IndexData::U32(vec![7, 6, 4, 6, 5, 4])));
    }

    #[test]
    fn out_of_range_elements_are_errors() {
        let v = verts(3);
        let err = assemble(
            &input(Primitive::Triangles, &v, Some(Elements::U16(&[0, 1, 3]))),
            CAPS,
        )
        .expect_err("3 >= 3");
        assert!(err.to_string().contains("element 2 = 3"), "{err}");
        let mut i = input(Primitive::Triangles, &v, Some(Elements::U16(&[0, 1, 2])));
        i.range = Some((0, 1));
        assert!(assemble(&i, CAPS).is_err());
    }

    #[test]
    fn fans_become_lists_without_triangle_fans() {
        let v = verts(5);
        let caps = AssemblyCaps {
            triangle_fans: false,
            ..CAPS
        };
        let a = assemble(&input(Primitive::TriangleFan, &v, None), caps)
            .expect("ok")
            .expect("drawn");
        assert_eq!(a.topology, Topology::TriangleList);
        assert_eq!(
            a.indices,
            Some(IndexData::U32(vec![1, 2, 0, 2, 3, 0, 3, 4, 0]))
        );
    }
}
