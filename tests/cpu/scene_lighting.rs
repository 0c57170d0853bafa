//! The scene format's lighting, material and fog keys (README "Scene format") reach
//! `RasterState::shading` exactly as the GL calls they name would set it: values written out
//! in the test, GL's defaults where a key is absent, light positions and spot directions moved
//! from world to eye space by the camera's view (hand-computed gluLookAt), objects inheriting
//! the scene's lights and overriding state, materials per object, and per-vertex normals and
//! fog coordinates in the vertices. No GPU: only parsing.

use std::path::Path;

use ashlar::render::shading::{
    ColorMaterial, ColorMaterialMode, Faces, Fog, FogCoord, FogMode, Hint, Light, Material,
    Shading, SpecularModel,
};
use ashlar::scene::{parse, Scene};

fn scene(toml: &str) -> Scene {
    parse(toml, Path::new("lighting.toml")).unwrap_or_else(|e| panic!("scene parses: {e}"))
}

/// The shading state object `index` draws with.
fn shading(scene: &Scene, index: usize) -> &Shading {
    &scene.objects[index].state.shading
}

const TRIANGLE: &str = r#"
[[object]]
primitive = "triangles"
vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
"#;

/// Every element within `tolerance` of the expectation.
fn assert_close<const N: usize>(got: [f32; N], want: [f32; N], tolerance: f32, what: &str) {
    for (g, w) in got.iter().zip(&want) {
        assert!(
            (g - w).abs() <= tolerance,
            "{what}: got {got:?}, expected {want:?}"
        );
    }
}

#[test]
fn a_scene_without_lighting_keys_has_gls_initial_shading() {
    let s = scene(TRIANGLE);
    // GL 2.1 tables 6.9-6.11 written out, not Shading::default(): the oracle must not be the
    // code under test.
    let shading = shading(&s, 0);
    assert!(!shading.lighting && !shading.fog_enabled);
    assert!(!shading.normalize && !shading.rescale_normal);
    assert_eq!(shading.color_material, None);
    assert_eq!(shading.model.global_ambient, [0.2, 0.2, 0.2, 1.0]);
    assert!(!shading.model.two_side && !shading.model.local_viewer);
    assert!(!shading.model.separate_specular);
    for (i, light) in shading.lights.iter().enumerate() {
        assert!(!light.enabled, "light {i}");
        let first = if i == 0 { 1.0 } else { 0.0 };
        assert_eq!(light.diffuse, [first, first, first, 1.0], "light {i}");
        assert_eq!(light.specular, [first, first, first, 1.0], "light {i}");
        assert_eq!(light.ambient, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(light.position, [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(light.spot_direction, [0.0, 0.0, -1.0]);
        assert_eq!(
            (light.spot_exponent, light.spot_cutoff),
            (0.0, 180.0),
            "light {i}"
        );
        assert_eq!(light.attenuation, [1.0, 0.0, 0.0]);
    }
    for m in &shading.materials {
        assert_eq!(m.ambient, [0.2, 0.2, 0.2, 1.0]);
        assert_eq!(m.diffuse, [0.8, 0.8, 0.8, 1.0]);
        assert_eq!(m.specular, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(m.emission, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(m.shininess, 0.0);
        assert_eq!(m.specular_model, SpecularModel::Blinn);
    }
    assert_eq!(
        (shading.fog.mode, shading.fog.start, shading.fog.end),
        (FogMode::Exp, 0.0, 1.0),
        "GL's initial fog mode is GL_EXP"
    );
    assert_eq!((shading.fog.density, shading.fog.color), (1.0, [0.0; 4]));
    assert_eq!(
        (shading.fog.hint, shading.fog.coord),
        (Hint::DontCare, FogCoord::Depth)
    );
    // And the vertices carry GL's initial current normal and fog coordinate.
    for v in &s.objects[0].draws[0].vertices {
        assert_eq!((v.normal, v.fog_coord), ([0.0, 0.0, 1.0], 0.0));
    }
}

#[test]
fn every_lighting_key_reaches_the_state_exactly() {
    // An identity view: world space is eye space, so positions are stored as written.
    let s = scene(&format!(
        r#"
[state]
lighting = true
normalize = true
rescale_normal = true
shade_model = "phong"
color_material = "ambient_and_diffuse"
fog = {{ mode = "linear", color = [0.5, 0.25, 0.125, 1], start = 2.0, end = 12.5, density = 0.75, hint = "fastest", coord = "radial" }}

[lighting]
global_ambient = [0.1, 0.2, 0.3, 0.4]
two_side = true
local_viewer = true
separate_specular = true

[[light]]
position = [1, 2, 3, 1]
ambient = [0.05, 0.1, 0.15, 1]
diffuse = [0.9, 0.8, 0.7]
specular = [2, 1.5, 1, 1]
spot_direction = [0, -1, 0]
spot_exponent = 64
spot_cutoff = 30
constant_attenuation = 0.5
linear_attenuation = 0.25
quadratic_attenuation = 0.125

[[light]]
position = [0, 0, -1, 0]
spot_cutoff = 180
spot_exponent = 128

{TRIANGLE}
material = {{ ambient = [0.1, 0, 0, 1], diffuse = [0, 0.6, 0, 0.5], specular = [1, 1, 1, 1], emission = [0, 0, 0.2, 1], shininess = 96, specular_model = "schlick" }}
back_material = {{ diffuse = [0.3, 0.3, 0.9, 1], shininess = 8 }}
front_material = {{ specular_model = "phong" }}
"#
    ));
    let shading = shading(&s, 0);
    assert!(shading.lighting && shading.normalize && shading.rescale_normal);
    assert_eq!(
        s.objects[0].state.shade_model,
        ashlar::gpu::state::ShadeModel::Phong
    );
    assert_eq!(
        shading.color_material,
        Some(ColorMaterial {
            faces: Faces::FrontAndBack,
            mode: ColorMaterialMode::AmbientAndDiffuse
        })
    );
    assert!(shading.fog_enabled);
    assert_eq!(
        shading.fog,
        Fog {
            mode: FogMode::Linear,
            color: [0.5, 0.25, 0.125, 1.0],
            start: 2.0,
            end: 12.5,
            density: 0.75,
            coord: FogCoord::Radial,
            hint: Hint::Fastest,
        }
    );
    assert_eq!(shading.model.global_ambient, [0.1, 0.2, 0.3, 0.4]);
    assert!(shading.model.two_side && shading.model.local_viewer);
    assert!(shading.model.separate_specular);
    assert_eq!(
        shading.lights[0],
        Light {
            enabled: true,
            ambient: [0.05, 0.1, 0.15, 1.0],
            diffuse: [0.9, 0.8, 0.7, 1.0],
            specular: [2.0, 1.5, 1.0, 1.0],
            position: [1.0, 2.0, 3.0, 1.0],
            spot_direction: [0.0, -1.0, 0.0],
            spot_exponent: 64.0,
            spot_cutoff: 30.0,
            attenuation: [0.5, 0.25, 0.125],
        }
    );
    // The second light: what was given, GL's defaults for a light other than 0 (black
    // diffuse and specular) for the rest.
    assert_eq!(
        shading.lights[1],
        Light {
            enabled: true,
            ambient: [0.0, 0.0, 0.0, 1.0],
            diffuse: [0.0, 0.0, 0.0, 1.0],
            specular: [0.0, 0.0, 0.0, 1.0],
            position: [0.0, 0.0, -1.0, 0.0],
            spot_direction: [0.0, 0.0, -1.0],
            spot_exponent: 128.0,
            spot_cutoff: 180.0,
            attenuation: [1.0, 0.0, 0.0],
        }
    );
    assert!(shading.lights[2..].iter().all(|l| !l.enabled));
    // `material` sets both faces, then `front_material` and `back_material` change only the
    // keys they give.
    let both = Material {
        ambient: [0.1, 0.0, 0.0, 1.0],
        diffuse: [0.0, 0.6, 0.0, 0.5],
        specular: [1.0, 1.0, 1.0, 1.0],
        emission: [0.0, 0.0, 0.2, 1.0],
        shininess: 96.0,
        specular_model: SpecularModel::Schlick,
    };
    assert_eq!(
        shading.materials[0],
        Material {
            specular_model: SpecularModel::Phong,
            ..both
        }
    );
    assert_eq!(
        shading.materials[1],
        Material {
            diffuse: [0.3, 0.3, 0.9, 1.0],
            shininess: 8.0,
            ..both
        }
    );
}

#[test]
fn lights_are_given_in_world_space_and_stored_in_eye_space() {
    // gluLookAt(eye (5, 0, 0), centre 0, up +y), worked by hand: f = (−1, 0, 0),
    // s = f × up = (0, 0, −1), u = s × f = (0, 1, 0); eye coordinates of a world point p are
    // (s·(p − eye), u·(p − eye), −f·(p − eye)) = (−p_z, p_y, p_x − 5), of a direction d
    // (−d_z, d_y, d_x).
    let s = scene(&format!(
        r#"
[camera]
look_at = {{ eye = [5, 0, 0], center = [0, 0, 0], up = [0, 1, 0] }}

[state]
lighting = true

[[light]]
position = [1, 2, 3, 1]
spot_direction = [-1, 0, 0]
spot_cutoff = 45

[[light]]
position = [1, 0, 0, 0]

[[light]]
position = [0, 0, 0, 1]
spot_direction = [0, 1, 1]

[[light]]

{TRIANGLE}
transform = [{{ rotate = [90, 0, 0, 1] }}, {{ translate = [7, 8, 9] }}]
state = {{ shade_model = "flat" }}
"#
    ));
    // The lookAt's normalizations of exact unit vectors round at most an ulp or so.
    const TOLERANCE: f32 = 1e-6;
    let lights = &shading(&s, 0).lights;
    assert_close(
        lights[0].position,
        [-3.0, 2.0, -4.0, 1.0],
        TOLERANCE,
        "point light",
    );
    assert_close(
        lights[0].spot_direction,
        [0.0, 0.0, -1.0],
        TOLERANCE,
        "spot towards the world origin",
    );
    assert_close(
        lights[1].position,
        [0.0, 0.0, 1.0, 0.0],
        TOLERANCE,
        "directional light towards +x: behind the viewer, +z in eye space",
    );
    assert_close(
        lights[2].position,
        [0.0, 0.0, -5.0, 1.0],
        TOLERANCE,
        "light at the world origin",
    );
    assert_close(
        lights[2].spot_direction,
        [-1.0, 1.0, 0.0],
        TOLERANCE,
        "spot direction: a direction, not moved by the eye's translation",
    );
    // A light without position keeps GL's initial eye-space (0, 0, 1, 0): no glLightfv call,
    // so the view does not move it (a headlight).
    assert_eq!(lights[3].position, [0.0, 0.0, 1.0, 0.0]);
    assert_eq!(lights[3].spot_direction, [0.0, 0.0, -1.0]);
    assert!(lights[..4].iter().all(|l| l.enabled) && !lights[4].enabled);
    // The object's own transform does not move the scene's lights (they were set before it).
    assert_eq!(
        s.objects[0].state.shade_model,
        ashlar::gpu::state::ShadeModel::Flat
    );
}

#[test]
fn objects_inherit_the_scene_lights_and_override_state_keys() {
    let s = scene(&format!(
        r#"
[state]
lighting = true
color_material = "diffuse"
fog = {{ mode = "exp2", density = 0.5, color = [1, 1, 1, 1] }}

[[light]]
diffuse = [0.5, 0.5, 0.5, 1]

{TRIANGLE}

{TRIANGLE}
state = {{ lighting = false, color_material = "none", fog = false, normalize = true }}

{TRIANGLE}
state = {{ fog = {{ density = 2.0 }} }}
material = {{ shininess = 5 }}

{TRIANGLE}
state = {{ fog = true, color_material = "emission" }}
"#
    ));
    let (first, second, third, fourth) = (
        shading(&s, 0),
        shading(&s, 1),
        shading(&s, 2),
        shading(&s, 3),
    );
    for (i, sh) in [first, second, third, fourth].iter().enumerate() {
        assert!(sh.lights[0].enabled, "object {i} inherits light 0");
        assert_eq!(sh.lights[0].diffuse, [0.5, 0.5, 0.5, 1.0], "object {i}");
    }
    assert!(first.lighting && first.fog_enabled && !first.normalize);
    assert_eq!(
        first.color_material.map(|c| c.mode),
        Some(ColorMaterialMode::Diffuse)
    );
    assert!(!second.lighting && !second.fog_enabled && second.normalize);
    assert_eq!(second.color_material, None);
    // glFog(GL_FOG_DENSITY) alone: the other fog parameters stay the scene's.
    assert!(third.fog_enabled);
    assert_eq!(
        (third.fog.mode, third.fog.density, third.fog.color),
        (FogMode::Exp2, 2.0, [1.0; 4])
    );
    assert_eq!(first.fog.density, 0.5);
    // Materials are per object: only the third object's changed.
    assert_eq!(third.materials[0].shininess, 5.0);
    assert_eq!(first.materials[0].shininess, 0.0);
    assert!(fourth.fog_enabled && fourth.fog.density == 0.5);
    assert_eq!(
        fourth.color_material.map(|c| c.mode),
        Some(ColorMaterialMode::Emission)
    );
}

#[test]
fn listed_normals_and_fog_coordinates_reach_the_vertices() {
    let s = scene(
        r#"
[[object]]
primitive = "triangles"
vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
normals = [[1, 0, 0], [0, 2, 0], [0, 0, -1]]
fog_coords = [0.5, 1.5, 2.5]

[[object]]
primitive = "lines"
vertices = [[0, 0, 0], [1, 0, 0]]
normals = [[0.6, 0.8, 0]]
fog_coords = [3]
"#,
    );
    let per_vertex = &s.objects[0].draws[0].vertices;
    // glNormal3f's values as given: GL does not normalize them (GL_NORMALIZE does, later).
    let normals: Vec<[f32; 3]> = per_vertex.iter().map(|v| v.normal).collect();
    assert_eq!(
        normals,
        vec![[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, -1.0]]
    );
    let fog: Vec<f32> = per_vertex.iter().map(|v| v.fog_coord).collect();
    assert_eq!(fog, vec![0.5, 1.5, 2.5]);
    for v in &s.objects[1].draws[0].vertices {
        assert_eq!((v.normal, v.fog_coord), ([0.6, 0.8, 0.0], 3.0));
    }
}

#[test]
fn the_eight_light_limit_is_the_device_paths() {
    let lights = "[[light]]\n".repeat(ashlar::render::shading::MAX_LIGHTS);
    let s = scene(&format!("{lights}{TRIANGLE}"));
    assert!(shading(&s, 0).lights.iter().all(|l| l.enabled));
    let err = parse(
        &format!("{lights}[[light]]\n{TRIANGLE}"),
        Path::new("nine.toml"),
    )
    .expect_err("a ninth light is refused");
    let message = err.to_string();
    assert!(message.starts_with("nine.toml:9: light[8]"), "{message}");
    assert!(message.contains("at most 8"), "{message}");
}

#[test]
fn the_loaded_state_passes_the_renderers_own_range_check() {
    // The ranges the loader enforces at the edges it allows (cutoff 90 and 180, exponent and
    // shininess 128, zero attenuation and density) are ones the renderer accepts too.
    let s = scene(&format!(
        r#"
[state]
lighting = true
fog = {{ mode = "exp", density = 0 }}
[[light]]
spot_cutoff = 90
spot_exponent = 128
constant_attenuation = 0
[[light]]
spot_cutoff = 0
{TRIANGLE}
material = {{ shininess = 128 }}
"#
    ));
    ashlar::render::shading::check(shading(&s, 0)).expect("in GL's ranges");
}
