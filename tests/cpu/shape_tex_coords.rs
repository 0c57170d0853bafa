//! Shapes and meshes bring texture coordinates: what a scene object's `gpu::Vertex`es carry on
//! unit 0, judged against the GL code behind each shape written out here: SGI GLU's quad.c
//! (gluCylinder: s = 1 − i/slices, t = j/stacks; gluSphere: s = 1 − i/slices,
//! t = 1 − j/stacks, stacks emitted top ring first; gluDisk: (½ + x / 2·outer,
//! ½ + y / 2·outer)), GLUT's teapot (a bilinear GL_MAP2_TEXTURE_COORD_2 over each patch on a
//! 7 × 7 grid), listing 6.2's umbrella ((f, 1) on the small ring, (f, 0) on the large one),
//! and, for OBJ (`vt`, per face corner) and PLY (`s t`, `u v`, `texture_u texture_v`) files
//! written here, the file's values. Where a source sets none, GL's current value (0, 0, 0, 1).
//! No GPU: only parsing.

use std::path::{Path, PathBuf};

use ashlar::scene::{parse, SceneDraw};

/// GL's initial current texture coordinates.
const INITIAL: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

fn draws_in(object: &str, file: &Path) -> Vec<SceneDraw> {
    let toml = format!("[[object]]\n{object}\n");
    let mut scene = parse(&toml, file).unwrap_or_else(|e| panic!("{object}: {e}"));
    scene.objects.remove(0).draws
}

fn draws_of(object: &str) -> Vec<SceneDraw> {
    draws_in(object, Path::new("tex.toml"))
}

fn unit0(draw: &SceneDraw) -> Vec<[f32; 4]> {
    draw.vertices.iter().map(|v| v.tex_coords[0]).collect()
}

/// glTexCoord2f(s, t) as GL stores it.
fn st(s: f32, t: f32) -> [f32; 4] {
    [s, t, 0.0, 1.0]
}

/// How many vertices of a filled gluCylinder (stacks quad strips of slices + 1 pairs) differ
/// from quad.c's `glTexCoord2f(1 - (float) i / slices, (float) j / stacks)` at the low ring
/// and `(j+1) / stacks` at the high one, outside orientation (low vertex first). Also checks
/// the pair's position is at angle 2πi/slices (x = r sin, y = r cos), so s is tied to where
/// it is.
fn glu_cylinder_mismatches(draws: &[SceneDraw], slices: usize, stacks: usize) -> usize {
    assert_eq!(draws.len(), stacks);
    let mut wrong = 0;
    for (j, draw) in draws.iter().enumerate() {
        assert_eq!(draw.vertices.len(), 2 * (slices + 1));
        for i in 0..=slices {
            let s = 1.0 - i as f32 / slices as f32;
            let angle = 2.0 * std::f64::consts::PI * i as f64 / slices as f64;
            for (k, ring) in [(2 * i, j), (2 * i + 1, j + 1)] {
                let v = &draw.vertices[k];
                assert!((f64::from(v.position[0]) - angle.sin()).abs() < 1e-5);
                assert!((f64::from(v.position[1]) - angle.cos()).abs() < 1e-5);
                if v.tex_coords[0] != st(s, ring as f32 / stacks as f32) {
                    wrong += 1;
                }
            }
        }
    }
    wrong
}

#[test]
fn glu_cylinder_carries_glu_quadric_texture_coordinates() {
    let shape =
        "shape = { glu_cylinder = { base = 1, top = 1, height = 2, slices = 4, stacks = 2 } }";
    let textured = draws_of(&format!("{shape}\ntexture_coords = true"));
    assert_eq!(glu_cylinder_mismatches(&textured, 4, 2), 0);
    // This test can fail: without gluQuadricTexture every vertex keeps GL's (0, 0, 0, 1),
    // which the oracle rejects (as it rejected the scene path before it copied the
    // generator's coordinates).
    let plain = draws_of(shape);
    assert!(plain.iter().flat_map(unit0).all(|t| t == INITIAL));
    assert!(glu_cylinder_mismatches(&plain, 4, 2) > 0);
}

#[test]
fn glu_sphere_carries_glu_quadric_texture_coordinates() {
    let (slices, stacks) = (4usize, 3usize);
    let draws = draws_of(
        "shape = { glu_sphere = { radius = 1, slices = 4, stacks = 3 } }\ntexture_coords = true",
    );
    // With texture coordinates GLU draws every stack as a quad strip (no fans at the poles),
    // outside: the vertex on ring j + 1 (further from +z) first, then ring j.
    assert_eq!(draws.len(), stacks);
    for (j, draw) in draws.iter().enumerate() {
        for i in 0..=slices {
            let s = 1.0 - i as f32 / slices as f32;
            for (k, ring) in [(2 * i, j + 1), (2 * i + 1, j)] {
                let v = &draw.vertices[k];
                let z = (std::f64::consts::PI * ring as f64 / stacks as f64).cos();
                assert!((f64::from(v.position[2]) - z).abs() < 1e-5, "{k}: {v:?}");
                assert_eq!(
                    v.tex_coords[0],
                    st(s, 1.0 - ring as f32 / stacks as f32),
                    "stack {j} vertex {k}"
                );
            }
        }
    }
}

#[test]
fn glu_disk_centres_the_texture_on_the_disk() {
    let outer = 2.0f32;
    let draws = draws_of(
        "shape = { glu_disk = { inner = 0.5, outer = 2, slices = 6, loops = 2 } }\ntexture_coords = true",
    );
    let mut count = 0;
    for v in draws.iter().flat_map(|d| &d.vertices) {
        // quad.c: texLow = radiusLow / outerRadius / 2; (texLow sin + ½, texLow cos + ½),
        // i.e. ½ + position / (2 · outer). Tolerance: sin·r/outer/2 and x/(2·outer) round
        // differently in the last bits.
        let expected = [
            0.5 + v.position[0] / (2.0 * outer),
            0.5 + v.position[1] / (2.0 * outer),
        ];
        let t = v.tex_coords[0];
        assert!((t[0] - expected[0]).abs() < 1e-6 && (t[1] - expected[1]).abs() < 1e-6);
        assert_eq!((t[2], t[3]), (0.0, 1.0));
        count += 1;
    }
    assert!(count > 0);
}

#[test]
fn glut_teapot_maps_each_patch_over_its_grid() {
    let draws = draws_of("shape = { glut_solid_teapot = { size = 1 } }");
    // GLUT: glMap2f(GL_MAP2_TEXTURE_COORD_2, 0, 1, 2, 2, 0, 1, 4, 2, tex) with corners
    // (0, 0), (1, 0), (0, 1), (1, 1) and glMapGrid2f(7, 0, 1, 7, 0, 1): every vertex is at a
    // grid point (i/7, j/7), and every grid point of [0, 1]² occurs. Tolerance: the evaluator
    // computes u = i/7 and the bilinear map in f32.
    let grid = 7.0f32;
    let mut seen = [[false; 8]; 8];
    for t in draws.iter().flat_map(unit0) {
        let (i, j) = ((t[0] * grid).round(), (t[1] * grid).round());
        assert!(
            (t[0] * grid - i).abs() < 1e-4 && (t[1] * grid - j).abs() < 1e-4,
            "{t:?}"
        );
        assert!(
            (0.0..=grid).contains(&i) && (0.0..=grid).contains(&j),
            "{t:?}"
        );
        assert_eq!((t[2], t[3]), (0.0, 1.0));
        seen[i as usize][j as usize] = true;
    }
    assert!(seen.iter().flatten().all(|&s| s), "{seen:?}");
}

#[test]
fn umbrella_has_listing_6_2s_coordinates_and_the_straw_none() {
    let n = 10usize;
    let draws = draws_of(
        "shape = { textbook_umbrella = { sides = 10, radius1 = 1, radius2 = 30, height = 15 } }",
    );
    let v = &draws[0].vertices;
    assert_eq!(v.len(), 2 * (n + 1));
    let mut f = 0.0f32;
    for i in 0..=n {
        // Listing 6.2: glTexCoord2f(f, 1.0) before the radius1 vertex at −height/2, then
        // glTexCoord2f(f, 0.0) before the radius2 vertex at +height/2; f += 1.0/n, as the
        // listing accumulates it (within 1e-5 of i/n for n = 10).
        assert_eq!(v[2 * i].position[2], -7.5);
        assert_eq!(v[2 * i + 1].position[2], 7.5);
        for (k, t) in [(2 * i, 1.0), (2 * i + 1, 0.0)] {
            let got = v[k].tex_coords[0];
            assert!((got[0] - f).abs() < 1e-5, "{k}: {got:?} vs f = {f}");
            assert_eq!(&got[1..], &[t, 0.0, 1.0]);
        }
        f += (1.0 / n as f64) as f32;
    }
    // Listing 6.3's straw calls no glTexCoord (and draws with texturing off): GL's current
    // value, which in a scene object of its own is the initial one.
    let straw = draws_of("shape = { textbook_straw = { sides = 8, radius = 1, height = 150 } }");
    assert!(straw.iter().flat_map(unit0).all(|t| t == INITIAL));
    // GLUT's spheres come from a quadric without texture coordinates.
    let sphere = draws_of("shape = { glut_solid_sphere = { radius = 1, slices = 6, stacks = 4 } }");
    assert!(sphere.iter().flat_map(unit0).all(|t| t == INITIAL));
}

/// A directory of its own for the files one test writes.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ashlar-tex-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The unit-0 coordinates of a scene object drawing `file` (written with `text`).
fn mesh_tex_coords(dir: &Path, file: &str, text: &str) -> Vec<[f32; 4]> {
    std::fs::write(dir.join(file), text).expect("write mesh");
    let draws = draws_in(&format!("mesh = \"{file}\""), &dir.join("scene.toml"));
    draws.iter().flat_map(unit0).collect()
}

#[test]
fn obj_vt_reaches_each_face_corner() {
    let dir = scratch("obj");
    // A quad fanned into (1, 2, 3), (1, 3, 4); vt with one, two and three components; then a
    // triangle naming vertex 2 with another vt (a seam: one position, two coordinates) by a
    // negative reference, and a face without vt.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
               vt 0.1 0.2\nvt 0.9 0.2 0.5\nvt 0.9 0.8\nvt 0.3\n\
               f 1/1 2/2 3/3 4/4\n\
               vt 0.5 0.625\n\
               f 2/-1/ 4/4 3/3\n\
               f 1 2 4\n";
    let got = mesh_tex_coords(&dir, "quad.obj", obj);
    let expected = [
        // (1, 2, 3)
        [0.1, 0.2, 0.0, 1.0],
        [0.9, 0.2, 0.5, 1.0],
        [0.9, 0.8, 0.0, 1.0],
        // (1, 3, 4)
        [0.1, 0.2, 0.0, 1.0],
        [0.9, 0.8, 0.0, 1.0],
        [0.3, 0.0, 0.0, 1.0],
        // (2, 4, 3) with vertex 2's second vt
        [0.5, 0.625, 0.0, 1.0],
        [0.3, 0.0, 0.0, 1.0],
        [0.9, 0.8, 0.0, 1.0],
        // no vt: GL's initial value
        INITIAL,
        INITIAL,
        INITIAL,
    ];
    assert_eq!(got, expected);

    // A file without vt: every corner GL's initial value.
    let plain = mesh_tex_coords(&dir, "plain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(plain, vec![INITIAL; 3]);

    // A vt reference outside the file's vt is an error naming the line and the statement.
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n").expect("write");
    let e = ashlar::mesh::load(&bad, &Default::default()).expect_err("vt 2 does not exist");
    let message = e.to_string();
    assert!(
        message.contains("line 5") && message.contains("f 1/1 2/2 3/1") && message.contains("vt"),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn obj_corner_coordinates_survive_welding() {
    let dir = scratch("weld");
    // Two triangles with their own copies of the shared edge's vertices: welding merges the
    // copies, each corner keeps its vt.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
               vt 0 0\nvt 1 0\nvt 0 1\nvt 0.25 0\nvt 1 1\nvt 0 0.75\n\
               f 1/1 2/2 3/3\nf 4/4 5/5 6/6\n";
    let path = dir.join("two.obj");
    std::fs::write(&path, obj).expect("write");
    let loaded =
        ashlar::mesh::load(&path, &ashlar::mesh::LoadOptions { weld: Some(1e-6) }).expect("load");
    assert_eq!(loaded.mesh.positions.len(), 4);
    assert_eq!(loaded.mesh.triangles.len(), 2);
    let tex = loaded.tex_coords.expect("the file has vt");
    let uv = |t: usize, c: usize| tex[t][c].truncate().to_array();
    assert_eq!(
        [uv(0, 0), uv(0, 1), uv(0, 2)],
        [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    );
    assert_eq!(
        [uv(1, 0), uv(1, 1), uv(1, 2)],
        [[0.25, 0.0], [1.0, 1.0], [0.0, 0.75]]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ply_texture_properties_reach_the_vertices() {
    let dir = scratch("ply");
    let values = [[0.0, 0.25], [1.0, 0.25], [1.0, 0.75], [0.5, 1.0]];
    for (s, t) in [("s", "t"), ("u", "v"), ("texture_u", "texture_v")] {
        let vertices: String = [[0, 0], [1, 0], [1, 1], [0, 1]]
            .iter()
            .zip(&values)
            .map(|([x, y], [a, b])| format!("{x} {y} 0 {a} {b}\n"))
            .collect();
        let ply = format!(
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
             property float z\nproperty float {s}\nproperty float {t}\nelement face 1\n\
             property list uchar int vertex_indices\nend_header\n{vertices}4 0 1 2 3\n"
        );
        let got = mesh_tex_coords(&dir, &format!("quad_{s}.ply"), &ply);
        // The quad fans into (0, 1, 2), (0, 2, 3).
        let expected: Vec<[f32; 4]> = [0, 1, 2, 0, 2, 3]
            .iter()
            .map(|&k| st(values[k][0], values[k][1]))
            .collect();
        assert_eq!(got, expected, "properties {s}, {t}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
