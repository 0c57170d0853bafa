//! Shapes from the scene format (`shape = { glu_partial_disk = .. }`) render where the
//! analytic figure is: a GLU partial disk against the annulus sector it approximates (GLU's
//! angles: 0° on +y, clockwise towards +x), coloured by its normal (`color = "normal"`).

use crate::common;

use common::*;

const SIZE: u32 = 120;

#[test]
fn a_partial_disk_covers_its_annulus_sector() {
    let (inner, outer, start, sweep, slices) = (15.0f64, 50.0f64, 30.0f64, 200.0f64, 96);
    let toml = format!(
        r#"[output]
width = {SIZE}
height = {SIZE}
clear_color = [0, 0, 0, 1]

[camera]
projection = {{ ortho = {{ left = 0, right = {SIZE}, bottom = 0, top = {SIZE}, near = -1, far = 1 }} }}

[[object]]
shape = {{ glu_partial_disk = {{ inner = {inner}, outer = {outer}, slices = {slices}, loops = 4, start = {start}, sweep = {sweep} }} }}
color = "normal"
transform = [{{ translate = [60, 60, 0] }}]
"#
    );
    let scene = ashlar::scene::parse(&toml, std::path::Path::new("partial_disk.toml"))
        .expect("scene parses");
    gpu(|r| {
        let image = scene.render(r).expect("renders");
        // The disk's normal is +z: colour (0.5, 0.5, 1).
        let disk = rgba8([0.5, 0.5, 1.0, 1.0]);
        let black = rgba8(BLACK);
        // The polygon approximation lies within the sagitta of the true arcs.
        let sagitta = outer * (1.0 - (std::f64::consts::PI * sweep / 360.0 / slices as f64).cos());
        let (mut inside, mut checked) = (0, 0);
        for y in 0..SIZE {
            for x in 0..SIZE {
                let (dx, dy) = (x as f64 + 0.5 - 60.0, y as f64 + 0.5 - 60.0);
                let radius = (dx * dx + dy * dy).sqrt();
                // GLU: angle 0 on +y, growing clockwise (towards +x).
                let angle = dx.atan2(dy).to_degrees().rem_euclid(360.0);
                let from_start = (angle - start).rem_euclid(360.0);
                let margin = 1.0 / radius.max(1.0) * 57.3;
                let in_angle = from_start > margin && from_start < sweep - margin;
                let out_angle = from_start > sweep + margin && from_start < 360.0 - margin;
                let want = if in_angle && radius > inner + 1.0 && radius < outer - sagitta - 1.0 {
                    Some(disk)
                } else if out_angle || radius < inner - 1.0 || radius > outer + 1.0 {
                    Some(black)
                } else {
                    None
                };
                if let Some(want) = want {
                    checked += 1;
                    inside += usize::from(want == disk);
                    assert_eq!(
                        gl_pixel(&image, x, y),
                        want,
                        "pixel ({x}, {y}), r = {radius:.1}, angle = {angle:.1}"
                    );
                }
            }
        }
        assert!(
            inside > 3000 && checked > 12000,
            "{inside} inside of {checked} checked"
        );
    });
}

/// glutWireTorus draws the solid torus's quads under glPolygonMode(GL_FRONT_AND_BACK,
/// GL_LINE) (GLUT 3.7's `glutWireTorus`): seen along its axis, only the quads' edges are lit.
/// The oracle is the edges' projection computed here from GLUT's parametrisation (ring angle
/// θ clockwise from +x seen from +z, tube angle φ from the outer equator).
#[test]
fn a_wire_torus_is_its_quads_edges() {
    const PIXELS_PER_UNIT: f64 = 50.0;
    const HALF_EXTENT: f64 = 1.2;
    let side = (2.0 * HALF_EXTENT * PIXELS_PER_UNIT) as u32;
    let (inner, outer, sides, rings) = (0.25f64, 0.75f64, 4usize, 8usize);
    let toml = format!(
        r#"[output]
width = {side}
height = {side}

[camera]
projection = {{ ortho = {{ left = -{HALF_EXTENT}, right = {HALF_EXTENT}, bottom = -{HALF_EXTENT}, top = {HALF_EXTENT}, near = -1, far = 1 }} }}

[[object]]
shape = {{ glut_wire_torus = {{ inner = {inner}, outer = {outer}, sides = {sides}, rings = {rings} }} }}
"#
    );
    let window = |k: usize, j: usize| {
        let theta = 2.0 * std::f64::consts::PI * k as f64 / rings as f64;
        let phi = 2.0 * std::f64::consts::PI * j as f64 / sides as f64;
        let dist = outer + inner * phi.cos();
        [
            (theta.cos() * dist + HALF_EXTENT) * PIXELS_PER_UNIT,
            (-theta.sin() * dist + HALF_EXTENT) * PIXELS_PER_UNIT,
        ]
    };
    let mut edges = Vec::new();
    for k in 0..rings {
        for j in 0..sides {
            edges.push((window(k, j), window(k, j + 1)));
            edges.push((window(k, j), window(k + 1, j)));
        }
    }
    let scene =
        ashlar::scene::parse(&toml, std::path::Path::new("wire_torus.toml")).expect("scene parses");
    gpu(|r| {
        let image = scene.render(r).expect("renders");
        let (white, black) = (rgba8(WHITE), rgba8(BLACK));
        let (mut on_edges, mut lit_on_edges) = (0, 0);
        for y in 0..side {
            for x in 0..side {
                let distance = common::oracle::nearest_segment_distance(&edges, x, y);
                let got = gl_pixel(&image, x, y);
                // A width-1 line lights the pixels whose centres lie within half a pixel
                // across it (less near its ends); 1.5 px leaves room for either line rule.
                if distance > 1.5 {
                    assert_eq!(
                        got, black,
                        "pixel ({x}, {y}) is {distance:.2} px off every edge"
                    );
                } else if distance < 0.25 {
                    on_edges += 1;
                    lit_on_edges += usize::from(got == white);
                }
            }
        }
        assert!(
            on_edges > 300 && lit_on_edges * 10 >= on_edges * 9,
            "{lit_on_edges} of {on_edges} pixels on the edges lit"
        );
    });
}

/// A shape follows the object's glFrontFace: a counter-clockwise GLU disk seen from the front
/// is culled as a back face under `front_face = "cw"` with back faces culled, as in GL, and
/// drawn under "ccw".
#[test]
fn shapes_follow_the_states_front_face() {
    let scene = |front_face: &str| {
        let toml = format!(
            r#"[output]
width = 40
height = 40
clear_color = [0, 0, 0, 1]

[state]
front_face = "{front_face}"
cull_face = "back"

[[object]]
shape = {{ glu_disk = {{ inner = 0, outer = 0.8, slices = 16, loops = 1 }} }}
color = [1, 1, 1]
"#
        );
        ashlar::scene::parse(&toml, std::path::Path::new("disk.toml")).expect("scene parses")
    };
    gpu(|r| {
        let lit = |image: &image::RgbaImage| image.pixels().filter(|p| p.0[0] == 255).count();
        let front = scene("ccw").render(r).expect("renders");
        let back = scene("cw").render(r).expect("renders");
        assert!(
            lit(&front) > 500,
            "the disk faces the viewer: {} px",
            lit(&front)
        );
        assert_eq!(
            lit(&back),
            0,
            "under GL_CW the disk is a back face and culled"
        );
    });
}
