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

/// Listing 4.1's vertices: a quad strip around the z axis, radius 50, z from −50 to 50,
/// colours alternating between red and green per step, computed with the listing's own
/// single-precision loop (`GL_PI` = 3.1415f, step π/8, `angle < 2π`).
fn cylinder_mantle_object() -> String {
    // The listing's own constant, not π: its loop bound decides how many quads there are.
    #[allow(clippy::approx_constant)]
    let gl_pi = 3.1415f32;
    let mut vertices = Vec::new();
    let mut colors = Vec::new();
    let mut angle = 0.0f32;
    let mut pivot = 1;
    while angle < 2.0 * gl_pi {
        let x = 50.0 * angle.sin();
        let y = 50.0 * angle.cos();
        let color = if pivot % 2 == 0 {
            "[0, 1, 0]"
        } else {
            "[1, 0, 0]"
        };
        pivot += 1;
        vertices.push(format!("[{x}, {y}, -50]"));
        vertices.push(format!("[{x}, {y}, 50]"));
        colors.push(color);
        colors.push(color);
        angle += gl_pi / 8.0;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_parses() {
        for b in all() {
            b.scene().unwrap_or_else(|e| panic!("{}: {e}", b.name));
        }
    }

    #[test]
    fn builtins_parse() {
        for b in all().into_iter().filter(|b| b.name.starts_with("cylinder")) {
            let scene = b.scene().unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert_eq!(scene.objects.len(), 1);
            // 16 steps of π/8 with the listing's float loop: 32 vertices, 15 quads.
            assert_eq!(scene.objects[0].vertices.len() % 2, 0);
            assert!(scene.objects[0].vertices.len() >= 32);
        }
    }
}
