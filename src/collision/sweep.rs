//! Dynamic collision against a solid BSP (SPEC C4, section 7.3): a point, sphere, vertical
//! cylinder or convex hull moving from `p0` to `p1`, tested by shifting every plane on the fly
//! by the shape's extent (dynamic plane shifting) and running HitCheckBSP (listing 7.1).
//!
//! # The model
//!
//! The tree is a polygon-aligned BSP (the builder of [`super::bsp`]) over closed meshes: a leaf
//! reached from the back of its parent is a *solid cell*, a convex region
//! `⋂ {x : nᵢ · x + dᵢ ≤ 0}` of its ancestors' half-spaces. The negative half-space of each
//! plane is solid, as in the text. A shape of reference point `p` overlaps the half-space
//! `n · x + d ≤ 0` exactly when `n · p + d − h(−n) ≤ 0`, and `n · x + d ≥ 0` when
//! `n · p + d + h(n) ≥ 0`, where `h(u) = max over the shape of u · (s − p)` is its support
//! function ([`Shape::support`]). So a swept shape becomes a swept point against shifted
//! planes, which HitCheckBSP clips the segment by, the solid side's shift being `h(−n)` and the
//! empty side's `h(n)`; the two clipped segments overlap, as the text notes.
//!
//! The shifted cell contains the cell's true Minkowski sum with the shape, so the answer is
//! *conservative*: never later than the exact first contact, exact for a point and for contacts
//! on a face, early near edges and corners where shifted planes stick out. Bevel planes
//! ([`Bevels`]) are extra planes through a cell's sharp edges (and optionally corners) that
//! bound how far they stick out.
//!
//! Solids must be closed, consistently oriented (counter-clockwise seen from outside) and must
//! not overlap each other: with overlapping solids the inside of one is classified by the
//! other's faces and some cells come out wrong. Touching is fine.
//!
//! # Reading the text
//!
//! Listing 7.1 as printed cannot work and is implemented as the algorithm it describes:
//! - line 3, `if(not isSolidCell(N)) return FALSE`, would return at every inner node; the
//!   test meant is "`N` is an empty leaf";
//! - line 13 clips the outside part by the plane "shift out" again; it needs the plane shifted
//!   the other way (into the solid), or the two parts would not overlap as the text says;
//! - line 14 assigns `hit =`, which forgets a hit found on the negative side when the positive
//!   side has none; it must be `hit = hit or …`.
//!
//! Equations 7.2 and 7.4 give the shape's extreme point towards `+n`, the empty side; the plane
//! whose negative side is solid must be moved by the extreme point towards `−n` (7.3's rule for
//! `t_z` does pick that side). The two agree for shapes symmetric about `p₀`, like the sphere;
//! see [`cylinder_touch_point`] and [`Shape::support`].

use glam::{DVec3, Vec3};

use super::bsp::{build_raw, BspOptions, RawNode};
use super::polygon::{DPlane, PolygonMesh};
use super::ray::Plane;
use super::{check_finite, Error, Result};

/// A moving shape, positioned by a reference point that travels from `p0` to `p1`.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The reference point alone.
    Point,
    /// A ball centred on the reference point: planes shifted by ±`radius`.
    Sphere {
        /// Radius, ≥ 0.
        radius: f32,
    },
    /// A vertical (+z axis) cylinder whose bottom disc is centred on the reference point, as in
    /// figure 7.3(a).
    Cylinder {
        /// Radius, ≥ 0.
        radius: f32,
        /// Height above the reference point, ≥ 0.
        height: f32,
    },
    /// The convex hull of `points`, given relative to the reference point (equation 7.2's
    /// `vᵢ − p₀`).
    Hull {
        /// Hull vertices relative to the reference point; at least one. Interior points may be
        /// included, they only cost time.
        points: Vec<Vec3>,
    },
}

impl Shape {
    /// Fails with [`Error::InvalidParameter`], [`Error::NonFinite`] or [`Error::EmptyHull`] for a
    /// shape no query can use.
    pub fn validate(&self) -> Result<()> {
        let non_negative = |what, v: f32| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    what,
                    value: f64::from(v),
                    expected: "a finite length ≥ 0",
                })
            }
        };
        match self {
            Shape::Point => Ok(()),
            Shape::Sphere { radius } => non_negative("sphere radius", *radius),
            Shape::Cylinder { radius, height } => {
                non_negative("cylinder radius", *radius)?;
                non_negative("cylinder height", *height)
            }
            Shape::Hull { points } => {
                if points.is_empty() {
                    return Err(Error::EmptyHull);
                }
                points
                    .iter()
                    .try_for_each(|&p| check_finite("hull vertex", p))
            }
        }
    }

    /// The support function `h(u) = max over the shape of u · (s − p₀)` for a unit `u`: how far
    /// a plane with normal `u` must move to touch the shape.
    ///
    /// - sphere: `r`;
    /// - convex hull: `max uᵢ · (vᵢ − p₀)`, equation 7.2;
    /// - cylinder: `|u · (t − p₀)|` of equation 7.3 with `t` the touching rim point of
    ///   equation 7.4, i.e. `max(0, h u_z) + r √(u_x² + u_y²)` (see [`cylinder_touch_point`]).
    ///
    /// A plane `n · x + d = 0` with the solid behind it is shifted by `support(−n)`.
    pub fn support(&self, u: Vec3) -> f32 {
        self.support64(u.as_dvec3()) as f32
    }

    fn support64(&self, u: DVec3) -> f64 {
        match self {
            Shape::Point => 0.0,
            Shape::Sphere { radius } => f64::from(*radius),
            Shape::Cylinder { radius, height } => {
                (f64::from(*height) * u.z).max(0.0)
                    + f64::from(*radius) * (u.x * u.x + u.y * u.y).sqrt()
            }
            Shape::Hull { points } => points
                .iter()
                .map(|p| u.dot(p.as_dvec3()))
                .fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// Equation 7.4 (with 7.3's choice of `t_z`): the point `t − p₀` of a vertical cylinder (bottom
/// centre `p₀`, radius `r`, height `h`) that first touches a plane with unit normal `n` whose
/// solid side is behind it, i.e. the shape's extreme point towards `−n`.
///
/// `t_z` is the bottom when `n_z > 0`, else the top; when `n_x = n_y = 0` the disc's centre;
/// otherwise the rim point `−r (n_x, n_y) / √(n_x² + n_y²)`. The textbook prints the rim point
/// with a `+` sign; with the `t_z` rule and the solid behind the plane, the touching rim point
/// is on the side facing the solid, hence `−` (the absolute value of 7.3 hides the difference
/// only when `n_z > 0`).
pub fn cylinder_touch_point(radius: f32, height: f32, n: Vec3) -> Vec3 {
    let z = if n.z > 0.0 { 0.0 } else { height };
    let horizontal = (n.x * n.x + n.y * n.y).sqrt();
    if horizontal == 0.0 {
        Vec3::new(0.0, 0.0, z)
    } else {
        Vec3::new(-radius * n.x / horizontal, -radius * n.y / horizontal, z)
    }
}

/// Which bevel planes are added to the solid cells (section 7.3, last paragraph).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bevels {
    /// None: shifted planes meeting at a sharp edge stick out without bound.
    None,
    /// The textbook's: a plane through every cell edge whose two faces meet at an exterior
    /// angle over 90°, with the mean of their normals. A sharp edge then sticks out at most
    /// `√2` times the shift instead of `1 / cos(α/2)`.
    Edges,
    /// [`Bevels::Edges`] and, at every corner where two of its faces meet at over 90°, a
    /// plane with the mean of the corner's face normals and one facing against the mean of its
    /// edges (when that plane supports the cell), which cap needle-like corners. Not in the
    /// textbook; on the random scenes of the tests it keeps a sphere's early hit within `r` of
    /// the solid where [`Bevels::Edges`] alone allows about `3r`.
    EdgesAndCorners,
}

/// How to build a [`SolidBsp`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidBspOptions {
    /// The polygon BSP's options (splitter choice, seed, epsilon).
    pub bsp: BspOptions,
    /// Bevel planes.
    pub bevels: Bevels,
}

impl Default for SolidBspOptions {
    fn default() -> Self {
        Self {
            bsp: BspOptions::default(),
            bevels: Bevels::Edges,
        }
    }
}

/// The first contact of a swept shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepHit {
    /// Segment parameter in `[0, 1]`: the reference point is at `p0 + t (p1 − p0)`.
    pub t: f32,
    /// The reference point's position at the impact (the textbook's `p_impact`).
    pub point: Vec3,
    /// Unit normal of the shifted plane the segment entered the solid through (pointing out of
    /// the solid, possibly a bevel plane); `None` when the shape already overlaps at `p0`.
    pub normal: Option<Vec3>,
}

/// Shape of a built solid BSP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolidBspStats {
    /// Nodes, bevel nodes and leaves included.
    pub nodes: usize,
    /// Solid cells.
    pub solid_cells: usize,
    /// Bevel planes added.
    pub bevels: usize,
    /// Deepest leaf below the bevels.
    pub depth: usize,
}

#[derive(Clone, Copy, Debug)]
enum Node {
    Empty,
    Solid,
    Split {
        plane: DPlane,
        front: u32,
        back: u32,
    },
}

/// A solid-leaf BSP tree built from closed polygon meshes, with bevel planes, for dynamic
/// collision (section 7.3).
#[derive(Clone, Debug)]
pub struct SolidBsp {
    nodes: Vec<Node>,
    stats: SolidBspStats,
}

impl SolidBsp {
    /// Builds the tree. Fails with [`Error::OpenMesh`] unless `mesh` is closed, and like
    /// [`super::PolygonBsp::build`] otherwise. A mesh without usable polygons gives a tree that
    /// is empty everywhere.
    pub fn build(mesh: &PolygonMesh, options: &SolidBspOptions) -> Result<Self> {
        mesh.check_closed()?;
        let raw = build_raw(mesh, &options.bsp)?;
        let mut nodes: Vec<Node> = raw
            .nodes
            .iter()
            .map(|n| match *n {
                RawNode::Leaf { solid: true } => Node::Solid,
                RawNode::Leaf { solid: false } => Node::Empty,
                RawNode::Split {
                    plane, front, back, ..
                } => Node::Split { plane, front, back },
            })
            .collect();
        let mut stats = SolidBspStats {
            depth: raw.stats.depth,
            ..SolidBspStats::default()
        };
        let diag = mesh
            .bounds()
            .map_or(1.0, |b| f64::from(b.diagonal()).max(1e-30));
        let center = mesh.bounds().map_or(DVec3::ZERO, |b| b.center().as_dvec3());
        let cells = solid_cells(&nodes);
        stats.solid_cells = cells.len();
        if options.bevels != Bevels::None {
            let geom_eps = 1e-9 * diag + raw.eps;
            let world = (
                center - DVec3::splat(2.0 * diag),
                center + DVec3::splat(2.0 * diag),
            );
            for (leaf, path) in cells {
                let bevels = bevel_planes(&path, world, geom_eps, options.bevels);
                stats.bevels += bevels.len();
                // Each bevel plane supports the cell, so the cell stays on its back and only
                // the shifted version of the cell shrinks.
                let mut below = leaf;
                for plane in bevels {
                    let empty = nodes.len() as u32;
                    nodes.push(Node::Empty);
                    let solid = nodes.len() as u32;
                    nodes.push(Node::Solid);
                    nodes[below as usize] = Node::Split {
                        plane,
                        front: empty,
                        back: solid,
                    };
                    below = solid;
                }
            }
        }
        stats.nodes = nodes.len();
        Ok(Self { nodes, stats })
    }

    /// Node counts, solid cells, bevels and depth.
    pub fn stats(&self) -> SolidBspStats {
        self.stats
    }

    /// Every solid cell, bevel planes included, as the planes whose negative sides it is the
    /// intersection of: `cell = ⋂ {x : normal · x + d ≤ 0}`. For inspection and for checking
    /// [`SolidBsp::sweep`] against a brute-force clip over all cells.
    pub fn solid_cells(&self) -> Vec<Vec<Plane>> {
        solid_cells(&self.nodes)
            .into_iter()
            .map(|(_, path)| path.into_iter().map(DPlane::to_plane).collect())
            .collect()
    }

    /// Whether `shape` at `position` overlaps the solid (as the shifted planes see it, so
    /// conservatively near edges and corners).
    pub fn overlaps(&self, shape: &Shape, position: Vec3) -> Result<bool> {
        Ok(self.sweep(shape, position, position)?.is_some())
    }

    /// HitCheckBSP (listing 7.1): the first point of the segment `p0 → p1` at which `shape`
    /// touches the solid, or `None` when it moves freely. A shape that already overlaps at
    /// `p0` hits at `t = 0`.
    ///
    /// The recursion of the listing runs on an explicit stack, so deep trees cannot overflow
    /// the call stack; its line 11 (`v1 = p_impact`) becomes "every pending segment ends at
    /// the best impact so far", which is the same truncation applied to all later siblings.
    /// The segment is closed: touching counts.
    ///
    /// Fails with [`Error::NonFinite`] for NaN/infinite ends and like [`Shape::validate`].
    pub fn sweep(&self, shape: &Shape, p0: Vec3, p1: Vec3) -> Result<Option<SweepHit>> {
        check_finite("sweep start p0", p0)?;
        check_finite("sweep end p1", p1)?;
        shape.validate()?;
        let (start, w) = (p0.as_dvec3(), (p1 - p0).as_dvec3());
        let mut best_t = f64::INFINITY;
        let mut best_normal: Option<DVec3> = None;
        // (node, segment start, segment end, normal of the plane that set the start)
        let mut stack: Vec<(u32, f64, f64, Option<DVec3>)> = vec![(0, 0.0, 1.0, None)];
        while let Some((i, ta, tb, entry)) = stack.pop() {
            let tb = tb.min(best_t);
            if ta > tb {
                continue;
            }
            match self.nodes[i as usize] {
                Node::Empty => {}
                Node::Solid => {
                    // Listing 7.1 line 5: p_impact = v0.
                    if ta < best_t {
                        best_t = ta;
                        best_normal = entry;
                    }
                }
                Node::Split { plane, front, back } => {
                    let a = plane.dist(start);
                    let b = plane.n.dot(w);
                    // clipLineInside: the part in the solid side, the plane shifted out.
                    let inside = clip_le(a - shape.support64(-plane.n), b, ta, tb);
                    // clipLineOutside: the part in the empty side, the plane shifted the
                    // other way; the two parts overlap.
                    let outside = clip_le(-(a + shape.support64(plane.n)), -b, ta, tb);
                    let back_task = inside.map(|(s, e, entered)| {
                        (back, s, e, if entered { Some(plane.n) } else { entry })
                    });
                    let front_task = outside.map(|(s, e, entered)| {
                        (front, s, e, if entered { Some(-plane.n) } else { entry })
                    });
                    // Visit the side the segment starts in first (popped first): its impacts
                    // are earlier and cut the other side's segment short.
                    let start_in_back = a + b * ta < 0.0;
                    let (near, far) = if start_in_back {
                        (back_task, front_task)
                    } else {
                        (front_task, back_task)
                    };
                    stack.extend(far);
                    stack.extend(near);
                }
            }
        }
        if best_t > 1.0 {
            return Ok(None);
        }
        Ok(Some(SweepHit {
            t: best_t as f32,
            point: (start + w * best_t).as_vec3(),
            normal: best_normal.map(|n| n.as_vec3()),
        }))
    }
}

/// Clips `[ta, tb]` to `c + m t ≤ 0`; `Some((start, end, whether the plane moved the start))`.
fn clip_le(c: f64, m: f64, ta: f64, tb: f64) -> Option<(f64, f64, bool)> {
    if m == 0.0 {
        return (c <= 0.0).then_some((ta, tb, false));
    }
    let t = -c / m;
    let (s, e, entered) = if m > 0.0 {
        (ta, tb.min(t), false)
    } else if t > ta {
        (t, tb, true)
    } else {
        (ta, tb, false)
    };
    (s <= e).then_some((s, e, entered))
}

/// Every solid leaf with the half-spaces (`n · x + d ≤ 0`) of its ancestors, in root-to-leaf
/// order. Iterative so that deep trees are no risk.
fn solid_cells(nodes: &[Node]) -> Vec<(u32, Vec<DPlane>)> {
    let mut cells = Vec::new();
    let mut path: Vec<DPlane> = Vec::new();
    let mut stack: Vec<(u32, usize, Option<DPlane>)> = vec![(0, 0, None)];
    while let Some((i, depth, half_space)) = stack.pop() {
        path.truncate(depth);
        path.extend(half_space);
        match nodes[i as usize] {
            Node::Empty => {}
            Node::Solid => cells.push((i, path.clone())),
            Node::Split { plane, front, back } => {
                stack.push((front, path.len(), Some(plane.flipped())));
                stack.push((back, path.len(), Some(plane)));
            }
        }
    }
    cells
}

/// A face of a cell polytope: its corners and which half-space made it (`None` for the world
/// box that bounds the computation).
struct Face {
    corners: Vec<DVec3>,
    plane: Option<usize>,
}

/// The convex cell `⋂ {n · x + d ≤ 0}` cut out of the world box, as faces.
fn cell_polytope(halfspaces: &[DPlane], world: (DVec3, DVec3), eps: f64) -> Vec<Face> {
    let (lo, hi) = world;
    let corner = |i: usize| {
        DVec3::new(
            if i & 1 != 0 { hi.x } else { lo.x },
            if i & 2 != 0 { hi.y } else { lo.y },
            if i & 4 != 0 { hi.z } else { lo.z },
        )
    };
    let boxes = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    let mut faces: Vec<Face> = boxes
        .iter()
        .map(|f| Face {
            corners: f.iter().map(|&i| corner(i)).collect(),
            plane: None,
        })
        .collect();
    for (k, h) in halfspaces.iter().enumerate() {
        let mut cap: Vec<DVec3> = Vec::new();
        let mut kept = Vec::with_capacity(faces.len() + 1);
        for face in faces {
            let n = face.corners.len();
            let dist: Vec<f64> = face.corners.iter().map(|&c| h.dist(c)).collect();
            let mut out = Vec::with_capacity(n + 1);
            for i in 0..n {
                let j = (i + 1) % n;
                let (a, b) = (face.corners[i], face.corners[j]);
                if dist[i] <= eps {
                    out.push(a);
                    if dist[i] >= -eps {
                        cap.push(a);
                    }
                }
                if (dist[i] < -eps && dist[j] > eps) || (dist[i] > eps && dist[j] < -eps) {
                    let p = a + (b - a) * (dist[i] / (dist[i] - dist[j]));
                    out.push(p);
                    cap.push(p);
                }
            }
            if out.len() >= 3 {
                kept.push(Face {
                    corners: out,
                    plane: face.plane,
                });
            }
        }
        faces = kept;
        if faces.is_empty() {
            return faces;
        }
        if let Some(ring) = convex_ring(&cap, h.n, eps) {
            faces.push(Face {
                corners: ring,
                plane: Some(k),
            });
        }
    }
    faces
}

/// Points of one plane ordered around their centroid, duplicates dropped; `None` for fewer
/// than three distinct points.
fn convex_ring(points: &[DVec3], normal: DVec3, eps: f64) -> Option<Vec<DVec3>> {
    let mut unique: Vec<DVec3> = Vec::new();
    for &p in points {
        if unique.iter().all(|q| q.distance(p) > eps) {
            unique.push(p);
        }
    }
    if unique.len() < 3 {
        return None;
    }
    let centroid = unique.iter().copied().sum::<DVec3>() / unique.len() as f64;
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    unique.sort_by(|a, b| {
        let (da, db) = (*a - centroid, *b - centroid);
        da.dot(v)
            .atan2(da.dot(u))
            .total_cmp(&db.dot(v).atan2(db.dot(u)))
    });
    Some(unique)
}

/// Bevel planes of one solid cell (section 7.3): through each edge (and, for
/// [`Bevels::EdgesAndCorners`], each corner) where faces meet at an exterior angle over 90°.
fn bevel_planes(path: &[DPlane], world: (DVec3, DVec3), eps: f64, which: Bevels) -> Vec<DPlane> {
    let faces = cell_polytope(path, world, eps);
    let real: Vec<&Face> = faces.iter().filter(|f| f.plane.is_some()).collect();
    let plane_of = |f: &Face| f.plane.map(|k| path[k]);
    let mut bevels: Vec<DPlane> = Vec::new();
    let add = |n: DVec3, through: DVec3, bevels: &mut Vec<DPlane>| {
        let Some(n) = n.try_normalize() else { return };
        let plane = DPlane {
            n,
            d: -n.dot(through),
        };
        let duplicate = path
            .iter()
            .chain(bevels.iter())
            .any(|q| q.n.dot(n) > 1.0 - 1e-9 && (q.d - plane.d).abs() <= eps);
        if !duplicate {
            bevels.push(plane);
        }
    };
    // Exterior angle over 90° ⇔ the outward normals make an obtuse angle.
    let sharp = |a: DVec3, b: DVec3| a.dot(b) < -1e-9;
    for (i, fi) in real.iter().enumerate() {
        let Some(pi) = plane_of(fi) else { continue };
        for fj in real.iter().skip(i + 1) {
            let Some(pj) = plane_of(fj) else { continue };
            if !sharp(pi.n, pj.n) {
                continue;
            }
            let shared: Vec<DVec3> = fi
                .corners
                .iter()
                .copied()
                .filter(|&c| pj.dist(c).abs() <= eps)
                .collect();
            let edge = shared
                .iter()
                .flat_map(|&a| shared.iter().map(move |&b| (a, b)));
            if let Some((a, _)) = edge
                .filter(|(a, b)| a.distance(*b) > eps)
                .max_by(|x, y| x.0.distance(x.1).total_cmp(&y.0.distance(y.1)))
            {
                add(pi.n + pj.n, a, &mut bevels);
            }
        }
    }
    if which == Bevels::EdgesAndCorners {
        let mut corners: Vec<DVec3> = Vec::new();
        for f in &real {
            for &c in &f.corners {
                if corners.iter().all(|q| q.distance(c) > eps) {
                    corners.push(c);
                }
            }
        }
        for c in corners {
            let normals: Vec<DVec3> = real
                .iter()
                .filter_map(|f| plane_of(f))
                .filter(|p| p.dist(c).abs() <= eps)
                .map(|p| p.n)
                .collect();
            let any_sharp = normals
                .iter()
                .enumerate()
                .any(|(i, &a)| normals[i + 1..].iter().any(|&b| sharp(a, b)));
            if normals.len() < 3 || !any_sharp {
                continue;
            }
            add(normals.iter().copied().sum(), c, &mut bevels);
            // The mean normal can be nearly perpendicular to a needle's axis; the plane facing
            // against the mean of the corner's edges caps the needle itself, when it supports
            // the cell (every edge leaves the corner behind it).
            let edges: Vec<DVec3> = real
                .iter()
                .filter_map(|f| {
                    let n = f.corners.len();
                    let i = f.corners.iter().position(|q| q.distance(c) <= eps)?;
                    Some([f.corners[(i + 1) % n] - c, f.corners[(i + n - 1) % n] - c])
                })
                .flatten()
                .filter_map(|e| e.try_normalize())
                .collect();
            let axis = -edges.iter().copied().sum::<DVec3>();
            if let Some(m) = axis.try_normalize() {
                if edges.iter().all(|e| e.dot(m) <= 1e-9) {
                    add(m, c, &mut bevels);
                }
            }
        }
    }
    bevels
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn unit_box() -> SolidBsp {
        let m =
            PolygonMesh::cuboid(Vec3::ZERO, Vec3::ONE, Quat::IDENTITY).expect("valid test input");
        SolidBsp::build(&m, &SolidBspOptions::default()).expect("valid test input")
    }

    #[test]
    fn sphere_hits_a_face_at_the_analytic_time() {
        let bsp = unit_box();
        let hit = bsp
            .sweep(
                &Shape::Sphere { radius: 0.5 },
                Vec3::new(-5.0, 0.2, 0.1),
                Vec3::new(5.0, 0.2, 0.1),
            )
            .expect("valid test input")
            .expect("valid test input");
        // Centre reaches x = −1.5 after 3.5 of 10 units.
        assert!((hit.t - 0.35).abs() < 1e-6, "{hit:?}");
        assert_eq!(hit.normal, Some(-Vec3::X));
    }

    #[test]
    fn cylinder_touch_point_matches_its_support() {
        for n in [
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(0.6, 0.0, -0.8),
            Vec3::Z,
            -Vec3::Z,
        ] {
            let t = cylinder_touch_point(0.5, 2.0, n);
            let shape = Shape::Cylinder {
                radius: 0.5,
                height: 2.0,
            };
            assert!((n.dot(t).abs() - shape.support(-n)).abs() < 1e-6, "{n}");
        }
    }

    #[test]
    fn box_cells_get_no_bevels_but_a_wedge_does() {
        assert_eq!(unit_box().stats().bevels, 0);
        // A wedge: its sloped face meets the bottom at 45° inside, 135° outside.
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        let polys = vec![
            vec![0, 1, 2],
            vec![3, 5, 4],
            vec![0, 3, 4, 1],
            vec![1, 4, 5, 2],
            vec![0, 2, 5, 3],
        ];
        let m = PolygonMesh::new(p, polys).expect("valid test input");
        m.check_closed().expect("valid test input");
        let bsp = SolidBsp::build(&m, &SolidBspOptions::default()).expect("valid test input");
        assert_eq!(bsp.stats().bevels, 2, "{:?}", bsp.stats());
    }
}
