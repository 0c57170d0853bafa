//! The polygon-aligned BSP tree (SPEC C3, section 7.2.2, figure 7.2): each node's plane is the
//! plane of one of the polygons, the others are split by it, and a traversal that always
//! visits the far side of the eye first yields an exact back-to-front order for the painter's
//! algorithm.
//!
//! # Epsilon policy
//!
//! Splitting and classification run in f64. A point whose signed distance from a plane is within
//! `ε = BspOptions::epsilon × (diagonal of the mesh's bounding box)` is *on* the plane. A polygon
//! with every corner on the plane is coplanar and stays at the node (both facings); one with
//! corners strictly on both sides is split, the corners that are on going to both pieces and a
//! new corner being made only on edges whose ends are strictly on opposite sides. So no piece
//! is thinner than ε, and pieces of one polygon tile it without gaps.

use glam::{DVec3, Vec3};

use super::polygon::{DPlane, PolygonMesh};
use super::{check_finite, Error, Result};

/// The deepest a polygon BSP may be. Builds are iterative, so this is a guard against runaway
/// input rather than against the stack; a convex solid needs one level per face.
pub const BSP_MAX_DEPTH: usize = 1 << 16;

/// How to build a polygon-aligned BSP tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BspOptions {
    /// k: how many polygons are tried as the splitter at each node, chosen at random; the one
    /// crossed by the fewest others wins (the least-crossed criterion; the textbook reports 5
    /// as enough for a 1000-polygon scene). At least 1.
    pub candidates: usize,
    /// Seed of the candidate choice: equal seeds give equal trees.
    pub seed: u64,
    /// The on-plane tolerance, relative to the mesh's bounding-box diagonal (see the module's
    /// epsilon policy).
    pub epsilon: f64,
    /// Crossings of a candidate are counted over at most this many polygons of the node,
    /// evenly spaced, so that large nodes cost O(k · sample) to plan instead of O(k · n).
    pub crossing_sample: usize,
}

impl Default for BspOptions {
    fn default() -> Self {
        Self {
            candidates: 5,
            seed: 0x00c0_11de,
            epsilon: 1e-5,
            crossing_sample: 1024,
        }
    }
}

impl BspOptions {
    fn validate(&self) -> Result<()> {
        if self.candidates == 0 {
            return Err(Error::InvalidParameter {
                what: "BspOptions::candidates",
                value: 0.0,
                expected: "at least 1 candidate",
            });
        }
        if self.crossing_sample == 0 {
            return Err(Error::InvalidParameter {
                what: "BspOptions::crossing_sample",
                value: 0.0,
                expected: "at least 1 polygon",
            });
        }
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "BspOptions::epsilon",
                value: self.epsilon,
                expected: "a finite tolerance ≥ 0",
            });
        }
        Ok(())
    }
}

/// A piece of an input polygon as stored in the tree: the whole polygon or a part cut off by
/// splitting planes, with the same winding and plane as its source.
#[derive(Clone, Debug, PartialEq)]
pub struct BspPiece {
    /// Index of the source polygon in the [`PolygonMesh`].
    pub source: u32,
    /// The piece's corners, counter-clockwise seen from the front like the source.
    pub vertices: Vec<Vec3>,
}

/// Shape of a built tree.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BspStats {
    /// Nodes, leaves included.
    pub nodes: usize,
    /// Leaves.
    pub leaves: usize,
    /// Deepest leaf (the root is depth 0).
    pub depth: usize,
    /// Pieces stored (≥ the usable polygons).
    pub pieces: usize,
    /// How many times a polygon was cut in two.
    pub splits: usize,
}

/// A fragment while building: corners and the source polygon's plane.
#[derive(Clone, Debug)]
pub(crate) struct Frag {
    pub source: u32,
    pub corners: Vec<DVec3>,
    pub plane: DPlane,
}

#[derive(Clone, Debug)]
pub(crate) enum RawNode {
    Split {
        plane: DPlane,
        /// Range of the coplanar pieces in `RawTree::pieces`.
        first: usize,
        count: usize,
        front: u32,
        back: u32,
    },
    /// A leaf; `solid` when reached from the back of its parent (inside a closed mesh).
    Leaf { solid: bool },
}

#[derive(Clone, Debug)]
pub(crate) struct RawTree {
    pub nodes: Vec<RawNode>,
    pub pieces: Vec<Frag>,
    pub eps: f64,
    pub stats: BspStats,
}

enum Side {
    On,
    Front,
    Back,
    Spanning,
}

fn classify(plane: &DPlane, corners: &[DVec3], eps: f64) -> Side {
    let (mut front, mut back) = (false, false);
    for &c in corners {
        let d = plane.dist(c);
        front |= d > eps;
        back |= d < -eps;
    }
    match (front, back) {
        (false, false) => Side::On,
        (true, false) => Side::Front,
        (false, true) => Side::Back,
        (true, true) => Side::Spanning,
    }
}

/// Cuts a spanning polygon into its front and back pieces (see the module's epsilon policy).
fn split(plane: &DPlane, corners: &[DVec3], eps: f64) -> (Vec<DVec3>, Vec<DVec3>) {
    let n = corners.len();
    let dist: Vec<f64> = corners.iter().map(|&c| plane.dist(c)).collect();
    let side = |d: f64| {
        if d > eps {
            1
        } else if d < -eps {
            -1
        } else {
            0
        }
    };
    let (mut front, mut back) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
    for i in 0..n {
        let j = (i + 1) % n;
        let (a, b) = (corners[i], corners[j]);
        let (sa, sb) = (side(dist[i]), side(dist[j]));
        if sa >= 0 {
            front.push(a);
        }
        if sa <= 0 {
            back.push(a);
        }
        if sa * sb < 0 {
            let t = dist[i] / (dist[i] - dist[j]);
            let p = a + (b - a) * t;
            front.push(p);
            back.push(p);
        }
    }
    (front, back)
}

/// SplitMix64: a tiny, well-mixed generator, enough to pick splitter candidates reproducibly
/// without a dependency.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// The least-crossed splitter among `k` random candidates; ties go to the better balanced one.
fn choose_splitter(frags: &[Frag], opts: &BspOptions, rng: &mut SplitMix64, eps: f64) -> usize {
    let n = frags.len();
    let candidates: Vec<usize> = if n <= opts.candidates {
        (0..n).collect()
    } else {
        (0..opts.candidates).map(|_| rng.below(n)).collect()
    };
    if candidates.len() == 1 {
        return candidates[0];
    }
    let sample = opts.crossing_sample.min(n);
    let mut best = (usize::MAX, usize::MAX, 0usize);
    for &c in &candidates {
        let plane = frags[c].plane;
        let (mut crossed, mut front, mut back) = (0usize, 0usize, 0usize);
        for s in 0..sample {
            let f = &frags[s * n / sample];
            match classify(&plane, &f.corners, eps) {
                Side::Spanning => crossed += 1,
                Side::Front => front += 1,
                Side::Back => back += 1,
                Side::On => {}
            }
        }
        let score = (crossed, front.abs_diff(back), c);
        if (score.0, score.1) < (best.0, best.1) {
            best = score;
        }
    }
    best.2
}

/// Builds the tree shared by [`PolygonBsp`] and the solid BSP of [`super::sweep`]. Iterative,
/// so deep trees (a convex solid has one level per face) cannot overflow the stack.
pub(crate) fn build_raw(mesh: &PolygonMesh, opts: &BspOptions) -> Result<RawTree> {
    opts.validate()?;
    let diag = mesh.bounds().map_or(0.0, |b| f64::from(b.diagonal()));
    let eps = opts.epsilon * diag;
    let frags: Vec<Frag> = mesh
        .usable()
        .map(|(source, corners, plane)| Frag {
            source,
            corners,
            plane,
        })
        .collect();
    let mut rng = SplitMix64(opts.seed);
    let mut tree = RawTree {
        nodes: vec![RawNode::Leaf { solid: false }],
        pieces: Vec::new(),
        eps,
        stats: BspStats::default(),
    };
    // (node, fragments, depth, solid if it turns out empty)
    let mut stack = vec![(0u32, frags, 0usize, false)];
    while let Some((node, frags, depth, solid)) = stack.pop() {
        if frags.is_empty() {
            tree.nodes[node as usize] = RawNode::Leaf { solid };
            tree.stats.leaves += 1;
            tree.stats.depth = tree.stats.depth.max(depth);
            continue;
        }
        if depth >= BSP_MAX_DEPTH {
            return Err(Error::TreeTooDeep {
                depth,
                limit: BSP_MAX_DEPTH,
            });
        }
        let chosen = choose_splitter(&frags, opts, &mut rng, eps);
        let plane = frags[chosen].plane;
        let first = tree.pieces.len();
        let (mut front, mut back) = (Vec::new(), Vec::new());
        for f in frags {
            match classify(&plane, &f.corners, eps) {
                Side::On => tree.pieces.push(f),
                Side::Front => front.push(f),
                Side::Back => back.push(f),
                Side::Spanning => {
                    let (fc, bc) = split(&plane, &f.corners, eps);
                    tree.stats.splits += 1;
                    for (corners, list) in [(fc, &mut front), (bc, &mut back)] {
                        if corners.len() >= 3 {
                            list.push(Frag {
                                source: f.source,
                                corners,
                                plane: f.plane,
                            });
                        }
                    }
                }
            }
        }
        let front_node = tree.nodes.len() as u32;
        let back_node = front_node + 1;
        tree.nodes.push(RawNode::Leaf { solid: false });
        tree.nodes.push(RawNode::Leaf { solid: true });
        tree.nodes[node as usize] = RawNode::Split {
            plane,
            first,
            count: tree.pieces.len() - first,
            front: front_node,
            back: back_node,
        };
        stack.push((back_node, back, depth + 1, true));
        stack.push((front_node, front, depth + 1, false));
    }
    tree.stats.nodes = tree.nodes.len();
    tree.stats.pieces = tree.pieces.len();
    Ok(tree)
}

/// A polygon-aligned BSP tree over a [`PolygonMesh`] (section 7.2.2).
#[derive(Clone, Debug)]
pub struct PolygonBsp {
    nodes: Vec<RawNode>,
    pieces: Vec<BspPiece>,
    eps: f64,
    stats: BspStats,
}

impl PolygonBsp {
    /// Builds the tree: splitters by the least-crossed criterion among
    /// [`BspOptions::candidates`] random candidates, recursively until every polygon (or piece
    /// of one) lies on a node's plane. A mesh without usable polygons gives a single empty leaf.
    ///
    /// Fails with [`Error::InvalidParameter`] for bad options and [`Error::TreeTooDeep`] past
    /// [`BSP_MAX_DEPTH`].
    pub fn build(mesh: &PolygonMesh, options: &BspOptions) -> Result<Self> {
        let raw = build_raw(mesh, options)?;
        let pieces = raw
            .pieces
            .iter()
            .map(|f| BspPiece {
                source: f.source,
                vertices: f.corners.iter().map(|c| c.as_vec3()).collect(),
            })
            .collect();
        Ok(Self {
            nodes: raw.nodes,
            pieces,
            eps: raw.eps,
            stats: raw.stats,
        })
    }

    /// Every piece, in node order.
    pub fn pieces(&self) -> &[BspPiece] {
        &self.pieces
    }

    /// Node counts, depth, pieces and splits.
    pub fn stats(&self) -> BspStats {
        self.stats
    }

    /// The absolute on-plane tolerance the tree was built with (see the module's epsilon
    /// policy).
    pub fn epsilon(&self) -> f64 {
        self.eps
    }

    /// Every piece, in an exact back-to-front order seen from `eye`, for the painter's
    /// algorithm with the depth test off: at each node the side of the plane away from the eye
    /// comes first, then the node's own pieces, then the eye's side. A later piece is never
    /// behind an earlier one along a ray from the eye. (A piece behind the eye's back is
    /// still listed; clipping is the renderer's job.)
    ///
    /// Fails with [`Error::NonFinite`] for a NaN or infinite eye.
    pub fn back_to_front(&self, eye: Vec3) -> Result<Vec<&BspPiece>> {
        self.ordered(eye, true)
    }

    /// Exactly the reverse of [`PolygonBsp::back_to_front`]: nearest first.
    pub fn front_to_back(&self, eye: Vec3) -> Result<Vec<&BspPiece>> {
        self.ordered(eye, false)
    }

    fn ordered(&self, eye: Vec3, back_first: bool) -> Result<Vec<&BspPiece>> {
        check_finite("eye", eye)?;
        let eye = eye.as_dvec3();
        enum Task {
            Node(u32),
            Emit(usize, usize),
        }
        let mut order = Vec::with_capacity(self.pieces.len());
        let mut stack = vec![Task::Node(0)];
        while let Some(task) = stack.pop() {
            match task {
                Task::Emit(first, count) => {
                    let coplanar = self.pieces[first..first + count].iter();
                    // Reversed too, so that one order is exactly the other backwards.
                    if back_first {
                        order.extend(coplanar);
                    } else {
                        order.extend(coplanar.rev());
                    }
                }
                Task::Node(i) => {
                    if let RawNode::Split {
                        plane,
                        first,
                        count,
                        front,
                        back,
                    } = self.nodes[i as usize]
                    {
                        // The eye's side is drawn last; an eye on the plane sees the two sides
                        // through disjoint rays, so either order is exact there.
                        let eye_in_front = plane.dist(eye) >= 0.0;
                        let (far, near) = if eye_in_front {
                            (back, front)
                        } else {
                            (front, back)
                        };
                        let (first_drawn, last_drawn) =
                            if back_first { (far, near) } else { (near, far) };
                        // A stack pops in reverse.
                        stack.push(Task::Node(last_drawn));
                        stack.push(Task::Emit(first, count));
                        stack.push(Task::Node(first_drawn));
                    }
                }
            }
        }
        Ok(order)
    }
}

/// A polygon-aligned BSP tree over a triangle mesh answering nearest-hit ray queries
/// (`ashlar ray --accel bsp`): the ray visits the nodes in the order it crosses their planes,
/// each visited node's triangles are tested exactly (Möller–Trumbore on the source triangle,
/// so hits equal brute force), and subtrees beyond the best hit so far are skipped.
pub struct TriangleBsp<'m> {
    mesh: &'m super::ray::TriangleMesh,
    bsp: PolygonBsp,
}

impl<'m> TriangleBsp<'m> {
    /// Builds the tree over the mesh's triangles (polygon ids are triangle ids).
    pub fn build(mesh: &'m super::ray::TriangleMesh, options: &BspOptions) -> Result<Self> {
        let polygons = PolygonMesh::from_triangles(mesh)?;
        Ok(Self {
            mesh,
            bsp: PolygonBsp::build(&polygons, options)?,
        })
    }

    /// The tree.
    pub fn tree(&self) -> &PolygonBsp {
        &self.bsp
    }
}

impl super::ray::RayCast for TriangleBsp<'_> {
    fn nearest_hit(&self, ray: &super::ray::Ray) -> Option<super::ray::Hit> {
        let origin = ray.origin().as_dvec3();
        let direction = ray.direction().as_dvec3();
        let t_max = f64::from(ray.max_distance());
        // Pieces may reach the tree's on-plane tolerance across their node's plane (they are
        // only cut where an edge crosses strictly), so every plane test allows that distance;
        // along the ray it is distance / |n·d|. Extra visits cost time, not correctness.
        let eps = self.bsp.eps.max(1e-9) * 4.0;
        let mut best: Option<super::ray::Hit> = None;
        let mut stack = vec![(0u32, 0.0f64, t_max)];
        while let Some((node, t0, t1)) = stack.pop() {
            if best.is_some_and(|b| t0 > f64::from(b.t)) {
                continue;
            }
            let RawNode::Split {
                plane,
                first,
                count,
                front,
                back,
            } = self.bsp.nodes[node as usize]
            else {
                continue;
            };
            for piece in &self.bsp.pieces[first..first + count] {
                if let Some(hit) = self.mesh.intersect_triangle(ray, piece.source) {
                    best = super::ray::nearer(best, hit);
                }
            }
            let d0 = plane.dist(origin);
            let dd = plane.n.dot(direction);
            let at_start = d0 + dd * t0;
            let (near, far) = if at_start >= 0.0 {
                (front, back)
            } else {
                (back, front)
            };
            if at_start.abs() <= eps || dd.abs() * (t1 - t0) <= 2.0 * eps {
                // Starting on the plane, or running along it: both sides, whole interval.
                stack.push((far, t0, t1));
                stack.push((near, t0, t1));
                continue;
            }
            let t_plane = -d0 / dd;
            let t_slack = eps / dd.abs();
            if t_plane >= t0 - t_slack && t_plane <= t1 + t_slack {
                stack.push((far, (t_plane - t_slack).max(t0), t1));
                stack.push((near, t0, (t_plane + t_slack).min(t1)));
            } else {
                stack.push((near, t0, t1));
            }
        }
        best
    }

    fn bounds(&self) -> Option<super::ray::Aabb> {
        super::ray::RayCast::bounds(self.mesh)
    }
}
