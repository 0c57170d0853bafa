//! T4: mesh simplification by edge collapse with the Garland–Heckbert quadric error (8.5.3,
//! "Háló egyszerűsítés", equation 8.3), recorded as a progressive mesh.
//!
//! * Cost (8.3): `c(v) = Σ (n_i · v + d_i)²` over the planes of the triangles around the
//!   vertices merged so far, kept as one 4×4 quadric per vertex (M. Garland, P. Heckbert,
//!   "Surface Simplification Using Quadric Error Metrics", SIGGRAPH 1997). Planes are weighted by
//!   their triangle's area by default (Garland's thesis, 1999), so the cost does not depend on
//!   how finely a flat region was tessellated.
//! * Boundary and crease planes (8.5.3, modification 1–2): for each boundary edge a plane
//!   through the edge perpendicular to its triangle; for each edge whose dihedral angle exceeds
//!   the crease angle, a plane through the edge whose normal is the average of the two triangle
//!   normals, as the text describes. Both are weighted so that sliding off the feature costs.
//! * Placement: half-edge (the text's "részhalmaz elhelyezés": the merged vertex is one of the
//!   two, so every output vertex is an input vertex at its input position) or optimal (the
//!   minimiser of the summed quadric; a singular system is solved in the least-squares sense
//!   around the edge midpoint by a symmetric eigendecomposition, so flat and straight regions
//!   still get a minimiser).
//! * Rejected collapses (8.5.3: "ellenőrizni kell, hogy vajon a szomszédos poligonok
//!   normálvektorának az iránya megfordul-e"): a surrounding triangle whose normal would turn by
//!   more than allowed, or that would lose its area; and, to keep a manifold input manifold, an
//!   edge failing the link condition, an interior edge joining two boundary vertices (it would
//!   pinch), and any vertex on a fin or T-joint (an edge of more than two triangles traversed
//!   more often one way than the other) is locked: it stays, others may merge into it. An edge
//!   of four triangles traversed twice each way (a closed surface touching itself, as where the
//!   Stanford dragon's holes were patched with repeated triangles) may collapse, taking all of
//!   its triangles with it.
//! * Order: a priority queue of edges by cost; after a collapse only the edges at the merged
//!   vertex (as Garland–Heckbert do) and at the corners opposite the collapsed edge (whose
//!   boundary status may have changed) are evaluated again. With optimal placement the new
//!   edges' costs are at least the minimum of the merged quadric, which was the cost just paid
//!   (quadrics are positive semi-definite), and the other edges keep their costs, so the cost
//!   sequence does not decrease. When the queue runs dry before the target, every
//!   remaining edge is queued again (a new *round*, see [`Collapse::round`]). An edge that
//!   was refused and later became possible, cheaper than the last collapse, waits for the next
//!   round, so costs never decrease within a round (with half-edge placement, where a new
//!   edge can cost less than the collapse that made it, the same rule defers it).
//! * Progressive mesh (8.5.3: "Az él összevonása művelet visszafordítható"; H. Hoppe,
//!   "Progressive Meshes", SIGGRAPH 1996): each collapse records what it changed, so
//!   [`ProgressiveMesh::set_level`] moves between any two levels by collapses and vertex splits,
//!   and level 0 is the input exactly (positions bit for bit, triangles in order).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet};

use glam::{DMat3, DVec3, Vec3};

use super::indexed::{edge_key, repeats_index};
use super::{Error, Result, TriMesh};

/// Where the merged vertex of a collapse goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// One of the two endpoints (subset placement): vertices never move.
    HalfEdge,
    /// The minimiser of the summed quadric.
    Optimal,
}

/// Options of [`simplify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifyOptions {
    /// Placement of the merged vertex.
    pub placement: Placement,
    /// Stop at or below this many triangles (`None`: no count target).
    pub target_triangles: Option<usize>,
    /// Stop before a collapse costing more than this (`None`: no error target).
    pub max_error: Option<f64>,
    /// Add boundary planes and keep boundary vertices on the boundary: a collapse of a boundary
    /// and an interior vertex keeps the boundary one where it is.
    pub preserve_boundary: bool,
    /// Weight of boundary planes relative to the triangle planes.
    pub boundary_weight: f64,
    /// Edges with a dihedral angle above this (degrees) get a crease plane; `None` disables.
    pub crease_angle_deg: Option<f32>,
    /// Weight of crease planes.
    pub crease_weight: f64,
    /// Weight planes by triangle area (Garland's thesis); `false` is 8.3 as written.
    pub area_weighted: bool,
    /// Reject a collapse when a surrounding triangle's normal would turn so that the cosine
    /// between old and new falls below this.
    pub min_normal_cos: f64,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            placement: Placement::Optimal,
            target_triangles: None,
            max_error: None,
            preserve_boundary: true,
            boundary_weight: 100.0,
            crease_angle_deg: Some(60.0),
            crease_weight: 10.0,
            area_weighted: true,
            min_normal_cos: 0.0,
        }
    }
}

/// A symmetric 4×4 quadric `vᵀ A v + 2 bᵀ v + c`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Quadric {
    a: [f64; 6], // xx xy xz yy yz zz
    b: [f64; 3],
    c: f64,
}

impl Quadric {
    /// The squared distance to the plane `n · v + d = 0`, times `w`.
    pub fn plane(n: DVec3, d: f64, w: f64) -> Self {
        Quadric {
            a: [
                w * n.x * n.x,
                w * n.x * n.y,
                w * n.x * n.z,
                w * n.y * n.y,
                w * n.y * n.z,
                w * n.z * n.z,
            ],
            b: [w * d * n.x, w * d * n.y, w * d * n.z],
            c: w * d * d,
        }
    }

    /// The quadric's value at `v` (8.3).
    pub fn eval(&self, v: DVec3) -> f64 {
        let a = &self.a;
        let q = a[0] * v.x * v.x
            + 2.0 * a[1] * v.x * v.y
            + 2.0 * a[2] * v.x * v.z
            + a[3] * v.y * v.y
            + 2.0 * a[4] * v.y * v.z
            + a[5] * v.z * v.z
            + 2.0 * (self.b[0] * v.x + self.b[1] * v.y + self.b[2] * v.z)
            + self.c;
        // Rounding can make an exact zero slightly negative.
        q.max(0.0)
    }

    fn add(&mut self, o: &Quadric) {
        for k in 0..6 {
            self.a[k] += o.a[k];
        }
        for k in 0..3 {
            self.b[k] += o.b[k];
        }
        self.c += o.c;
    }

    fn sum(&self, o: &Quadric) -> Quadric {
        let mut q = *self;
        q.add(o);
        q
    }

    fn matrix(&self) -> DMat3 {
        let a = &self.a;
        DMat3::from_cols(
            DVec3::new(a[0], a[1], a[2]),
            DVec3::new(a[1], a[3], a[4]),
            DVec3::new(a[2], a[4], a[5]),
        )
    }

    /// A minimiser of the quadric: the least-squares solution of `A v = −b` nearest to `near`
    /// (eigen-directions with eigenvalues below `1e-10` of the largest are left at `near`).
    pub fn minimizer(&self, near: DVec3) -> DVec3 {
        let m = self.matrix();
        // Well-conditioned systems (curved regions, most of a mesh) are solved directly; the
        // eigendecomposition is for the near-singular ones (flat or straight regions).
        let scale = (self.a[0] + self.a[3] + self.a[5]) / 3.0;
        let det = m.determinant();
        if scale > 0.0 && det.abs() > 1e-6 * scale * scale * scale {
            return m.inverse() * -DVec3::from(self.b);
        }
        let (values, vectors) = symmetric_eigen(m);
        let max = values.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        if max <= 0.0 {
            return near;
        }
        let r = -DVec3::from(self.b) - m * near;
        let mut x = near;
        for (k, &value) in values.iter().enumerate() {
            if value.abs() > 1e-10 * max {
                let u = vectors.col(k);
                x += u * (u.dot(r) / value);
            }
        }
        x
    }
}

/// Jacobi eigendecomposition of a symmetric 3×3 matrix: eigenvalues and eigenvectors as
/// columns.
fn symmetric_eigen(m: DMat3) -> ([f64; 3], DMat3) {
    let mut a = m.to_cols_array_2d();
    let mut v = DMat3::IDENTITY.to_cols_array_2d();
    let diag = m.x_axis.x.abs() + m.y_axis.y.abs() + m.z_axis.z.abs();
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-15 * diag || off < 1e-300 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // Rotate rows/columns p and q (the matrix is kept symmetric in full).
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    // `v` was built as rows of the accumulated rotation acting on columns: transpose back.
    let vm = DMat3::from_cols_array_2d(&v).transpose();
    ([a[0][0], a[1][1], a[2][2]], vm)
}

/// One edge collapse, with what undoing it (a vertex split) needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Collapse {
    /// The vertex that stays.
    pub kept: u32,
    /// The vertex that goes.
    pub removed: u32,
    /// Position of `kept` before the collapse.
    pub kept_before: Vec3,
    /// Position of `kept` after it.
    pub kept_after: Vec3,
    /// Triangles (ids in the input's order) that disappear.
    pub removed_triangles: Vec<u32>,
    /// Triangle corners that referred to `removed` and now refer to `kept`.
    pub changed_corners: Vec<(u32, u8)>,
    /// Quadric cost of the collapse (8.3 at the new position).
    pub cost: f64,
    /// Queue round (0 first; see the module documentation).
    pub round: u32,
}

/// A mesh with its recorded collapses: any level between the input (0) and the coarsest
/// (all collapses applied) can be set.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgressiveMesh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    tri_alive: Vec<bool>,
    collapses: Vec<Collapse>,
    level: usize,
    alive_triangles: usize,
    /// Collapses refused because a triangle would flip or degenerate.
    pub rejected_flips: usize,
    /// Collapses refused by the topology rules.
    pub rejected_topology: usize,
}

impl ProgressiveMesh {
    /// The recorded collapses, in order.
    pub fn collapses(&self) -> &[Collapse] {
        &self.collapses
    }

    /// Number of collapses applied now.
    pub fn level(&self) -> usize {
        self.level
    }

    /// Triangles alive at the current level.
    pub fn triangle_count(&self) -> usize {
        self.alive_triangles
    }

    /// Triangle count after `level` collapses, without changing the level.
    pub fn triangle_count_at(&self, level: usize) -> usize {
        let removed: usize = self.collapses[..level.min(self.collapses.len())]
            .iter()
            .map(|c| c.removed_triangles.len())
            .sum();
        self.triangles.len() - removed
    }

    /// Largest collapse cost among the first `level` collapses (the error bound of that level).
    pub fn error_at(&self, level: usize) -> f64 {
        self.collapses[..level.min(self.collapses.len())]
            .iter()
            .fold(0.0, |a, c| a.max(c.cost))
    }

    /// Applies one more collapse; `false` at the coarsest level.
    pub fn coarsen(&mut self) -> bool {
        let Some(c) = self.collapses.get(self.level) else {
            return false;
        };
        self.positions[c.kept as usize] = c.kept_after;
        for &t in &c.removed_triangles {
            self.tri_alive[t as usize] = false;
        }
        for &(t, k) in &c.changed_corners {
            self.triangles[t as usize][k as usize] = c.kept;
        }
        self.alive_triangles -= c.removed_triangles.len();
        self.level += 1;
        true
    }

    /// Undoes the last collapse (a vertex split); `false` at level 0.
    pub fn refine(&mut self) -> bool {
        if self.level == 0 {
            return false;
        }
        self.level -= 1;
        let c = &self.collapses[self.level];
        self.positions[c.kept as usize] = c.kept_before;
        for &t in &c.removed_triangles {
            self.tri_alive[t as usize] = true;
        }
        for &(t, k) in &c.changed_corners {
            self.triangles[t as usize][k as usize] = c.removed;
        }
        self.alive_triangles += c.removed_triangles.len();
        true
    }

    /// Moves to `level` collapses (clamped to the recorded number) by collapses or splits.
    pub fn set_level(&mut self, level: usize) {
        let level = level.min(self.collapses.len());
        while self.level < level && self.coarsen() {}
        while self.level > level && self.refine() {}
    }

    /// The smallest level with at most `triangles` triangles (the coarsest level if none).
    pub fn level_for_triangles(&self, triangles: usize) -> usize {
        let mut count = self.triangles.len();
        for (i, c) in self.collapses.iter().enumerate() {
            if count <= triangles {
                return i;
            }
            count -= c.removed_triangles.len();
        }
        self.collapses.len()
    }

    /// The mesh at the current level: the full vertex list of the input (removed vertices keep
    /// their last position and are simply unused) and the alive triangles in input order.
    pub fn mesh(&self) -> TriMesh {
        TriMesh {
            positions: self.positions.clone(),
            triangles: self
                .triangles
                .iter()
                .zip(&self.tri_alive)
                .filter(|(_, &a)| a)
                .map(|(&t, _)| t)
                .collect(),
            normals: None,
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
struct Entry {
    cost: f64,
    keep: u32,
    remove: u32,
    pos: DVec3,
    ver_keep: u32,
    ver_remove: u32,
}

impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on cost, ties by vertex ids for a deterministic order.
        o.cost
            .total_cmp(&self.cost)
            .then_with(|| o.keep.cmp(&self.keep))
            .then_with(|| o.remove.cmp(&self.remove))
    }
}

/// The neighbours of a vertex with the number of alive triangles on each edge to them.
struct EdgeUses(Vec<(u32, u32)>);

impl EdgeUses {
    fn get(&self, w: u32) -> Option<u32> {
        self.0.iter().find(|e| e.0 == w).map(|e| e.1)
    }

    fn any_boundary(&self) -> bool {
        self.0.iter().any(|e| e.1 == 1)
    }

    fn neighbours(&self) -> impl Iterator<Item = u32> + '_ {
        self.0.iter().map(|e| e.0)
    }
}

/// Rounds of re-queuing before the simplifier gives up on the target.
const MAX_ROUNDS: u32 = 64;

struct State<'a> {
    opt: &'a SimplifyOptions,
    pos: Vec<DVec3>,
    pos32: Vec<Vec3>,
    tris: Vec<[u32; 3]>,
    tri_alive: Vec<bool>,
    incident: Vec<Vec<u32>>,
    quadric: Vec<Quadric>,
    version: Vec<u32>,
    vertex_alive: Vec<bool>,
    locked: Vec<bool>,
    rejected_flips: usize,
    rejected_topology: usize,
}

impl State<'_> {
    /// Neighbours of `v` and, per neighbour, how many alive triangles hold the edge.
    fn edge_uses(&self, v: u32) -> EdgeUses {
        // A vertex has a handful of neighbours: a linear list beats hashing here.
        let mut m: Vec<(u32, u32)> = Vec::with_capacity(12);
        for &t in &self.incident[v as usize] {
            let tri = self.tris[t as usize];
            let mut seen = [u32::MAX; 3];
            for (k, &w) in tri.iter().enumerate() {
                if w != v && !seen.contains(&w) {
                    seen[k] = w;
                    match m.iter_mut().find(|e| e.0 == w) {
                        Some(e) => e.1 += 1,
                        None => m.push((w, 1)),
                    }
                }
            }
        }
        EdgeUses(m)
    }

    fn is_boundary(&self, v: u32) -> bool {
        self.edge_uses(v).any_boundary()
    }

    fn evaluate(&self, u: u32, v: u32) -> Option<Entry> {
        if self.locked[u as usize] && self.locked[v as usize] {
            return None;
        }
        let (bu, bv) = (self.is_boundary(u), self.is_boundary(v));
        let mut forced: Option<u32> = None;
        if self.locked[u as usize] {
            forced = Some(u);
        } else if self.locked[v as usize] {
            forced = Some(v);
        } else if self.opt.preserve_boundary && bu != bv {
            forced = Some(if bu { u } else { v });
        }
        let q = self.quadric[u as usize].sum(&self.quadric[v as usize]);
        let (pu, pv) = (self.pos[u as usize], self.pos[v as usize]);
        let (keep, remove, pos) = match (forced, self.opt.placement) {
            (Some(k), _) => (k, if k == u { v } else { u }, self.pos[k as usize]),
            (None, Placement::HalfEdge) => {
                if q.eval(pu) <= q.eval(pv) {
                    (u, v, pu)
                } else {
                    (v, u, pv)
                }
            }
            (None, Placement::Optimal) => {
                let x = q.minimizer(0.5 * (pu + pv));
                // Positions are stored in f32: evaluate where the vertex will really be.
                (u.min(v), u.max(v), x.as_vec3().as_dvec3())
            }
        };
        Some(Entry {
            cost: q.eval(pos),
            keep,
            remove,
            pos,
            ver_keep: self.version[keep as usize],
            ver_remove: self.version[remove as usize],
        })
    }

    /// Topology and flip checks for collapsing `remove` into `keep` at `pos`.
    fn allowed(&mut self, keep: u32, remove: u32, pos: DVec3) -> bool {
        let nk = self.edge_uses(keep);
        let nr = self.edge_uses(remove);
        let Some(shared) = nk.get(remove) else {
            return false;
        };
        // More than two triangles on the edge: only a balanced multi-edge (see `simplify`)
        // gets here, and all its triangles go with the collapse.
        if shared > 4 {
            self.rejected_topology += 1;
            return false;
        }
        // Link condition: the common neighbours are exactly the opposite corners of the
        // triangles on the edge.
        let mut opposite = HashSet::new();
        for &t in &self.incident[keep as usize] {
            let tri = self.tris[t as usize];
            if tri.contains(&remove) {
                for &w in &tri {
                    if w != keep && w != remove {
                        opposite.insert(w);
                    }
                }
            }
        }
        let common = nk
            .neighbours()
            .filter(|&w| w != remove && nr.get(w).is_some())
            .count();
        if common != opposite.len() {
            self.rejected_topology += 1;
            return false;
        }
        let boundary_edge = shared == 1;
        let bk = nk.any_boundary();
        let br = nr.any_boundary();
        if bk && br && !boundary_edge {
            self.rejected_topology += 1;
            return false;
        }
        // Two degree-3 interior vertices on one edge are a tetrahedron: collapsing it would
        // leave two coincident triangles.
        if !bk && !br && nk.0.len() <= 3 && nr.0.len() <= 3 {
            self.rejected_topology += 1;
            return false;
        }
        for (v, other) in [(keep, remove), (remove, keep)] {
            for &t in &self.incident[v as usize] {
                let tri = self.tris[t as usize];
                if tri.contains(&other) || repeats_index(tri) {
                    continue;
                }
                let p = tri.map(|w| self.pos[w as usize]);
                let old = (p[1] - p[0]).cross(p[2] - p[0]);
                let q = tri.map(|w| if w == v { pos } else { self.pos[w as usize] });
                let new = (q[1] - q[0]).cross(q[2] - q[0]);
                let (lo, ln) = (old.length(), new.length());
                if lo == 0.0 {
                    continue;
                }
                if ln <= 1e-12 * lo || old.dot(new) < self.opt.min_normal_cos * lo * ln {
                    self.rejected_flips += 1;
                    return false;
                }
            }
        }
        true
    }

    fn collapse(&mut self, e: &Entry, round: u32) -> Collapse {
        let (keep, remove) = (e.keep, e.remove);
        let kept_before = self.pos32[keep as usize];
        let mut removed_triangles = Vec::new();
        let mut changed_corners = Vec::new();
        for &t in &self.incident[remove as usize] {
            let tri = &mut self.tris[t as usize];
            if tri.contains(&keep) {
                self.tri_alive[t as usize] = false;
                removed_triangles.push(t);
            } else {
                for (k, w) in tri.iter_mut().enumerate() {
                    if *w == remove {
                        *w = keep;
                        changed_corners.push((t, k as u8));
                    }
                }
            }
        }
        removed_triangles.sort_unstable();
        let moved: Vec<u32> = self.incident[remove as usize]
            .iter()
            .copied()
            .filter(|&t| self.tri_alive[t as usize])
            .collect();
        let alive = &self.tri_alive;
        self.incident[keep as usize].retain(|&t| alive[t as usize]);
        self.incident[keep as usize].extend(moved);
        self.incident[remove as usize].clear();
        for &t in &removed_triangles {
            for w in self.tris[t as usize] {
                if w != keep && w != remove {
                    let alive = &self.tri_alive;
                    self.incident[w as usize].retain(|&x| alive[x as usize]);
                }
            }
        }
        let q = self.quadric[remove as usize];
        self.quadric[keep as usize].add(&q);
        self.pos[keep as usize] = e.pos;
        self.pos32[keep as usize] = e.pos.as_vec3();
        self.vertex_alive[remove as usize] = false;
        self.version[keep as usize] += 1;
        self.version[remove as usize] += 1;
        // The corners opposite the collapsed edge lost a triangle: their boundary status and
        // forced placements may have changed, so their queued edges are evaluated again.
        for &t in &removed_triangles {
            for w in self.tris[t as usize] {
                if w != keep && w != remove {
                    self.version[w as usize] += 1;
                }
            }
        }
        Collapse {
            kept: keep,
            removed: remove,
            kept_before,
            kept_after: self.pos32[keep as usize],
            removed_triangles,
            changed_corners,
            cost: e.cost,
            round,
        }
    }
}

/// Simplifies `mesh` by edge collapses until a target of `options` is met (or nothing more
/// can collapse) and returns the progressive mesh at that coarsest level.
pub fn simplify(mesh: &TriMesh, options: &SimplifyOptions) -> Result<ProgressiveMesh> {
    mesh.validate()?;
    for (name, w) in [
        ("boundary_weight", options.boundary_weight),
        ("crease_weight", options.crease_weight),
    ] {
        if !(w >= 0.0 && w.is_finite()) {
            return Err(Error::InvalidParameter {
                name,
                value: w.to_string(),
                expected: "a finite number >= 0",
            });
        }
    }
    if let Some(e) = options.max_error {
        if e.is_nan() || e < 0.0 {
            return Err(Error::InvalidParameter {
                name: "max_error",
                value: e.to_string(),
                expected: "a number >= 0",
            });
        }
    }
    let n = mesh.positions.len();
    let pos: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let mut quadric = vec![Quadric::default(); n];
    let mut incident = vec![Vec::new(); n];
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    let mut normals = Vec::with_capacity(mesh.triangles.len());
    let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
    let diag = f64::from((hi - lo).length()).max(f64::MIN_POSITIVE);
    for (t, &tri) in mesh.triangles.iter().enumerate() {
        let mut seen = Vec::with_capacity(3);
        for &v in &tri {
            if !seen.contains(&v) {
                seen.push(v);
                incident[v as usize].push(t as u32);
            }
        }
        let p = tri.map(|v| pos[v as usize]);
        let c = (p[1] - p[0]).cross(p[2] - p[0]);
        let area = 0.5 * c.length();
        normals.push(c.normalize_or_zero());
        if repeats_index(tri) || area == 0.0 {
            continue;
        }
        let nrm = c / (2.0 * area);
        // Without area weighting the weight is 1 per plane; scale by the squared diagonal so
        // both kinds of weight have the same units and the boundary weight means the same.
        let w = if options.area_weighted {
            area
        } else {
            diag * diag * 1e-4
        };
        let q = Quadric::plane(nrm, -nrm.dot(p[0]), w);
        for &v in &tri {
            quadric[v as usize].add(&q);
        }
        for k in 0..3 {
            edges
                .entry(edge_key(tri[k], tri[(k + 1) % 3]))
                .or_default()
                .push(t as u32);
        }
    }
    let mut locked = vec![false; n];
    let crease_cos = options
        .crease_angle_deg
        .map(|a| f64::from(a).to_radians().cos());
    for (&(a, b), faces) in &edges {
        let (pa, pb) = (pos[a as usize], pos[b as usize]);
        let len2 = pa.distance_squared(pb);
        match faces.len() {
            1 => {
                if options.preserve_boundary {
                    let fn_ = normals[faces[0] as usize];
                    let m = (pb - pa).cross(fn_).normalize_or_zero();
                    let w = options.boundary_weight
                        * if options.area_weighted {
                            len2
                        } else {
                            diag * diag * 1e-4
                        };
                    let q = Quadric::plane(m, -m.dot(pa), w);
                    quadric[a as usize].add(&q);
                    quadric[b as usize].add(&q);
                }
            }
            2 => {
                if let Some(cc) = crease_cos {
                    let (n1, n2) = (normals[faces[0] as usize], normals[faces[1] as usize]);
                    if n1.dot(n2) < cc {
                        let m = (n1 + n2).normalize_or_zero();
                        let w = options.crease_weight
                            * if options.area_weighted {
                                len2
                            } else {
                                diag * diag * 1e-4
                            };
                        let q = Quadric::plane(m, -m.dot(pa), w);
                        quadric[a as usize].add(&q);
                        quadric[b as usize].add(&q);
                    }
                }
            }
            _ => {
                // A fin or T-joint (the edge traversed more often one way than the other) has
                // no consistent surface to simplify: its vertices stay. An edge traversed
                // equally often both ways is a closed surface touching itself, as where the
                // dragon's holes were patched with repeated triangles of both windings; it is
                // treated as interior.
                let forward = faces
                    .iter()
                    .filter(|&&t| {
                        let tri = mesh.triangles[t as usize];
                        (0..3).any(|k| tri[k] == a && tri[(k + 1) % 3] == b)
                    })
                    .count();
                if 2 * forward != faces.len() {
                    locked[a as usize] = true;
                    locked[b as usize] = true;
                }
            }
        }
    }
    let mut st = State {
        opt: options,
        pos,
        pos32: mesh.positions.clone(),
        tris: mesh.triangles.clone(),
        tri_alive: vec![true; mesh.triangles.len()],
        incident,
        quadric,
        version: vec![0; n],
        vertex_alive: vec![true; n],
        locked,
        rejected_flips: 0,
        rejected_topology: 0,
    };
    let mut alive_tris = mesh.triangles.len();
    let target = options.target_triangles.unwrap_or(0);
    let mut collapses = Vec::new();
    let mut round = 0u32;
    let mut edge_list: Vec<(u32, u32)> = edges.keys().copied().collect();
    edge_list.sort_unstable();
    loop {
        let mut heap: BinaryHeap<Entry> = edge_list
            .iter()
            .filter_map(|&(a, b)| st.evaluate(a, b))
            .collect();
        let before = collapses.len();
        let mut stop = false;
        let mut last_cost = 0.0f64;
        while alive_tris > target {
            let Some(e) = heap.pop() else {
                break;
            };
            if !st.vertex_alive[e.keep as usize]
                || !st.vertex_alive[e.remove as usize]
                || st.version[e.keep as usize] != e.ver_keep
                || st.version[e.remove as usize] != e.ver_remove
            {
                continue;
            }
            if options.max_error.is_some_and(|m| e.cost > m) {
                stop = true;
                break;
            }
            // An edge cheaper than the last collapse was refused before and became possible
            // through a change around it; it waits for the next round, which keeps the costs
            // of a round non-decreasing.
            if e.cost < last_cost - 1e-12 * last_cost.abs() {
                continue;
            }
            if !st.allowed(e.keep, e.remove, e.pos) {
                continue;
            }
            let c = st.collapse(&e, round);
            alive_tris -= c.removed_triangles.len();
            last_cost = c.cost;
            let mut touched: Vec<u32> = vec![e.keep];
            for &t in &c.removed_triangles {
                touched.extend(st.tris[t as usize].iter().filter(|&&w| w != e.remove));
            }
            collapses.push(c);
            touched.sort_unstable();
            touched.dedup();
            for v in touched {
                let neighbours: Vec<u32> = st.edge_uses(v).neighbours().collect();
                for w in neighbours {
                    if let Some(x) = st.evaluate(v, w) {
                        heap.push(x);
                    }
                }
            }
        }
        let progress = collapses.len() > before;
        if stop || alive_tris <= target || !progress || round >= MAX_ROUNDS {
            break;
        }
        // The queue ran dry: edges refused earlier may be allowed now.
        round += 1;
        let mut set = HashSet::new();
        for (t, tri) in st.tris.iter().enumerate() {
            if st.tri_alive[t] {
                for k in 0..3 {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    if a != b {
                        set.insert(edge_key(a, b));
                    }
                }
            }
        }
        edge_list = set.into_iter().collect();
        edge_list.sort_unstable();
    }
    let mut pm = ProgressiveMesh {
        positions: mesh.positions.clone(),
        triangles: mesh.triangles.clone(),
        tri_alive: vec![true; mesh.triangles.len()],
        level: 0,
        alive_triangles: mesh.triangles.len(),
        collapses,
        rejected_flips: st.rejected_flips,
        rejected_topology: st.rejected_topology,
    };
    pm.set_level(pm.collapses.len());
    Ok(pm)
}

/// Discrete levels of detail (8.5.3, static simplification): one simplification down to the
/// smallest fraction, then the level with at most `fraction × triangles` for each fraction
/// (clamped to 0..=1), as meshes on the input's vertex list.
pub fn lod_chain(
    mesh: &TriMesh,
    fractions: &[f32],
    options: &SimplifyOptions,
) -> Result<Vec<TriMesh>> {
    let n = mesh.triangles.len();
    let targets: Vec<usize> = fractions
        .iter()
        .map(|f| (f64::from(f.clamp(0.0, 1.0)) * n as f64).round() as usize)
        .collect();
    let smallest = targets.iter().copied().min().unwrap_or(n);
    let mut o = *options;
    o.target_triangles = Some(smallest);
    let mut pm = simplify(mesh, &o)?;
    Ok(targets
        .iter()
        .map(|&t| {
            let level = pm.level_for_triangles(t);
            pm.set_level(level);
            pm.mesh()
        })
        .collect())
}

/// Distance from `p` to triangle `(a, b, c)` (C. Ericson, "Real-Time Collision Detection",
/// 5.1.5, closest point by Voronoi regions).
pub fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).length();
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).length();
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (p - (a + ab * v + ac * w)).length()
}

/// Uniform grid over a mesh's triangles for nearest-surface queries.
struct SurfaceGrid<'a> {
    mesh: &'a TriMesh,
    lo: DVec3,
    cell: f64,
    dims: [i64; 3],
    cells: HashMap<(i64, i64, i64), Vec<u32>>,
}

impl<'a> SurfaceGrid<'a> {
    fn new(mesh: &'a TriMesh, lo: DVec3, hi: DVec3) -> Self {
        let ext = (hi - lo).max(DVec3::splat(1e-12));
        let n = mesh.triangles.len().max(1) as f64;
        let cell = (ext.x * ext.y * ext.z / n)
            .cbrt()
            .max(ext.max_element() / 256.0);
        let dims = [
            (ext.x / cell).ceil() as i64 + 1,
            (ext.y / cell).ceil() as i64 + 1,
            (ext.z / cell).ceil() as i64 + 1,
        ];
        let mut g = SurfaceGrid {
            mesh,
            lo,
            cell,
            dims,
            cells: HashMap::new(),
        };
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let p = tri.map(|v| mesh.positions[v as usize].as_dvec3());
            let (a, b) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            let (ca, cb) = (g.coord(a), g.coord(b));
            for x in ca.0..=cb.0 {
                for y in ca.1..=cb.1 {
                    for z in ca.2..=cb.2 {
                        g.cells.entry((x, y, z)).or_default().push(t as u32);
                    }
                }
            }
        }
        g
    }

    fn coord(&self, p: DVec3) -> (i64, i64, i64) {
        let q = ((p - self.lo) / self.cell).floor();
        (
            (q.x as i64).clamp(0, self.dims[0] - 1),
            (q.y as i64).clamp(0, self.dims[1] - 1),
            (q.z as i64).clamp(0, self.dims[2] - 1),
        )
    }

    fn distance(&self, p: DVec3) -> f64 {
        let c = self.coord(p);
        let mut best = f64::INFINITY;
        let max_r = self.dims.iter().copied().max().unwrap_or(1);
        for r in 0..=max_r {
            // Everything outside the cube of radius r is at least r cells away.
            if best <= (r as f64 - 1.0).max(0.0) * self.cell {
                break;
            }
            for x in c.0 - r..=c.0 + r {
                for y in c.1 - r..=c.1 + r {
                    for z in c.2 - r..=c.2 + r {
                        let on_shell =
                            (x - c.0).abs() == r || (y - c.1).abs() == r || (z - c.2).abs() == r;
                        if !on_shell {
                            continue;
                        }
                        if let Some(list) = self.cells.get(&(x, y, z)) {
                            for &t in list {
                                let tri = self.mesh.triangles[t as usize];
                                let q = tri.map(|v| self.mesh.positions[v as usize].as_dvec3());
                                best = best.min(point_triangle_distance(p, q[0], q[1], q[2]));
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

/// Largest distance from samples of `from` (its used vertices, triangle centroids and edge
/// midpoints) to the surface of `to`.
pub fn one_sided_distance(from: &TriMesh, to: &TriMesh) -> f64 {
    let bounds = |m: &TriMesh| m.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
    let (a0, a1) = bounds(from);
    let (b0, b1) = bounds(to);
    let grid = SurfaceGrid::new(to, a0.min(b0).as_dvec3(), a1.max(b1).as_dvec3());
    let mut worst = 0.0f64;
    for tri in &from.triangles {
        let p = tri.map(|v| from.positions[v as usize].as_dvec3());
        let samples = [
            p[0],
            p[1],
            p[2],
            (p[0] + p[1] + p[2]) / 3.0,
            0.5 * (p[0] + p[1]),
            0.5 * (p[1] + p[2]),
            0.5 * (p[2] + p[0]),
        ];
        for s in samples {
            worst = worst.max(grid.distance(s));
        }
    }
    worst
}

/// Symmetric Hausdorff distance between two meshes, sampled at vertices, centroids and edge
/// midpoints of both (an estimate from below of the exact one).
pub fn hausdorff_distance(a: &TriMesh, b: &TriMesh) -> f64 {
    one_sided_distance(a, b).max(one_sided_distance(b, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_decomposition_reconstructs_the_matrix() {
        let m = DMat3::from_cols(
            DVec3::new(4.0, 1.0, -2.0),
            DVec3::new(1.0, 3.0, 0.5),
            DVec3::new(-2.0, 0.5, 5.0),
        );
        let (values, v) = symmetric_eigen(m);
        let d = DMat3::from_diagonal(DVec3::from(values));
        let back = v * d * v.transpose();
        for (a, b) in back.to_cols_array().iter().zip(m.to_cols_array()) {
            assert!((a - b).abs() < 1e-9, "{back} vs {m}");
        }
        // Orthonormal eigenvectors.
        let id = v.transpose() * v;
        assert!((id - DMat3::IDENTITY)
            .to_cols_array()
            .iter()
            .all(|x| x.abs() < 1e-9));
    }

    #[test]
    fn minimizer_of_a_full_rank_quadric_solves_the_normal_equations() {
        let mut q = Quadric::plane(DVec3::new(1.0, 0.0, 0.0), -1.0, 1.0);
        q.add(&Quadric::plane(
            DVec3::new(0.0, 1.0, 1.0).normalize(),
            -2.0,
            3.0,
        ));
        q.add(&Quadric::plane(
            DVec3::new(0.0, 1.0, -1.0).normalize(),
            0.5,
            2.0,
        ));
        let x = q.minimizer(DVec3::ZERO);
        // Each plane passes through the minimiser (three independent planes meet in a point).
        assert!(q.eval(x) < 1e-12, "{}", q.eval(x));
        for d in [DVec3::X, DVec3::Y, DVec3::Z] {
            assert!(q.eval(x + d * 1e-3) > q.eval(x));
        }
    }
}
