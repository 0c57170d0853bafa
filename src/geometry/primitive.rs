//! GL primitives (fig. 2.8) and their conversion to Vulkan's topologies (SPEC P3).
//!
//! Vulkan lacks line loops, quads, quad strips and polygons. [`to_native`] turns every GL
//! primitive into the cheapest native topology plus an index list; [`to_triangles`] and
//! [`to_segments`] split primitives into independent triangles or segments, with which edges
//! and vertices belong to the GL polygon's boundary, for the paths that need that (polygon
//! modes, edge flags, flat shading without `VK_EXT_provoking_vertex`).
//!
//! A quadrilateral or polygon has two triangulations, and with per-vertex colours (or any
//! attribute that is not planar over it) they interpolate differently. GL leaves the choice to
//! the implementation; Ashlar takes Mesa's (OSMesa on llvmpipe, `tests/render/quad_split.rs`):
//!
//! - smooth shading: every GL polygon is a fan from its first vertex. GL_QUADS quad
//!   (v0, v1, v2, v3) is (v0, v1, v2) + (v0, v2, v3); GL_QUAD_STRIP quad q, whose boundary is
//!   (2q, 2q+1, 2q+3, 2q+2), is (2q, 2q+1, 2q+3) + (2q, 2q+3, 2q+2); GL_POLYGON is the fan
//!   (0, i, i+1).
//! - flat shading: the vertex GL takes the flat colour from (the provoking vertex: the last
//!   vertex of each primitive, the first of a GL_POLYGON) is the *last* vertex of every
//!   emitted Vulkan primitive, so a pipeline in last-vertex provoking mode shades exactly as
//!   GL does. That moves GL_QUADS' diagonal to v1–v3, (v0, v1, v3) + (v1, v2, v3), which is
//!   Mesa's flat split too (it shows in the depth of a non-planar quad); quad strips and
//!   polygons keep the smooth split, rotated.
//!
//! Winding is always preserved. Incomplete trailing primitives are ignored, as in GL.

use serde::{Deserialize, Serialize};

use crate::gpu::state::Topology;

/// The ten GL primitive types (GL: glBegin's mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Primitive {
    /// GL_POINTS.
    Points,
    /// GL_LINES.
    Lines,
    /// GL_LINE_STRIP.
    LineStrip,
    /// GL_LINE_LOOP: a strip closed back to the first vertex.
    LineLoop,
    /// GL_TRIANGLES.
    Triangles,
    /// GL_TRIANGLE_STRIP.
    TriangleStrip,
    /// GL_TRIANGLE_FAN.
    TriangleFan,
    /// GL_QUADS: independent quadrilaterals.
    Quads,
    /// GL_QUAD_STRIP.
    QuadStrip,
    /// GL_POLYGON: one convex polygon.
    Polygon,
}

impl Primitive {
    /// All ten, in fig. 2.8's order.
    pub const ALL: [Self; 10] = [
        Self::Points,
        Self::Lines,
        Self::LineStrip,
        Self::LineLoop,
        Self::Triangles,
        Self::TriangleStrip,
        Self::TriangleFan,
        Self::Quads,
        Self::QuadStrip,
        Self::Polygon,
    ];

    /// GL_LINES, GL_LINE_STRIP or GL_LINE_LOOP.
    pub fn is_line(self) -> bool {
        matches!(self, Self::Lines | Self::LineStrip | Self::LineLoop)
    }

    /// Whether it makes polygons (culling, polygon mode and stippling apply).
    pub fn is_polygonal(self) -> bool {
        !matches!(
            self,
            Self::Points | Self::Lines | Self::LineStrip | Self::LineLoop
        )
    }

    /// Whether GL treats its polygons as more than one triangle, so triangulation adds
    /// interior edges that GL does not have.
    pub fn has_hidden_diagonals(self) -> bool {
        matches!(self, Self::Quads | Self::QuadStrip | Self::Polygon)
    }

    /// Whether GL honours glEdgeFlag for it (independent triangles, quads and polygons; strips
    /// and fans ignore edge flags), as [`to_triangles`] does.
    pub fn honours_edge_flags(self) -> bool {
        matches!(self, Self::Triangles | Self::Quads | Self::Polygon)
    }

    /// Whether `count` vertices of it are drawn as they are by its native topology: a native
    /// primitive whose last primitive is complete.
    pub fn draws_all_natively(self, count: usize) -> bool {
        match self {
            Self::Points => count >= 1,
            Self::Lines => count >= 2 && count.is_multiple_of(2),
            Self::LineStrip => count >= 2,
            Self::Triangles => count >= 3 && count.is_multiple_of(3),
            Self::TriangleStrip | Self::TriangleFan => count >= 3,
            Self::LineLoop | Self::Quads | Self::QuadStrip | Self::Polygon => false,
        }
    }

    /// The native topology it maps to without conversion, if any.
    pub fn native_topology(self) -> Option<Topology> {
        Some(match self {
            Self::Points => Topology::PointList,
            Self::Lines => Topology::LineList,
            Self::LineStrip => Topology::LineStrip,
            Self::Triangles => Topology::TriangleList,
            Self::TriangleStrip => Topology::TriangleStrip,
            Self::TriangleFan => Topology::TriangleFan,
            Self::LineLoop | Self::Quads | Self::QuadStrip | Self::Polygon => return None,
        })
    }

    /// GL's enum name, for messages and docs.
    pub fn gl_name(self) -> &'static str {
        match self {
            Self::Points => "GL_POINTS",
            Self::Lines => "GL_LINES",
            Self::LineStrip => "GL_LINE_STRIP",
            Self::LineLoop => "GL_LINE_LOOP",
            Self::Triangles => "GL_TRIANGLES",
            Self::TriangleStrip => "GL_TRIANGLE_STRIP",
            Self::TriangleFan => "GL_TRIANGLE_FAN",
            Self::Quads => "GL_QUADS",
            Self::QuadStrip => "GL_QUAD_STRIP",
            Self::Polygon => "GL_POLYGON",
        }
    }
}

/// A native topology and the indices (into the GL vertex array) to draw with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IndexedPrimitives {
    /// The native topology.
    pub topology: Topology,
    /// Indices into the caller's vertices; empty when no complete primitive was given.
    pub indices: Vec<u32>,
}

/// Number of quads in a quad strip of `count` vertices.
fn quad_strip_quads(count: usize) -> usize {
    if count < 4 {
        0
    } else {
        (count - 2) / 2
    }
}

fn range(n: usize) -> Vec<u32> {
    (0..n as u32).collect()
}

/// Converts `count` vertices of `primitive` to a native topology, split as the module says.
/// With `flat` false the provoking vertex does not matter: strips, fans and polygons (a fan
/// from vertex 0) stay native, quads and quad strips become triangle lists with GL's smooth
/// split. With `flat` true quads, quad strips and polygons become triangle lists ordered so the
/// last vertex of each triangle is GL's provoking vertex.
pub fn to_native(primitive: Primitive, count: usize, flat: bool) -> IndexedPrimitives {
    use Primitive as P;
    let (topology, indices) = match primitive {
        P::Points => (Topology::PointList, range(count)),
        P::Lines => (Topology::LineList, range(count / 2 * 2)),
        P::LineStrip => (
            Topology::LineStrip,
            if count < 2 { vec![] } else { range(count) },
        ),
        P::LineLoop => {
            let mut indices = if count < 2 { vec![] } else { range(count) };
            if count >= 2 {
                indices.push(0);
            }
            (Topology::LineStrip, indices)
        }
        P::Triangles => (Topology::TriangleList, range(count / 3 * 3)),
        P::TriangleStrip => (
            Topology::TriangleStrip,
            if count < 3 { vec![] } else { range(count) },
        ),
        P::TriangleFan => (
            Topology::TriangleFan,
            if count < 3 { vec![] } else { range(count) },
        ),
        P::Polygon if !flat => (
            Topology::TriangleFan,
            if count < 3 { vec![] } else { range(count) },
        ),
        // A quad strip's own vertex order would be a triangle strip of the same winding, but
        // split along 2q+1–2q+2 instead of GL's 2q–2q+3.
        P::Quads | P::QuadStrip | P::Polygon => {
            let indices = to_triangles(primitive, count, None, flat)
                .into_iter()
                .flat_map(|t| t.vertices)
                .collect();
            (Topology::TriangleList, indices)
        }
    };
    IndexedPrimitives { topology, indices }
}

/// One triangle of a GL polygon, with what belongs to the polygon's boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PolygonTriangle {
    /// Vertex indices, winding preserved; GL's provoking vertex last when split for flat
    /// shading.
    pub vertices: [u32; 3],
    /// `edges[k]`: the edge from `vertices[k]` to `vertices[(k + 1) % 3]` is a boundary edge
    /// of the GL polygon whose edge flag is set (drawn in GL_LINE mode).
    pub edges: [bool; 3],
    /// `points[k]`: this triangle draws `vertices[k]` in GL_POINT mode (each polygon vertex
    /// with its edge flag set is drawn by exactly one triangle of its polygon).
    pub points: [bool; 3],
}

/// Splits a polygonal primitive into triangles with boundary information, GL's smooth split
/// or (`flat`) its flat one with the provoking vertex last, as the module says. `edge_flags`
/// (GL: glEdgeFlag, one per vertex: the edge starting at that vertex is a boundary edge)
/// applies to GL_TRIANGLES, GL_QUADS and GL_POLYGON, as in GL; strips and fans ignore it.
/// Returns nothing for points and lines.
pub fn to_triangles(
    primitive: Primitive,
    count: usize,
    edge_flags: Option<&[bool]>,
    flat: bool,
) -> Vec<PolygonTriangle> {
    use Primitive as P;
    let flag =
        |v: u32| edge_flags.is_none_or(|flags| flags.get(v as usize).copied().unwrap_or(true));
    let mut out = Vec::new();
    match primitive {
        P::Points | P::Lines | P::LineStrip | P::LineLoop => {}
        P::Triangles => {
            for t in 0..count / 3 {
                let v = [3 * t as u32, 3 * t as u32 + 1, 3 * t as u32 + 2];
                let f = v.map(flag);
                out.push(PolygonTriangle {
                    vertices: v,
                    edges: f,
                    points: f,
                });
            }
        }
        P::TriangleStrip => {
            for i in 0..count.saturating_sub(2) as u32 {
                let v = if i % 2 == 0 {
                    [i, i + 1, i + 2]
                } else {
                    [i + 1, i, i + 2]
                };
                out.push(PolygonTriangle {
                    vertices: v,
                    edges: [true; 3],
                    points: [true; 3],
                });
            }
        }
        P::TriangleFan => {
            for i in 0..count.saturating_sub(2) as u32 {
                out.push(PolygonTriangle {
                    vertices: [0, i + 1, i + 2],
                    edges: [true; 3],
                    points: [true; 3],
                });
            }
        }
        P::Quads => {
            for q in 0..count / 4 {
                let [a, b, c, d] = [0, 1, 2, 3].map(|k| 4 * q as u32 + k);
                if flat {
                    // Split along b–d so that d, GL's provoking vertex, ends both triangles.
                    out.push(PolygonTriangle {
                        vertices: [a, b, d],
                        edges: [flag(a), false, flag(d)],
                        points: [flag(a), flag(b), flag(d)],
                    });
                    out.push(PolygonTriangle {
                        vertices: [b, c, d],
                        edges: [flag(b), flag(c), false],
                        points: [false, flag(c), false],
                    });
                } else {
                    out.extend(quad_fan([a, b, c, d], [a, b, c, d].map(flag)));
                }
            }
        }
        P::QuadStrip => {
            for q in 0..quad_strip_quads(count) as u32 {
                // GL's quad q is (2q, 2q+1, 2q+3, 2q+2) in boundary order, split along 2q–2q+3
                // in both shadings; flat shading rotates the first triangle so that 2q+3, the
                // provoking vertex, ends both.
                let (a, b, c, d) = (2 * q, 2 * q + 1, 2 * q + 3, 2 * q + 2);
                let [first, second] = quad_fan([a, b, c, d], [true; 4]);
                if flat {
                    out.push(PolygonTriangle {
                        vertices: [d, a, c],
                        edges: [true, false, true],
                        points: [true, true, true],
                    });
                    out.push(PolygonTriangle {
                        points: [false, true, false],
                        ..first
                    });
                } else {
                    out.extend([first, second]);
                }
            }
        }
        P::Polygon => {
            if count >= 3 {
                let last = count as u32 - 1;
                for i in 1..last {
                    // Fan triangle (0, i, i+1) rotated so that vertex 0 (GL's provoking vertex
                    // of a polygon) comes last: (i, i+1, 0).
                    let first = i == 1;
                    out.push(PolygonTriangle {
                        vertices: [i, i + 1, 0],
                        edges: [flag(i), i + 1 == last && flag(last), first && flag(0)],
                        points: [first && flag(i), flag(i + 1), first && flag(0)],
                    });
                }
            }
        }
    }
    out
}

/// The quad `[a, b, c, d]` (boundary order, `flags[k]`: the edge from vertex k is a boundary
/// edge) as GL's smooth split, a fan from its first vertex: (a, b, c) + (a, c, d), the
/// diagonal a–c hidden, each vertex drawn once in point mode.
fn quad_fan([a, b, c, d]: [u32; 4], flags: [bool; 4]) -> [PolygonTriangle; 2] {
    let [fa, fb, fc, fd] = flags;
    [
        PolygonTriangle {
            vertices: [a, b, c],
            edges: [fa, fb, false],
            points: [fa, fb, fc],
        },
        PolygonTriangle {
            vertices: [a, c, d],
            edges: [false, fc, fd],
            points: [false, false, fd],
        },
    ]
}

/// Splits a line primitive into segments, GL's provoking vertex last. Returns nothing for
/// points and polygons.
pub fn to_segments(primitive: Primitive, count: usize) -> Vec<[u32; 2]> {
    let n = count as u32;
    match primitive {
        Primitive::Lines => (0..n / 2).map(|i| [2 * i, 2 * i + 1]).collect(),
        Primitive::LineStrip => (1..n.max(1)).map(|i| [i - 1, i]).collect(),
        Primitive::LineLoop if n >= 2 => (1..n)
            .map(|i| [i - 1, i])
            .chain(std::iter::once([n - 1, 0]))
            .collect(),
        _ => vec![],
    }
}

/// A triangle fan's indices as a triangle list with the same triangles in the same order.
/// Vulkan's fan triangle i is (f_i+1, f_i+2, f0), with f_i+2 provoking in last-vertex mode.
/// For smooth shading the list uses that vertex order, so interpolation rounds exactly as the
/// native fan does; for flat shading (`flat`) it uses the rotation (f0, f_i+1, f_i+2), so the
/// provoking vertex f_i+2 is last. Both keep the winding.
pub fn fan_to_list(fan: &[u32], flat: bool) -> Vec<u32> {
    (0..fan.len().saturating_sub(2))
        .flat_map(|i| {
            if flat {
                [fan[0], fan[i + 1], fan[i + 2]]
            } else {
                [fan[i + 1], fan[i + 2], fan[0]]
            }
        })
        .collect()
}

/// The index of GL's provoking vertex of primitive number `index` (GL spec table
/// "Provoking vertex selection"), for oracles and documentation.
pub fn gl_provoking_vertex(primitive: Primitive, index: usize, count: usize) -> Option<usize> {
    use Primitive as P;
    let i = index;
    let v = match primitive {
        P::Points => i,
        P::Lines => 2 * i + 1,
        P::LineStrip => i + 1,
        P::LineLoop => {
            if i + 1 < count {
                i + 1
            } else {
                0
            }
        }
        P::Triangles => 3 * i + 2,
        P::TriangleStrip | P::TriangleFan => i + 2,
        P::Quads => 4 * i + 3,
        P::QuadStrip => 2 * i + 3,
        P::Polygon => 0,
    };
    (v < count).then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Vertices of a convex polygon, counter-clockwise.
    fn circle(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                [a.cos(), a.sin()]
            })
            .collect()
    }

    fn area(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
        (q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])
    }

    /// Triangles of a native topology as vertex triples, Vulkan's strip/fan rules.
    fn native_triangles(prims: &IndexedPrimitives) -> Vec<[u32; 3]> {
        let ix = &prims.indices;
        match prims.topology {
            Topology::TriangleList => ix.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            Topology::TriangleStrip => (0..ix.len().saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [ix[i], ix[i + 1], ix[i + 2]]
                    } else {
                        [ix[i + 1], ix[i], ix[i + 2]]
                    }
                })
                .collect(),
            Topology::TriangleFan => (0..ix.len().saturating_sub(2))
                .map(|i| [ix[0], ix[i + 1], ix[i + 2]])
                .collect(),
            _ => vec![],
        }
    }

    #[test]
    fn drawing_natively_means_identity_indices() {
        for p in Primitive::ALL {
            for n in 0..13 {
                if p.draws_all_natively(n) {
                    let native = to_native(p, n, false);
                    assert_eq!(Some(native.topology), p.native_topology());
                    assert_eq!(native.indices, range(n), "{p:?} {n}");
                }
            }
        }
    }

    #[test]
    fn native_primitives_pass_through() {
        for p in [
            Primitive::Points,
            Primitive::Lines,
            Primitive::Triangles,
            Primitive::TriangleStrip,
        ] {
            let native = to_native(p, 6, false);
            assert_eq!(Some(native.topology), p.native_topology());
            assert_eq!(native.indices, range(6));
        }
    }

    #[test]
    fn line_loop_closes_back_to_the_first_vertex() {
        let native = to_native(Primitive::LineLoop, 4, false);
        assert_eq!(native.topology, Topology::LineStrip);
        assert_eq!(native.indices, vec![0, 1, 2, 3, 0]);
        assert_eq!(
            to_segments(Primitive::LineLoop, 3),
            vec![[0, 1], [1, 2], [2, 0]]
        );
        assert!(to_native(Primitive::LineLoop, 1, false).indices.is_empty());
    }

    /// Triangles of a triangle list as vertex triples.
    fn list_triangles(indices: &[u32]) -> Vec<[u32; 3]> {
        indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    }

    /// GL's polygons of a draw in boundary order (GL 2.1 §2.6.1: quad q of a quad strip is
    /// 2q, 2q+1, 2q+3, 2q+2), written out from the specification, not from the code above.
    fn gl_boundaries(primitive: Primitive, count: usize) -> Vec<Vec<u32>> {
        let n = count as u32;
        match primitive {
            Primitive::Quads => (0..n / 4).map(|q| (4 * q..4 * q + 4).collect()).collect(),
            Primitive::QuadStrip if n >= 4 => (0..(n - 2) / 2)
                .map(|q| vec![2 * q, 2 * q + 1, 2 * q + 3, 2 * q + 2])
                .collect(),
            Primitive::Polygon if n >= 3 => vec![(0..n).collect()],
            _ => vec![],
        }
    }

    /// The fan from a boundary's first vertex: (b0, b_i, b_i+1).
    fn fan_from_first(boundary: &[u32]) -> Vec<[u32; 3]> {
        (1..boundary.len() - 1)
            .map(|i| [boundary[0], boundary[i], boundary[i + 1]])
            .collect()
    }

    fn assert_native(primitive: Primitive, count: usize, flat: bool, expected: IndexedPrimitives) {
        let what = format!("{} of {count}, flat: {flat}", primitive.gl_name());
        assert_eq!(to_native(primitive, count, flat), expected, "{what}");
    }

    fn list(indices: &[u32]) -> IndexedPrimitives {
        IndexedPrimitives {
            topology: Topology::TriangleList,
            indices: indices.to_vec(),
        }
    }

    #[test]
    fn smooth_quads_split_along_v0_v2_and_flat_ones_along_v1_v3() {
        let smooth = list(&[0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7]);
        assert_native(Primitive::Quads, 9, false, smooth);
        let flat = list(&[0, 1, 3, 1, 2, 3, 4, 5, 7, 5, 6, 7]);
        assert_native(Primitive::Quads, 9, true, flat);
    }

    #[test]
    fn quad_strips_split_along_2q_2q3_in_both_shadings() {
        // Not the triangle strip of the same vertices, whose diagonals are 1–2 and 3–4.
        let smooth = list(&[0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4]);
        assert_native(Primitive::QuadStrip, 7, false, smooth);
        let flat = list(&[2, 0, 3, 0, 1, 3, 4, 2, 5, 2, 3, 5]);
        assert_native(Primitive::QuadStrip, 7, true, flat);
    }

    #[test]
    fn smooth_polygons_stay_fans_and_flat_ones_rotate_vertex_0_last() {
        let fan = IndexedPrimitives {
            topology: Topology::TriangleFan,
            indices: range(5),
        };
        assert_native(Primitive::Polygon, 5, false, fan);
        assert_native(
            Primitive::Polygon,
            5,
            true,
            list(&[1, 2, 0, 2, 3, 0, 3, 4, 0]),
        );
    }

    /// Smooth: every GL polygon is the fan from its first vertex (Mesa's split). Flat: the
    /// same polygons, each triangle ending at the provoking vertex; quads take the other
    /// diagonal for that, quad strips and polygons the same triangles rotated.
    #[test]
    fn splits_are_fans_from_the_first_vertex_or_end_at_the_provoking_vertex() {
        let same_triangle =
            |t: [u32; 3], u: [u32; 3]| (0..3).any(|r| t == [u[r], u[(r + 1) % 3], u[(r + 2) % 3]]);
        for primitive in [Primitive::Quads, Primitive::QuadStrip, Primitive::Polygon] {
            for count in [4, 8, 12] {
                let boundaries = gl_boundaries(primitive, count);
                let fans: Vec<[u32; 3]> =
                    boundaries.iter().flat_map(|b| fan_from_first(b)).collect();
                let smooth = to_triangles(primitive, count, None, false);
                let smooth: Vec<[u32; 3]> = smooth.iter().map(|t| t.vertices).collect();
                let flat: Vec<[u32; 3]> = to_triangles(primitive, count, None, true)
                    .iter()
                    .map(|t| t.vertices)
                    .collect();
                let name = primitive.gl_name();
                assert_eq!(smooth.len(), fans.len(), "{name} {count}");
                assert_eq!(flat.len(), fans.len(), "{name} {count}");
                for (k, (s, f)) in smooth.iter().zip(&fans).enumerate() {
                    assert!(
                        same_triangle(*s, *f),
                        "{name} {count}: smooth {k} {s:?} is not {f:?}"
                    );
                }
                let per_polygon = fans.len() / boundaries.len();
                for (k, t) in flat.iter().enumerate() {
                    let polygon = k / per_polygon;
                    let provoking = gl_provoking_vertex(primitive, polygon, count);
                    assert_eq!(
                        Some(t[2] as usize),
                        provoking,
                        "{name} {count}: flat {k} {t:?}"
                    );
                    assert!(
                        t.iter().all(|v| boundaries[polygon].contains(v)),
                        "{name} {count}: flat {k} {t:?} outside its polygon"
                    );
                    let polygon_fans = &fans[polygon * per_polygon..(polygon + 1) * per_polygon];
                    assert_eq!(
                        polygon_fans.iter().any(|&f| same_triangle(*t, f)),
                        primitive != Primitive::Quads,
                        "{name} {count}: flat {k} {t:?} against the fan {polygon_fans:?}"
                    );
                }
                let native = to_native(primitive, count, false);
                if native.topology == Topology::TriangleList {
                    assert_eq!(list_triangles(&native.indices), smooth, "{name} {count}");
                }
                assert_eq!(
                    list_triangles(&to_native(primitive, count, true).indices),
                    flat,
                    "{name} {count}"
                );
            }
        }
    }

    /// In both splits of every polygonal primitive that hides diagonals, the boundary edges
    /// are drawn once each (the diagonals never) and each vertex once in point mode.
    #[test]
    fn interior_edges_are_hidden_and_each_vertex_drawn_once() {
        for primitive in [Primitive::Quads, Primitive::QuadStrip, Primitive::Polygon] {
            let count = 8;
            let mut expected_edges: Vec<(u32, u32)> = gl_boundaries(primitive, count)
                .iter()
                .flat_map(|b| (0..b.len()).map(|k| (b[k], b[(k + 1) % b.len()])))
                .collect();
            expected_edges.sort_unstable();
            for flat in [false, true] {
                let tris = to_triangles(primitive, count, None, flat);
                let mut edges: Vec<(u32, u32)> = tris
                    .iter()
                    .flat_map(|t| {
                        (0..3)
                            .filter(|&k| t.edges[k])
                            .map(|k| (t.vertices[k], t.vertices[(k + 1) % 3]))
                            .collect::<Vec<_>>()
                    })
                    .collect();
                edges.sort_unstable();
                let what = format!("{} flat={flat}", primitive.gl_name());
                assert_eq!(edges, expected_edges, "{what}");
                let mut drawn = vec![0; count];
                for t in &tris {
                    for k in 0..3 {
                        if t.points[k] {
                            drawn[t.vertices[k] as usize] += 1;
                        }
                    }
                }
                // A quad strip's inner vertices belong to two quads, each of which draws them
                // (GL draws the vertices of every polygon).
                let expected: Vec<usize> = (0..count)
                    .map(|v| {
                        let v = v as u32;
                        gl_boundaries(primitive, count)
                            .iter()
                            .filter(|b| b.contains(&v))
                            .count()
                    })
                    .collect();
                assert_eq!(drawn, expected, "{what}");
            }
        }
    }

    #[test]
    fn edge_flags_hide_edges_of_independent_polygons_only() {
        let flags = [true, false, true, true];
        for flat in [false, true] {
            let quad = to_triangles(Primitive::Quads, 4, Some(&flags), flat);
            let drawn: Vec<(u32, u32)> = quad
                .iter()
                .flat_map(|t| {
                    (0..3)
                        .filter(move |&k| t.edges[k])
                        .map(move |k| (t.vertices[k], t.vertices[(k + 1) % 3]))
                })
                .collect();
            assert_eq!(drawn.len(), 3, "flat={flat}");
            assert!(!drawn.contains(&(1, 2)), "flat={flat}");
            let strip = to_triangles(Primitive::TriangleStrip, 4, Some(&flags), flat);
            assert!(strip.iter().all(|t| t.edges == [true; 3]));
        }
    }

    #[test]
    fn edge_flags_matter_exactly_for_the_primitives_that_honour_them() {
        let hidden = [false; 12];
        for p in Primitive::ALL {
            for flat in [false, true] {
                let flagged = to_triangles(p, 12, Some(&hidden), flat);
                let plain = to_triangles(p, 12, None, flat);
                assert_eq!(flagged != plain, p.honours_edge_flags(), "{}", p.gl_name());
            }
        }
    }

    /// A fixed seed and no failure files, as every property test of the crate (see
    /// `tests/cpu/proptest_config.rs` for why): the same cases on every run, unless
    /// `PROPTEST_RNG_SEED` asks for others (`ProptestConfig::default()` reads it).
    fn fixed_seed() -> ProptestConfig {
        let base = ProptestConfig::default();
        let rng_seed = if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            base.rng_seed
        } else {
            proptest::test_runner::RngSeed::Fixed(0x5eed_a5b1_a2c0_0013)
        };
        ProptestConfig {
            rng_seed,
            failure_persistence: None,
            ..base
        }
    }

    proptest! {
        #![proptest_config(fixed_seed())]

        /// Every conversion keeps the winding of a convex polygon and the GL provoking vertex.
        #[test]
        fn conversions_keep_winding_and_provoking_vertex(n in 3usize..24, flat in any::<bool>()) {
            let ring = circle(n);
            for primitive in [Primitive::Polygon, Primitive::TriangleFan] {
                let native = to_native(primitive, n, flat);
                let tris = native_triangles(&native);
                prop_assert_eq!(tris.len(), n - 2);
                for t in &tris {
                    prop_assert!(area(ring[t[0] as usize], ring[t[1] as usize], ring[t[2] as usize]) > 0.0);
                }
                if flat {
                    for (i, t) in tris.iter().enumerate() {
                        prop_assert_eq!(Some(t[2] as usize), gl_provoking_vertex(primitive, i, n));
                    }
                }
            }
        }

        /// Quads and quad strips: two triangles per quad, same winding as the quad, and with
        /// flat shading both end at the quad's provoking vertex.
        #[test]
        fn quads_keep_winding_and_provoking_vertex(quads in 1usize..12, flat in any::<bool>()) {
            // A strip of unit squares along x: bottom vertex then top vertex, which makes both
            // a GL quad strip and (reordered) GL quads, all counter-clockwise.
            let strip: Vec<[f64; 2]> = (0..=quads).flat_map(|i| [[i as f64, 0.0], [i as f64, 1.0]]).collect();
            let native = to_native(Primitive::QuadStrip, strip.len(), flat);
            let tris = native_triangles(&native);
            prop_assert_eq!(tris.len(), 2 * quads);
            for (i, t) in tris.iter().enumerate() {
                let a = area(strip[t[0] as usize], strip[t[1] as usize], strip[t[2] as usize]);
                // GL's quad-strip quads (2i, 2i+1, 2i+3, 2i+2) are clockwise for this layout.
                prop_assert!(a < 0.0);
                if flat {
                    prop_assert_eq!(Some(t[2] as usize), gl_provoking_vertex(Primitive::QuadStrip, i / 2, strip.len()));
                }
            }
            let mut quad_list = Vec::new();
            for q in 0..quads {
                let x = q as f64;
                quad_list.extend([[x, 0.0], [x + 1.0, 0.0], [x + 1.0, 1.0], [x, 1.0]]);
            }
            let tris = native_triangles(&to_native(Primitive::Quads, quad_list.len(), flat));
            prop_assert_eq!(tris.len(), 2 * quads);
            for (i, t) in tris.iter().enumerate() {
                prop_assert!(area(quad_list[t[0] as usize], quad_list[t[1] as usize], quad_list[t[2] as usize]) > 0.0);
                if flat {
                    prop_assert_eq!(Some(t[2] as usize), gl_provoking_vertex(Primitive::Quads, i / 2, quad_list.len()));
                }
            }
        }

        /// Trailing vertices that do not complete a primitive are ignored, never read past.
        #[test]
        fn incomplete_primitives_are_dropped(count in 0usize..40) {
            for primitive in Primitive::ALL {
                for flat in [false, true] {
                    let native = to_native(primitive, count, flat);
                    prop_assert!(native.indices.iter().all(|&i| (i as usize) < count));
                }
                for flat in [false, true] {
                    for t in to_triangles(primitive, count, None, flat) {
                        prop_assert!(t.vertices.iter().all(|&i| (i as usize) < count));
                    }
                }
                for s in to_segments(primitive, count) {
                    prop_assert!(s.iter().all(|&i| (i as usize) < count));
                }
            }
        }
    }
}
