//! The indexed triangle mesh every algorithm of [`crate::mesh`] works on, its welding and its
//! topology report (8.3 "Indexelt vertextömbök", 8.5.2 "Háromszöghálók": a vertex list and
//! triangles given as index triples into it).

use std::collections::HashMap;

use glam::Vec3;

use super::{Error, Result};

/// An indexed triangle mesh: positions, counter-clockwise triangles as index triples, and
/// optional per-vertex normals (same length as `positions` when present).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangles, each three indices into `positions`; the order of a triple is its winding.
    pub triangles: Vec<[u32; 3]>,
    /// Per-vertex normals, when the file had them (one per position).
    pub normals: Option<Vec<Vec3>>,
}

/// What [`TriMesh::topology`] found. Nothing in it is fatal: real scans have holes and
/// non-manifold edges, and the algorithms skip what they cannot use.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TopologyReport {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Connected chains of boundary edges: holes, plus the outer rim of an open surface.
    pub boundary_loops: usize,
    /// Edges used by three or more triangles.
    pub non_manifold_edges: usize,
    /// Edges shared by two triangles that traverse it in the same direction (inconsistent
    /// orientation).
    pub inconsistent_edges: usize,
    /// Triangles with a repeated index or zero area.
    pub degenerate_triangles: usize,
    /// Triangles whose vertex set equals that of an earlier triangle.
    pub duplicate_triangles: usize,
    /// Vertices no triangle uses.
    pub unreferenced_vertices: usize,
    /// Connected components of triangles (sharing an edge).
    pub components: usize,
}

impl std::fmt::Display for TopologyReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} vertices, {} triangles, {} edges; {} boundary edges in {} loops, {} non-manifold \
             edges, {} inconsistently oriented edges, {} degenerate and {} duplicate triangles, \
             {} unreferenced vertices, {} components",
            self.vertices,
            self.triangles,
            self.edges,
            self.boundary_edges,
            self.boundary_loops,
            self.non_manifold_edges,
            self.inconsistent_edges,
            self.degenerate_triangles,
            self.duplicate_triangles,
            self.unreferenced_vertices,
            self.components
        )
    }
}

/// Undirected edge key with the smaller index first.
pub(crate) fn edge_key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// `true` when the triangle repeats an index (it has no area whatever the positions).
pub(crate) fn repeats_index(t: [u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// The triangle rotated so that its smallest index comes first: equal for the three rotations
/// of one winding and different for the opposite winding, which is what an orientation-aware
/// comparison of triangle sets needs.
pub fn canonical_triangle(t: [u32; 3]) -> [u32; 3] {
    let m = if t[0] <= t[1] && t[0] <= t[2] {
        0
    } else if t[1] <= t[2] {
        1
    } else {
        2
    };
    [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
}

/// The multiset of triangles in canonical form, sorted: two lists describe the same oriented
/// triangles exactly when these are equal.
pub fn canonical_triangle_set(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = triangles.iter().map(|&t| canonical_triangle(t)).collect();
    v.sort_unstable();
    v
}

impl TriMesh {
    /// A mesh from positions and triangles, checking every index.
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        let mesh = TriMesh {
            positions,
            triangles,
            normals: None,
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks that every index refers to a vertex.
    pub fn validate(&self) -> Result<()> {
        let n = self.positions.len();
        for (i, t) in self.triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= n {
                    return Err(Error::BadMesh {
                        triangle: i,
                        index: v,
                        vertex_count: n,
                    });
                }
            }
        }
        Ok(())
    }

    /// The triangles as a flat index list (three per triangle), the layout GPU index buffers
    /// and meshoptimizer use.
    pub fn indices(&self) -> Vec<u32> {
        self.triangles.iter().flatten().copied().collect()
    }

    /// Unnormalised normal of triangle `t` (twice its area in length).
    pub fn triangle_cross(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangles[t];
        let (a, b, c) = (
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        );
        (b - a).cross(c - a)
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| 0.5 * f64::from(self.triangle_cross(t).length()))
            .sum()
    }

    /// Axis-aligned bounds `(min, max)`; `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Area-weighted vertex normals (the sum of the unnormalised face normals around a vertex,
    /// normalised; zero for unreferenced vertices).
    pub fn compute_normals(&self) -> Vec<Vec3> {
        let mut n = vec![Vec3::ZERO; self.positions.len()];
        for (t, tri) in self.triangles.iter().enumerate() {
            let c = self.triangle_cross(t);
            for &v in tri {
                n[v as usize] += c;
            }
        }
        n.iter().map(|v| v.normalize_or_zero()).collect()
    }

    /// Welds vertices closer than `tolerance` (Euclidean) into one, keeping the lowest index
    /// of each group as its representative and compacting the vertex list in order.
    ///
    /// Grouping is greedy in index order (a vertex joins the first earlier representative within
    /// the tolerance), so chains of near points are not merged transitively. `tolerance == 0`
    /// merges only bitwise-equal positions. Triangles are kept even when welding makes them
    /// degenerate: [`TriMesh::topology`] reports them and [`TriMesh::remove_degenerate`] drops
    /// them. Returns the welded mesh and, per old vertex, its new index.
    pub fn weld(&self, tolerance: f32) -> Result<(TriMesh, Vec<u32>)> {
        if !(tolerance >= 0.0 && tolerance.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "weld tolerance",
                value: tolerance.to_string(),
                expected: "a finite number >= 0",
            });
        }
        self.validate()?;
        let n = self.positions.len();
        let mut remap = vec![u32::MAX; n];
        let mut positions = Vec::new();
        let mut normals = self.normals.as_ref().map(|_| Vec::new());
        // Representatives are hashed by cell; a query inspects the 27 cells around it, so any
        // representative within `tolerance` is found when the cell is at least that wide.
        let cell = if tolerance > 0.0 { tolerance } else { 1.0 };
        let key = |p: Vec3| -> (i64, i64, i64) {
            let q = (p / cell).floor();
            (q.x as i64, q.y as i64, q.z as i64)
        };
        let mut grid: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
        let tol2 = tolerance * tolerance;
        for (i, &p) in self.positions.iter().enumerate() {
            let k = key(p);
            let mut found = None;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&(k.0 + dx, k.1 + dy, k.2 + dz)) {
                            for &r in list {
                                let q = positions[r as usize];
                                let hit = if tolerance > 0.0 {
                                    p.distance_squared(q) <= tol2
                                } else {
                                    p.to_array().map(f32::to_bits) == q.to_array().map(f32::to_bits)
                                };
                                if hit {
                                    found = Some(r);
                                    break 'search;
                                }
                            }
                        }
                    }
                }
            }
            remap[i] = match found {
                Some(r) => r,
                None => {
                    let r = positions.len() as u32;
                    positions.push(p);
                    if let (Some(out), Some(src)) = (normals.as_mut(), self.normals.as_ref()) {
                        out.push(src[i]);
                    }
                    grid.entry(k).or_default().push(r);
                    r
                }
            };
        }
        let triangles = self
            .triangles
            .iter()
            .map(|t| t.map(|v| remap[v as usize]))
            .collect();
        Ok((
            TriMesh {
                positions,
                triangles,
                normals,
            },
            remap,
        ))
    }

    /// Drops triangles with a repeated index; returns how many were dropped.
    pub fn remove_degenerate(&mut self) -> usize {
        let before = self.triangles.len();
        self.triangles.retain(|&t| !repeats_index(t));
        before - self.triangles.len()
    }

    /// Counts boundary, non-manifold and inconsistently oriented edges, holes, degenerate and
    /// duplicate triangles, unreferenced vertices and components.
    pub fn topology(&self) -> TopologyReport {
        let mut edges: HashMap<(u32, u32), EdgeUse> = HashMap::new();
        let mut degenerate = 0;
        for (t, &tri) in self.triangles.iter().enumerate() {
            if repeats_index(tri) || self.triangle_cross(t) == Vec3::ZERO {
                degenerate += 1;
            }
            if repeats_index(tri) {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let e = edges.entry(edge_key(a, b)).or_default();
                if a < b {
                    e.forward += 1;
                } else {
                    e.backward += 1;
                }
                e.faces.push(t as u32);
            }
        }
        let mut report = TopologyReport {
            vertices: self.positions.len(),
            triangles: self.triangles.len(),
            edges: edges.len(),
            degenerate_triangles: degenerate,
            ..TopologyReport::default()
        };
        // Boundary loops are the connected components of the graph of boundary edges.
        let mut boundary = UnionFind::new(self.positions.len());
        let mut boundary_vertices = Vec::new();
        let mut faces = UnionFind::new(self.triangles.len());
        for (&(a, b), e) in &edges {
            let uses = e.forward + e.backward;
            match uses {
                1 => {
                    report.boundary_edges += 1;
                    boundary.union(a as usize, b as usize);
                    boundary_vertices.push(a);
                    boundary_vertices.push(b);
                }
                2 => {
                    if e.forward != 1 {
                        report.inconsistent_edges += 1;
                    }
                }
                _ => report.non_manifold_edges += 1,
            }
            for w in e.faces.windows(2) {
                faces.union(w[0] as usize, w[1] as usize);
            }
        }
        boundary_vertices.sort_unstable();
        boundary_vertices.dedup();
        let mut roots: Vec<usize> = boundary_vertices
            .iter()
            .map(|&v| boundary.find(v as usize))
            .collect();
        roots.sort_unstable();
        roots.dedup();
        report.boundary_loops = roots.len();
        let mut seen = std::collections::HashSet::new();
        for &tri in &self.triangles {
            let mut s = tri;
            s.sort_unstable();
            if !seen.insert(s) {
                report.duplicate_triangles += 1;
            }
        }
        let mut used = vec![false; self.positions.len()];
        for &tri in &self.triangles {
            for v in tri {
                if let Some(u) = used.get_mut(v as usize) {
                    *u = true;
                }
            }
        }
        report.unreferenced_vertices = used.iter().filter(|&&u| !u).count();
        let mut comp: Vec<usize> = (0..self.triangles.len()).map(|t| faces.find(t)).collect();
        comp.sort_unstable();
        comp.dedup();
        report.components = comp.len();
        report
    }
}

#[derive(Default)]
struct EdgeUse {
    forward: u32,
    backward: u32,
    faces: Vec<u32>,
}

/// Disjoint sets with path halving.
pub(crate) struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }

    pub(crate) fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    pub(crate) fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// Triangle adjacency across manifold, consistently oriented edges: `neighbors[t][k]` is the
/// triangle across the edge from corner `k` to corner `k + 1` of `t`, or `u32::MAX`.
///
/// Only edges used by exactly two triangles that traverse it in opposite directions link
/// triangles: walking across any other edge would flip the winding of a strip or join sheets
/// that merely touch. Triangles with a repeated index have no neighbours.
pub(crate) fn oriented_adjacency(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut directed: HashMap<(u32, u32), (u32, u8, u32)> = HashMap::new();
    for (t, &tri) in triangles.iter().enumerate() {
        if repeats_index(tri) {
            continue;
        }
        for k in 0..3u8 {
            let (a, b) = (tri[k as usize], tri[(k as usize + 1) % 3]);
            directed
                .entry((a, b))
                .and_modify(|e| e.2 += 1)
                .or_insert((t as u32, k, 1));
        }
    }
    let mut adj = vec![[u32::MAX; 3]; triangles.len()];
    for (&(a, b), &(t, k, count)) in &directed {
        if count != 1 {
            continue;
        }
        if let Some(&(u, _, c2)) = directed.get(&(b, a)) {
            // The reverse direction must also be used once, and nothing else may share the
            // undirected edge (that is already implied: both directions are used exactly once).
            if c2 == 1 && u != t {
                adj[t as usize][k as usize] = u;
            }
        }
    }
    adj
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_form_keeps_winding() {
        assert_eq!(canonical_triangle([5, 2, 9]), [2, 9, 5]);
        assert_eq!(canonical_triangle([9, 5, 2]), [2, 9, 5]);
        assert_ne!(canonical_triangle([2, 5, 9]), canonical_triangle([2, 9, 5]));
    }

    #[test]
    fn adjacency_links_only_consistent_manifold_edges() {
        // Quad split in two, plus a third triangle on the diagonal (non-manifold) in a second
        // mesh, plus a flipped neighbour in a third.
        let good = [[0, 1, 2], [0, 2, 3]];
        let adj = oriented_adjacency(&good);
        assert_eq!(adj[0][2], 1);
        assert_eq!(adj[1][0], 0);
        let fin = [[0, 1, 2], [0, 2, 3], [2, 0, 4]];
        assert!(oriented_adjacency(&fin)
            .iter()
            .all(|a| a.iter().all(|&n| n == u32::MAX)));
        let flipped = [[0, 1, 2], [2, 0, 3]];
        assert!(oriented_adjacency(&flipped)
            .iter()
            .all(|a| a.iter().all(|&n| n == u32::MAX)));
    }
}
