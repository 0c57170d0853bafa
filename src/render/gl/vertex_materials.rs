//! glMaterial between glBegin and glEnd: GL lights each following vertex with the new
//! material. Each vertex carries a material *slot* in its flags
//! ([`crate::gpu::vertex::MATERIAL_SLOT_SHIFT`]) and a draw's lighting block holds
//! [`MATERIAL_SLOTS`] materials, so the vertex stage lights every vertex with its own
//! material, also inside one primitive, as GL does.
//!
//! The calls split a batch into *versions* of the material: version 0 is the material at
//! glBegin, version v the material after the calls made before the v-th vertex index at which
//! calls were made. One draw holds [`MATERIAL_SLOTS`] consecutive versions, so a batch is
//! drawn in as many pieces as its versions need, each of whole *units* that a split leaves
//! exactly as GL draws them: a primitive of the independent ones (points, lines, triangles,
//! quads), a quad of a quad strip, a pair of triangles of a triangle strip (pieces start at an
//! even triangle, so every triangle keeps its winding and provoking vertex). A unit has at most
//! 4 vertices, so any number of calls works there. Line strips and loops (whose stipple runs
//! on across the batch), fans and polygons (whose triangles all share the first vertex) are one
//! draw: they take at most [`MATERIAL_SLOTS`] − 1 changes, and a further call is an error.
//!
//! The phong shade model (Ashlar's per-fragment lighting, not GL's) lights each fragment with
//! one material, so there a change is accepted only between whole primitives.

use std::borrow::Cow;
use std::ops::Range;

use crate::geometry::Primitive;
use crate::gpu::shader::MATERIAL_SLOTS;
use crate::gpu::vertex::{Vertex, MATERIAL_SLOT_MASK, MATERIAL_SLOT_SHIFT};
use crate::render::shading::{Material, Shading, ShadingOp};

/// Vertices per primitive of the primitives that share none (`None` for strips, loops, fans
/// and polygons).
fn independent_size(primitive: Primitive) -> Option<usize> {
    match primitive {
        Primitive::Points => Some(1),
        Primitive::Lines => Some(2),
        Primitive::Triangles => Some(3),
        Primitive::Quads => Some(4),
        _ => None,
    }
}

/// The units a batch can be split between: (vertices per unit, vertices from one unit's
/// start to the next's). `None`: the batch is one draw.
fn split_units(primitive: Primitive) -> Option<(usize, usize)> {
    match primitive {
        Primitive::TriangleStrip | Primitive::QuadStrip => Some((4, 2)),
        _ => independent_size(primitive).map(|size| (size, size)),
    }
}

/// Whether a material change before vertex `at` of a `primitive` batch falls between whole
/// primitives (no primitive has vertices of both materials).
pub(super) fn splits_between_primitives(primitive: Primitive, at: usize) -> bool {
    match independent_size(primitive) {
        Some(size) => at.is_multiple_of(size),
        None => at == 0,
    }
}

/// The glMaterial calls of one batch, grouped into the versions they make.
#[derive(Clone, Debug, Default)]
pub(super) struct BatchMaterials {
    /// The calls in call order.
    calls: Vec<ShadingOp>,
    /// Per version from 1: the vertex index it starts at (ascending) and its first call.
    versions: Vec<(usize, usize)>,
}

/// One draw of a batch: its vertices and the version its material slot 0 holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct MaterialPiece {
    pub vertices: Range<usize>,
    pub first_version: usize,
    /// Versions its slots hold (1..=[`MATERIAL_SLOTS`]).
    pub versions: usize,
}

impl BatchMaterials {
    /// Records a call made after `at` vertices of a `primitive` batch, or says why one draw
    /// cannot light the batch so.
    pub(super) fn push(
        &mut self,
        primitive: Primitive,
        at: usize,
        op: ShadingOp,
    ) -> Result<(), String> {
        let new_version = self.versions.last().is_none_or(|&(last, _)| last != at);
        if new_version && split_units(primitive).is_none() {
            let changes = self.versions.len() + 1;
            if changes >= MATERIAL_SLOTS {
                return Err(format!(
                    "material inside begin({}) … end after vertex {at}: a line strip, line \
                     loop, triangle fan or polygon is drawn at once and takes at most {} \
                     material changes after its first vertex (Ashlar's material slots per \
                     draw, MATERIAL_SLOTS = {MATERIAL_SLOTS}); this is change {changes}: end \
                     the batch and begin another, or vary the material per vertex with \
                     color_material",
                    primitive.gl_name(),
                    MATERIAL_SLOTS - 1,
                ));
            }
        }
        if new_version {
            self.versions.push((at, self.calls.len()));
        }
        self.calls.push(op);
        Ok(())
    }

    /// The version of vertex `vertex`: the versions started at or before it.
    fn version_of(&self, vertex: usize) -> usize {
        self.versions.partition_point(|&(at, _)| at <= vertex)
    }

    /// Whether some primitive has vertices lit with different materials.
    pub(super) fn mixes_within_primitives(&self, primitive: Primitive, len: usize) -> bool {
        self.versions
            .iter()
            .any(|&(at, _)| at < len && !splits_between_primitives(primitive, at))
    }

    /// The draws of a batch of `len` vertices (calls after the last vertex start no version
    /// any vertex uses). Pieces of strips share the vertices between them.
    pub(super) fn pieces(&self, primitive: Primitive, len: usize) -> Vec<MaterialPiece> {
        let version = |vertex: usize| self.version_of(vertex);
        let used = self.versions.partition_point(|&(at, _)| at < len);
        let Some((size, step)) = split_units(primitive).filter(|_| used > 0) else {
            return vec![MaterialPiece {
                vertices: 0..len,
                first_version: 0,
                versions: used + 1,
            }];
        };
        let mut pieces: Vec<MaterialPiece> = Vec::new();
        let mut start = 0;
        while start < len {
            // Whole units (an incomplete last one, which draws nothing or its strip's last
            // triangle, rides along).
            let end = (start + size).min(len);
            let (low, high) = (version(start), version(end - 1));
            match pieces.last_mut() {
                Some(piece) if high - piece.first_version < MATERIAL_SLOTS => {
                    piece.vertices.end = end;
                    piece.versions = high - piece.first_version + 1;
                }
                _ => pieces.push(MaterialPiece {
                    vertices: start..end,
                    first_version: low,
                    versions: high - low + 1,
                }),
            }
            if end == len {
                break;
            }
            start += step;
        }
        pieces
    }

    /// The vertices of `piece`, each with its material slot (its version less the piece's
    /// first) in its flags (borrowed as they are where the batch has one material).
    pub(super) fn stamped<'v>(
        &self,
        vertices: &'v [Vertex],
        piece: &MaterialPiece,
    ) -> Cow<'v, [Vertex]> {
        let range = piece.vertices.clone();
        if self.calls.is_empty() {
            return Cow::Borrowed(&vertices[range]);
        }
        range
            .clone()
            .zip(&vertices[range])
            .map(|(i, &v)| {
                let slot = (self.version_of(i) - piece.first_version) as u32;
                Vertex {
                    flags: (v.flags & !MATERIAL_SLOT_MASK) | (slot << MATERIAL_SLOT_SHIFT),
                    ..v
                }
            })
            .collect()
    }

    /// The calls that make version `version` from the one before (version ≥ 1), and, for
    /// `version` one past the last, the calls after the last vertex.
    pub(super) fn calls_of(&self, version: usize) -> &[ShadingOp] {
        let Some(&(_, first)) = version.checked_sub(1).and_then(|v| self.versions.get(v)) else {
            return &[];
        };
        let end = self
            .versions
            .get(version)
            .map_or(self.calls.len(), |&(_, f)| f);
        &self.calls[first..end]
    }

    /// The calls of versions `first + 1 .. first + count`: what makes slots 1… of a piece
    /// whose slot 0 holds version `first`.
    pub(super) fn slot_calls(
        &self,
        first: usize,
        count: usize,
    ) -> impl Iterator<Item = &[ShadingOp]> + '_ {
        (first + 1..first + count).map(|v| self.calls_of(v))
    }

    /// The number of versions after version 0 (including one made only by calls after the
    /// last vertex).
    pub(super) fn version_count(&self) -> usize {
        self.versions.len()
    }

    /// The vertex index of the first version, if any (the calls before it act at once).
    #[cfg(test)]
    pub(super) fn first_change(&self) -> Option<usize> {
        self.versions.first().map(|&(at, _)| at)
    }
}

/// The materials of slots 1.. of a piece: `base` (the state holding the piece's first
/// version) with each following version's calls applied in turn.
pub(super) fn slot_materials<'a>(
    base: &Shading,
    versions: impl IntoIterator<Item = &'a [ShadingOp]>,
) -> Vec<[Material; 2]> {
    let mut scratch = *base;
    versions
        .into_iter()
        .map(|calls| {
            for &op in calls {
                // Material calls do not read the modelview.
                scratch.apply(op, glam::Mat4::IDENTITY);
            }
            scratch.materials
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::shading::{Faces, MaterialParam};

    fn op(shininess: f32) -> ShadingOp {
        ShadingOp::Material(Faces::Front, MaterialParam::Shininess(shininess))
    }

    #[test]
    fn independent_primitives_split_into_pieces_of_whole_primitives() {
        let mut m = BatchMaterials::default();
        // A change before each triangle's second vertex: every triangle has two versions.
        for t in 0..5 {
            m.push(Primitive::Triangles, 3 * t + 1, op(t as f32))
                .expect("independent primitives take any number");
        }
        let pieces = m.pieces(Primitive::Triangles, 15);
        // Versions: triangle t spans t..=t+1; a piece holds 4 consecutive versions.
        assert_eq!(
            pieces,
            vec![
                MaterialPiece {
                    vertices: 0..9,
                    first_version: 0,
                    versions: 4
                },
                MaterialPiece {
                    vertices: 9..15,
                    first_version: 3,
                    versions: 3
                },
            ]
        );
        let vertices = vec![Vertex::default(); 15];
        let slots: Vec<u32> = pieces
            .iter()
            .flat_map(|p| m.stamped(&vertices, p).to_vec())
            .map(|v| v.flags >> MATERIAL_SLOT_SHIFT)
            .collect();
        assert_eq!(slots, [0, 1, 1, 1, 2, 2, 2, 3, 3, 0, 1, 1, 1, 2, 2]);
        assert!(m.mixes_within_primitives(Primitive::Triangles, 15));
    }

    #[test]
    fn fans_loops_and_polygons_take_the_slots_of_one_draw() {
        let mut m = BatchMaterials::default();
        for (k, at) in [2, 2, 3, 5].into_iter().enumerate() {
            m.push(Primitive::TriangleFan, at, op(k as f32))
                .expect("three versions after the first");
        }
        // Two calls at vertex 2 make one version.
        assert_eq!(m.version_count(), 3);
        assert_eq!(m.calls_of(1).len(), 2);
        assert_eq!(m.calls_of(3).len(), 1);
        let error = m
            .push(Primitive::TriangleFan, 6, op(9.0))
            .expect_err("a fourth change");
        assert!(error.contains("GL_TRIANGLE_FAN") && error.contains("at most 3"));
        // A further call at the same vertex is no new version.
        m.push(Primitive::TriangleFan, 5, op(9.0))
            .expect("same vertex");
        let pieces = m.pieces(Primitive::TriangleFan, 7);
        assert_eq!(pieces.len(), 1);
        assert_eq!(pieces[0].versions, 4);
        assert!(m.mixes_within_primitives(Primitive::TriangleFan, 7));
    }

    #[test]
    fn strips_split_into_pieces_that_share_their_boundary_vertices() {
        for primitive in [Primitive::TriangleStrip, Primitive::QuadStrip] {
            let mut m = BatchMaterials::default();
            // A new material at every vertex after the first: 10 vertices, 10 versions.
            for at in 1..10 {
                m.push(primitive, at, op(at as f32))
                    .expect("strips take any number");
            }
            let pieces = m.pieces(primitive, 10);
            let ranges: Vec<_> = pieces.iter().map(|p| p.vertices.clone()).collect();
            // Units of 4 vertices 2 apart: each piece holds one (4 versions); the next starts
            // 2 vertices on, at an even triangle (a whole quad).
            assert_eq!(ranges, [0..4, 2..6, 4..8, 6..10], "{primitive:?}");
            let vertices = vec![Vertex::default(); 10];
            let second = m.stamped(&vertices, &pieces[1]);
            let slots: Vec<u32> = second
                .iter()
                .map(|v| v.flags >> MATERIAL_SLOT_SHIFT)
                .collect();
            assert_eq!(slots, [0, 1, 2, 3]);
            assert_eq!(pieces[1].first_version, 2);
        }
        // An odd-length strip's last triangle rides along with the last pair.
        let mut m = BatchMaterials::default();
        m.push(Primitive::TriangleStrip, 4, op(1.0))
            .expect("change");
        m.push(Primitive::TriangleStrip, 6, op(2.0))
            .expect("change");
        let ranges: Vec<_> = m
            .pieces(Primitive::TriangleStrip, 7)
            .iter()
            .map(|p| p.vertices.clone())
            .collect();
        assert_eq!(ranges, vec![0..7]);
    }

    #[test]
    fn changes_between_whole_primitives_mix_nothing() {
        let mut m = BatchMaterials::default();
        m.push(Primitive::Quads, 4, op(1.0)).expect("between quads");
        m.push(Primitive::Quads, 8, op(2.0))
            .expect("after the last vertex");
        assert!(!m.mixes_within_primitives(Primitive::Quads, 8));
        // The call after the last vertex starts no version a vertex uses.
        let pieces = m.pieces(Primitive::Quads, 8);
        assert_eq!(pieces.len(), 1);
        assert_eq!(pieces[0].versions, 2);
    }
}
