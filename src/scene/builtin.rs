//! Built-in scenes: the textbook's figures, written as scene files (so `ashlar demo` goes
//! through the same parser as user scenes, and each can be saved as an example).

use super::{parse, Error, Scene};
use crate::scene::load::builtin_path;

/// A built-in scene: its name, what it shows, and its TOML text.
#[derive(Clone, Debug)]
pub struct Builtin {
    /// File stem of its outputs.
    pub name: &'static str,
    /// One line on what it reproduces.
    pub description: &'static str,
    /// The scene file.
    pub toml: String,
}

impl Builtin {
    /// Parses it.
    pub fn scene(&self) -> Result<Scene, Error> {
        parse(&self.toml, &builtin_path(self.name))
    }
}

/// Listing 4.1's quad strip (`geometry::textbook::listing_4_1_mantle_draws`: radius 50, z
/// from −50 to 50, colours alternating red and green, the listing's own `GL_PI = 3.1415f`
/// loop) as a scene object.
fn cylinder_mantle_object() -> String {
    let draws = match crate::geometry::textbook::listing_4_1_mantle_draws() {
        Ok(draws) => draws,
        // Cannot happen for the listing's constants; the scene then fails to parse, naming it.
        Err(e) => return format!("# listing 4.1 not generated: {e}\n"),
    };
    let (mut vertices, mut colors) = (Vec::new(), Vec::new());
    for v in draws.iter().flat_map(|d| &d.vertices) {
        vertices.push(format!(
            "[{}, {}, {}]",
            v.position.x, v.position.y, v.position.z
        ));
        colors.push(format!("[{}, {}, {}]", v.color.x, v.color.y, v.color.z));
    }
    format!(
        "[[object]]\nprimitive = \"quad_strip\"\ntransform = [{{ rotate = [-85, 1, 0, 0] }}]\nvertices = [\n  {}\n]\ncolors = [\n  {}\n]\n",
        vertices.join(",\n  "),
        colors.join(",\n  ")
    )
}

fn cylinder_scene(comment: &str, depth_test: bool, cull: &str) -> String {
    cylinder_scene_with(comment, depth_test, cull, "flat", "line")
}

fn cylinder_scene_with(
    comment: &str,
    depth_test: bool,
    cull: &str,
    shade_model: &str,
    back: &str,
) -> String {
    format!(
        "# {comment}\n\
         # Listing 4.1 of the textbook: glShadeModel(GL_FLAT) so each quad has one colour,\n\
         # glPolygonMode(GL_BACK, GL_LINE), glRotatef(-85, 1, 0, 0), glOrtho(-100, 100, ...).\n\
         [output]\nwidth = 400\nheight = 400\nclear_color = [0, 0, 0, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = -100, right = 100, bottom = -100, top = 100, near = -200, far = 200 }} }}\n\n\
         [state]\ndepth_test = {depth_test}\ncull_face = \"{cull}\"\nshade_model = \"{shade_model}\"\n\
         polygon_mode = {{ front = \"fill\", back = \"{back}\" }}\n\n{}",
        cylinder_mantle_object()
    )
}

/// Every built-in scene, in the order `ashlar demo` renders them.
pub fn all() -> Vec<Builtin> {
    vec![
        Builtin {
            name: "cylinder_depth_test",
            description: "fig. 4.1(a): the cylinder mantle of listing 4.1 with the depth test on",
            toml: cylinder_scene("Fig. 4.1(a): depth test on.", true, "none"),
        },
        Builtin {
            name: "cylinder_no_depth_test",
            description:
                "fig. 4.1(b): the same without the depth test (later quads overwrite nearer ones)",
            toml: cylinder_scene("Fig. 4.1(b): depth test off.", false, "none"),
        },
        Builtin {
            name: "cylinder_cull_back",
            description: "fig. 4.7: back faces culled (glEnable(GL_CULL_FACE))",
            toml: cylinder_scene("Fig. 4.7: back-face culling.", true, "back"),
        },
        Builtin {
            name: "winding",
            description:
                "fig. 4.2: two triangles given counter-clockwise and clockwise; back faces as lines",
            toml: WINDING.into(),
        },
        Builtin {
            name: "cylinder_filled_back",
            description: "fig. 4.3: the cylinder mantle with filled back faces",
            toml: cylinder_scene_with(
                "Fig. 4.3: back faces filled (glPolygonMode(GL_BACK, GL_FILL)).",
                true,
                "none",
                "flat",
                "fill",
            ),
        },
        Builtin {
            name: "point_square",
            description: "fig. 4.4(a): a point of size 40 without GL_POINT_SMOOTH",
            toml: big_point(false),
        },
        Builtin {
            name: "point_smooth",
            description: "fig. 4.4(b): the same point with GL_POINT_SMOOTH",
            toml: big_point(true),
        },
        Builtin {
            name: "arm_rigid",
            description:
                "fig. 3.7(a): an arm's upper and lower parts moved rigidly (the elbow breaks)",
            toml: arm(false),
        },
        Builtin {
            name: "arm_blended",
            description: "fig. 3.7(b): the same pose with vertex blending across the elbow (3.69)",
            toml: arm(true),
        },
        Builtin {
            name: "orientations_slerp_squad",
            description:
                "5 key orientations interpolated per segment by slerp (top) and by squad (bottom)",
            toml: orientation_sheet(),
        },
        Builtin {
            name: "gear_all_edges",
            description: "fig. 4.5(a): the gear of listing 4.2 in line mode without edge flags",
            toml: gear(false),
        },
        Builtin {
            name: "gear_edge_flags",
            description: "fig. 4.5(b): the same with the listing's edge flags (inner edges hidden)",
            toml: gear(true),
        },
        Builtin {
            name: "bezier_curve",
            description:
                "fig. 4.8: a cubic Bézier curve (glMap1 + glEvalMesh1) with its control points",
            toml: BEZIER_CURVE.into(),
        },
        Builtin {
            name: "gallery",
            description:
                "every GLU quadric and GLUT solid, filled (normals as colours) and as wire",
            toml: gallery(),
        },
        Builtin {
            name: "car_on_road",
            description: "section 7.1: a car placed on a hilly road by four wheel rays (side view)",
            toml: car_on_road(),
        },
        Builtin {
            name: "cylinder_smooth",
            description: "fig. 4.6: the cylinder mantle with smooth shading (colour gradients)",
            toml: cylinder_scene_with(
                "Fig. 4.6: glShadeModel(GL_SMOOTH).",
                true,
                "none",
                "smooth",
                "line",
            ),
        },
        Builtin {
            name: "mirror_stencil",
            description: "section 9.3.1: a lit cube and torus over a mirror floor, the reflection (lit by the mirrored light) kept inside the mirror by the stencil",
            toml: mirror(true),
        },
        Builtin {
            name: "mirror_no_stencil",
            description: "section 9.3.1 without the stencil: the reflection leaks past the mirror onto the ground",
            toml: mirror(false),
        },
        Builtin {
            name: "shadow_stencil",
            description: "section 9.4.1: a lit torus's projected shadow from its point light, on the receiver only, each pixel darkened once",
            toml: shadow(true),
        },
        Builtin {
            name: "shadow_no_stencil",
            description: "section 9.4.1 without the stencil: overlapping shadow triangles darken twice and the shadow hangs off the floor",
            toml: shadow(false),
        },
        Builtin {
            name: "transparency_sorted",
            description: "section 5.4: two intersecting transparent quads sorted whole, back to front (wrong on one side of the intersection)",
            toml: transparent_quads("sorted"),
        },
        Builtin {
            name: "transparency_peeled",
            description: "section 5.4: the same quads by depth peeling, sorted per pixel",
            toml: transparent_quads("depth_peeling"),
        },
        Builtin {
            name: "lit_glass",
            description: "section 5.5, fig. 5.3: listing 5.4's glass lit as listing 5.5 sets it up, transparent (depth-peeled)",
            toml: LIT_GLASS.into(),
        },
        Builtin {
            name: "specular_grid",
            description: "section 5.3.2: spheres with shininess rising to the right, Blinn, Phong and Schlick specular terms top to bottom",
            toml: specular_grid(),
        },
        Builtin {
            name: "shading_frequencies",
            description: "section 5.3, fig. 5.1: one coarse sphere flat, Gouraud and Phong shaded (the highlight tells them apart)",
            toml: shading_frequencies(),
        },
        Builtin {
            name: "spot_and_point_lights",
            description: "sections 5.1, 5.3.4: an attenuated point light and a spot light on a finely tessellated floor",
            toml: spot_and_point_lights(),
        },
        Builtin {
            name: "two_sided_cylinder",
            description: "section 5.3: an open GLU cylinder with two-sided lighting, its inside lit with the back material",
            toml: open_cylinder(true),
        },
        Builtin {
            name: "one_sided_cylinder",
            description: "the same cylinder lit one-sided: its inside takes the front material and the outward normal, so it stays dark",
            toml: open_cylinder(false),
        },
        Builtin {
            name: "fog_modes",
            description: "section 5.6: receding spheres in linear, exponential and squared exponential fog (rows top to bottom)",
            toml: fog_modes(),
        },
        Builtin {
            name: "teapot_lit",
            description: "GLUT's teapot lit by two directional lights, per-fragment shading, a brass material",
            toml: TEAPOT_LIT.into(),
        },
    ]
}

/// Fig. 4.2: the same triangle shape twice, its vertices given counter-clockwise (front
/// facing, filled) and clockwise (back facing, drawn as lines).
const WINDING: &str = r#"# Fig. 4.2: vertex order decides the facing. glPolygonMode(GL_BACK, GL_LINE).
[output]
width = 400
height = 200
clear_color = [0, 0, 0, 1]

[camera]
projection = { ortho = { left = 0, right = 400, bottom = 0, top = 200, near = -1, far = 1 } }

[state]
polygon_mode = { front = "fill", back = "line" }
line_width = 1.0

[[object]]
primitive = "triangles"
vertices = [[40, 30, 0], [180, 30, 0], [110, 170, 0]]
colors = [[1, 1, 0]]

[[object]]
primitive = "triangles"
vertices = [[220, 30, 0], [290, 170, 0], [360, 30, 0]]
colors = [[1, 1, 0]]
"#;

/// Fig. 4.4: one point of size 40 in the middle of the window.
fn big_point(smooth: bool) -> String {
    let (figure, call) = if smooth {
        ("b", " with glEnable(GL_POINT_SMOOTH)")
    } else {
        ("a", "")
    };
    format!(
        r#"# Fig. 4.4({figure}): glPointSize(40){call}.
[output]
width = 100
height = 100
clear_color = [0, 0, 0, 1]

[camera]
projection = {{ ortho = {{ left = 0, right = 100, bottom = 0, top = 100, near = -1, far = 1 }} }}

[state]
point_size = 40.0
point_smooth = {smooth}

[[object]]
primitive = "points"
vertices = [[50, 50, 0]]
colors = [[1, 1, 1]]
"#
    )
}

/// Fig. 3.7: an arm along x, the upper part bone 0 (bind at the shoulder), the forearm bone
/// 1 (bind at the elbow, x = 2), bent by 60° at the elbow. Rigid: two overlapping quad
/// strips, each bound to one bone. Blended: one strip whose weights fade from the upper arm
/// to the forearm over the elbow, as the figure's (2/3, 1/3) vertices do.
fn arm(blended: bool) -> String {
    const BONES: &str =
        "bones = [ { bind = [] }, { bind = [{ translate = [2, 0, 0] }], parent = 0 } ]";
    const POSE: &str = "pose = [ [{ translate = [0.3, 0.2, 0] }, { rotate = [15, 0, 0, 1] }], [{ translate = [2, 0, 0] }, { rotate = [60, 0, 0, 1] }] ]";
    let strip = |from: f32,
                 to: f32,
                 weight: &dyn Fn(f32) -> String,
                 colour: &dyn Fn(f32) -> String| {
        let steps = 12;
        let (mut vertices, mut weights, mut colors) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..=steps {
            let x = from + (to - from) * k as f32 / steps as f32;
            for y in [-0.3f32, 0.3] {
                vertices.push(format!("[{x}, {y}, 0]"));
                weights.push(weight(x));
                colors.push(colour(x));
            }
        }
        format!(
            "[[object]]\nprimitive = \"quad_strip\"\nvertices = [{}]\ncolors = [{}]\n[object.skin]\n{BONES}\n{POSE}\nweights = [{}]\n\n",
            vertices.join(", "),
            colors.join(", "),
            weights.join(", ")
        )
    };
    let upper = |_: f32| "[1, 0.3, 0.2]".to_owned();
    let lower = |_: f32| "[0.2, 0.4, 1]".to_owned();
    let objects = if blended {
        // Upper arm weight 1 up to x = 1.5, 0 from x = 2.5, linear between.
        let w = |x: f32| {
            let f = ((x - 1.5) / 1.0).clamp(0.0, 1.0);
            format!("[[0, {}], [1, {}]]", 1.0 - f, f)
        };
        let c = |x: f32| {
            let f = ((x - 1.5) / 1.0).clamp(0.0, 1.0);
            format!("[{}, {}, {}]", 1.0 - 0.8 * f, 0.3 + 0.1 * f, 0.2 + 0.8 * f)
        };
        strip(0.0, 4.0, &w, &c)
    } else {
        strip(0.0, 2.2, &|_| "[[0, 1]]".into(), &upper)
            + &strip(1.8, 4.0, &|_| "[[1, 1]]".into(), &lower)
    };
    format!(
        "# Fig. 3.7({}): {}.\n[output]\nwidth = 320\nheight = 320\nclear_color = [0, 0, 0, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = -0.5, right = 4.5, bottom = -0.5, top = 4.5, near = -1, far = 1 }} }}\n\n\
         [state]\npolygon_mode = {{ front = \"fill\", back = \"fill\" }}\n\n{objects}",
        if blended { "b" } else { "a" },
        if blended {
            "one skin, weights blended across the elbow"
        } else {
            "upper arm and forearm transformed rigidly"
        }
    )
}

/// A coordinate-frame glyph (red x, green y, blue z bars) at 9 parameters through 5 key
/// orientations: per-segment slerp in the top row, squad (3.64–3.65) in the bottom row.
fn orientation_sheet() -> String {
    use glam::{Quat, Vec3};
    let keys = [
        Quat::IDENTITY,
        Quat::from_axis_angle(Vec3::Y, 1.4),
        Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 2.2),
        Quat::from_axis_angle(Vec3::X, -1.2) * Quat::from_axis_angle(Vec3::Z, 0.8),
        Quat::from_axis_angle(Vec3::Z, 2.6),
    ];
    let spline = crate::math::QuatSpline::new(&keys);
    let bar = |axis: usize, color: &str| {
        let mut lo = [-0.1f32; 3];
        let mut hi = [0.1f32; 3];
        lo[axis] = 0.0;
        hi[axis] = 1.0;
        // An axis-aligned box as 6 quads.
        let corner = |i: usize| {
            [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]
        };
        let faces = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let v: Vec<String> = faces
            .iter()
            .flatten()
            .map(|&i| format!("[{}, {}, {}]", corner(i)[0], corner(i)[1], corner(i)[2]))
            .collect();
        (v.join(", "), color.to_owned())
    };
    let bars = [
        bar(0, "[1, 0.2, 0.2]"),
        bar(1, "[0.2, 1, 0.2]"),
        bar(2, "[0.3, 0.4, 1]"),
    ];
    let mut objects = String::new();
    for row in 0..2 {
        for k in 0..9 {
            let t = k as f32 * 0.5;
            let q = if row == 0 {
                let i = (t.floor() as usize).min(keys.len() - 2);
                crate::math::slerp(keys[i], keys[i + 1], t - i as f32)
            } else {
                match &spline {
                    Ok(s) => s.evaluate(t),
                    Err(_) => Quat::IDENTITY,
                }
            };
            let (x, y) = (50.0 + 87.5 * k as f32, if row == 0 { 150.0 } else { 50.0 });
            for (vertices, color) in &bars {
                objects.push_str(&format!(
                    "[[object]]\nprimitive = \"quads\"\nvertices = [{vertices}]\ncolors = [{color}]\n\
                     transform = [{{ translate = [{x}, {y}, 0] }}, {{ quat = [{}, {}, {}, {}] }}, {{ scale = [32, 32, 32] }}]\n\n",
                    q.x, q.y, q.z, q.w
                ));
            }
        }
    }
    format!(
        "# Five key orientations (t = 0, 1, 2, 3, 4) sampled every 0.5: per-segment slerp (top row)\n\
         # changes direction abruptly at the keys; squad (bottom row) passes through the same keys smoothly.\n\
         [output]\nwidth = 800\nheight = 200\nclear_color = [0.1, 0.1, 0.1, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = 0, right = 800, bottom = 0, top = 200, near = -100, far = 100 }} }}\n\n\
         [state]\ndepth_test = true\n\n{objects}"
    )
}

/// Fig. 4.5: the gear of listing 4.2 in line mode, with and without its edge flags.
fn gear(edge_flags: bool) -> String {
    format!(
        r#"# Fig. 4.5({}): listing 4.2's gear, glPolygonMode(GL_FRONT_AND_BACK, GL_LINE){}.
[output]
width = 300
height = 300
clear_color = [0, 0, 0, 1]

[camera]
projection = {{ ortho = {{ left = -3, right = 3, bottom = -3, top = 3, near = -1, far = 1 }} }}

[state]
polygon_mode = {{ front = "line", back = "line" }}

[[object]]
shape = {{ textbook_gear = {{ teeth = 12, radius = 1.0 }} }}
color = [1, 1, 0]
edge_flags = {edge_flags}
"#,
        if edge_flags { "b" } else { "a" },
        if edge_flags {
            ", edge flags hiding the inner edges"
        } else {
            ", every edge drawn"
        }
    )
}

/// Fig. 4.8: a cubic Bézier curve evaluated on a 30-segment grid, its control polygon and
/// control points.
const BEZIER_CURVE: &str = r#"# Fig. 4.8: glMap1f(GL_MAP1_VERTEX_3, ...), glMapGrid1f(30, 0, 1), glEvalMesh1(GL_LINE).
[output]
width = 400
height = 300
clear_color = [1, 1, 1, 1]

[camera]
projection = { ortho = { left = 0, right = 10, bottom = 0, top = 7.5, near = -1, far = 1 } }

[[object]]
primitive = "line_strip"
vertices = [[1, 1, 0], [2.5, 6.5, 0], [7, 6.5, 0], [9, 1.5, 0]]
colors = [[0.6, 0.6, 0.6]]

[[object]]
primitive = "points"
vertices = [[1, 1, 0], [2.5, 6.5, 0], [7, 6.5, 0], [9, 1.5, 0]]
colors = [[1, 0, 0]]
state = { point_size = 7.0 }

[[object]]
shape = { bezier_curve = { points = [[1, 1, 0], [2.5, 6.5, 0], [7, 6.5, 0], [9, 1.5, 0]], segments = 30 } }
color = [0, 0, 0.8]
state = { line_width = 2.0 }
"#;

/// All GLU quadrics and GLUT solids: top two rows filled (normals shown as colours), bottom
/// two rows as lines.
fn gallery() -> String {
    let shapes = [
        "glu_sphere = { radius = 1, slices = 16, stacks = 12 }",
        "glu_cylinder = { base = 0.8, top = 0.5, height = 1.6, slices = 16, stacks = 4 }",
        "glu_cylinder = { base = 0.9, top = 0, height = 1.6, slices = 16, stacks = 4 }",
        "glu_disk = { inner = 0.4, outer = 1, slices = 16, loops = 3 }",
        "glu_partial_disk = { inner = 0.3, outer = 1, slices = 16, loops = 3, start = 30, sweep = 240 }",
        "glut_STYLE_sphere = { radius = 1, slices = 14, stacks = 10 }",
        "glut_STYLE_cube = { size = 1.4 }",
        "glut_STYLE_cone = { base = 0.9, height = 1.6, slices = 14, stacks = 4 }",
        "glut_STYLE_torus = { inner = 0.25, outer = 0.75, sides = 10, rings = 20 }",
        "glut_STYLE_tetrahedron = {}",
        "glut_STYLE_octahedron = {}",
        "glut_STYLE_dodecahedron = {}",
        "glut_STYLE_icosahedron = {}",
        "glut_STYLE_teapot = { size = 0.8 }",
    ];
    let columns = 7;
    let mut objects = String::new();
    for (wire, row0) in [(false, 0), (true, 2)] {
        for (k, shape) in shapes.iter().enumerate() {
            let (col, row) = (k % columns, row0 + k / columns);
            let (x, y) = (col as f32 + 0.5, 3.5 - row as f32);
            let scale = if shape.contains("dodecahedron") {
                0.22
            } else {
                0.33
            };
            let glu = shape.starts_with("glu_");
            let shape = shape.replace("STYLE", if wire { "wire" } else { "solid" });
            let extra = match (glu, wire) {
                (true, true) => "draw_style = \"line\"\n",
                _ => "",
            };
            let color = if wire { "[1, 1, 1]" } else { "\"normal\"" };
            objects.push_str(&format!(
                "[[object]]\nshape = {{ {shape} }}\n{extra}color = {color}\n\
                 transform = [{{ translate = [{x}, {y}, 0] }}, {{ rotate = [-60, 1, 0, 0] }}, {{ rotate = [30, 0, 0, 1] }}, {{ scale = [{scale}, {scale}, {scale}] }}]\n\n"
            ));
        }
    }
    format!(
        "# GLU quadrics (sphere, cylinder, cone, disk, partial disk) and GLUT solids (sphere, cube,\n\
         # cone, torus, tetrahedron, octahedron, dodecahedron, icosahedron, teapot): filled with\n\
         # normals as colours (top), as lines (bottom); the lit scenes are the other builtins.\n\
         [output]\nwidth = 700\nheight = 400\nclear_color = [0.1, 0.1, 0.12, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = 0, right = 7, bottom = 0, top = 4, near = -10, far = 10 }} }}\n\n\
         [state]\ndepth_test = true\n\n{objects}"
    )
}

/// Section 7.1's example: a hilly road mesh and a car placed at five points along it by casting
/// its four wheel rays at the road (`collision::place_car`), seen from the side.
fn car_on_road() -> String {
    use crate::collision::{place_car, Car, HillyRoad, KdOptions, KdTree};
    let road = HillyRoad {
        segments_along: 120,
        segments_across: 2,
        ..HillyRoad::default()
    };
    let car = Car {
        wheelbase: 4.0,
        track: 2.0,
    };
    let mut objects = String::new();
    let mut comment = String::new();
    match road.mesh() {
        Ok(mesh) => {
            let vertices: Vec<String> = mesh
                .triangles()
                .iter()
                .flat_map(|t| t.iter().map(|&i| mesh.positions()[i as usize]))
                .map(|p| format!("[{}, {}, {}]", p.x, p.y, p.z))
                .collect();
            objects.push_str(&format!(
                "[[object]]\nprimitive = \"triangles\"\nvertices = [{}]\ncolors = [[0.45, 0.45, 0.5]]\n\n",
                vertices.join(", ")
            ));
            let tree = KdTree::build(&mesh, KdOptions::default());
            for x in [12.0f32, 31.0, 50.0, 69.0, 88.0] {
                match place_car(&tree, &car, x, 0.0, 0.0) {
                    Ok(pose) => {
                        let (p, q) = (pose.position, pose.rotation);
                        // The body: a box above the wheel contacts, tilted with the car.
                        objects.push_str(&format!(
                            "[[object]]\nshape = {{ glut_solid_cube = {{ size = 1 }} }}\ncolor = [0.9, 0.2, 0.1]\n\
                             transform = [{{ translate = [{}, {}, {}] }}, {{ quat = [{}, {}, {}, {}] }}, {{ translate = [0, 0, 0.8] }}, {{ scale = [5.2, 2, 1.2] }}]\n\n",
                            p.x, p.y, p.z, q.x, q.y, q.z, q.w
                        ));
                    }
                    Err(e) => comment.push_str(&format!("# car at x = {x} not placed: {e}\n")),
                }
            }
        }
        Err(e) => comment.push_str(&format!("# road not built: {e}\n")),
    }
    format!(
        "# Section 7.1: the car-on-road example, four wheel rays against the road mesh.\n{comment}\
         [output]\nwidth = 800\nheight = 240\nclear_color = [0.75, 0.85, 1, 1]\n\n\
         [camera]\nlook_at = {{ eye = [50, -60, 3], center = [50, 0, 3], up = [0, 0, 1] }}\n\
         projection = {{ ortho = {{ left = -50, right = 50, bottom = -12, top = 18, near = 1, far = 200 }} }}\n\n\
         [state]\ndepth_test = true\n\n{objects}"
    )
}

/// A material's colours and shininess (glMaterial), written as the scene format's inline
/// table.
#[derive(Clone, Copy)]
struct Surface {
    ambient: [f32; 3],
    diffuse: [f32; 3],
    specular: [f32; 3],
    shininess: f32,
}

impl Surface {
    /// Plastic-like: `diffuse`, a third of it as the ambient colour, a grey highlight.
    const fn plastic(diffuse: [f32; 3], specular: f32, shininess: f32) -> Self {
        Self {
            ambient: [diffuse[0] / 3.0, diffuse[1] / 3.0, diffuse[2] / 3.0],
            diffuse,
            specular: [specular; 3],
            shininess,
        }
    }

    /// The same colour ambient and diffuse, so the side away from the light keeps its colour
    /// under the global ambient light.
    const fn uniform(color: [f32; 3], specular: f32, shininess: f32) -> Self {
        Self {
            ambient: color,
            diffuse: color,
            specular: [specular; 3],
            shininess,
        }
    }

    /// The table's keys, without braces, so a caller can add more.
    fn keys(&self) -> String {
        format!(
            "ambient = {:?}, diffuse = {:?}, specular = {:?}, shininess = {:?}",
            self.ambient, self.diffuse, self.specular, self.shininess
        )
    }

    /// `{ ambient = …, diffuse = …, specular = …, shininess = … }`.
    fn table(&self) -> String {
        format!("{{ {} }}", self.keys())
    }
}

/// One `[[object]]` of a generated `shape` (the inside of `shape = { … }`) under `transform`
/// (the inside of `transform = [ … ]`), followed by the lines of `keys`.
fn shape_object(shape: &str, transform: &str, keys: &str) -> String {
    format!("[[object]]\nshape = {{ {shape} }}\ntransform = [{transform}]\n{keys}\n")
}

/// The mirror's surface: pale blue, a little specular.
const MIRROR_SURFACE: Surface = Surface::uniform([0.55, 0.7, 0.95], 0.5, 40.0);
/// The mirror scene's cube and torus.
const RED_PLASTIC: Surface = Surface::plastic([0.9, 0.25, 0.15], 0.6, 30.0);
const GREEN_PLASTIC: Surface = Surface::plastic([0.25, 0.8, 0.3], 0.8, 50.0);
/// The shadow scene's torus.
const ORANGE_PLASTIC: Surface = Surface::plastic([0.9, 0.4, 0.15], 0.7, 40.0);
/// The shadow scene's floor: matte off-white.
const MATTE_FLOOR: Surface = Surface::uniform([0.85, 0.85, 0.8], 0.0, 0.0);
/// The shadow scene's point light, both its `[[light]]` and the `[shadow]` it casts from.
const SHADOW_LIGHT: [f32; 4] = [-1.2, 3.0, -0.6, 1.0];

/// Section 9.3.1: a mirror floor with a cube and a torus above it, the cube near the mirror's
/// edge so its reflection would cross it, lit by a point light. Nothing else is drawn there
/// (an opaque ground drawn afterwards would hide the leak: the reflection lies below the
/// floor's plane).
fn mirror(stencil: bool) -> String {
    let what = if stencil {
        "the stencil keeps the reflection inside the mirror polygon"
    } else {
        "no stencil: the reflection shows wherever it projects, past the mirror's edge"
    };
    format!(
        r#"# Section 9.3.1, planar reflection: M = F^-1 S(1,-1,1) F for the plane y = 0;
# {what}.
[output]
width = 400
height = 300
clear_color = [0.08, 0.08, 0.1, 1]

[camera]
look_at = {{ eye = [0.4, 2.0, 4.2], center = [0, 0.2, 0], up = [0, 1, 0] }}
projection = {{ perspective = {{ fovy = 45, aspect = 1.3333, near = 0.5, far = 20 }} }}

[state]
depth_test = true
cull_face = "back"
lighting = true
shade_model = "phong"

# A point light above the front left; the reflection pass moves it with the mirrored scene.
[[light]]
position = [-1.5, 3, 2, 1]

[reflection]
mirror = 0
plane = [0, 1, 0, 0]
alpha = 0.35
stencil = {stencil}

# 0: the mirror.
[[object]]
primitive = "quads"
vertices = [[-1.2, 0, -1.2], [-1.2, 0, 1.2], [1.2, 0, 1.2], [1.2, 0, -1.2]]
normals = [[0, 1, 0]]
material = {mirror}

# 1: a cube at the mirror's right edge.
[[object]]
shape = {{ glut_solid_cube = {{ size = 0.7 }} }}
material = {cube}
transform = [{{ translate = [1.05, 0.75, 0.2] }}, {{ rotate = [30, 0, 1, 0] }}, {{ rotate = [20, 1, 0, 0] }}]

# 2: a torus over the middle.
[[object]]
shape = {{ glut_solid_torus = {{ inner = 0.12, outer = 0.4, sides = 12, rings = 24 }} }}
material = {torus}
transform = [{{ translate = [-0.4, 0.6, -0.2] }}, {{ rotate = [60, 1, 0, 0] }}]
"#,
        mirror = MIRROR_SURFACE.table(),
        cube = RED_PLASTIC.table(),
        torus = GREEN_PLASTIC.table(),
    )
}

/// Section 9.4.1: a torus over a small floor lit by a point light, its shadow from that
/// light partly off the floor.
fn shadow(stencil: bool) -> String {
    let what = if stencil {
        "the stencil darkens each floor pixel once and keeps the shadow on the floor"
    } else {
        "no stencil: pixels under overlapping projected triangles are darkened again, and the shadow hangs off the floor"
    };
    format!(
        r#"# Section 9.4.1, projected shadow (matrix 9.15) of a torus from a point light;
# {what}.
[output]
width = 400
height = 300
clear_color = [0.75, 0.8, 0.9, 1]

[camera]
look_at = {{ eye = [0, 2.6, 3.6], center = [0, 0.2, 0], up = [0, 1, 0] }}
projection = {{ perspective = {{ fovy = 45, aspect = 1.3333, near = 0.5, far = 20 }} }}

[state]
depth_test = true
cull_face = "back"
lighting = true
shade_model = "phong"

# The light the shadow is cast from, lighting the scene.
[[light]]
position = {light:?}

[shadow]
receiver = 0
plane = [0, 1, 0, 0]
light = {light:?}
color = [0, 0, 0, 0.5]
stencil = {stencil}

# 0: the receiver.
[[object]]
primitive = "quads"
vertices = [[-1.2, 0, -1.2], [-1.2, 0, 1.2], [1.2, 0, 1.2], [1.2, 0, -1.2]]
normals = [[0, 1, 0]]
material = {floor}

# 1: the occluder.
[[object]]
shape = {{ glut_solid_torus = {{ inner = 0.15, outer = 0.5, sides = 12, rings = 24 }} }}
material = {torus}
transform = [{{ translate = [0.3, 0.9, 0.3] }}, {{ rotate = [50, 1, 0, 0] }}]
"#,
        light = SHADOW_LIGHT,
        floor = MATTE_FLOOR.table(),
        torus = ORANGE_PLASTIC.table(),
    )
}

/// Section 5.4: two transparent quads crossing each other in front of an opaque wall. Sorting
/// whole objects draws one entirely before the other, which is right on one side of the
/// intersection only; depth peeling sorts per pixel.
fn transparent_quads(method: &str) -> String {
    format!(
        r#"# Section 5.4: intersecting transparent quads, transparency method "{method}".
[output]
width = 400
height = 300
clear_color = [0.1, 0.1, 0.1, 1]

[camera]
look_at = {{ eye = [0.3, 0.5, 3.5], center = [0, 0, 0], up = [0, 1, 0] }}
projection = {{ perspective = {{ fovy = 45, aspect = 1.3333, near = 0.5, far = 20 }} }}

[state]
depth_test = true

[transparency]
method = "{method}"

# An opaque wall behind, with a white stripe across.
[[object]]
primitive = "quads"
vertices = [[-2, -1.5, -1.2], [2, -1.5, -1.2], [2, 1.5, -1.2], [-2, 1.5, -1.2],
            [-2, -0.15, -1.1], [2, -0.15, -1.1], [2, 0.15, -1.1], [-2, 0.15, -1.1]]
colors = [[0.2, 0.45, 0.25], [0.2, 0.45, 0.25], [0.2, 0.45, 0.25], [0.2, 0.45, 0.25],
          [1, 1, 1], [1, 1, 1], [1, 1, 1], [1, 1, 1]]

# Red, alpha 0.6, in the plane z = 0.6 x.
[[object]]
primitive = "quads"
vertices = [[-1, -0.8, -0.6], [1, -0.8, 0.6], [1, 0.8, 0.6], [-1, 0.8, -0.6]]
colors = [[1, 0.15, 0.1, 0.6]]

# Blue, alpha 0.5, in the plane z = -0.6 x.
[[object]]
primitive = "quads"
vertices = [[-1, -0.6, 0.6], [1, -0.6, -0.6], [1, 0.6, -0.6], [-1, 0.6, 0.6]]
colors = [[0.1, 0.3, 1, 0.5]]
"#
    )
}

/// Section 5.5, fig. 5.3: listing 5.4's glass (`Uveg_kulso(800, 40, 40, 160)` and
/// `Uveg_belso(800, 39.9, 39.9, 160)` with listing 5.1's normals) lit as listing 5.5's
/// SetupRC sets it up. Listing 5.4 draws it blended, back faces culled, depth writes off, in
/// file order: outer wall, then inner wall, which is back to front only where the inner
/// wall is the farther one. Depth peeling composites the two visible layers (the near
/// outer wall, the far inner wall) in depth order per pixel instead; the object keeps the
/// listing's state, so `transparency = "none"` would draw the listing's own picture.
const LIT_GLASS: &str = r#"# Section 5.5, fig. 5.3: the glass of listings 5.2-5.4, lit by listing 5.5's light 0 at
# (0, 0, 75) in eye space (SetupRC sets it under the identity modelview; the scene has no
# gluLookAt, so world space is eye space), glColor4f(0.7, 0.1, 0.3, 0.35) through
# glColorMaterial(GL_AMBIENT_AND_DIFFUSE), white specular with shininess 20, on grey.
# Look for the highlight on the near outer wall, the far inner wall seen through it and the
# rim of the open top. xRot = 20 tilts the top towards the viewer; the listing's ChangeSize
# is not printed, so the window is an orthographic +-120 high.
[output]
width = 400
height = 300
clear_color = [0.5, 0.5, 0.5, 1]

[camera]
projection = { ortho = { left = -160, right = 160, bottom = -120, top = 120, near = -200, far = 200 } }

[state]
depth_test = true
front_face = "ccw"
shade_model = "smooth"
lighting = true
# Listing 5.5 asks for glColorMaterial(GL_FRONT, ...); the format's is GL_FRONT_AND_BACK,
# the same here: one-sided lighting never reads the back material.
color_material = "ambient_and_diffuse"

[lighting]
global_ambient = [0.3, 0.3, 0.3, 1]

[[light]]
position = [0, 0, 75, 1]
ambient = [0.3, 0.3, 0.3, 1]
diffuse = [0.7, 0.7, 0.7, 1]
specular = [1, 1, 1, 1]

[transparency]
method = "depth_peeling"

[[object]]
shape = { textbook_glass = {} }
color = [0.7, 0.1, 0.3, 0.35]
front_material = { specular = [1, 1, 1, 1], shininess = 20 }
# glRotatef(xRot, 1, 0, 0); glRotatef(90, 1, 0, 0); glTranslatef(0, 0, 80).
transform = [{ rotate = [20, 1, 0, 0] }, { rotate = [90, 1, 0, 0] }, { translate = [0, 0, 80] }]
state = { cull_face = "back", depth_mask = false, blend = { src = "src_alpha", dst = "one_minus_src_alpha" } }
"#;

/// Section 5.3.2: a grid of spheres lit per fragment by one directional light, the same
/// dull blue with a white specular colour, shininess rising across, one specular term per
/// row: Blinn's (n·h)^s, Phong's (r·v)^s and Schlick's approximation of the latter.
fn specular_grid() -> String {
    const SHININESS: [f32; 5] = [5.0, 10.0, 20.0, 40.0, 80.0];
    const MODELS: [&str; 3] = ["blinn", "phong", "schlick"];
    let surface = |shininess| Surface::plastic([0.25, 0.35, 0.75], 1.0, shininess);
    let mut objects = String::new();
    for (row, model) in MODELS.iter().enumerate() {
        for (column, &shininess) in SHININESS.iter().enumerate() {
            let (x, y) = (2 * column as i32 - 4, 2 - 2 * row as i32);
            objects += &shape_object(
                "glu_sphere = { radius = 0.8, slices = 32, stacks = 24 }",
                &format!("{{ translate = [{x}, {y}, 0] }}"),
                &format!(
                    "material = {{ {}, specular_model = \"{model}\" }}",
                    surface(shininess).keys()
                ),
            );
        }
    }
    format!(
        "# Section 5.3.2: the specular term. Shininess 5, 10, 20, 40, 80 left to right; Blinn's\n\
         # (n.h)^s (GL's, eq. 5.5), Phong's (r.v)^s (5.3) and Schlick's approximation (5.9) top to\n\
         # bottom. For one exponent Blinn's highlight is the widest; Schlick's follows Phong's with a\n\
         # softer rim. Orthographic, so every sphere sees the light and the eye alike.\n\
         [output]\nwidth = 400\nheight = 300\nclear_color = [0.08, 0.08, 0.1, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = -5, right = 5, bottom = -3.75, top = 3.75, near = -10, far = 10 }} }}\n\n\
         [state]\ndepth_test = true\nlighting = true\nshade_model = \"phong\"\n\n\
         [[light]]\nposition = [-1, 1, 1.5, 0]\n\n{objects}"
    )
}

/// Section 5.3, fig. 5.1: one coarse GLU sphere three times, flat, Gouraud and Phong shaded:
/// the same equation (5.17) per polygon at its provoking vertex, per vertex, per fragment.
fn shading_frequencies() -> String {
    let surface = Surface::plastic([0.8, 0.35, 0.1], 1.0, 40.0);
    let objects: String = ["flat", "smooth", "phong"]
        .iter()
        .zip([-3.2f32, 0.0, 3.2])
        .map(|(shade_model, x)| {
            shape_object(
                "glu_sphere = { radius = 1.3, slices = 12, stacks = 8 }",
                &format!("{{ translate = [{x}, 0, 0] }}, {{ rotate = [-70, 1, 0, 0] }}"),
                &format!(
                    "material = {}\nstate = {{ shade_model = \"{shade_model}\" }}",
                    surface.table()
                ),
            )
        })
        .collect();
    format!(
        "# Section 5.3, fig. 5.1: gluSphere(1.3, 12, 8) flat (left: one colour per facet, lit at its\n\
         # provoking vertex), Gouraud (middle: vertex colours interpolated, the highlight smeared\n\
         # over the facets around the vertex nearest it) and Phong (right: lit per fragment, a round\n\
         # highlight between the vertices).\n\
         [output]\nwidth = 480\nheight = 180\nclear_color = [0.08, 0.08, 0.1, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = -4.8, right = 4.8, bottom = -1.8, top = 1.8, near = -10, far = 10 }} }}\n\n\
         [state]\ndepth_test = true\ncull_face = \"back\"\nlighting = true\n\n\
         [[light]]\nposition = [-0.6, 0.7, 1, 0]\n\n{objects}"
    )
}

/// Sections 5.1 and 5.3.4: a warm point light with constant, linear and quadratic
/// attenuation (5.12) and a cool spot light (5.14) over a floor of 96 × 96 quads (glMap2 +
/// glEvalMesh2 of a flat patch), lit per vertex as GL does: the tessellation is what lets
/// Gouraud shading show a round pool and the spot's cone (fig. 5.1's point).
fn spot_and_point_lights() -> String {
    const POINT: [f32; 3] = [-1.8, 0.6, 0.8];
    const POINT_COLOR: [f32; 3] = [1.0, 0.7, 0.35];
    const SPOT: [f32; 3] = [1.8, 2.4, -0.6];
    const SPOT_COLOR: [f32; 3] = [0.5, 0.75, 1.0];
    let floor = Surface::plastic([0.8, 0.8, 0.8], 0.3, 30.0);
    // Each light's position marked by a small unlit sphere of its colour.
    let marker = |at: [f32; 3], color: [f32; 3]| {
        shape_object(
            "glu_sphere = { radius = 0.08, slices = 12, stacks = 8 }",
            &format!("{{ translate = {at:?} }}"),
            &format!("color = {color:?}\nstate = {{ lighting = false }}"),
        )
    };
    format!(
        "# Sections 5.1, 5.3.4: a warm point light low on the left, attenuated as 1 / (0.3 + 0.4 d + 0.4 d^2),\n\
         # and a cool spot light on the right (cutoff 25 degrees, exponent 8) aimed down and forward,\n\
         # over a floor of 96 x 96 quads lit per vertex; small spheres mark the lights. Look for the\n\
         # pool fading with distance on the left and the spot's cone, brightest at its axis, on the right.\n\
         [output]\nwidth = 400\nheight = 300\nclear_color = [0.02, 0.02, 0.03, 1]\n\n\
         [camera]\nlook_at = {{ eye = [0, 3.6, 7], center = [0, 0.4, 0], up = [0, 1, 0] }}\n\
         projection = {{ perspective = {{ fovy = 45, aspect = 1.3333, near = 0.5, far = 30 }} }}\n\n\
         [state]\ndepth_test = true\ncull_face = \"back\"\nlighting = true\n\n\
         [lighting]\nglobal_ambient = [0.05, 0.05, 0.05, 1]\n\n\
         [[light]]\nposition = [{}, {}, {}, 1]\ndiffuse = {POINT_COLOR:?}\nspecular = {POINT_COLOR:?}\n\
         constant_attenuation = 0.3\nlinear_attenuation = 0.4\nquadratic_attenuation = 0.4\n\n\
         [[light]]\nposition = [{}, {}, {}, 1]\ndiffuse = {SPOT_COLOR:?}\nspecular = {SPOT_COLOR:?}\n\
         spot_direction = [0, -1, 0.3]\nspot_cutoff = 25\nspot_exponent = 8\n\n\
         # The floor, y = 0: its counter-clockwise side faces up, and GL_AUTO_NORMAL's dP/du x dP/dv\n\
         # of this net would point down (glEvalMesh2's quads wind against it), so the normal comes\n\
         # from a GL_MAP2_NORMAL net instead.\n\
         [[object]]\nshape = {{ bezier_surface = {{ points = [[[-4, 0, -4], [4, 0, -4]], [[-4, 0, 4], [4, 0, 4]]], segments = [96, 96], \
         auto_normal = false, normal_map = [[[0, 1, 0], [0, 1, 0]], [[0, 1, 0], [0, 1, 0]]] }} }}\n\
         material = {}\n\n{}\n{}",
        POINT[0],
        POINT[1],
        POINT[2],
        SPOT[0],
        SPOT[1],
        SPOT[2],
        floor.table(),
        marker(POINT, POINT_COLOR),
        marker(SPOT, SPOT_COLOR),
    )
}

/// Section 5.3: an open gluCylinder seen from above, so its inside shows, orange outside and
/// blue inside. Two-sided (GL_LIGHT_MODEL_TWO_SIDE), the inside is lit with the back material
/// and the negated normal; one-sided, with the front material and the outward normal, which
/// faces away from the light there. The light model is scene-wide in the format, so the two
/// are separate figures.
fn open_cylinder(two_side: bool) -> String {
    let what = if two_side {
        "two-sided lighting: the inside takes the blue back material, lit where it faces the light"
    } else {
        "one-sided lighting: the inside takes the orange front material with the outward normal (dark)"
    };
    let front = Surface::plastic([0.9, 0.55, 0.15], 0.6, 30.0);
    let back = Surface::plastic([0.2, 0.5, 0.9], 0.6, 30.0);
    format!(
        "# Section 5.3: an open gluCylinder(0.9, 0.9, 1.4, 32, 6), no caps, seen from above;\n\
         # {what}.\n\
         [output]\nwidth = 400\nheight = 300\nclear_color = [0.1, 0.1, 0.12, 1]\n\n\
         [camera]\nlook_at = {{ eye = [0, 3.2, 4.2], center = [0, 0.1, 0], up = [0, 1, 0] }}\n\
         projection = {{ perspective = {{ fovy = 40, aspect = 1.3333, near = 0.5, far = 20 }} }}\n\n\
         [state]\ndepth_test = true\nlighting = true\n\n\
         [lighting]\ntwo_side = {two_side}\n\n\
         [[light]]\nposition = [1.5, 3, 3, 0]\n\n{}",
        shape_object(
            "glu_cylinder = { base = 0.9, top = 0.9, height = 1.4, slices = 32, stacks = 6 }",
            "{ translate = [0, -0.7, 0] }, { rotate = [-90, 1, 0, 0] }",
            &format!(
                "front_material = {}\nback_material = {}",
                front.table(),
                back.table()
            ),
        )
    )
}

/// Section 5.6: three rows of seven lit spheres receding from 4 to 25 units, each row in one
/// fog mode (set per object), the fog colour the background's. The spheres are placed on
/// rays through fixed points of the window, so the rows stay level and evenly spaced on screen
/// while the spheres shrink with distance.
fn fog_modes() -> String {
    const FOG_COLOR: &str = "[0.6, 0.65, 0.7]";
    const ROWS: [&str; 3] = [
        "mode = \"linear\", start = 3, end = 26",
        "mode = \"exp\", density = 0.1",
        "mode = \"exp2\", density = 0.07",
    ];
    let surface = Surface::plastic([0.85, 0.2, 0.15], 0.5, 25.0);
    let mut objects = String::new();
    for (row, fog) in ROWS.iter().enumerate() {
        // The ray's slope in y: 0.22 of the distance (the window's half-height is tan 20°).
        let up = 0.22 - 0.22 * row as f64;
        for k in 0..7 {
            let distance = 4.0 + 3.5 * k as f64;
            let across = -0.36 + 0.13 * k as f64;
            objects += &shape_object(
                "glu_sphere = { radius = 0.28, slices = 20, stacks = 14 }",
                &format!(
                    "{{ translate = [{:.3}, {:.3}, {:.3}] }}",
                    across * distance,
                    up * distance,
                    -distance
                ),
                &format!(
                    "material = {}\nstate = {{ fog = {{ {fog}, color = {FOG_COLOR} }} }}",
                    surface.table()
                ),
            );
        }
    }
    format!(
        "# Section 5.6: the three fog modes on rows of receding spheres, from 4 to 25 units away.\n\
         # Top: linear from 3 to 26 (eq. 5.20); middle: exp, density 0.1 (5.21), already hazy up\n\
         # close; bottom: exp2, density 0.07 (5.22), clear up close and gone sooner. The fog colour\n\
         # is the background's, so the farthest spheres fade into it.\n\
         [output]\nwidth = 400\nheight = 300\nclear_color = [0.6, 0.65, 0.7, 1]\n\n\
         [camera]\nprojection = {{ perspective = {{ fovy = 40, aspect = 1.3333, near = 1, far = 40 }} }}\n\n\
         [state]\ndepth_test = true\ncull_face = \"back\"\nlighting = true\n\n\
         [[light]]\nposition = [-1, 1, 1, 0]\n\n{objects}"
    )
}

/// GLUT's teapot (Newell's patches) lit: a key light from the upper left and a dim blue
/// fill light from the right and behind, a brass material, per-fragment shading.
const TEAPOT_LIT: &str = r#"# glutSolidTeapot(0.85) lit: a white key light from the upper left front and a dim blue fill
# light from the right, brass (ambient 0.33 0.22 0.03, diffuse 0.78 0.57 0.11, specular 0.99
# 0.94 0.81, shininess 28), lit per fragment. Look for the key light's highlight on the body
# and the lid, the blue fill on the right of the spout and handle.
[output]
width = 400
height = 300
clear_color = [0.12, 0.12, 0.14, 1]

[camera]
look_at = { eye = [0, 1.6, 4.2], center = [0, 0.05, 0], up = [0, 1, 0] }
projection = { perspective = { fovy = 35, aspect = 1.3333, near = 0.5, far = 20 } }

[state]
depth_test = true
cull_face = "back"
lighting = true
shade_model = "phong"

[lighting]
global_ambient = [0.15, 0.15, 0.15, 1]

[[light]]
position = [-2, 3, 2.5, 0]
diffuse = [0.9, 0.9, 0.85]
specular = [1, 1, 1]

[[light]]
position = [3, 0.5, -1, 0]
diffuse = [0.25, 0.3, 0.45]
specular = [0.3, 0.35, 0.5]

[[object]]
shape = { glut_solid_teapot = { size = 0.85 } }
transform = [{ rotate = [-30, 0, 1, 0] }]
material = { ambient = [0.33, 0.22, 0.03], diffuse = [0.78, 0.57, 0.11], specular = [0.99, 0.94, 0.81], shininess = 28 }
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_parses() {
        for b in all() {
            b.scene()
                .unwrap_or_else(|e| panic!("{}: {e}\n{}", b.name, b.toml));
        }
    }

    #[test]
    fn builtins_parse() {
        for b in all().into_iter().filter(|b| b.name.starts_with("cylinder")) {
            let scene = b.scene().unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert_eq!(scene.objects.len(), 1);
            // 16 steps of π/8 with the listing's float loop: 32 vertices, 15 quads.
            assert_eq!(scene.objects[0].draws[0].vertices.len() % 2, 0);
            assert!(scene.objects[0].draws[0].vertices.len() >= 32);
        }
    }
}
