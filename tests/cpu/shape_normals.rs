//! Shapes bring normals: every generated shape and loaded mesh a scene draws carries, in its
//! `gpu::Vertex`es, the normals the GL program behind it would send, judged against the
//! analytic surface normal (sphere, cylinder, cone, disk, torus, evaluator patches, the
//! textbook's frustums), the plane of each face (polyhedra, listing 5.1's glass), the
//! winding under the draw's glFrontFace (outward, or inward for GLU_INSIDE), GLU_FLAT's
//! face-middle normal on each primitive's provoking vertex, and GLU_NONE's current normal.
//! Faces are rebuilt from GL's primitive rules written out here. No GPU: only parsing.

use std::path::Path;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::FrontFace;
use ashlar::scene::{parse, SceneDraw};
use glam::{DVec3, Vec3};

/// The draws of a one-object scene whose object is `object` (TOML keys of an `[[object]]`).
fn draws_of(object: &str) -> Vec<SceneDraw> {
    draws_in(object, Path::new("normals.toml"))
}

fn draws_in(object: &str, file: &Path) -> Vec<SceneDraw> {
    let toml = format!("[[object]]\n{object}\n");
    let mut scene = parse(&toml, file).unwrap_or_else(|e| panic!("{object}: {e}"));
    scene.objects.remove(0).draws
}

fn position(draw: &SceneDraw, i: usize) -> DVec3 {
    Vec3::from(draw.vertices[i].position).as_dvec3()
}

fn normal(draw: &SceneDraw, i: usize) -> DVec3 {
    Vec3::from(draw.vertices[i].normal).as_dvec3()
}

/// One polygon GL rasterizes from a draw: its vertices in GL's winding order and the vertex
/// whose attributes flat shading uses.
struct Face {
    corners: Vec<usize>,
    provoking: usize,
}

/// GL 2.1 §2.6.1's assembly of the filled primitives, with §2.14.7's provoking vertices.
fn faces(primitive: Primitive, n: usize) -> Vec<Face> {
    let face = |corners: Vec<usize>, provoking: usize| Face { corners, provoking };
    match primitive {
        Primitive::Triangles => (0..n / 3)
            .map(|k| face(vec![3 * k, 3 * k + 1, 3 * k + 2], 3 * k + 2))
            .collect(),
        Primitive::TriangleStrip => (0..n.saturating_sub(2))
            .map(|k| {
                let corners = if k % 2 == 0 {
                    vec![k, k + 1, k + 2]
                } else {
                    vec![k + 1, k, k + 2]
                };
                face(corners, k + 2)
            })
            .collect(),
        Primitive::TriangleFan => (0..n.saturating_sub(2))
            .map(|k| face(vec![0, k + 1, k + 2], k + 2))
            .collect(),
        Primitive::Quads => (0..n / 4)
            .map(|k| face((4 * k..4 * k + 4).collect(), 4 * k + 3))
            .collect(),
        Primitive::QuadStrip => (0..(n / 2).saturating_sub(1))
            .map(|k| face(vec![2 * k, 2 * k + 1, 2 * k + 3, 2 * k + 2], 2 * k + 3))
            .collect(),
        Primitive::Polygon => vec![face((0..n).collect(), 0)],
        Primitive::Points | Primitive::Lines | Primitive::LineStrip | Primitive::LineLoop => {
            Vec::new()
        }
    }
}

/// Every filled face of the draws with the direction its front side faces: Newell's normal
/// of the corners, reversed under glFrontFace(GL_CW). Zero-area faces are left out.
fn front_faces(draws: &[SceneDraw]) -> Vec<(&SceneDraw, Face, DVec3)> {
    let mut out = Vec::new();
    for draw in draws {
        let sign = match draw.front_face {
            Some(FrontFace::Cw) => -1.0,
            _ => 1.0,
        };
        for face in faces(draw.primitive, draw.vertices.len()) {
            let c = &face.corners;
            let mut newell = DVec3::ZERO;
            for k in 0..c.len() {
                newell += position(draw, c[k]).cross(position(draw, c[(k + 1) % c.len()]));
            }
            let scale = c
                .iter()
                .map(|&i| position(draw, i).length())
                .fold(1.0, f64::max);
            if newell.length() > 1e-9 * scale * scale {
                out.push((draw, face, newell.normalize() * sign));
            }
        }
    }
    out
}

fn centroid(draw: &SceneDraw, corners: &[usize]) -> DVec3 {
    corners.iter().map(|&i| position(draw, i)).sum::<DVec3>() / corners.len() as f64
}

/// The mean of a face's corner normals lies on its front side: the normals agree with the
/// winding GL culls and lights two-sided by.
fn normals_agree_with_winding(draws: &[SceneDraw]) -> Result<(), String> {
    for (draw, face, front) in front_faces(draws) {
        let mean: DVec3 = face.corners.iter().map(|&i| normal(draw, i)).sum();
        if mean.dot(front) <= 0.0 {
            return Err(format!(
                "face at {} faces {front} but its normals average {}",
                centroid(draw, &face.corners),
                mean / face.corners.len() as f64
            ));
        }
    }
    Ok(())
}

/// Every vertex normal within `tolerance` of `expected(position)`.
fn normals_match(
    draws: &[SceneDraw],
    tolerance: f64,
    expected: impl Fn(DVec3) -> DVec3,
) -> Result<(), String> {
    for draw in draws {
        for i in 0..draw.vertices.len() {
            let (p, n) = (position(draw, i), normal(draw, i));
            let want = expected(p);
            if (n - want).length() > tolerance {
                return Err(format!("at {p}: normal {n}, expected {want}"));
            }
        }
    }
    Ok(())
}

fn unit_normals(draws: &[SceneDraw]) {
    for draw in draws {
        for v in &draw.vertices {
            let length = Vec3::from(v.normal).length();
            // f32 trigonometry and one normalization: a few ulps.
            assert!((length - 1.0).abs() < 1e-5, "normal {:?}", v.normal);
        }
    }
}

/// GLU's angles of a point: longitude φ from +y towards +x, colatitude θ from +z.
fn longitude(p: DVec3) -> f64 {
    p.x.atan2(p.y)
}

#[test]
fn glu_sphere_smooth_normals_are_radial_outside_and_inward_inside() {
    for texture in [false, true] {
        let sphere = |orientation: &str| {
            draws_of(&format!(
                "shape = {{ glu_sphere = {{ radius = 2.5, slices = 12, stacks = 7 }} }}\n\
                 orientation = \"{orientation}\"\ntexture_coords = {texture}"
            ))
        };
        let outside = sphere("outside");
        unit_normals(&outside);
        // f32 positions of radius 2.5 and f32 angles: about 1e-6.
        normals_match(&outside, 1e-5, |p| p.normalize()).expect("outside: radial");
        normals_agree_with_winding(&outside).expect("outside winding");
        // Outward: every front face looks away from the centre.
        for (draw, face, front) in front_faces(&outside) {
            assert!(front.dot(centroid(draw, &face.corners)) > 0.0);
        }
        let inside = sphere("inside");
        normals_match(&inside, 1e-5, |p| -p.normalize()).expect("inside: towards the centre");
        normals_agree_with_winding(&inside).expect("inside winding");
        // This test can fail: the outside oracle rejects the inside sphere's normals.
        assert!(normals_match(&inside, 1e-5, |p| p.normalize()).is_err());
    }
}

/// GLU_FLAT: the provoking vertex of each filled primitive carries the normal of the face's
/// middle, GLU's direction at the mean longitude and mean colatitude of its rings, so
/// glShadeModel(GL_FLAT) lights each face by it.
#[test]
fn glu_flat_normals_are_the_face_middles_on_the_provoking_vertices() {
    let radius = 3.0;
    let sphere = draws_of(&format!(
        "shape = {{ glu_sphere = {{ radius = {radius}, slices = 10, stacks = 6 }} }}\nnormals = \"flat\""
    ));
    unit_normals(&sphere);
    let middle = |draw: &SceneDraw, face: &Face| {
        let phi = longitude(centroid(draw, &face.corners));
        // The colatitudes of the face's rings (two distinct heights; a pole is one).
        let mut thetas: Vec<f64> = face
            .corners
            .iter()
            .map(|&i| (position(draw, i).z / radius).clamp(-1.0, 1.0).acos())
            .collect();
        thetas.sort_by(f64::total_cmp);
        let theta = (thetas[0] + thetas[thetas.len() - 1]) / 2.0;
        DVec3::new(
            theta.sin() * phi.sin(),
            theta.sin() * phi.cos(),
            theta.cos(),
        )
    };
    let mut checked = 0;
    for (draw, face, _) in front_faces(&sphere) {
        let n = normal(draw, face.provoking);
        let want = middle(draw, &face);
        // GLU's f32 sines and cosines of the rounded angles against f64 ones: ~1e-6.
        assert!(
            (n - want).length() < 1e-5,
            "face at {}: {n} vs {want}",
            centroid(draw, &face.corners)
        );
        // This test can fail: the smooth normal of the provoking vertex is not the middle's.
        assert!((position(draw, face.provoking).normalize() - want).length() > 1e-3);
        checked += 1;
    }
    assert_eq!(checked, 10 * 6, "every face of the sphere");

    // A frustum's flat normal: the cone's normal (h sin φ, h cos φ, base − top) / length at
    // the face's middle longitude.
    let (base, top, height) = (2.0f64, 1.0f64, 3.0f64);
    let cylinder = draws_of(&format!(
        "shape = {{ glu_cylinder = {{ base = {base}, top = {top}, height = {height}, slices = 9, stacks = 2 }} }}\nnormals = \"flat\""
    ));
    let length = ((base - top).powi(2) + height * height).sqrt();
    let faces = front_faces(&cylinder);
    assert_eq!(faces.len(), 9 * 2);
    for (draw, face, _) in faces {
        let phi = longitude(centroid(draw, &face.corners));
        let want = DVec3::new(height * phi.sin(), height * phi.cos(), base - top) / length;
        let n = normal(draw, face.provoking);
        assert!((n - want).length() < 1e-5, "{n} vs {want}");
    }
}

#[test]
fn glu_none_makes_no_normal_calls_so_vertices_keep_the_current_normal() {
    // gluQuadricNormals(GLU_NONE) and the listings that set no normal: every vertex has the
    // current normal, GL's initial (0, 0, 1) (each object starts from it).
    for object in [
        "shape = { glu_sphere = { radius = 1, slices = 8, stacks = 4 } }\nnormals = \"none\"",
        "shape = { glu_cylinder = { base = 1, top = 0.5, height = 2, slices = 8, stacks = 2 } }\nnormals = \"none\"",
        "shape = { glu_disk = { inner = 0.5, outer = 1, slices = 8, loops = 2 } }\nnormals = \"none\"\norientation = \"inside\"",
        "shape = { textbook_gear = { teeth = 8, radius = 1 } }",
        "shape = { textbook_cylinder = { radius = 1, height = 2, steps = 8 } }",
    ] {
        let draws = draws_of(object);
        assert!(!draws.is_empty());
        normals_match(&draws, 0.0, |_| DVec3::Z).unwrap_or_else(|e| panic!("{object}: {e}"));
    }
}

#[test]
fn cylinders_cones_and_disks_have_their_surface_normals() {
    // gluCylinder: (h·x/r, h·y/r, base − top) / √((base − top)² + h²) at a point of radius r.
    for (base, top, height) in [(1.5f64, 1.5f64, 2.0f64), (2.0, 0.5, 1.0), (1.0, 0.0, 3.0)] {
        let draws = draws_of(&format!(
            "shape = {{ glu_cylinder = {{ base = {base}, top = {top}, height = {height}, slices = 16, stacks = 3 }} }}"
        ));
        unit_normals(&draws);
        let length = ((base - top).powi(2) + height * height).sqrt();
        let surface = |p: DVec3| {
            // At the cone's apex (r = 0) the normal is that of its slice, not of the point:
            // the longitude is not given by the position there, so compare the z part only.
            let r = p.truncate().length();
            let xy = if r > 1e-9 {
                p.truncate() / r * height
            } else {
                glam::DVec2::ZERO
            };
            DVec3::new(xy.x, xy.y, base - top) / length
        };
        for draw in &draws {
            for i in 0..draw.vertices.len() {
                let (p, n) = (position(draw, i), normal(draw, i));
                let want = surface(p);
                if p.truncate().length() > 1e-9 {
                    assert!((n - want).length() < 1e-5, "at {p}: {n} vs {want}");
                } else {
                    assert!((n.z - want.z).abs() < 1e-5, "apex: {n}");
                }
            }
        }
        normals_agree_with_winding(&draws).expect("cylinder winding");
        let glut = draws_of(&format!(
            "shape = {{ glut_solid_cone = {{ base = {base}, height = {height}, slices = 16, stacks = 3 }} }}"
        ));
        let cone_length = (base * base + height * height).sqrt();
        for draw in &glut {
            for i in 0..draw.vertices.len() {
                let p = position(draw, i);
                let r = p.truncate().length();
                if r > 1e-9 {
                    let want = (p.truncate() / r * height).extend(base) / cone_length;
                    assert!((normal(draw, i) - want).length() < 1e-5);
                }
            }
        }
    }
    for (orientation, z) in [("outside", 1.0), ("inside", -1.0)] {
        for shape in [
            "glu_disk = { inner = 0, outer = 2, slices = 12, loops = 3 }",
            "glu_partial_disk = { inner = 1, outer = 2, slices = 12, loops = 3, start = 30, sweep = 100 }",
        ] {
            let draws = draws_of(&format!(
                "shape = {{ {shape} }}\norientation = \"{orientation}\""
            ));
            normals_match(&draws, 0.0, |_| DVec3::new(0.0, 0.0, z)).expect("disk plane normal");
            normals_agree_with_winding(&draws).expect("disk winding");
        }
    }
}

#[test]
fn glut_torus_and_sphere_normals_leave_the_surface_at_right_angles() {
    let (inner, outer) = (0.75f64, 2.0f64);
    let torus = draws_of(&format!(
        "shape = {{ glut_solid_torus = {{ inner = {inner}, outer = {outer}, sides = 10, rings = 14 }} }}"
    ));
    unit_normals(&torus);
    // From the nearest point of the core circle (radius `outer` in z = 0) to the vertex.
    normals_match(&torus, 1e-5, |p| {
        let core = (p.truncate().normalize() * outer).extend(0.0);
        (p - core) / inner
    })
    .expect("torus: away from the core circle");
    normals_agree_with_winding(&torus).expect("torus winding");
    let sphere =
        draws_of("shape = { glut_solid_sphere = { radius = 1.25, slices = 9, stacks = 5 } }");
    normals_match(&sphere, 1e-5, |p| p.normalize()).expect("glut sphere");
    let wire = draws_of("shape = { glut_wire_sphere = { radius = 1.25, slices = 9, stacks = 5 } }");
    normals_match(&wire, 1e-5, |p| p.normalize()).expect("wire sphere: lit lines too");
}

#[test]
fn glut_polyhedra_have_one_outward_normal_per_face_in_its_plane() {
    for solid in [
        "glut_solid_cube = { size = 1.5 }",
        "glut_solid_tetrahedron = {}",
        "glut_solid_octahedron = {}",
        "glut_solid_dodecahedron = {}",
        "glut_solid_icosahedron = {}",
    ] {
        let draws = draws_of(&format!("shape = {{ {solid} }}"));
        unit_normals(&draws);
        let faces = front_faces(&draws);
        assert!(faces.len() >= 4, "{solid}");
        for (draw, face, front) in faces {
            for &i in &face.corners {
                let n = normal(draw, i);
                // One glNormal per face (GLUT), equal to the face's plane normal.
                assert!((n - front).length() < 1e-5, "{solid}: {n} vs {front}");
            }
            // Convex and centred on the origin: the front side faces away from it.
            assert!(front.dot(centroid(draw, &face.corners)) > 0.0, "{solid}");
        }
    }
}

#[test]
fn the_teapots_auto_normals_are_unit_and_face_out_of_its_clockwise_fronts() {
    let draws = draws_of("shape = { glut_solid_teapot = { size = 1 } }");
    assert!(draws.iter().all(|d| d.front_face == Some(FrontFace::Cw)));
    unit_normals(&draws);
    normals_agree_with_winding(&draws).expect("GL_AUTO_NORMAL agrees with GLUT's CW fronts");
    // The body's normals point away from the vertical axis (y up once GLUT turns it).
    let mut body = 0;
    for draw in &draws {
        for i in 0..draw.vertices.len() {
            let (p, n) = (position(draw, i), normal(draw, i));
            // The body proper (radius 0.75 to 1 at size 1): below the rim's inward lip
            // (y = 0.45) and above the bottom's rounding, away from the spout and the handle,
            // which stay near the plane z = 0.
            if (-0.6..0.3).contains(&p.y) && p.z.abs() > 0.45 {
                let radial = DVec3::new(p.x, 0.0, p.z).normalize();
                assert!(n.dot(radial) > 0.3, "{p}: {n}");
                body += 1;
            }
        }
    }
    assert!(body > 100, "{body} body vertices");
}

#[test]
fn evaluator_normals_are_auto_normals_or_the_normal_map() {
    // P(u, v) = (u, v, (1 − 2v)²): a parabolic cylinder as a 2 × 3 Bézier net (x linear in
    // u, y = v, z's control values 1, −1, 1). ∂P/∂u × ∂P/∂v = (0, 4(1 − 2v), 1).
    let points = "[[[0, 0, 1], [1, 0, 1]], [[0, 0.5, -1], [1, 0.5, -1]], [[0, 1, 1], [1, 1, 1]]]";
    let auto = draws_of(&format!(
        "shape = {{ bezier_surface = {{ points = {points}, segments = [4, 8] }} }}"
    ));
    unit_normals(&auto);
    normals_match(&auto, 1e-5, |p| {
        DVec3::new(0.0, 4.0 * (1.0 - 2.0 * p.y), 1.0).normalize()
    })
    .expect("GL_AUTO_NORMAL");
    // GL_MAP2_NORMAL with a bilinear net: n(u, v) = (1 − u, u, 0), not normalized (GL leaves
    // that to GL_NORMALIZE).
    let mapped = draws_of(&format!(
        "shape = {{ bezier_surface = {{ points = {points}, segments = [4, 8], auto_normal = false, \
         normal_map = [[[1, 0, 0], [0, 1, 0]], [[1, 0, 0], [0, 1, 0]]] }} }}"
    ));
    normals_match(&mapped, 1e-6, |p| DVec3::new(1.0 - p.x, p.x, 0.0)).expect("GL_MAP2_NORMAL");
    // Neither: the current normal.
    let plain = draws_of(&format!(
        "shape = {{ bezier_surface = {{ points = {points}, segments = [2, 2], auto_normal = false }} }}"
    ));
    normals_match(&plain, 0.0, |_| DVec3::Z).expect("no normal map: the current normal");
}

#[test]
fn the_textbook_models_keep_their_listing_normals() {
    // Listings 5.2-5.3: one calcNormal (listing 5.1: (v0 − v1) × (v1 − v2), normalized) per
    // quad and per bottom triangle, negated on the inner wall, which is drawn under GL_CW:
    // so each face's normal is its plane normal on its front side.
    let glass = draws_of("shape = { textbook_glass = {} }");
    assert!(glass.iter().any(|d| d.front_face == Some(FrontFace::Cw)));
    unit_normals(&glass);
    for draw in &glass {
        let sign = if draw.front_face == Some(FrontFace::Cw) {
            -1.0
        } else {
            1.0
        };
        for face in faces(draw.primitive, draw.vertices.len()) {
            let [a, b, c] = [0, 1, 2].map(|k| position(draw, face.corners[k]));
            let listing = ((a - b).cross(b - c)).normalize() * sign;
            for &i in &face.corners {
                assert!((normal(draw, i) - listing).length() < 1e-4, "glass");
            }
        }
    }
    normals_agree_with_winding(&glass).expect("glass winding");
    // Listing 6.3's straw: radial; listing 6.2's umbrella: the frustum's normal.
    let straw = draws_of("shape = { textbook_straw = { sides = 12, radius = 1, height = 10 } }");
    normals_match(&straw, 1e-5, |p| p.truncate().normalize().extend(0.0)).expect("straw");
    let (r1, r2, h) = (3.0f64, 0.5f64, 2.0f64);
    let umbrella = draws_of(&format!(
        "shape = {{ textbook_umbrella = {{ sides = 12, radius1 = {r1}, radius2 = {r2}, height = {h} }} }}"
    ));
    let length = ((r1 - r2).powi(2) + h * h).sqrt();
    normals_match(&umbrella, 1e-5, |p| {
        (p.truncate().normalize() * h).extend(r1 - r2) / length
    })
    .expect("umbrella");
    normals_agree_with_winding(&umbrella).expect("umbrella winding");
}

#[test]
fn colour_by_normal_shows_the_normals_the_vertices_carry() {
    let draws = draws_of(
        "shape = { glu_sphere = { radius = 1, slices = 6, stacks = 3 } }\ncolor = \"normal\"",
    );
    for draw in &draws {
        for v in &draw.vertices {
            let n = Vec3::from(v.normal);
            let want = (n * 0.5 + Vec3::splat(0.5)).extend(1.0).to_array();
            assert_eq!(v.color, want);
        }
    }
    // A fixed colour is the current colour of every vertex; the normals stay.
    let coloured = draws_of(
        "shape = { glu_sphere = { radius = 1, slices = 6, stacks = 3 } }\ncolor = [1, 0, 0, 0.5]",
    );
    normals_match(&coloured, 1e-5, |p| p.normalize()).expect("normals kept");
    assert!(coloured
        .iter()
        .flat_map(|d| &d.vertices)
        .all(|v| v.color == [1.0, 0.0, 0.0, 0.5]));
}

/// A scratch directory for mesh files, removed when dropped.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("ashlar-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch directory");
        Self(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The regular tetrahedron (±1, ±1, ±1) with an even number of minus signs, faces
/// counter-clockwise seen from outside.
const TETRAHEDRON_OBJ: &str = "v 1 1 1\nv 1 -1 -1\nv -1 1 -1\nv -1 -1 1\n\
                               f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";

#[test]
fn loaded_meshes_bring_their_normals_or_get_smooth_ones() {
    let scratch = Scratch::new("mesh-normals");
    let dir = &scratch.0;
    std::fs::write(dir.join("tetra.obj"), TETRAHEDRON_OBJ).expect("write");
    // With `vn`: the file's normals, as given.
    std::fs::write(
        dir.join("lit.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0.6 0.8\nf 1//1 2//1 3//2\n",
    )
    .expect("write");
    std::fs::create_dir_all(dir.join("models")).expect("models/");
    std::fs::write(
        dir.join("models/tri.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
         property float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
         element face 1\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0 1 0 0\n1 0 0 0 1 0\n0 1 0 0 0 1\n3 0 1 2\n",
    )
    .expect("write");
    let scene_file = dir.join("scene.toml");

    let tetra = draws_in("mesh = \"tetra.obj\"", &scene_file);
    assert_eq!(tetra.len(), 1);
    assert_eq!(tetra[0].primitive, Primitive::Triangles);
    assert_eq!(tetra[0].vertices.len(), 12);
    // No normals in the file: smooth ones, which on a regular tetrahedron point from the
    // centre through each vertex (its three faces are symmetric about that axis).
    normals_match(&tetra, 1e-6, |p| p.normalize()).expect("computed smooth normals");
    normals_agree_with_winding(&tetra).expect("mesh winding");

    let lit = draws_in("mesh = \"lit.obj\"\ncolor = [0, 1, 0]", &scene_file);
    let normals: Vec<[f32; 3]> = lit[0].vertices.iter().map(|v| v.normal).collect();
    assert_eq!(
        normals,
        vec![[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.6, 0.8]]
    );
    assert!(lit[0]
        .vertices
        .iter()
        .all(|v| v.color == [0.0, 1.0, 0.0, 1.0]));

    let ply = draws_in("mesh = \"models/tri.ply\"", &scene_file);
    let normals: Vec<[f32; 3]> = ply[0].vertices.iter().map(|v| v.normal).collect();
    assert_eq!(
        normals,
        vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    );

    // A file that is not there is an error naming the key and the file.
    let err = parse("[[object]]\nmesh = \"missing.obj\"\n", &scene_file).expect_err("missing mesh");
    let message = err.to_string();
    assert!(message.contains(":2: object[0].mesh"), "{message}");
    assert!(message.contains("missing.obj"), "{message}");
}
