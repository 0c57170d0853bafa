//! T5: view-dependent terrain from a heightfield with a binary triangle tree (8.5.3,
//! "Nézőpont-függő egyszerűsítés", fig. 8.9).
//!
//! * The grid is tiled by square patches of `P × P` cells (`P` a power of two), each two right
//!   isosceles root triangles sharing the patch diagonal. A triangle splits by joining the
//!   midpoint of its hypotenuse to the opposite corner (fig. 8.9), down to half grid cells.
//!   `P` need not divide the grid: the largest whole number of patches is covered, centred, and
//!   the rows and columns left over at the edges (at most `P − 1` in each direction) are not
//!   part of the mesh ([`TerrainLod::covered`] says which).
//! * Error bounds (the text's "hibahatár"): for every bintree triangle, the largest vertical
//!   distance between a grid sample inside it and the triangle's plane, made nested by taking
//!   the maximum with the children's bounds, so that a triangle's bound is never below its
//!   descendants' and the "wedge" of the triangle ± bound holds all the terrain under it.
//! * Screen-space error: the bound divided by the distance from the camera to the wedge's
//!   bounding box, times `viewport_height / (2 tan(fov_y / 2))`, in pixels; a triangle splits
//!   while that exceeds the threshold.
//! * Crack-free output: splits follow ROAM's forced-split rule (M. Duchaineau et al., "ROAMing
//!   Terrain: Real-time Optimally Adapting Meshes", IEEE Visualization 1997): a triangle only
//!   splits together with its base neighbour across the hypotenuse (a diamond), first forcing
//!   that neighbour's own split when it is coarser, so no vertex ever lies on a neighbour's
//!   edge (no T-junctions).
//! * Each call refines from the roots (the split half of ROAM; its merge queue for frame-to-
//!   frame coherence is not implemented) and returns the leaves as an indexed mesh with y up,
//!   x east and z south, in the heightfield's units.

use std::path::Path;

use glam::{IVec2, Vec2, Vec3};

use super::{Error, Result, TriMesh};

/// A regular grid of heights.
#[derive(Debug, Clone, PartialEq)]
pub struct Heightfield {
    /// Samples along x (columns).
    pub width: usize,
    /// Samples along z (rows).
    pub height: usize,
    /// Row-major heights, `width × height`.
    pub heights: Vec<f32>,
    /// Grid spacing along x and z, in the heights' units.
    pub cell: Vec2,
}

impl Heightfield {
    /// Reads a greyscale PNG (16-bit or 8-bit) whose values are heights, with grid spacing
    /// `cell` (x, z).
    pub fn from_png(path: impl AsRef<Path>, cell: Vec2) -> Result<Self> {
        let path = path.as_ref();
        let img = image::open(path).map_err(|source| Error::Image {
            path: path.to_path_buf(),
            source,
        })?;
        let (w, h) = (img.width() as usize, img.height() as usize);
        let heights: Vec<f32> = match &img {
            image::DynamicImage::ImageLuma16(g) => g.pixels().map(|p| f32::from(p.0[0])).collect(),
            image::DynamicImage::ImageLuma8(g) => g.pixels().map(|p| f32::from(p.0[0])).collect(),
            other => {
                return Err(Error::Heightfield {
                    path: path.to_path_buf(),
                    found: format!("{:?} pixels", other.color()),
                    expected: "16-bit or 8-bit greyscale",
                })
            }
        };
        let field = Heightfield {
            width: w,
            height: h,
            heights,
            cell,
        };
        if w < 2 || h < 2 {
            return Err(Error::Heightfield {
                path: path.to_path_buf(),
                found: format!("{w}×{h} samples"),
                expected: "at least 2×2 samples",
            });
        }
        Ok(field)
    }

    /// Height at grid point `(x, z)`.
    pub fn get(&self, x: i32, z: i32) -> f32 {
        self.heights[z as usize * self.width + x as usize]
    }

    /// World position of grid point `(x, z)`.
    pub fn position(&self, x: i32, z: i32) -> Vec3 {
        Vec3::new(
            x as f32 * self.cell.x,
            self.get(x, z),
            z as f32 * self.cell.y,
        )
    }

    /// Largest vertical distance between the grid samples inside the triangle with grid
    /// corners `c` (boundary included) and the plane through its three corners.
    pub fn max_deviation(&self, c: [IVec2; 3]) -> f32 {
        let lo = c[0].min(c[1]).min(c[2]);
        let hi = c[0].max(c[1]).max(c[2]);
        let h = c.map(|p| self.get(p.x, p.y));
        let d = (c[1] - c[0]).perp_dot(c[2] - c[0]);
        if d == 0 {
            return 0.0;
        }
        let mut worst = 0.0f32;
        for z in lo.y..=hi.y {
            for x in lo.x..=hi.x {
                let p = IVec2::new(x, z);
                // Barycentric weights times the doubled area, exact in integers.
                let w0 = (c[1] - p).perp_dot(c[2] - p);
                let w1 = (c[2] - p).perp_dot(c[0] - p);
                let w2 = (c[0] - p).perp_dot(c[1] - p);
                let inside = if d > 0 {
                    w0 >= 0 && w1 >= 0 && w2 >= 0
                } else {
                    w0 <= 0 && w1 <= 0 && w2 <= 0
                };
                if inside {
                    let plane = (w0 as f32 * h[0] + w1 as f32 * h[1] + w2 as f32 * h[2]) / d as f32;
                    worst = worst.max((self.get(x, z) - plane).abs());
                }
            }
        }
        worst
    }
}

/// The viewer for the screen-space error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainCamera {
    /// Eye position in the terrain's world units.
    pub position: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Viewport height, pixels.
    pub viewport_height: f32,
}

impl TerrainCamera {
    /// Pixels per world unit of error at distance 1.
    pub fn pixels_per_unit(&self) -> f32 {
        self.viewport_height / (2.0 * (0.5 * self.fov_y).tan())
    }
}

/// One leaf of the refined bintree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainLeaf {
    /// Grid corners: apex, left, right (counter-clockwise seen from above).
    pub corners: [IVec2; 3],
    /// Nested error bound of the triangle (height units).
    pub error: f32,
    /// That bound projected to the screen, pixels.
    pub projected: f32,
    /// Whether the triangle is a half grid cell (cannot split further).
    pub finest: bool,
}

/// A refined terrain.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainLod {
    /// The leaves as an indexed mesh (vertices only where a leaf has a corner).
    pub mesh: TriMesh,
    /// Grid coordinates of each mesh vertex.
    pub grid: Vec<IVec2>,
    /// Leaves, in the order of `mesh.triangles`.
    pub leaves: Vec<TerrainLeaf>,
    /// Covered grid rectangle: lowest and highest grid point (inclusive).
    pub covered: (IVec2, IVec2),
}

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone, Copy)]
struct Node {
    apex: IVec2,
    left: IVec2,
    right: IVec2,
    root: u32,
    heap: u32,
    child: u32,
    left_nb: u32,
    right_nb: u32,
    base_nb: u32,
}

/// Precomputed bintree over a heightfield: the patches and every triangle's error bound.
#[derive(Debug, Clone)]
pub struct Bintree {
    field: Heightfield,
    patch: i32,
    origin: IVec2,
    patches: IVec2,
    /// Per root, nested error bounds by heap index (root 1, children `2i`, `2i + 1`).
    errors: Vec<Vec<f32>>,
}

fn can_split(n: &Node) -> bool {
    let s = n.left + n.right;
    s.x % 2 == 0 && s.y % 2 == 0 && (n.left - n.right).abs().max_element() > 1
}

fn children(n: &Node) -> (Node, Node) {
    let m = (n.left + n.right) / 2;
    let c0 = Node {
        apex: m,
        left: n.apex,
        right: n.left,
        heap: n.heap * 2,
        child: NONE,
        left_nb: NONE,
        right_nb: NONE,
        base_nb: NONE,
        ..*n
    };
    let c1 = Node {
        apex: m,
        left: n.right,
        right: n.apex,
        heap: n.heap * 2 + 1,
        ..c0
    };
    (c0, c1)
}

impl Bintree {
    /// Builds the patches and error bounds; `patch` cells per patch side, a power of two ≥ 2.
    pub fn new(field: Heightfield, patch: usize) -> Result<Self> {
        if patch < 2 || !patch.is_power_of_two() || patch > 1 << 14 {
            return Err(Error::InvalidParameter {
                name: "patch",
                value: patch.to_string(),
                expected: "a power of two from 2 to 16384",
            });
        }
        if field.heights.len() != field.width * field.height
            || field.width < 2
            || field.height < 2
            || field.width > i32::MAX as usize / 2
            || field.height > i32::MAX as usize / 2
        {
            return Err(Error::InvalidParameter {
                name: "heightfield",
                value: format!(
                    "{}×{} with {} heights",
                    field.width,
                    field.height,
                    field.heights.len()
                ),
                expected: "at least 2×2 samples and width × height heights",
            });
        }
        if let Some(i) = field.heights.iter().position(|h| !h.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "heightfield",
                value: format!("height {} at sample {i}", field.heights[i]),
                expected: "finite heights",
            });
        }
        if !(field.cell.x > 0.0 && field.cell.y > 0.0 && field.cell.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "heightfield cell",
                value: format!("{}", field.cell),
                expected: "a finite spacing > 0 along x and z",
            });
        }
        let p = patch as i32;
        let (cw, ch) = (field.width as i32 - 1, field.height as i32 - 1);
        let patches = IVec2::new(cw / p, ch / p);
        if patches.x == 0 || patches.y == 0 {
            return Err(Error::InvalidParameter {
                name: "patch",
                value: patch.to_string(),
                expected: "at most the heightfield's cells along each side",
            });
        }
        let origin = IVec2::new((cw - patches.x * p) / 2, (ch - patches.y * p) / 2);
        let mut tree = Bintree {
            field,
            patch: p,
            origin,
            patches,
            errors: Vec::new(),
        };
        let roots = tree.roots();
        let depth = 2 * patch.trailing_zeros();
        for r in &roots {
            let mut e = vec![0.0f32; 1 << (depth + 1)];
            tree.fill_errors(r, &mut e);
            tree.errors.push(e);
        }
        Ok(tree)
    }

    /// The heightfield.
    pub fn field(&self) -> &Heightfield {
        &self.field
    }

    /// Covered grid rectangle (inclusive corners).
    pub fn covered(&self) -> (IVec2, IVec2) {
        (self.origin, self.origin + self.patches * self.patch)
    }

    fn fill_errors(&self, n: &Node, e: &mut [f32]) -> f32 {
        let own = self.field.max_deviation([n.apex, n.left, n.right]);
        let mut bound = own;
        if can_split(n) {
            let (c0, c1) = children(n);
            bound = bound
                .max(self.fill_errors(&c0, e))
                .max(self.fill_errors(&c1, e));
        }
        e[n.heap as usize] = bound;
        bound
    }

    /// The two roots of every patch, linked to each other and to the neighbouring patches.
    fn roots(&self) -> Vec<Node> {
        let (px, pz) = (self.patches.x, self.patches.y);
        let p = self.patch;
        let mut out = Vec::with_capacity((2 * px * pz) as usize);
        let id = |x: i32, z: i32, b: i32| (2 * (z * px + x) + b) as u32;
        for z in 0..pz {
            for x in 0..px {
                let o = self.origin + IVec2::new(x * p, z * p);
                let (c00, c10, c01, c11) = (
                    o,
                    o + IVec2::new(p, 0),
                    o + IVec2::new(0, p),
                    o + IVec2::new(p, p),
                );
                // A: apex at the north-west corner; B: apex at the south-east corner. Their
                // left legs run along the west/east patch edges, right legs along north/south.
                let a = Node {
                    apex: c00,
                    left: c01,
                    right: c10,
                    root: id(x, z, 0),
                    heap: 1,
                    child: NONE,
                    left_nb: if x > 0 { id(x - 1, z, 1) } else { NONE },
                    right_nb: if z > 0 { id(x, z - 1, 1) } else { NONE },
                    base_nb: id(x, z, 1),
                };
                let b = Node {
                    apex: c11,
                    left: c10,
                    right: c01,
                    root: id(x, z, 1),
                    heap: 1,
                    child: NONE,
                    left_nb: if x + 1 < px { id(x + 1, z, 0) } else { NONE },
                    right_nb: if z + 1 < pz { id(x, z + 1, 0) } else { NONE },
                    base_nb: id(x, z, 0),
                };
                out.push(a);
                out.push(b);
            }
        }
        out
    }

    fn bound(&self, n: &Node) -> f32 {
        self.errors[n.root as usize][n.heap as usize]
    }

    fn projected(&self, n: &Node, camera: &TerrainCamera) -> f32 {
        let e = self.bound(n);
        if e == 0.0 {
            return 0.0;
        }
        let ps = [n.apex, n.left, n.right].map(|c| self.field.position(c.x, c.y));
        let lo = ps[0].min(ps[1]).min(ps[2]) - Vec3::new(0.0, e, 0.0);
        let hi = ps[0].max(ps[1]).max(ps[2]) + Vec3::new(0.0, e, 0.0);
        let closest = camera.position.clamp(lo, hi);
        let d = camera.position.distance(closest).max(1e-3);
        e * camera.pixels_per_unit() / d
    }

    /// Refines to `threshold` pixels of screen-space error for `camera` and returns the leaves
    /// as a crack-free mesh.
    pub fn refine(&self, camera: &TerrainCamera, threshold: f32) -> Result<TerrainLod> {
        if !(threshold > 0.0 && threshold.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "threshold",
                value: threshold.to_string(),
                expected: "a finite number of pixels > 0",
            });
        }
        let valid = camera.fov_y > 0.0
            && camera.fov_y < std::f32::consts::PI
            && camera.viewport_height > 0.0
            && camera.viewport_height.is_finite()
            && camera.position.is_finite();
        if !valid {
            return Err(Error::InvalidParameter {
                name: "camera",
                value: format!("{camera:?}"),
                expected: "a finite position, 0 < fov_y < π and viewport_height > 0",
            });
        }
        let mut nodes = self.roots();
        let mut work: Vec<u32> = (0..nodes.len() as u32).collect();
        while let Some(t) = work.pop() {
            let n = nodes[t as usize];
            if n.child != NONE || !can_split(&n) {
                continue;
            }
            if self.projected(&n, camera) > threshold {
                split(&mut nodes, t, &mut work);
            }
        }
        let mut lod = TerrainLod {
            mesh: TriMesh::default(),
            grid: Vec::new(),
            leaves: Vec::new(),
            covered: self.covered(),
        };
        let w = self.field.width;
        let mut index = vec![u32::MAX; w * self.field.height];
        for n in &nodes {
            if n.child != NONE {
                continue;
            }
            let corners = [n.apex, n.left, n.right];
            let tri = corners.map(|c| {
                let k = c.y as usize * w + c.x as usize;
                if index[k] == u32::MAX {
                    index[k] = lod.mesh.positions.len() as u32;
                    lod.mesh.positions.push(self.field.position(c.x, c.y));
                    lod.grid.push(c);
                }
                index[k]
            });
            lod.mesh.triangles.push(tri);
            lod.leaves.push(TerrainLeaf {
                corners,
                error: self.bound(n),
                projected: self.projected(n, camera),
                finest: !can_split(n),
            });
        }
        Ok(lod)
    }
}

/// Replaces the link in `nb` that points to `old` by `new`.
fn relink(nodes: &mut [Node], nb: u32, old: u32, new: u32) {
    if nb == NONE {
        return;
    }
    let n = &mut nodes[nb as usize];
    if n.left_nb == old {
        n.left_nb = new;
    } else if n.right_nb == old {
        n.right_nb = new;
    } else if n.base_nb == old {
        n.base_nb = new;
    }
}

/// Splits `t` into two children (pushed to `work`) and links them to `t`'s leg neighbours.
fn split_one(nodes: &mut Vec<Node>, t: u32, work: &mut Vec<u32>) -> (u32, u32) {
    let n = nodes[t as usize];
    let (mut c0, mut c1) = children(&n);
    let (i0, i1) = (nodes.len() as u32, nodes.len() as u32 + 1);
    // c0's hypotenuse is t's left leg, c1's is t's right leg; c0's left leg meets c1's right.
    c0.base_nb = n.left_nb;
    c1.base_nb = n.right_nb;
    c0.left_nb = i1;
    c1.right_nb = i0;
    nodes.push(c0);
    nodes.push(c1);
    nodes[t as usize].child = i0;
    relink(nodes, n.left_nb, t, i0);
    relink(nodes, n.right_nb, t, i1);
    work.push(i0);
    work.push(i1);
    (i0, i1)
}

/// ROAM's split: `t` and its base neighbour split together; a coarser base neighbour is split
/// first (recursively), which is what keeps the mesh free of T-junctions.
fn split(nodes: &mut Vec<Node>, t: u32, work: &mut Vec<u32>) {
    if nodes[t as usize].child != NONE {
        return;
    }
    let b = nodes[t as usize].base_nb;
    if b != NONE && nodes[b as usize].base_nb != t {
        split(nodes, b, work);
    }
    // The forced split made t's base neighbour one of b's children, whose base is t.
    let b = nodes[t as usize].base_nb;
    let (t0, t1) = split_one(nodes, t, work);
    if b != NONE && nodes[b as usize].child == NONE {
        let (b0, b1) = split_one(nodes, b, work);
        // t's children's hypotenuse-side legs meet b's children: t.c0's right leg runs from
        // t's left corner to the midpoint, along b.c1's left leg, and likewise t.c1 / b.c0.
        nodes[t0 as usize].right_nb = b1;
        nodes[b1 as usize].left_nb = t0;
        nodes[t1 as usize].left_nb = b0;
        nodes[b0 as usize].right_nb = t1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn children_keep_the_winding_and_halve_the_area() {
        let n = Node {
            apex: IVec2::new(0, 0),
            left: IVec2::new(0, 4),
            right: IVec2::new(4, 0),
            root: 0,
            heap: 1,
            child: NONE,
            left_nb: NONE,
            right_nb: NONE,
            base_nb: NONE,
        };
        let area = |n: &Node| (n.left - n.apex).perp_dot(n.right - n.apex);
        let (c0, c1) = children(&n);
        assert_eq!(area(&c0) * 2, area(&n));
        assert_eq!(area(&c1) * 2, area(&n));
        assert_eq!(c0.apex, IVec2::new(2, 2));
        assert!(can_split(&n) && can_split(&c0));
        let leaf = Node {
            apex: IVec2::new(0, 0),
            left: IVec2::new(0, 1),
            right: IVec2::new(1, 0),
            ..n
        };
        assert!(!can_split(&leaf));
    }
}
