//! The alpha test (GL_ALPHA_TEST, glAlphaFunc; GL 1.x §4.1.3, SPEC P5) against GL's rule
//! written out here: "ref is clamped to lie in [0, 1], and then converted to a fixed-point
//! value according to the rules given for an A component; for purposes of the alpha test, the
//! fragment's alpha value is also rounded to the nearest integer", then compared with table
//! 4.1's function. Every function runs on alphas k/255 straddling references at and around
//! the fixed-point boundaries; discarded fragments leave colour, depth and stencil as cleared
//! (read back); disabled or GL_ALWAYS draws everything; Mesa's OSMesa draws the same figure
//! from the same scene file; a float comparison and a table with its ties swapped are
//! rejected; the reference is per-draw state; a smooth ramp on the native and polygon-mode
//! shader paths, display lists, and depth peeling honour the test.

use crate::common;
use crate::fragment_ops::{gl_compare, ALL_FUNCS};

use std::fmt::Write as _;

use ash::vk;
use ashlar::geometry::Primitive;
use ashlar::gpu::state::{CompareFunc, PolygonMode, StencilFace, StencilOp, StencilState};
use ashlar::gpu::Vertex;
use ashlar::render::technique::{
    render_frame, DepthPeeling, Frame, FrameResources, Object as FrameObject, Shape,
    SortedTransparency, Technique,
};
use ashlar::render::{
    AlphaFunc, Clear, DisplayLists, FacePolygonModes, GlContext, ListMode, RasterState, Renderer,
    StatePatch, Target, TargetDesc,
};
use common::*;
use glam::Mat4;

/// The side of one cell of the figure, in pixels.
const CELL: u32 = 4;
/// Columns of the figure: the alphas of one row.
const COLUMNS: u32 = 7;

/// References at and around GL's fixed-point boundaries (in units of 1/255): 0, the near-ties
/// 0.5, 2.5 and 126.5 (their f32 values lie a hair above the tie, and Mesa rounds them as
/// ties, to even: 0, 2, 126), 0.49999 (127.497: 127, where a float comparison would start at
/// 128), 0.5 itself (exactly 127.5: to even, 128), 128 exactly, the near-tie 128.5 (a hair
/// below: 128) and 1.
const REFERENCES: [f32; 9] = [
    0.0,
    0.5 / 255.0,
    2.5 / 255.0,
    126.5 / 255.0,
    0.49999,
    0.5,
    128.0 / 255.0,
    128.5 / 255.0,
    1.0,
];

/// Where a fragment's colour came from: (1, 0.6, 0.2) with the cell's alpha.
fn cell_color(alpha: u8) -> [f32; 4] {
    [1.0, 0.6, 0.2, f32::from(alpha) / 255.0]
}

const CLEAR_COLOR: [f32; 4] = [0.0, 0.0, 1.0, 1.0];
/// Colour, depth 1 and stencil 0: what a discarded fragment leaves.
const CLEAR: Clear = Clear {
    color: Some(CLEAR_COLOR),
    depth: Some(1.0),
    stencil: Some(0),
};

/// GL's conversion of an alpha (fragment or reference) for the alpha test into the fixed
/// point of an 8-bit alpha: x·255 rounded to the nearest integer. GL names no rule for ties;
/// the product is formed in f32 and ties go to even, as Mesa's llvmpipe converts (OSMesa:
/// 0.5 → 128, 0.5/255 → 0, 2.5/255 → 2).
fn gl_alpha_fixed(x: f32) -> i32 {
    (x.clamp(0.0, 1.0) * 255.0).round_ties_even() as i32
}

/// GL's alpha test on an 8-bit framebuffer: `alpha func ref` on the fixed-point values.
fn gl_alpha_passes(func: CompareFunc, alpha: u8, reference: f32) -> bool {
    gl_compare(
        func,
        gl_alpha_fixed(f32::from(alpha) / 255.0),
        gl_alpha_fixed(reference),
    )
}

/// One square of the figure: alpha k/255 under glAlphaFunc(func, reference), in GL window
/// cells (row 0 at the bottom).
#[derive(Clone, Copy, Debug)]
struct Cell {
    column: u32,
    row: u32,
    alpha: u8,
    func: CompareFunc,
    reference: f32,
}

/// The alphas of a row for `reference`: 0, the two steps either side of its fixed-point value
/// and that value, and 255.
fn row_alphas(reference: f32) -> [u8; COLUMNS as usize] {
    let k = gl_alpha_fixed(reference);
    let at = |d: i32| (k + d).clamp(0, 255) as u8;
    [0, at(-2), at(-1), at(0), at(1), at(2), 255]
}

/// The figure of `funcs`: one row per (function, reference), bottom up; each row is one draw.
fn figure(funcs: &[CompareFunc]) -> Vec<Vec<Cell>> {
    let mut rows = Vec::new();
    for &func in funcs {
        for reference in REFERENCES {
            let row = rows.len() as u32;
            let cells = row_alphas(reference)
                .into_iter()
                .enumerate()
                .map(|(column, alpha)| Cell {
                    column: column as u32,
                    row,
                    alpha,
                    func,
                    reference,
                })
                .collect();
            rows.push(cells);
        }
    }
    rows
}

fn figure_size(rows: &[Vec<Cell>]) -> (u32, u32) {
    (COLUMNS * CELL, rows.len() as u32 * CELL)
}

/// The window rectangle [x0, x1] × [y0, y1] of a cell.
fn cell_rect(cell: &Cell) -> [f32; 4] {
    let (x, y) = ((cell.column * CELL) as f32, (cell.row * CELL) as f32);
    [x, y, x + CELL as f32, y + CELL as f32]
}

fn row_vertices(row: &[Cell]) -> Vec<Vertex> {
    row.iter()
        .flat_map(|cell| {
            let [x0, y0, x1, y1] = cell_rect(cell);
            rect(x0, y0, x1, y1, 0.0, cell_color(cell.alpha))
        })
        .collect()
}

/// The alpha test of `cell` with the depth test (GL_LESS, so a drawn fragment writes depth
/// 0.5 over the cleared 1) and a stencil test that writes 1 wherever a fragment gets through.
fn tested_state(func: CompareFunc, reference: f32) -> RasterState {
    RasterState {
        alpha_test: true,
        alpha_func: AlphaFunc { func, reference },
        depth_test: true,
        stencil: StencilState::both(StencilFace {
            func: CompareFunc::Always,
            reference: 1,
            pass: StencilOp::Replace,
            ..StencilFace::default()
        }),
        ..RasterState::default()
    }
}

/// What a frame left in the three buffers.
struct Buffers {
    width: u32,
    height: u32,
    color: image::RgbaImage,
    depth: Vec<f32>,
    stencil: Vec<u8>,
    depth_tolerance: f64,
}

impl Buffers {
    fn read(r: &mut Renderer, target: &Target, color: image::RgbaImage) -> Self {
        Self {
            width: target.width(),
            height: target.height(),
            color,
            depth: r.read_depth(target).expect("depth readback"),
            stencil: r.read_stencil(target).expect("stencil readback"),
            depth_tolerance: depth_tolerance(r),
        }
    }

    /// Whether every pixel of `cell` shows its fragment drawn (its colour, depth 0.5 and
    /// stencil 1) or every pixel shows it discarded (the clear colour, depth 1 and stencil 0);
    /// anything else (a colour written without depth, a partly drawn cell) is an error.
    fn cell_drawn(&self, cell: &Cell) -> Result<bool, String> {
        let drawn_color = rgba8(cell_color(cell.alpha));
        let drawn_depth = ortho_window_depth(0.0, 0.0, 1.0);
        let mut seen = None;
        for y in cell.row * CELL..(cell.row + 1) * CELL {
            for x in cell.column * CELL..(cell.column + 1) * CELL {
                let i = gl_index(self.width, self.height, x, y);
                let (color, depth, stencil) = (
                    gl_pixel(&self.color, x, y),
                    f64::from(self.depth[i]),
                    self.stencil[i],
                );
                let near = |d: f64| (depth - d).abs() <= self.depth_tolerance;
                let drawn = if color == drawn_color && near(drawn_depth) && stencil == 1 {
                    true
                } else if color == rgba8(CLEAR_COLOR) && near(1.0) && stencil == 0 {
                    false
                } else {
                    return Err(format!(
                        "{cell:?} pixel ({x}, {y}): colour {color:?}, depth {depth}, stencil {stencil}"
                    ));
                };
                if seen.is_some_and(|s| s != drawn) {
                    return Err(format!("{cell:?} is partly drawn"));
                }
                seen = Some(drawn);
            }
        }
        Ok(seen.unwrap_or(false))
    }
}

/// Renders the rows of `cells`, each under `state_of(its first cell)`, into a fresh target.
fn render_rows(
    r: &mut Renderer,
    rows: &[Vec<Cell>],
    state_of: impl Fn(&Cell) -> RasterState,
) -> Buffers {
    let (width, height) = figure_size(rows);
    let target = r.create_target(width, height).expect("target");
    let vertices: Vec<Vec<Vertex>> = rows.iter().map(|row| row_vertices(row)).collect();
    let objects: Vec<Object<'_>> = rows
        .iter()
        .zip(&vertices)
        .map(|(row, vertices)| Object {
            primitive: Primitive::Triangles,
            vertices,
            state: state_of(&row[0]),
        })
        .collect();
    let color = render(r, &target, CLEAR, pixel_ortho(width, height), &objects);
    Buffers::read(r, &target, color)
}

/// The cells whose drawn state differs from `expect`'s, described.
fn mismatches(
    buffers: &Buffers,
    rows: &[Vec<Cell>],
    expect: impl Fn(&Cell) -> bool,
) -> Vec<String> {
    rows.iter()
        .flatten()
        .filter_map(|cell| match buffers.cell_drawn(cell) {
            Err(e) => Some(e),
            Ok(drawn) if drawn != expect(cell) => Some(format!(
                "{cell:?} (fixed point {} vs {}): drawn {drawn}",
                gl_alpha_fixed(f32::from(cell.alpha) / 255.0),
                gl_alpha_fixed(cell.reference)
            )),
            Ok(_) => None,
        })
        .collect()
}

/// Hand-computed cases of the oracle, so that a slip in it cannot hide behind a matching slip
/// in the shader.
#[test]
fn the_oracle_rounds_as_gl_and_mesa() {
    assert_eq!(gl_alpha_fixed(0.5), 128, "127.5: to even");
    assert_eq!(gl_alpha_fixed(0.49999), 127);
    assert_eq!(gl_alpha_fixed(128.0 / 255.0), 128);
    assert_eq!(gl_alpha_fixed(0.5 / 255.0), 0);
    assert_eq!(gl_alpha_fixed(2.5 / 255.0), 2);
    assert_eq!(gl_alpha_fixed(126.5 / 255.0), 126);
    assert_eq!(gl_alpha_fixed(128.5 / 255.0), 128);
    assert_eq!(gl_alpha_fixed(-1.0), 0, "GL clamps");
    assert_eq!(gl_alpha_fixed(2.0), 255, "GL clamps");
    assert!(gl_alpha_passes(CompareFunc::Gequal, 127, 0.49999));
    assert!(!gl_alpha_passes(CompareFunc::Greater, 128, 0.5));
    assert!(gl_alpha_passes(CompareFunc::Equal, 128, 0.5));
    assert_eq!(row_alphas(0.5), [0, 126, 127, 128, 129, 130, 255]);
    assert_eq!(row_alphas(0.0), [0, 0, 0, 0, 1, 2, 255]);
}

#[test]
fn every_function_at_the_fixed_point_boundary_with_depth_and_stencil_untouched() {
    let rows = figure(&ALL_FUNCS);
    gpu(|r| {
        let buffers = render_rows(r, &rows, |cell| tested_state(cell.func, cell.reference));
        let wrong = mismatches(&buffers, &rows, |c| {
            gl_alpha_passes(c.func, c.alpha, c.reference)
        });
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
        let discarded = rows
            .iter()
            .flatten()
            .filter(|c| !gl_alpha_passes(c.func, c.alpha, c.reference))
            .count();
        println!(
            "{} cells of {} px, {discarded} discarded: colour, depth and stencil as cleared",
            rows.len() * COLUMNS as usize,
            CELL * CELL
        );

        // This test can fail: a comparison of the unrounded floats, and GL's table with the
        // ties of LESS/LEQUAL and GREATER/GEQUAL swapped, each predict another picture.
        let float_compare = mismatches(&buffers, &rows, |c| {
            gl_compare(c.func, f32::from(c.alpha) / 255.0, c.reference)
        });
        assert!(
            !float_compare.is_empty(),
            "the float comparison is rejected"
        );
        let swapped = |func| match func {
            CompareFunc::Less => CompareFunc::Lequal,
            CompareFunc::Lequal => CompareFunc::Less,
            CompareFunc::Greater => CompareFunc::Gequal,
            CompareFunc::Gequal => CompareFunc::Greater,
            other => other,
        };
        let swapped_table = mismatches(&buffers, &rows, |c| {
            gl_alpha_passes(swapped(c.func), c.alpha, c.reference)
        });
        assert!(
            swapped_table.len() >= 4 * REFERENCES.len(),
            "the swapped table is rejected in every row of the four functions: {}",
            swapped_table.len()
        );
        println!(
            "rejected: float comparison on {} cells, swapped ties on {}",
            float_compare.len(),
            swapped_table.len()
        );
    });
}

#[test]
fn disabled_or_always_draws_everything_and_never_nothing() {
    let rows = figure(&[CompareFunc::Always]);
    gpu(|r| {
        // glAlphaFunc(GL_NEVER, 1) with GL_ALPHA_TEST disabled: the function is kept, unused.
        let disabled = |_: &Cell| RasterState {
            alpha_test: false,
            ..tested_state(CompareFunc::Never, 1.0)
        };
        let always = |_: &Cell| tested_state(CompareFunc::Always, 1.0);
        let never = |c: &Cell| tested_state(CompareFunc::Never, c.reference);
        for (what, state, drawn) in [
            ("disabled", &disabled as &dyn Fn(&Cell) -> RasterState, true),
            ("GL_ALWAYS", &always, true),
            ("GL_NEVER", &never, false),
        ] {
            let buffers = render_rows(r, &rows, state);
            let wrong = mismatches(&buffers, &rows, |_| drawn);
            assert!(wrong.is_empty(), "{what}: {}", wrong.join("\n"));
        }
    });
}

/// The function is baked (each its own pipeline; GL_ALWAYS and the disabled test share the
/// untested one), the reference is per draw: changing it creates no pipeline.
#[test]
fn the_reference_changes_without_a_pipeline_and_the_function_with_one() {
    let rows = figure(&[CompareFunc::Greater]);
    gpu(|r| {
        let created = |r: &Renderer| r.stats().pipelines.created;
        let plain = |_: &Cell| RasterState {
            alpha_test: false,
            ..tested_state(CompareFunc::Always, 0.0)
        };
        render_rows(r, &rows, plain);
        let before = created(r);
        render_rows(r, &rows, |_| tested_state(CompareFunc::Always, 0.7));
        assert_eq!(created(r), before, "GL_ALWAYS is the untested pipeline");
        let buffers = render_rows(r, &rows, |c| tested_state(c.func, c.reference));
        assert_eq!(created(r), before + 1, "GL_GREATER: one pipeline");
        let wrong = mismatches(&buffers, &rows, |c| {
            gl_alpha_passes(c.func, c.alpha, c.reference)
        });
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
        // Every row again with the references in the opposite order.
        let reversed = |c: &Cell| {
            let row = c.row as usize % REFERENCES.len();
            tested_state(c.func, REFERENCES[REFERENCES.len() - 1 - row])
        };
        let buffers = render_rows(r, &rows, reversed);
        assert_eq!(created(r), before + 1, "nine references, no new pipeline");
        let wrong = mismatches(&buffers, &rows, |c| {
            let row = c.row as usize % REFERENCES.len();
            gl_alpha_passes(c.func, c.alpha, REFERENCES[REFERENCES.len() - 1 - row])
        });
        // The rows' alphas were chosen for the other references: most cells just pass or
        // fail, but the rule is the same.
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    });
}

/// The figure as a scene file: one `quads` object per row with its `alpha_test` key.
fn figure_scene(rows: &[Vec<Cell>]) -> String {
    let (width, height) = figure_size(rows);
    let mut toml = format!(
        "[output]\nwidth = {width}\nheight = {height}\nclear_color = [0, 0, 1, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = 0, right = {width}, bottom = 0, \
         top = {height}, near = -1, far = 1 }} }}\n"
    );
    for row in rows {
        let (mut vertices, mut colors) = (Vec::new(), Vec::new());
        for cell in row {
            let [x0, y0, x1, y1] = cell_rect(cell);
            for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] {
                vertices.push(format!("[{x}, {y}, 0]"));
                let [r, g, b, a] = cell_color(cell.alpha);
                colors.push(format!("[{r}, {g}, {b}, {a:?}]"));
            }
        }
        let cell = row[0];
        let _ = write!(
            toml,
            "\n[[object]]\nprimitive = \"quads\"\nvertices = [{}]\ncolors = [{}]\n\
             state = {{ alpha_test = {{ func = \"{}\", ref = {:?} }} }}\n",
            vertices.join(", "),
            colors.join(", "),
            format!("{:?}", cell.func).to_lowercase(),
            cell.reference
        );
    }
    toml
}

/// Real GL (Mesa's OSMesa on llvmpipe) draws the figure from the same scene file as Ashlar,
/// pixel for pixel, and both agree with the oracle: OSMesa too compares in the 8-bit fixed
/// point (at ref = 0.49999, GL_GEQUAL passes alpha 127/255).
#[test]
fn every_function_matches_real_gl_from_the_scene_file() {
    let rows = figure(&ALL_FUNCS);
    let toml = figure_scene(&rows);
    let scene = ashlar::scene::parse(&toml, std::path::Path::new("alpha_test.toml"))
        .expect("the figure's scene parses");
    for (object, row) in scene.objects.iter().zip(&rows) {
        assert!(object.state.alpha_test);
        assert_eq!(object.state.alpha_func.func, row[0].func);
        assert_eq!(object.state.alpha_func.reference, row[0].reference);
    }
    gpu(|r| {
        let Some((ashlar, gl)) = crate::real_gl::ashlar_and_gl(r, &toml, &scene) else {
            return;
        };
        let (width, height) = figure_size(&rows);
        let mut differing = Vec::new();
        for y in 0..height {
            for x in 0..width {
                let (a, g) = (gl_pixel(&ashlar, x, y), gl_pixel(&gl, x, y));
                if a != g {
                    differing.push(format!("({x}, {y}): Ashlar {a:?}, GL {g:?}"));
                }
            }
        }
        assert!(differing.is_empty(), "{}", differing.join("\n"));
        // GL's picture is the oracle's too (its cells' colours alone: no depth or stencil).
        for cell in rows.iter().flatten() {
            let drawn = gl_alpha_passes(cell.func, cell.alpha, cell.reference);
            let want = rgba8(if drawn {
                cell_color(cell.alpha)
            } else {
                CLEAR_COLOR
            });
            let (x, y) = (cell.column * CELL + 1, cell.row * CELL + 1);
            assert_eq!(gl_pixel(&gl, x, y), want, "real GL at {cell:?}");
        }
    });
}

/// On a colour attachment with a floating-point alpha (RGBA16F) there is no fixed point to
/// round to: the test compares the floats, as GL does for float colour buffers and llvmpipe
/// for every format other than 8-bit ones. Read from the stencil, which the draws replace
/// with 1 where fragments pass.
#[test]
fn a_float_attachment_compares_the_floats() {
    let format = vk::Format::R16G16B16A16_SFLOAT;
    let rows = figure(&ALL_FUNCS);
    gpu(|r| {
        let usage = vk::FormatFeatureFlags::COLOR_ATTACHMENT;
        if !r.device().format_supports(format, usage) {
            println!("skipped: {format:?} is no colour attachment here");
            return;
        }
        let (width, height) = figure_size(&rows);
        let target = r
            .create_target_with(TargetDesc {
                color_format: format,
                ..TargetDesc::new(width, height)
            })
            .expect("float target");
        let vertices: Vec<Vec<Vertex>> = rows.iter().map(|row| row_vertices(row)).collect();
        {
            let mut pass = r.begin_pass(&target, &CLEAR).expect("pass");
            for (row, vertices) in rows.iter().zip(&vertices) {
                let state = tested_state(row[0].func, row[0].reference);
                pass.draw(&ashlar::render::Draw {
                    primitive: Primitive::Triangles,
                    vertices,
                    edge_flags: None,
                    modelview: Mat4::IDENTITY,
                    projection: pixel_ortho(width, height),
                    state: &state,
                })
                .expect("draw");
            }
            pass.end().expect("end");
        }
        let stencil = r.read_stencil(&target).expect("stencil");
        let drawn = |cell: &Cell| {
            let (x, y) = (cell.column * CELL + 1, cell.row * CELL + 1);
            stencil[gl_index(width, height, x, y)] == 1
        };
        // The fragment's alpha k/255 interpolated in f32 may be an ulp off k/255: the cells
        // where that decides (alpha = ref exactly in f32, for EQUAL and its neighbours) are
        // left out: only 128/255 and 1, whose f32 alphas are the references' own.
        let exact = |c: &Cell| f32::from(c.alpha) / 255.0 == c.reference;
        let wrong: Vec<&Cell> = rows
            .iter()
            .flatten()
            .filter(|c| !exact(c))
            .filter(|c| drawn(c) != gl_compare(c.func, f32::from(c.alpha) / 255.0, c.reference))
            .collect();
        assert!(wrong.is_empty(), "{wrong:?}");
        // And the 8-bit rule is rejected there: 127/255 >= 0.49999 fails in floats.
        let gequal_127 = rows
            .iter()
            .flatten()
            .find(|c| c.func == CompareFunc::Gequal && c.reference == 0.49999 && c.alpha == 127)
            .expect("the cell");
        assert!(gl_alpha_passes(CompareFunc::Gequal, 127, 0.49999));
        assert!(
            !drawn(gequal_127),
            "compared in floats, not rounded to 8 bits"
        );
    });
}

/// A quad whose alpha runs smoothly from 0 at the left to 1 at the right edge: each
/// fragment's interpolated alpha (x + ½) / 256 is rounded and tested on its own, and the
/// stored alpha of the passing ones is that rounded value. On the native path and through the
/// polygon-mode geometry shader (mixed polygon modes), which shares the fragment shader.
#[test]
fn a_smooth_alpha_ramp_is_tested_per_fragment_on_every_path() {
    const W: u32 = 256;
    const H: u32 = 4;
    let ramp = |alpha_left: f32, alpha_right: f32| {
        let [r, g, b, _] = cell_color(0);
        vec![
            v(0.0, 0.0, 0.0, [r, g, b, alpha_left]),
            v(W as f32, 0.0, 0.0, [r, g, b, alpha_right]),
            v(W as f32, H as f32, 0.0, [r, g, b, alpha_right]),
            v(0.0, H as f32, 0.0, [r, g, b, alpha_left]),
        ]
    };
    let quad = ramp(0.0, 1.0);
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let shader_path = r.device().features().geometry_shader;
        if !shader_path {
            println!("the polygon-mode shader path is skipped: no geometryShader here");
        }
        for (func, reference) in [(CompareFunc::Greater, 0.5), (CompareFunc::Lequal, 0.25)] {
            let native = tested_state(func, reference);
            // Back faces in line mode: the front-facing quad is filled by the geometry shader.
            let mixed = RasterState {
                polygon_mode: FacePolygonModes {
                    front: PolygonMode::Fill,
                    back: PolygonMode::Line,
                },
                ..native
            };
            let paths = [("native", native), ("polygon-mode shader", mixed)];
            for (path, state) in paths.into_iter().take(if shader_path { 2 } else { 1 }) {
                let color = render(
                    r,
                    &target,
                    CLEAR,
                    pixel_ortho(W, H),
                    &[Object {
                        primitive: Primitive::Quads,
                        vertices: &quad,
                        state,
                    }],
                );
                let mut passed = 0;
                for x in 0..W {
                    let alpha = (x as f32 + 0.5) / W as f32;
                    let k = gl_alpha_fixed(alpha);
                    let passes = gl_compare(func, k, gl_alpha_fixed(reference));
                    passed += u32::from(passes);
                    let mut want = rgba8(if passes { cell_color(0) } else { CLEAR_COLOR });
                    if passes {
                        want[3] = k as u8;
                    }
                    for y in 0..H {
                        assert_eq!(
                            gl_pixel(&color, x, y),
                            want,
                            "{path}, {func:?} {reference}: pixel ({x}, {y}), alpha {alpha}"
                        );
                    }
                }
                println!("{path}, {func:?} {reference}: {passed} of {W} columns pass");
            }
        }
    });
}

/// GlContext::alpha_func clamps the reference to [0, 1] as GL does, refuses NaN, and is an
/// error between begin and end (GL_INVALID_OPERATION).
#[test]
fn alpha_func_clamps_its_reference() {
    let mut gl = GlContext::new();
    gl.alpha_func(CompareFunc::Less, 2.0).expect("alpha_func");
    assert_eq!(gl.state.alpha_func.reference, 1.0);
    gl.alpha_func(CompareFunc::Greater, -0.5)
        .expect("alpha_func");
    assert_eq!(
        gl.state.alpha_func,
        AlphaFunc {
            func: CompareFunc::Greater,
            reference: 0.0
        }
    );
    assert!(!gl.state.alpha_test, "glAlphaFunc does not enable the test");
    assert!(gl.alpha_func(CompareFunc::Less, f32::NAN).is_err());
    gl.begin(Primitive::Quads).expect("begin");
    assert!(gl.alpha_func(CompareFunc::Less, 0.5).is_err());
}

/// glAlphaFunc and glEnable(GL_ALPHA_TEST) recorded in a display list take effect when it is
/// called and persist after it, as GL's state changes do; a list without them drawn under an
/// alpha test set outside honours it however it is replayed: a call "from a secondary" falls
/// back to the primary, whose draw block carries the reference (no secondary is recorded for
/// it, while the same call without the alpha test records one).
#[test]
fn display_lists_record_the_alpha_function_and_honour_the_current_one() {
    let rows = figure(&[CompareFunc::Gequal]);
    let (width, height) = figure_size(&rows);
    let draw_row = |gl: &mut GlContext, row: &[Cell]| {
        gl.begin(Primitive::Quads).expect("begin");
        for cell in row {
            let [r, g, b, a] = cell_color(cell.alpha);
            gl.color4(r, g, b, a);
            let [x0, y0, x1, y1] = cell_rect(cell);
            for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] {
                gl.vertex2(x, y);
            }
        }
        gl.end_recorded().expect("end");
    };
    gpu(|r| {
        let target = r.create_target(width, height).expect("target");
        let mut gl = GlContext::new();
        gl.state.depth_test = true;
        gl.state.stencil = tested_state(CompareFunc::Always, 0.0).stencil;
        gl.projection.load(pixel_ortho(width, height));
        let mut lists = DisplayLists::default();
        let first = lists.gen_lists(2);
        let (tested, plain) = (first, first + 1);
        // List `tested`: GL_ALPHA_TEST enabled, then glAlphaFunc and the row, row by row.
        gl.new_list(tested, ListMode::Compile).expect("new list");
        gl.patch_state(StatePatch {
            alpha_test: Some(true),
            ..StatePatch::default()
        });
        for row in &rows {
            gl.alpha_func(row[0].func, row[0].reference)
                .expect("recorded alpha_func");
            draw_row(&mut gl, row);
        }
        gl.end_list(r, &mut lists).expect("compile");
        assert!(!gl.state.alpha_test, "compiling executed nothing");
        gl.new_list(plain, ListMode::Compile).expect("new list");
        for row in &rows {
            draw_row(&mut gl, row);
        }
        gl.end_list(r, &mut lists).expect("compile");

        let mut frame = |gl: &mut GlContext, lists: &mut DisplayLists, name, replayed: bool| {
            lists.begin_frame(r).expect("begin frame");
            let color = {
                let mut pass = r.begin_pass(&target, &CLEAR).expect("pass");
                common::call_list(gl, &mut pass, lists, name, replayed);
                pass.end().expect("end");
                r.read_color(&target).expect("readback")
            };
            Buffers::read(r, &target, color)
        };
        // Without the alpha test the plain list replays from a secondary.
        let buffers = frame(&mut gl, &mut lists, plain, true);
        assert!(mismatches(&buffers, &rows, |_| true).is_empty());
        let recorded = lists.secondaries_recorded();
        assert!(recorded > 0, "the plain call is recorded into a secondary");

        let buffers = frame(&mut gl, &mut lists, tested, false);
        let wrong = mismatches(&buffers, &rows, |c| {
            gl_alpha_passes(c.func, c.alpha, c.reference)
        });
        assert!(
            wrong.is_empty(),
            "recorded alpha_func: {}",
            wrong.join("\n")
        );
        // The list's glEnable and last glAlphaFunc persist.
        let last = rows.last().expect("rows")[0];
        assert!(gl.state.alpha_test);
        assert_eq!(
            gl.state.alpha_func,
            AlphaFunc {
                func: last.func,
                reference: last.reference,
            }
        );
        // The plain list under the current alpha test, by both replays.
        let current = 0.5;
        gl.alpha_func(CompareFunc::Gequal, current)
            .expect("alpha_func");
        for replayed in [false, true] {
            let buffers = frame(&mut gl, &mut lists, plain, replayed);
            let wrong = mismatches(&buffers, &rows, |c| {
                gl_alpha_passes(CompareFunc::Gequal, c.alpha, current)
            });
            assert!(
                wrong.is_empty(),
                "plain list, replayed from a secondary: {replayed}: {}",
                wrong.join("\n")
            );
        }
        assert_eq!(
            lists.secondaries_recorded(),
            recorded,
            "the alpha-tested call fell back to the primary"
        );
        lists.delete_lists(first, 2);
        r.finish().expect("finish");
    });
}

fn frame_object(vertices: &[Vertex], state: RasterState) -> FrameObject<'_> {
    FrameObject {
        shapes: vec![Shape {
            primitive: Primitive::Triangles,
            vertices,
            edge_flags: None,
            front_face: None,
        }],
        model: Mat4::IDENTITY,
        state,
    }
}

/// A transparent layer with the alpha test on, depth-peeled and sorted: GL tests alpha before
/// depth, so its alpha-failing half never enters a layer's depth (the layer behind shows
/// through there) and is never blended. Both techniques give the picture of the same scene
/// with that half removed on the CPU and no alpha test at all (pixel for pixel); without the
/// alpha test the picture differs there (this test can fail).
#[test]
fn depth_peeling_and_sorting_discard_alpha_failing_fragments_before_the_depth_test() {
    const W: u32 = 32;
    const H: u32 = 16;
    let half = W as f32 / 2.0;
    let wall = rect(0.0, 0.0, W as f32, H as f32, -0.5, [0.2, 0.7, 0.3, 1.0]);
    let middle = rect(
        2.0,
        2.0,
        W as f32 - 2.0,
        H as f32 - 2.0,
        0.0,
        [0.1, 0.2, 1.0, 0.5],
    );
    // The front layer: alpha 0.2 on the left half (fails GL_GREATER 0.5), 0.8 on the right.
    let front_left = rect(4.0, 4.0, half, H as f32 - 4.0, 0.5, [1.0, 0.1, 0.1, 0.2]);
    let front_right = rect(
        half,
        4.0,
        W as f32 - 4.0,
        H as f32 - 4.0,
        0.5,
        [1.0, 0.1, 0.1, 0.8],
    );
    let depth_tested = RasterState {
        depth_test: true,
        ..RasterState::default()
    };
    let alpha_tested = RasterState {
        alpha_test: true,
        alpha_func: AlphaFunc {
            func: CompareFunc::Greater,
            reference: 0.5,
        },
        ..depth_tested
    };
    fn frame(objects: Vec<FrameObject<'_>>) -> Frame<'_> {
        Frame {
            objects,
            view: Mat4::IDENTITY,
            projection: pixel_ortho(W, H),
            clear: Clear {
                color: Some([0.0, 0.0, 0.0, 1.0]),
                ..Clear::default()
            },
        }
    }
    let tested_frame = |front: RasterState| {
        frame(vec![
            frame_object(&wall, depth_tested),
            frame_object(&middle, depth_tested),
            frame_object(&front_left, front),
            frame_object(&front_right, front),
        ])
    };
    let cut_frame = frame(vec![
        frame_object(&wall, depth_tested),
        frame_object(&middle, depth_tested),
        frame_object(&front_right, depth_tested),
    ]);
    let peel = DepthPeeling {
        layers: 4,
        early_end: false,
    };
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut draw = |frame: &Frame<'_>, technique: &dyn Technique| {
            render_frame(
                r,
                &target,
                frame,
                &[technique],
                &mut FrameResources::default(),
            )
            .expect("render_frame");
            r.read_color(&target).expect("readback")
        };
        for (name, technique) in [
            ("depth peeling", &peel as &dyn Technique),
            ("sorted transparency", &SortedTransparency),
        ] {
            let expected = draw(&cut_frame, technique);
            let tested = draw(&tested_frame(alpha_tested), technique);
            let untested = draw(&tested_frame(depth_tested), technique);
            let differing = |a: &image::RgbaImage, b: &image::RgbaImage| {
                a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
            };
            assert_eq!(differing(&tested, &expected), 0, "{name}");
            let left_half = (half as u32 - 4) * (H - 8);
            assert_eq!(
                differing(&untested, &expected) as u32,
                left_half,
                "{name}: without the alpha test the left half of the front layer is drawn"
            );
            // The left half shows the middle layer over the wall: 0.5 blue-ish over green.
            let over = |src: [f32; 4], dst: [f32; 3]| {
                [0, 1, 2].map(|i| src[i] * src[3] + dst[i] * (1.0 - src[3]))
            };
            let want = over([0.1, 0.2, 1.0, 0.5], [0.2, 0.7, 0.3]);
            let got = gl_pixel(&tested, 8, H / 2);
            for i in 0..3 {
                // One 8-bit step per blend or peel layer, as TRANSPARENCY_TOLERANCE says.
                let step = (f32::from(got[i]) - want[i] * 255.0).abs();
                assert!(step <= 3.0, "{name}: {got:?} vs {want:?}");
            }
        }
    });
}
