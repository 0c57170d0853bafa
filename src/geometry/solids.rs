//! GLUT's solids of table 4.3 (SPEC G5), solid and wire, with GLUT's parameters and sizes as
//! Mark Kilgard's GLUT 3.7 (`glut_shapes.c`) draws them: the sphere and cone through GLU
//! quadrics (footnote 10 of 4.2.3), the cube and torus as quads, the platonic solids with
//! one normal per face. The teapot is in [`crate::geometry::teapot`].
//!
//! Sizes (GLUT 3.7): tetrahedron, octahedron and icosahedron have circumradius 1; the
//! dodecahedron has the cube (±1, ±1, ±1) among its vertices, circumradius √3. (GLUT's manual
//! gives the tetrahedron radius √3, but its code normalizes the tetrahedron's vertices to the
//! unit sphere; this follows the code.) GLUT checks no parameter; Ashlar rejects the values
//! that make no solid: negative or non-finite sizes, tori with fewer than 3 sides or rings.

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::geometry::draw::{Draw, Immediate};
use crate::geometry::error::{at_least, grid_size, non_negative, Result};
use crate::geometry::mesh::{calc_normal, Mesh};
use crate::geometry::quadric::{DrawStyle, Normals, Orientation, Quadric};
use crate::geometry::Primitive;
use crate::gpu::state::ShadeModel;

/// GLUT's two renderings of every solid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Style {
    /// glutSolid*: filled polygons with normals.
    #[default]
    Solid,
    /// glutWire*: lines.
    Wire,
}

/// Solid draws as a triangle mesh, wire draws as a line mesh.
pub(crate) fn to_mesh(draws: &[Draw]) -> Result<Mesh> {
    Mesh::from_draws(draws, ShadeModel::Smooth)
}

fn glut_quadric(style: Style) -> Quadric {
    Quadric {
        draw_style: match style {
            Style::Solid => DrawStyle::Fill,
            Style::Wire => DrawStyle::Line,
        },
        normals: Normals::Smooth,
        orientation: Orientation::Outside,
        texture: false,
    }
}

/// A sphere: gluSphere with GLU_FILL (solid) or GLU_LINE (wire) and smooth normals, no
/// texture coordinates. Errors as gluSphere's.
///
/// GL: glutSolidSphere / glutWireSphere (table 4.3).
pub fn sphere_draws(style: Style, radius: f32, slices: i32, stacks: i32) -> Result<Vec<Draw>> {
    let name = match style {
        Style::Solid => "glutSolidSphere",
        Style::Wire => "glutWireSphere",
    };
    glut_quadric(style).sphere_impl(name, radius, slices, stacks)
}

/// [`sphere_draws`] as a mesh.
///
/// GL: glutSolidSphere / glutWireSphere.
pub fn sphere(style: Style, radius: f32, slices: i32, stacks: i32) -> Result<Mesh> {
    to_mesh(&sphere_draws(style, radius, slices, stacks)?)
}

/// A cone along +z with its base (radius `base`) at z = 0 and apex at z = `height`:
/// gluCylinder(base, 0, height, slices, stacks) with GLU_FILL or GLU_LINE and smooth normals.
/// As in GLUT 3.7 the base is open (freeglut adds a base disk). Errors as gluCylinder's.
///
/// GL: glutSolidCone / glutWireCone (table 4.3).
pub fn cone_draws(
    style: Style,
    base: f32,
    height: f32,
    slices: i32,
    stacks: i32,
) -> Result<Vec<Draw>> {
    let name = match style {
        Style::Solid => "glutSolidCone",
        Style::Wire => "glutWireCone",
    };
    glut_quadric(style).cylinder_impl(name, base, 0.0, height, slices, stacks)
}

/// [`cone_draws`] as a mesh.
///
/// GL: glutSolidCone / glutWireCone.
pub fn cone(style: Style, base: f32, height: f32, slices: i32, stacks: i32) -> Result<Mesh> {
    to_mesh(&cone_draws(style, base, height, slices, stacks)?)
}

/// The faces of the convex hull of `vertices` (all of which must be hull vertices), each as
/// vertex indices counter-clockwise seen from outside, in order of discovery. Brute force over
/// vertex triples: fine for the few vertices of a platonic solid.
fn convex_faces(vertices: &[DVec3]) -> Vec<Vec<usize>> {
    let n = vertices.len();
    let scale = vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
    let eps = 1e-9 * scale.max(1.0);
    let mut planes: Vec<(DVec3, f64)> = Vec::new();
    let mut faces = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                let normal = (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]);
                if normal.length() <= eps {
                    continue;
                }
                let mut normal = normal.normalize();
                let mut d = normal.dot(vertices[a]);
                let side: Vec<f64> = vertices.iter().map(|v| normal.dot(*v) - d).collect();
                let above = side.iter().any(|&s| s > eps);
                let below = side.iter().any(|&s| s < -eps);
                if above && below {
                    continue;
                }
                if above {
                    normal = -normal;
                    d = -d;
                }
                if planes
                    .iter()
                    .any(|(m, e)| m.dot(normal) > 1.0 - 1e-9 && (e - d).abs() <= eps)
                {
                    continue;
                }
                planes.push((normal, d));
                let mut face: Vec<usize> = (0..n).filter(|&i| side[i].abs() <= eps).collect();
                let centre = face.iter().map(|&i| vertices[i]).sum::<DVec3>() / face.len() as f64;
                let reference = vertices[face[0]] - centre;
                let angle = |i: usize| {
                    let r = vertices[i] - centre;
                    normal.dot(reference.cross(r)).atan2(reference.dot(r))
                };
                face.sort_by(|&i, &j| angle(i).total_cmp(&angle(j)));
                faces.push(face);
            }
        }
    }
    faces
}

/// Draws a convex polyhedron GLUT's way: per face one glNormal (listing 5.1's normal of its
/// first three vertices), then the face as `solid` (GL_TRIANGLES for triangles, a
/// GL_TRIANGLE_FAN for larger faces, as GLUT's dodecahedron) or GL_LINE_LOOP (wire).
fn polyhedron_draws(vertices: &[DVec3], style: Style) -> Result<Vec<Draw>> {
    let points: Vec<Vec3> = vertices.iter().map(|v| v.as_vec3()).collect();
    let mut gl = Immediate::new();
    for face in convex_faces(vertices) {
        let primitive = match (style, face.len()) {
            (Style::Wire, _) => Primitive::LineLoop,
            (Style::Solid, 3) => Primitive::Triangles,
            (Style::Solid, 4) => Primitive::Quads,
            (Style::Solid, _) => Primitive::TriangleFan,
        };
        gl.normal(calc_normal(
            points[face[0]],
            points[face[1]],
            points[face[2]],
        ));
        gl.begin(primitive);
        for &i in &face {
            gl.vertex(points[i]);
        }
        gl.end();
    }
    gl.finish()
}

/// A cube of edge `size` centred on the origin, faces axis-aligned, one normal per face
/// (solid: GL_QUADS, wire: one GL_LINE_LOOP per face). Errors: a negative or non-finite size.
///
/// GL: glutSolidCube / glutWireCube (table 4.3).
pub fn cube_draws(style: Style, size: f32) -> Result<Vec<Draw>> {
    non_negative(
        match style {
            Style::Solid => "glutSolidCube",
            Style::Wire => "glutWireCube",
        },
        "size",
        size,
    )?;
    if size == 0.0 {
        return Ok(Vec::new());
    }
    let h = size as f64 / 2.0;
    let corners: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { -h } else { h },
                if i & 2 == 0 { -h } else { h },
                if i & 4 == 0 { -h } else { h },
            )
        })
        .collect();
    polyhedron_draws(&corners, style)
}

/// [`cube_draws`] as a mesh.
///
/// GL: glutSolidCube / glutWireCube.
pub fn cube(style: Style, size: f32) -> Result<Mesh> {
    to_mesh(&cube_draws(style, size)?)
}

/// The regular tetrahedron with vertices (1, 1, 1)/√3, (1, −1, −1)/√3, (−1, 1, −1)/√3 and
/// (−1, −1, 1)/√3: GLUT 3.7's corners of the cube, normalized to radius 1.
///
/// GL: glutSolidTetrahedron / glutWireTetrahedron (table 4.3).
pub fn tetrahedron_draws(style: Style) -> Result<Vec<Draw>> {
    let s = 1.0 / 3f64.sqrt();
    let v = [
        DVec3::new(s, s, s),
        DVec3::new(s, -s, -s),
        DVec3::new(-s, s, -s),
        DVec3::new(-s, -s, s),
    ];
    polyhedron_draws(&v, style)
}

/// [`tetrahedron_draws`] as a mesh.
///
/// GL: glutSolidTetrahedron / glutWireTetrahedron.
pub fn tetrahedron(style: Style) -> Result<Mesh> {
    to_mesh(&tetrahedron_draws(style)?)
}

/// The regular octahedron with vertices ±x, ±y, ±z (radius 1).
///
/// GL: glutSolidOctahedron / glutWireOctahedron (table 4.3).
pub fn octahedron_draws(style: Style) -> Result<Vec<Draw>> {
    let v = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ];
    polyhedron_draws(&v, style)
}

/// [`octahedron_draws`] as a mesh.
///
/// GL: glutSolidOctahedron / glutWireOctahedron.
pub fn octahedron(style: Style) -> Result<Mesh> {
    to_mesh(&octahedron_draws(style)?)
}

/// The regular icosahedron of radius 1 with GLUT's vertices: the cyclic permutations of
/// (±X, 0, ±Z), X = 1/√(1 + φ²), Z = φ/√(1 + φ²), φ the golden ratio.
///
/// GL: glutSolidIcosahedron / glutWireIcosahedron (table 4.3).
pub fn icosahedron_draws(style: Style) -> Result<Vec<Draw>> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let x = 1.0 / (1.0 + phi * phi).sqrt();
    let z = phi * x;
    let mut v = Vec::with_capacity(12);
    for (a, b) in [(-x, z), (x, z), (-x, -z), (x, -z)] {
        v.push(DVec3::new(a, 0.0, b));
    }
    for (a, b) in [(z, x), (z, -x), (-z, x), (-z, -x)] {
        v.push(DVec3::new(0.0, a, b));
    }
    for (a, b) in [(z, x), (-z, x), (z, -x), (-z, -x)] {
        v.push(DVec3::new(a, b, 0.0));
    }
    polyhedron_draws(&v, style)
}

/// [`icosahedron_draws`] as a mesh.
///
/// GL: glutSolidIcosahedron / glutWireIcosahedron.
pub fn icosahedron(style: Style) -> Result<Mesh> {
    to_mesh(&icosahedron_draws(style)?)
}

/// The regular dodecahedron with GLUT's vertices: the cube (±1, ±1, ±1) and the cyclic
/// permutations of (0, ±β, ±α) with α = √(2 / (3 + √5)) and β = 1 + √(6 / (3 + √5) − 2 +
/// 2α) (so β = φ and α = 1/φ); radius √3. Solid: each pentagon a GL_TRIANGLE_FAN (three
/// triangles), wire: one GL_LINE_LOOP per face.
///
/// GL: glutSolidDodecahedron / glutWireDodecahedron (table 4.3).
pub fn dodecahedron_draws(style: Style) -> Result<Vec<Draw>> {
    let alpha = (2.0 / (3.0 + 5f64.sqrt())).sqrt();
    let beta = 1.0 + (6.0 / (3.0 + 5f64.sqrt()) - 2.0 + 2.0 * alpha).sqrt();
    let mut v = Vec::with_capacity(20);
    for i in 0..8 {
        v.push(DVec3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        ));
    }
    for (a, b) in [
        (-alpha, beta),
        (alpha, beta),
        (-alpha, -beta),
        (alpha, -beta),
    ] {
        v.push(DVec3::new(a, 0.0, b));
    }
    for (a, b) in [
        (beta, alpha),
        (beta, -alpha),
        (-beta, alpha),
        (-beta, -alpha),
    ] {
        v.push(DVec3::new(a, b, 0.0));
    }
    for (a, b) in [
        (beta, alpha),
        (beta, -alpha),
        (-beta, alpha),
        (-beta, -alpha),
    ] {
        v.push(DVec3::new(0.0, a, b));
    }
    polyhedron_draws(&v, style)
}

/// [`dodecahedron_draws`] as a mesh.
///
/// GL: glutSolidDodecahedron / glutWireDodecahedron.
pub fn dodecahedron(style: Style) -> Result<Mesh> {
    to_mesh(&dodecahedron_draws(style)?)
}

/// A torus around the z axis: tube radius `inner`, distance `outer` from the axis to the
/// tube's centre, `sides` around the tube and `rings` around the axis; smooth normals. As
/// GLUT does, each ring is a GL_QUAD_STRIP from angle θ₁ to θ (θ = 2πk/rings measured
/// clockwise from +x seen from +z), the tube angle φ starting on the outer equator; the wire
/// torus is the same quads drawn with glPolygonMode(GL_LINE), so its line mesh is the quads'
/// edges. Angles are computed as k·Δ rather than GLUT's running sums, so the seams close
/// exactly. Errors: `inner` or `outer` negative or non-finite, sides or rings < 3.
///
/// GL: glutSolidTorus / glutWireTorus (table 4.3).
pub fn torus_draws(
    style: Style,
    inner: f32,
    outer: f32,
    sides: i32,
    rings: i32,
) -> Result<Vec<Draw>> {
    let f = match style {
        Style::Solid => "glutSolidTorus",
        Style::Wire => "glutWireTorus",
    };
    non_negative(f, "innerRadius", inner)?;
    non_negative(f, "outerRadius", outer)?;
    at_least(f, "nsides", sides, 3, "an integer ≥ 3")?;
    at_least(f, "rings", rings, 3, "an integer ≥ 3")?;
    grid_size(f, "nsides × rings", sides.into(), rings.into(), 1)?;
    let (ns, nr) = (sides as usize, rings as usize);
    let angle = |k: usize, n: usize| {
        let a = 2.0 * std::f64::consts::PI * (k % n) as f64 / n as f64;
        (a.cos() as f32, a.sin() as f32)
    };
    let mut gl = Immediate::new();
    for ring in 0..nr {
        let (cos_t, sin_t) = angle(ring, nr);
        let (cos_t1, sin_t1) = angle(ring + 1, nr);
        gl.begin(Primitive::QuadStrip);
        for side in 0..=ns {
            let (cos_p, sin_p) = angle(side, ns);
            let dist = outer + inner * cos_p;
            for (c, s) in [(cos_t1, sin_t1), (cos_t, sin_t)] {
                gl.normal(Vec3::new(c * cos_p, -s * cos_p, sin_p));
                gl.vertex(Vec3::new(c * dist, -s * dist, inner * sin_p));
            }
        }
        gl.end();
    }
    gl.finish()
}

/// [`torus_draws`] as a mesh: triangles (solid) or the quads' edges (wire).
///
/// GL: glutSolidTorus / glutWireTorus.
pub fn torus(style: Style, inner: f32, outer: f32, sides: i32, rings: i32) -> Result<Mesh> {
    let draws = torus_draws(style, inner, outer, sides, rings)?;
    match style {
        Style::Solid => to_mesh(&draws),
        Style::Wire => Mesh::wireframe_from_draws(&draws),
    }
}
