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
    format!(
        "# {comment}\n\
         # Listing 4.1 of the textbook: glShadeModel(GL_FLAT) so each quad has one colour,\n\
         # glPolygonMode(GL_BACK, GL_LINE), glRotatef(-85, 1, 0, 0), glOrtho(-100, 100, ...).\n\
         [output]\nwidth = 400\nheight = 400\nclear_color = [0, 0, 0, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = -100, right = 100, bottom = -100, top = 100, near = -200, far = 200 }} }}\n\n\
         [state]\ndepth_test = {depth_test}\ncull_face = \"{cull}\"\nshade_model = \"flat\"\n\
         polygon_mode = {{ front = \"fill\", back = \"line\" }}\n\n{}",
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
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_parse() {
        for b in all() {
            let scene = b.scene().unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert_eq!(scene.objects.len(), 1);
            // 16 steps of π/8 with the listing's float loop: 32 vertices, 15 quads.
            assert_eq!(scene.objects[0].vertices.len() % 2, 0);
            assert!(scene.objects[0].vertices.len() >= 32);
        }
    }
}
