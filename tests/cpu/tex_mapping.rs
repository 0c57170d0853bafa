//! The textbook's mapping functions (6.1.1) and the scene keys `tex_coords` /
//! `tex_coords_units`. Oracles: hand-computed (s, t) at known points (equator, poles, the
//! seam: s = 1 − α/2π with α from +y towards +x, spherical t = 1 − θ/π, cylindrical t the
//! height fraction of the bounding box), and GLU quad.c's own texture coordinates, which the
//! mapping reproduces on a gluSphere and a gluCylinder; the keys against the values written in
//! the scene with GL's defaults for missing components, and every error naming its key. No
//! GPU: only parsing.

use std::path::Path;

use ashlar::geometry::texmap::{map_position, map_primitive, Mapping, MappingFrame};
use ashlar::geometry::Primitive;
use ashlar::scene::{parse, SceneDraw};
use glam::{Vec2, Vec3};

/// The frame of a unit sphere at the origin (or a cylinder from z = −1 to 1).
const UNIT: MappingFrame = MappingFrame {
    centre: Vec3::ZERO,
    z_min: -1.0,
    z_max: 1.0,
};

fn close(a: Vec2, b: [f32; 2]) -> bool {
    // f64 trigonometry rounded to f32: within a few ulps of the hand values.
    (a - Vec2::from(b)).abs().max_element() < 1e-6
}

#[test]
fn spherical_mapping_at_known_points() {
    let s = |p: [f32; 3]| map_position(Mapping::Spherical, &UNIT, Vec3::from(p));
    // The equator: α = 0 at +y (s = 1), a quarter turn towards +x (s = ¾), +y's antipode (½),
    // −x (¼); t = ½.
    for (p, expected) in [
        ([0.0, 1.0, 0.0], [1.0, 0.5]),
        ([1.0, 0.0, 0.0], [0.75, 0.5]),
        ([0.0, -1.0, 0.0], [0.5, 0.5]),
        ([-1.0, 0.0, 0.0], [0.25, 0.5]),
        // 45° above the equator over +x: θ = π/4, t = ¾; the radius does not matter.
        ([3.0, 0.0, 3.0], [0.75, 0.75]),
    ] {
        let m = s(p);
        assert!(close(m.st, expected) && !m.on_axis, "{p:?}: {m:?}");
    }
    // The poles: t = 1 at +z, 0 at −z, and no longitude.
    let north = s([0.0, 0.0, 2.0]);
    let south = s([0.0, 0.0, -0.5]);
    assert!(north.on_axis && south.on_axis);
    assert_eq!((north.st.y, south.st.y), (1.0, 0.0));
}

#[test]
fn cylindrical_mapping_at_known_points() {
    let frame = MappingFrame {
        centre: Vec3::new(1.0, 1.0, 0.0),
        z_min: -1.0,
        z_max: 3.0,
    };
    let c = |p: [f32; 3]| map_position(Mapping::Cylindrical, &frame, Vec3::from(p));
    // Round the axis x = y = 1: +y of it at mid-height, +x of it at the bottom, −y at the top.
    assert!(close(c([1.0, 5.0, 1.0]).st, [1.0, 0.5]));
    assert!(close(c([2.0, 1.0, -1.0]).st, [0.75, 0.0]));
    assert!(close(c([1.0, 0.0, 3.0]).st, [0.5, 1.0]));
    assert!(c([1.0, 1.0, 2.0]).on_axis);
    // A flat box has no height to measure: t = 0.
    let flat = MappingFrame {
        z_max: -1.0,
        ..frame
    };
    assert_eq!(
        map_position(Mapping::Cylindrical, &flat, Vec3::new(2.0, 1.0, -1.0))
            .st
            .y,
        0.0
    );
}

/// A point of the unit circle at `degrees` from +y towards +x, at height z.
fn at(degrees: f64, z: f32) -> Vec3 {
    let a = degrees.to_radians();
    Vec3::new(a.sin() as f32, a.cos() as f32, z)
}

#[test]
fn the_seam_is_unwrapped_within_each_primitive_and_poles_take_their_neighbours_s() {
    // A triangle across the seam: α = 350°, 10°, 0° have s = 1/36, 35/36 and 1 one by one.
    let triangle = [at(350.0, 0.0), at(10.0, 0.0), at(0.0, 0.0)];
    let plain: Vec<f32> = triangle
        .iter()
        .map(|&p| map_position(Mapping::Cylindrical, &UNIT, p).st.x)
        .collect();
    let span = |s: &[f32]| {
        s.iter().copied().fold(f32::MIN, f32::max) - s.iter().copied().fold(f32::MAX, f32::min)
    };
    // This test can fail: per vertex, the triangle would run back across almost the whole
    // texture, which the check below rejects.
    assert!(span(&plain) > 0.9, "{plain:?}");
    let st = map_primitive(Mapping::Cylindrical, &UNIT, Primitive::Triangles, &triangle);
    let s: Vec<f32> = st.iter().map(|v| v.x).collect();
    // Unwrapped from the first vertex: 1/36, 35/36 − 1, 1 − 1.
    for (got, expected) in s.iter().zip([1.0 / 36.0, -1.0 / 36.0, 0.0]) {
        assert!((got - expected).abs() < 1e-6, "{s:?}");
    }
    assert!(span(&s) < 0.1);

    // Two triangles of GL_TRIANGLES are unwrapped independently: the second, away from the
    // seam, keeps its own values.
    let two = [
        triangle.as_slice(),
        &[at(90.0, 0.0), at(100.0, 0.0), at(95.0, 1.0)],
    ]
    .concat();
    let st = map_primitive(Mapping::Cylindrical, &UNIT, Primitive::Triangles, &two);
    assert!((st[3].x - 0.75).abs() < 1e-6, "{st:?}");

    // A pole corner takes the mean s of its two neighbours: the wedge's middle.
    let wedge = [Vec3::Z, at(90.0, 0.0), at(180.0, 0.0)];
    let st = map_primitive(Mapping::Spherical, &UNIT, Primitive::Triangles, &wedge);
    assert!(close(st[0], [0.625, 1.0]), "{st:?}");
}

fn draws_of(object: &str) -> Vec<SceneDraw> {
    let toml = format!("[[object]]\n{object}\n");
    let mut scene = parse(&toml, Path::new("map.toml")).unwrap_or_else(|e| panic!("{object}: {e}"));
    scene.objects.remove(0).draws
}

#[test]
fn spherical_mapping_of_a_glu_sphere_gives_glu_quadric_textures_coordinates() {
    // Drawn with gluQuadricTexture's strips (so GLU's vertex order), the texture coordinates
    // replaced by the mapping: quad.c's (1 − i/slices, 1 − j/stacks) come back, the seam
    // column included (unwrapped along each strip to s = 0); the pole rows' t exactly.
    let (slices, stacks) = (8usize, 4usize);
    let draws = draws_of(
        "shape = { glu_sphere = { radius = 2, slices = 8, stacks = 4 } }\n\
         texture_coords = true\ntex_coords_units = [\"spherical\"]",
    );
    for (j, draw) in draws.iter().enumerate() {
        for i in 0..=slices {
            for (k, ring) in [(2 * i, j + 1), (2 * i + 1, j)] {
                let got = draw.vertices[k].tex_coords[0];
                let t = 1.0 - ring as f32 / stacks as f32;
                assert!((got[1] - t).abs() < 1e-6, "{j} {k}: {got:?}");
                if ring != 0 && ring != stacks {
                    let s = 1.0 - i as f32 / slices as f32;
                    assert!((got[0] - s).abs() < 1e-6, "{j} {k}: {got:?} vs s = {s}");
                }
                assert_eq!(&got[2..], &[0.0, 1.0]);
            }
        }
    }
}

#[test]
fn cylindrical_mapping_of_a_glu_cylinder_gives_glu_quadric_textures_coordinates() {
    let (slices, stacks) = (6usize, 3usize);
    let draws = draws_of(
        "shape = { glu_cylinder = { base = 1, top = 1, height = 3, slices = 6, stacks = 3 } }\n\
         tex_coords = \"cylindrical\"",
    );
    for (j, draw) in draws.iter().enumerate() {
        for i in 0..=slices {
            for (k, ring) in [(2 * i, j), (2 * i + 1, j + 1)] {
                let got = draw.vertices[k].tex_coords[0];
                let expected = [1.0 - i as f32 / slices as f32, ring as f32 / stacks as f32];
                assert!(
                    close(Vec2::new(got[0], got[1]), expected),
                    "{got:?} vs {expected:?}"
                );
            }
        }
    }
}

#[test]
fn listed_tex_coords_take_gls_defaults_for_missing_components() {
    let draws = draws_of(
        "primitive = \"triangles\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n\
         tex_coords = [[0.5], [0.25, 0.75], [1, 2, 3]]",
    );
    let got: Vec<_> = draws[0].vertices.iter().map(|v| v.tex_coords).collect();
    let unit1 = [0.0, 0.0, 0.0, 1.0];
    assert_eq!(
        got,
        [
            [[0.5, 0.0, 0.0, 1.0], unit1],
            [[0.25, 0.75, 0.0, 1.0], unit1],
            [[1.0, 2.0, 3.0, 1.0], unit1],
        ]
    );
}

#[test]
fn tex_coords_units_set_each_unit() {
    // Unit 0 listed, unit 1 mapped: the triangle's bounding box is centred at (0, 0, 0.5), so
    // (0, 1, 0) is at α = 0 (s = 1) and its height fraction is 0; (1, 0, 1) is a quarter turn
    // on (s = ¾) at the top (t = 1); (−1, −1, 0.5) is at α = 225° (s = 3/8) at mid-height.
    let draws = draws_of(
        "primitive = \"triangles\"\nvertices = [[0, 1, 0], [1, 0, 1], [-1, -1, 0.5]]\n\
         tex_coords_units = [ [[0, 0], [1, 0], [0, 1]], \"cylindrical\" ]",
    );
    let v = &draws[0].vertices;
    assert_eq!(v[1].tex_coords[0], [1.0, 0.0, 0.0, 1.0]);
    for (k, expected) in [[1.0, 0.0], [0.75, 1.0], [0.375, 0.5]].iter().enumerate() {
        let t = v[k].tex_coords[1];
        assert!(close(Vec2::new(t[0], t[1]), *expected), "{k}: {t:?}");
    }
}

#[test]
fn meshes_take_a_mapping() {
    let dir = std::env::temp_dir().join(format!("ashlar-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(
        dir.join("tri.obj"),
        "v 0 1 0\nv 1 0 1\nv -1 -1 0.5\nf 1 2 3\n",
    )
    .expect("obj");
    let toml = "[[object]]\nmesh = \"tri.obj\"\ntex_coords = \"cylindrical\"\n";
    let scene = parse(toml, &dir.join("scene.toml")).expect("scene");
    let v = &scene.objects[0].draws[0].vertices;
    // The same triangle as `tex_coords_units_set_each_unit`'s, so the same values.
    for (k, expected) in [[1.0, 0.0], [0.75, 1.0], [0.375, 0.5]].iter().enumerate() {
        let t = v[k].tex_coords[0];
        assert!(close(Vec2::new(t[0], t[1]), *expected), "{k}: {t:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn error(object: &str) -> String {
    match parse(&format!("[[object]]\n{object}\n"), Path::new("map.toml")) {
        Ok(_) => panic!("parsed: {object}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn errors_name_the_key_and_what_was_expected() {
    let triangle = "primitive = \"triangles\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n";
    let cases = [
        (
            "tex_coords = [[0, 0], [1, 0]]",
            "object[0].tex_coords",
            "one texture coordinate per vertex (3), got 2",
        ),
        (
            "tex_coords = [[0, 0], [1, 0, 0, 1], [0, 1]]",
            "object[0].tex_coords[1]",
            "[s], [s, t] or [s, t, r], got 4 components",
        ),
        (
            "tex_coords = [[0, 0], [], [0, 1]]",
            "object[0].tex_coords[1]",
            "got 0 components",
        ),
        (
            "tex_coords = [[0, 0], [1, 0], [0, nan]]",
            "object[0].tex_coords[2][1]",
            "finite",
        ),
        (
            "tex_coords = \"planar\"",
            "object[0].tex_coords",
            "\"spherical\" or \"cylindrical\", got \"planar\"",
        ),
        (
            "tex_coords_units = [\"spherical\", \"spherical\", \"spherical\"]",
            "object[0].tex_coords_units",
            "3 units given; expected at most 2",
        ),
        (
            "tex_coords_units = [\"spherical\", [[0, 0]]]",
            "object[0].tex_coords_units[1]",
            "one texture coordinate per vertex (3), got 1",
        ),
        (
            "tex_coords = \"spherical\"\ntex_coords_units = [\"spherical\"]",
            "object[0].tex_coords_units",
            "give one of them",
        ),
    ];
    for (keys, key, expected) in cases {
        let message = error(&format!("{triangle}{keys}"));
        assert!(
            message.contains(&format!("{key}:")) && message.contains(expected),
            "{keys}: {message}"
        );
    }
    // Explicit lists belong to listed vertices.
    let message = error(
        "shape = { glu_sphere = { radius = 1, slices = 4, stacks = 2 } }\ntex_coords = [[0, 0]]",
    );
    assert!(
        message.contains("object[0].tex_coords:")
            && message.contains("\"spherical\" or \"cylindrical\""),
        "{message}"
    );
}
