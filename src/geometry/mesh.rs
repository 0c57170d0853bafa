//! Indexed meshes (SPEC G1): the common output of every generator, with listing 5.1's face
//! normals, smooth vertex normals split at a crease angle, tangents, bounding boxes,
//! validation, and the conversion from recorded GL draws.

use std::collections::HashMap;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use crate::geometry::draw::{Attributes, Draw, Vertex};
use crate::geometry::error::{Error, Result};
use crate::geometry::primitive::{to_segments, to_triangles};
use crate::geometry::Primitive;
use crate::gpu::state::{FrontFace, ShadeModel};

/// What a mesh's index list describes. GLU's draw styles make lines and points from the same
/// surfaces, so a mesh is not always triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MeshPrimitive {
    /// Independent triangles, counter-clockwise seen from the front.
    #[default]
    Triangles,
    /// Independent segments.
    Lines,
    /// Points.
    Points,
}

impl MeshPrimitive {
    /// Indices per primitive.
    pub fn indices_per_primitive(self) -> usize {
        match self {
            Self::Triangles => 3,
            Self::Lines => 2,
            Self::Points => 1,
        }
    }

    /// Name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Triangles => "triangles",
            Self::Lines => "lines",
            Self::Points => "points",
        }
    }

    /// The kind a GL primitive rasterizes as (polygon mode fill).
    pub fn of(primitive: Primitive) -> Self {
        match primitive {
            Primitive::Points => Self::Points,
            Primitive::Lines | Primitive::LineStrip | Primitive::LineLoop => Self::Lines,
            _ => Self::Triangles,
        }
    }
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest coordinates.
    pub min: Vec3,
    /// Largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`; `None` when there are none.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let mut points = points.into_iter();
        let first = points.next()?;
        Some(points.fold(
            Self {
                min: first,
                max: first,
            },
            |b, p| Self {
                min: b.min.min(p),
                max: b.max.max(p),
            },
        ))
    }

    /// Centre.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Extent along each axis.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// Whether `p` lies inside or on the box, within `tolerance`.
    pub fn contains(&self, p: Vec3, tolerance: f32) -> bool {
        p.cmpge(self.min - Vec3::splat(tolerance)).all()
            && p.cmple(self.max + Vec3::splat(tolerance)).all()
    }
}

/// Listing 5.1's `calcNormal`: the unit normal of the triangle `p0, p1, p2` (counter-clockwise
/// is front), from the cross product of `p0 − p1` and `p1 − p2`. As the listing's
/// `ReduceToUnit` does, a zero-length result stays the zero vector, never NaN. Unlike the
/// listing's `float` arithmetic, the cross product is taken in `f64`, so triangles with edges
/// far below or above `f32`'s square root range (10⁻²⁰, 10²⁰) still get their normal; a
/// non-finite input gives zero.
///
/// GL: the textbook's calcNormal (listing 5.1), whose result is passed to glNormal3fv.
pub fn calc_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Vec3 {
    let (p0, p1, p2) = (p0.as_dvec3(), p1.as_dvec3(), p2.as_dvec3());
    let n = (p0 - p1).cross(p1 - p2);
    let m = n.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return Vec3::ZERO;
    }
    (n / m).normalize_or_zero().as_vec3()
}

/// `v` scaled to unit length, or zero when it has no direction (zero or not finite). Scaling by
/// the largest component first keeps tiny and huge vectors from underflowing or overflowing.
pub(crate) fn unit_or_zero(v: Vec3) -> Vec3 {
    let m = v.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return Vec3::ZERO;
    }
    (v / m).normalize_or_zero()
}

/// An indexed mesh. Every attribute array is either empty (the mesh does not have that
/// attribute) or holds one entry per position. Triangles are counter-clockwise seen from their
/// front side, whatever glFrontFace the GL draws they came from used.
///
/// GL: the vertex arrays and index list of glDrawElements (8.1), replacing the immediate-mode
/// calls of the textbook's listings.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// What the indices describe.
    pub primitive: MeshPrimitive,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals (GL: glNormal), unit length where computed.
    pub normals: Vec<Vec3>,
    /// Vertex colours, RGBA (GL: glColor).
    pub colors: Vec<Vec4>,
    /// Texture coordinates (s, t) (GL: glTexCoord2f).
    pub tex_coords: Vec<Vec2>,
    /// Optional tangents: xyz along increasing s, w = ±1 the handedness of the bitangent
    /// (`cross(normal, tangent) * w` points along increasing t).
    pub tangents: Vec<Vec4>,
    /// Indices into the vertex arrays.
    pub indices: Vec<u32>,
}

/// Hashable identity of a vertex: every attribute's bits, with −0 read as +0 so that values GL
/// would treat as equal weld.
type VertexKey = [u32; 16];

fn bits(x: f32) -> u32 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

impl Mesh {
    /// An empty mesh of `primitive`.
    pub fn new(primitive: MeshPrimitive) -> Self {
        Self {
            primitive,
            ..Self::default()
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles, segments or points.
    pub fn primitive_count(&self) -> usize {
        self.indices.len() / self.primitive.indices_per_primitive()
    }

    /// The triangles' index triples (empty unless the mesh is triangles).
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        let n = if self.primitive == MeshPrimitive::Triangles {
            self.indices.len() / 3 * 3
        } else {
            0
        };
        self.indices[..n]
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
    }

    /// The segments' index pairs (empty unless the mesh is lines).
    pub fn segments(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        let n = if self.primitive == MeshPrimitive::Lines {
            self.indices.len() / 2 * 2
        } else {
            0
        };
        self.indices[..n].chunks_exact(2).map(|c| [c[0], c[1]])
    }

    /// Whether the mesh has normals.
    pub fn has_normals(&self) -> bool {
        !self.normals.is_empty()
    }

    /// Whether the mesh has colours.
    pub fn has_colors(&self) -> bool {
        !self.colors.is_empty()
    }

    /// Whether the mesh has texture coordinates.
    pub fn has_tex_coords(&self) -> bool {
        !self.tex_coords.is_empty()
    }

    /// Whether the mesh has tangents.
    pub fn has_tangents(&self) -> bool {
        !self.tangents.is_empty()
    }

    /// Checks the structure: attribute lengths, whole primitives, indices in range, finite
    /// values.
    pub fn validate(&self) -> Result<()> {
        let n = self.positions.len();
        for (attribute, len) in [
            ("normals", self.normals.len()),
            ("colors", self.colors.len()),
            ("tex_coords", self.tex_coords.len()),
            ("tangents", self.tangents.len()),
        ] {
            if len != 0 && len != n {
                return Err(Error::AttributeLength {
                    attribute,
                    len,
                    expected: n,
                });
            }
        }
        let per = self.primitive.indices_per_primitive();
        if !self.indices.len().is_multiple_of(per) {
            return Err(Error::IndexCount {
                count: self.indices.len(),
                primitive: self.primitive.name(),
                per_primitive: per,
            });
        }
        if let Some((position, &index)) = self
            .indices
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= n)
        {
            return Err(Error::IndexOutOfRange {
                position,
                index,
                vertex_count: n,
            });
        }
        let non_finite = |what: &str, i: usize, value: String| Error::NonFinite {
            context: "mesh",
            what: format!("{what} of vertex {i}"),
            value,
        };
        for (i, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(non_finite("position", i, format!("{p}")));
            }
        }
        for (i, v) in self.normals.iter().enumerate() {
            if !v.is_finite() {
                return Err(non_finite("normal", i, format!("{v}")));
            }
        }
        for (i, v) in self.colors.iter().enumerate() {
            if !v.is_finite() {
                return Err(non_finite("color", i, format!("{v}")));
            }
        }
        for (i, v) in self.tex_coords.iter().enumerate() {
            if !v.is_finite() {
                return Err(non_finite("tex_coord", i, format!("{v}")));
            }
        }
        for (i, v) in self.tangents.iter().enumerate() {
            if !v.is_finite() {
                return Err(non_finite("tangent", i, format!("{v}")));
            }
        }
        Ok(())
    }

    /// The box around the referenced and unreferenced positions alike; `None` when empty.
    pub fn bounding_box(&self) -> Option<Aabb> {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// The corner positions of triangle `tri`, or `None` if an index is out of range.
    pub fn triangle_positions(&self, [a, b, c]: [u32; 3]) -> Option<[Vec3; 3]> {
        let p = |i: u32| self.positions.get(i as usize).copied();
        Some([p(a)?, p(b)?, p(c)?])
    }

    /// One [`calc_normal`] per triangle (zero for degenerate triangles and for triangles with
    /// an index out of range).
    pub fn face_normals(&self) -> Vec<Vec3> {
        self.triangles()
            .map(|tri| {
                self.triangle_positions(tri)
                    .map_or(Vec3::ZERO, |[p, q, r]| calc_normal(p, q, r))
            })
            .collect()
    }

    /// Replaces the normals by smooth vertex normals: each triangle corner gets the
    /// corner-angle-weighted mean of the face normals around its position whose angle to its
    /// own face's normal is at most `crease_degrees`, so the surface is smooth across gentle
    /// edges and sharp across creases. Corners of one vertex that end with different normals
    /// split it into several vertices (other attributes copied). Degenerate triangles add
    /// nothing; a corner with no usable face keeps a zero normal.
    pub fn compute_smooth_normals(&mut self, crease_degrees: f32) -> Result<()> {
        if self.primitive != MeshPrimitive::Triangles {
            return Err(Error::MixedPrimitives {
                operation: "compute_smooth_normals",
                first: "triangles",
                second: self.primitive.name(),
            });
        }
        if !(crease_degrees.is_finite() && crease_degrees >= 0.0) {
            return Err(crate::geometry::error::invalid(
                "compute_smooth_normals",
                "crease_degrees",
                crease_degrees,
                "a finite angle ≥ 0 degrees",
            ));
        }
        self.validate()?;
        let cos_crease = crease_degrees.min(180.0).to_radians().cos();
        let faces = self.face_normals();
        // Corners around each exact position: smoothing must cross texture seams, where one
        // position has several vertices.
        let mut around: HashMap<[u32; 3], Vec<(usize, usize)>> = HashMap::new();
        let tris: Vec<[u32; 3]> = self.triangles().collect();
        for (t, tri) in tris.iter().enumerate() {
            for (k, &v) in tri.iter().enumerate() {
                let p = self.positions[v as usize];
                around
                    .entry([bits(p.x), bits(p.y), bits(p.z)])
                    .or_default()
                    .push((t, k));
            }
        }
        let corner_angle = |t: usize, k: usize| {
            let tri = tris[t];
            let p = self.positions[tri[k] as usize];
            let a = self.positions[tri[(k + 1) % 3] as usize] - p;
            let b = self.positions[tri[(k + 2) % 3] as usize] - p;
            if a == Vec3::ZERO || b == Vec3::ZERO {
                0.0
            } else {
                a.angle_between(b)
            }
        };
        let mut corner_normals = vec![Vec3::ZERO; tris.len() * 3];
        for corners in around.values() {
            for &(t, k) in corners {
                let own = faces[t];
                let mut sum = Vec3::ZERO;
                for &(t2, k2) in corners {
                    let other = faces[t2];
                    if other == Vec3::ZERO {
                        continue;
                    }
                    // A degenerate face has no direction to compare with: it takes the mean
                    // of all its neighbours.
                    if own == Vec3::ZERO || own.dot(other) >= cos_crease - 1e-6 {
                        sum += other * corner_angle(t2, k2);
                    }
                }
                corner_normals[3 * t + k] = unit_or_zero(sum);
            }
        }
        // Rebuild the vertex list: one vertex per (old vertex, normal).
        let mut remap: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
        let old = std::mem::take(self);
        let mut out = Mesh {
            primitive: old.primitive,
            ..Mesh::default()
        };
        for (corner, &v) in old.indices.iter().enumerate() {
            let n = corner_normals[corner];
            let key = (v, [bits(n.x), bits(n.y), bits(n.z)]);
            let index = *remap.entry(key).or_insert_with(|| {
                let i = v as usize;
                out.positions.push(old.positions[i]);
                out.normals.push(n);
                if !old.colors.is_empty() {
                    out.colors.push(old.colors[i]);
                }
                if !old.tex_coords.is_empty() {
                    out.tex_coords.push(old.tex_coords[i]);
                }
                if !old.tangents.is_empty() {
                    out.tangents.push(old.tangents[i]);
                }
                out.positions.len() as u32 - 1
            });
            out.indices.push(index);
        }
        *self = out;
        Ok(())
    }

    /// Computes tangents from the texture coordinates (per-triangle UV gradients summed at
    /// each vertex, made perpendicular to the normal). A vertex whose triangles give no
    /// gradient (degenerate UVs) gets any unit vector perpendicular to its normal.
    pub fn compute_tangents(&mut self) -> Result<()> {
        const OP: &str = "compute_tangents";
        if self.primitive != MeshPrimitive::Triangles {
            return Err(Error::MixedPrimitives {
                operation: OP,
                first: "triangles",
                second: self.primitive.name(),
            });
        }
        if !self.has_normals() {
            return Err(Error::MissingAttribute {
                operation: OP,
                attribute: "normals",
            });
        }
        if !self.has_tex_coords() {
            return Err(Error::MissingAttribute {
                operation: OP,
                attribute: "tex_coords",
            });
        }
        self.validate()?;
        let n = self.positions.len();
        let mut tan = vec![Vec3::ZERO; n];
        let mut bitan = vec![Vec3::ZERO; n];
        let tris: Vec<[u32; 3]> = self.triangles().collect();
        for [a, b, c] in tris {
            let (a, b, c) = (a as usize, b as usize, c as usize);
            let e1 = self.positions[b] - self.positions[a];
            let e2 = self.positions[c] - self.positions[a];
            let d1 = self.tex_coords[b] - self.tex_coords[a];
            let d2 = self.tex_coords[c] - self.tex_coords[a];
            let det = d1.x * d2.y - d2.x * d1.y;
            if det == 0.0 || !det.is_finite() {
                continue;
            }
            let r = 1.0 / det;
            let t = (e1 * d2.y - e2 * d1.y) * r;
            let s = (e2 * d1.x - e1 * d2.x) * r;
            if !t.is_finite() || !s.is_finite() {
                continue;
            }
            for v in [a, b, c] {
                tan[v] += t;
                bitan[v] += s;
            }
        }
        self.tangents = (0..n)
            .map(|i| {
                let normal = self.normals[i];
                let t = unit_or_zero(tan[i] - normal * normal.dot(tan[i]));
                let t = if t == Vec3::ZERO {
                    if normal == Vec3::ZERO {
                        Vec3::X
                    } else {
                        normal.normalize_or_zero().any_orthonormal_vector()
                    }
                } else {
                    t
                };
                let w = if normal.cross(t).dot(bitan[i]) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                t.extend(w)
            })
            .collect();
        Ok(())
    }

    /// Applies `matrix` to positions, its inverse transpose to normals (renormalized) and its
    /// upper 3×3 to tangents. A mirroring matrix turns counter-clockwise triangles clockwise,
    /// as in GL; call [`Mesh::flip_winding`] after it if the front side must stay the front.
    pub fn transform(&mut self, matrix: Mat4) {
        let linear = Mat3::from_mat4(matrix);
        let normal_matrix = linear.inverse().transpose();
        for p in &mut self.positions {
            *p = matrix.transform_point3(*p);
        }
        if normal_matrix.is_finite() {
            for n in &mut self.normals {
                *n = unit_or_zero(normal_matrix * *n);
            }
        }
        for t in &mut self.tangents {
            *t = unit_or_zero(linear * t.truncate()).extend(t.w);
        }
    }

    /// Reverses every triangle's winding (the front side becomes the back); normals unchanged.
    pub fn flip_winding(&mut self) {
        if self.primitive == MeshPrimitive::Triangles {
            for tri in self.indices.chunks_exact_mut(3) {
                tri.swap(0, 1);
            }
        }
    }

    /// Negates every normal.
    pub fn flip_normals(&mut self) {
        for n in &mut self.normals {
            *n = -*n;
        }
    }

    /// Appends `other`'s vertices and primitives. Both must be the same primitive kind and
    /// have the same attributes (an empty mesh takes `other`'s).
    pub fn append(&mut self, other: &Mesh) -> Result<()> {
        if self.positions.is_empty() && self.indices.is_empty() {
            *self = other.clone();
            return Ok(());
        }
        if other.positions.is_empty() && other.indices.is_empty() {
            return Ok(());
        }
        if self.primitive != other.primitive {
            return Err(Error::MixedPrimitives {
                operation: "append",
                first: self.primitive.name(),
                second: other.primitive.name(),
            });
        }
        for (attribute, mine, theirs) in [
            ("normals", self.has_normals(), other.has_normals()),
            ("colors", self.has_colors(), other.has_colors()),
            ("tex_coords", self.has_tex_coords(), other.has_tex_coords()),
            ("tangents", self.has_tangents(), other.has_tangents()),
        ] {
            if mine != theirs {
                return Err(Error::MissingAttribute {
                    operation: "append",
                    attribute,
                });
            }
        }
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.colors.extend_from_slice(&other.colors);
        self.tex_coords.extend_from_slice(&other.tex_coords);
        self.tangents.extend_from_slice(&other.tangents);
        self.indices.extend(other.indices.iter().map(|i| i + base));
        Ok(())
    }

    fn vertex_key(&self, i: usize) -> VertexKey {
        let mut key = [0u32; 16];
        let p = self.positions[i];
        key[0..3].copy_from_slice(&[bits(p.x), bits(p.y), bits(p.z)]);
        if let Some(n) = self.normals.get(i) {
            key[3..6].copy_from_slice(&[bits(n.x), bits(n.y), bits(n.z)]);
        }
        if let Some(c) = self.colors.get(i) {
            key[6..10].copy_from_slice(&[bits(c.x), bits(c.y), bits(c.z), bits(c.w)]);
        }
        if let Some(t) = self.tex_coords.get(i) {
            key[10..12].copy_from_slice(&[bits(t.x), bits(t.y)]);
        }
        if let Some(t) = self.tangents.get(i) {
            key[12..16].copy_from_slice(&[bits(t.x), bits(t.y), bits(t.z), bits(t.w)]);
        }
        key
    }

    /// Merges vertices whose attributes are all equal, then drops repeated segments and points
    /// (a segment between the same two vertices, in either direction, is one segment).
    pub fn weld(&mut self) {
        let mut first: HashMap<VertexKey, u32> = HashMap::new();
        let remap: Vec<u32> = (0..self.positions.len())
            .map(|i| *first.entry(self.vertex_key(i)).or_insert(i as u32))
            .collect();
        for i in &mut self.indices {
            if let Some(&r) = remap.get(*i as usize) {
                *i = r;
            }
        }
        match self.primitive {
            MeshPrimitive::Triangles => {}
            MeshPrimitive::Lines => {
                let mut seen = std::collections::HashSet::new();
                let mut kept = Vec::with_capacity(self.indices.len());
                for s in self.indices.chunks_exact(2) {
                    let key = (s[0].min(s[1]), s[0].max(s[1]));
                    if seen.insert(key) {
                        kept.extend_from_slice(s);
                    }
                }
                self.indices = kept;
            }
            MeshPrimitive::Points => {
                let mut seen = std::collections::HashSet::new();
                self.indices.retain(|&i| seen.insert(i));
            }
        }
        self.compact();
    }

    /// Removes vertices no index refers to, keeping the others in order.
    pub fn compact(&mut self) {
        let n = self.positions.len();
        let mut used = vec![false; n];
        for &i in &self.indices {
            if let Some(u) = used.get_mut(i as usize) {
                *u = true;
            }
        }
        let mut new_index = vec![u32::MAX; n];
        let mut next = 0u32;
        for (i, &u) in used.iter().enumerate() {
            if u {
                new_index[i] = next;
                next += 1;
            }
        }
        fn keep<T: Copy>(v: &mut Vec<T>, used: &[bool]) {
            if !v.is_empty() {
                let mut k = used.iter();
                v.retain(|_| k.next().copied().unwrap_or(false));
            }
        }
        keep(&mut self.positions, &used);
        keep(&mut self.normals, &used);
        keep(&mut self.colors, &used);
        keep(&mut self.tex_coords, &used);
        keep(&mut self.tangents, &used);
        for i in &mut self.indices {
            if let Some(&r) = new_index.get(*i as usize) {
                *i = r;
            }
        }
    }

    /// Drops triangles with two equal positions and zero-length segments (what GL rasterizes as
    /// nothing, such as the collapsed rows of a cone's apex or a sphere's poles); returns how
    /// many were dropped.
    pub fn remove_degenerate(&mut self) -> usize {
        let per = self.primitive.indices_per_primitive();
        if per == 1 {
            return 0;
        }
        let before = self.indices.len() / per;
        let positions = &self.positions;
        let p = |i: u32| positions.get(i as usize).copied();
        let mut kept = Vec::with_capacity(self.indices.len());
        for prim in self.indices.chunks_exact(per) {
            let pts: Vec<Option<Vec3>> = prim.iter().map(|&i| p(i)).collect();
            let degenerate = (0..per).any(|a| (a + 1..per).any(|b| pts[a] == pts[b]));
            if !degenerate {
                kept.extend_from_slice(prim);
            }
        }
        self.indices = kept;
        before - self.indices.len() / per
    }

    /// Builds a mesh from recorded GL draws as GL would rasterize them with polygon mode fill:
    /// polygonal primitives become triangles, split as GL splits them for `shade_model`
    /// (`geometry::primitive::to_triangles`; winding normalized to counter-clockwise front, so
    /// draws recorded under glFrontFace(GL_CW) are reversed), line primitives segments, points
    /// points. With [`ShadeModel::Flat`] each triangle takes its GL provoking vertex's normal
    /// and colour on all three corners, which is what GL's flat shading shows. Triangles with
    /// two equal positions and zero-length segments are dropped (GL draws nothing for them),
    /// identical vertices are welded and unused ones removed. Attributes no draw set are left
    /// out. All draws must rasterize as one kind.
    pub fn from_draws(draws: &[Draw], shade_model: ShadeModel) -> Result<Mesh> {
        let mut kind: Option<MeshPrimitive> = None;
        let mut attributes = Attributes::default();
        for d in draws {
            let k = MeshPrimitive::of(d.primitive);
            match kind {
                None => kind = Some(k),
                Some(first) if first != k => {
                    return Err(Error::MixedPrimitives {
                        operation: "Mesh::from_draws",
                        first: first.name(),
                        second: k.name(),
                    })
                }
                Some(_) => {}
            }
            attributes = attributes.union(d.attributes);
        }
        let mut mesh = Mesh::new(kind.unwrap_or_default());
        let push = |mesh: &mut Mesh, v: &Vertex| -> u32 {
            mesh.positions.push(v.position);
            if attributes.normal {
                mesh.normals.push(v.normal);
            }
            if attributes.color {
                mesh.colors.push(v.color);
            }
            if attributes.tex_coord {
                mesh.tex_coords.push(v.tex_coord);
            }
            mesh.positions.len() as u32 - 1
        };
        for d in draws {
            let n = d.vertices.len();
            match mesh.primitive {
                MeshPrimitive::Triangles => {
                    let flat = shade_model == ShadeModel::Flat;
                    for tri in to_triangles(d.primitive, n, d.edge_flags.as_deref(), flat) {
                        let mut v = tri.vertices.map(|i| d.vertices[i as usize]);
                        if d.front_face == FrontFace::Cw {
                            // Keeps the provoking vertex last.
                            v.swap(0, 1);
                        }
                        if flat {
                            let provoking = v[2];
                            for c in &mut v {
                                c.normal = provoking.normal;
                                c.color = provoking.color;
                            }
                        }
                        for c in v {
                            let i = push(&mut mesh, &c);
                            mesh.indices.push(i);
                        }
                    }
                }
                MeshPrimitive::Lines => {
                    for [a, b] in to_segments(d.primitive, n) {
                        let mut v = [d.vertices[a as usize], d.vertices[b as usize]];
                        if shade_model == ShadeModel::Flat {
                            v[0].normal = v[1].normal;
                            v[0].color = v[1].color;
                        }
                        for c in v {
                            let i = push(&mut mesh, &c);
                            mesh.indices.push(i);
                        }
                    }
                }
                MeshPrimitive::Points => {
                    for v in &d.vertices {
                        let i = push(&mut mesh, v);
                        mesh.indices.push(i);
                    }
                }
            }
        }
        mesh.remove_degenerate();
        mesh.weld();
        mesh.validate()?;
        Ok(mesh)
    }

    /// The segments GL draws for `draws` with polygon mode GL_LINE: the boundary edges of every
    /// polygon whose edge flag is set (GL: glEdgeFlag; interior diagonals of quads and
    /// polygons never appear), plus the draws' own lines. Points are an error. Vertices are
    /// welded, so an edge shared by two polygons with equal attributes appears once.
    pub fn wireframe_from_draws(draws: &[Draw]) -> Result<Mesh> {
        let mut lines = Vec::with_capacity(draws.len());
        for d in draws {
            if d.primitive == Primitive::Points {
                return Err(Error::MixedPrimitives {
                    operation: "Mesh::wireframe_from_draws",
                    first: "lines",
                    second: "points",
                });
            }
            let mut vertices = Vec::new();
            if d.primitive.is_polygonal() {
                // Either split has the same boundary edges.
                let edge_flags = d.edge_flags.as_deref();
                for tri in to_triangles(d.primitive, d.vertices.len(), edge_flags, false) {
                    for k in 0..3 {
                        if tri.edges[k] {
                            vertices.push(d.vertices[tri.vertices[k] as usize]);
                            vertices.push(d.vertices[tri.vertices[(k + 1) % 3] as usize]);
                        }
                    }
                }
            } else {
                for [a, b] in to_segments(d.primitive, d.vertices.len()) {
                    vertices.push(d.vertices[a as usize]);
                    vertices.push(d.vertices[b as usize]);
                }
            }
            lines.push(Draw {
                primitive: Primitive::Lines,
                vertices,
                edge_flags: None,
                front_face: d.front_face,
                attributes: d.attributes,
            });
        }
        Mesh::from_draws(&lines, ShadeModel::Smooth)
    }
}
