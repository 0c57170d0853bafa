//! GL_QUADS, GL_QUAD_STRIP and GL_POLYGON interpolate across the diagonals GL draws them with
//! (issue 14, item 6), on every data path.
//!
//! GL leaves the triangulation of a polygon to the implementation (GL 2.1 §3.6.1 asks only for
//! a convex combination of the vertex values), and with per-vertex colours that are not planar
//! over a quad the two diagonals give visibly different pictures. What Mesa 22 does, found with
//! OSMesa by drawing one red vertex in a black quad and seeing which half of the quad turns
//! red, and with a quad whose depth is not planar in front of a plane:
//!
//! - GL_QUAD_STRIP: quad q = (2q, 2q+1, 2q+3, 2q+2) is split along 2q–2q+3, smooth or flat,
//!   on llvmpipe and softpipe, through glBegin, glDrawArrays, glDrawElements, buffer objects
//!   and display lists. (The triangle strip of the same vertices, Ashlar's smooth conversion
//!   before, splits along 2q+1–2q+2.)
//! - GL_POLYGON: a fan from vertex 0 everywhere.
//! - GL_QUADS, smooth: (v0, v1, v2) + (v0, v2, v3), along v0–v2, on llvmpipe through glBegin,
//!   glDrawArrays and vertex buffer objects (its non-indexed path tries each smooth quad as a
//!   rectangle, then draws it as those two triangles). Mesa is not consistent here: llvmpipe's
//!   indexed draws (glDrawElements) and compiled display lists, and softpipe on every path,
//!   split along v1–v3 as flat quads do. Ashlar takes llvmpipe's immediate-mode split, the
//!   oracle of the project's real-GL tests, for every one of its paths.
//! - GL_QUADS, flat: (v0, v1, v3) + (v1, v2, v3), along v1–v3, everywhere: the split that puts
//!   the provoking vertex v3 in both triangles, which Ashlar uses too (the depth test below).
//!
//! So smooth shading splits every GL polygon as a fan from its first vertex. Each picture is
//! judged twice: against OSMesa (llvmpipe) drawing the same vertices in immediate mode, and
//! against a CPU oracle that interpolates the vertex colours barycentrically over GL's
//! triangles at pixel centres, so the test means something without OSMesa too. Both reject
//! the other diagonal.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{PolygonMode, ShadeModel};
use ashlar::gpu::Vertex;
use ashlar::render::{
    BufferDraw, BufferKind, BufferSource, Clear, ClientArray, DisplayLists, Elements,
    FacePolygonModes, GlContext, IndexSize, ListMode, ParallelRecorder, Pass, PathOverrides,
    RasterState, Renderer, RendererOptions, Target, UsageHint, VertexArrays,
};
use common::oracle::{barycentric, convex_coverage, twice_signed_area, Coverage};
use common::*;
use glam::Mat4;
use image::RgbaImage;

use crate::image_diff::{distance, Tolerance};
use crate::polygon::gl_polygons;
use crate::real_gl::{c_floats, gl_primitive, render_gl};

const W: u32 = 64;
const H: u32 = 48;

type P2 = [f64; 2];

/// Pixels whose centre lies closer than this to a polygon's boundary are not judged by the
/// CPU oracle: which of them a polygon covers is the coverage rule's business (tested in
/// `coverage`), not the split's.
const EDGE_MARGIN: f64 = 0.75;

/// How far a smooth colour channel may be from the oracle's, in 8-bit steps: the exact
/// barycentric mix rounded to 8 bits is within ½, and the rasterizer's single-precision
/// interpolation adds a little (the same allowance as `polygon::smooth_shading_interpolates_barycentrically`).
const SMOOTH_CHANNEL_TOLERANCE: f64 = 2.0;

/// Against OSMesa: llvmpipe and lavapipe share their triangle rasterizer, so coverage is
/// identical and colours differ by at most the channel tolerance of the goldens
/// (`demo::CHANNEL_TOLERANCE`). Measured: 0 pixels beyond it on every fixture and path.
const GL_TOLERANCE: Tolerance = Tolerance {
    differing: 0,
    outside_edge_band: 0,
};

/// The other diagonal must be far outside `GL_TOLERANCE` and the CPU oracle: at least this
/// share of the judged pixels wrong (the fixtures give about a half).
const WRONG_SPLIT_MIN_SHARE: f64 = 0.2;

/// Colours of the form k/255, so 8-bit and float colours agree exactly.
const fn rgb(r: u8, g: u8, b: u8) -> [f32; 4] {
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0]
}

const COLOURS: [[f32; 4]; 8] = [
    rgb(255, 0, 0),
    rgb(0, 255, 0),
    rgb(0, 0, 255),
    rgb(255, 255, 0),
    rgb(0, 255, 255),
    rgb(255, 0, 255),
    rgb(255, 255, 255),
    rgb(51, 102, 153),
];

/// Vertices of one GL draw: window positions (glOrtho(0, W, 0, H, -1, 1)) and colours.
struct Fixture {
    primitive: Primitive,
    positions: Vec<P2>,
    colours: Vec<[f32; 4]>,
}

impl Fixture {
    fn name(&self) -> &'static str {
        self.primitive.gl_name()
    }

    fn vertices(&self) -> Vec<Vertex> {
        self.positions
            .iter()
            .zip(&self.colours)
            .map(|(p, &c)| v(p[0] as f32, p[1] as f32, 0.0, c))
            .collect()
    }

    /// GL's polygons (vertex indices in boundary order) with each one's provoking vertex.
    fn polygons(&self) -> Vec<(Vec<usize>, usize)> {
        gl_polygons(self.primitive, self.positions.len())
    }
}

/// Two quads, a quad strip of three quads and a hexagon, all convex, with a different colour
/// at every vertex: no quad's colours are planar, so its diagonals interpolate differently.
fn fixtures() -> Vec<Fixture> {
    let quads = vec![
        [3.3, 4.1],
        [29.7, 2.6],
        [27.2, 43.4],
        [5.1, 40.8],
        [34.4, 5.2],
        [61.1, 7.9],
        [58.6, 44.3],
        [36.2, 41.7],
    ];
    let strip = (0..8)
        .map(|i| {
            let column = f64::from(i / 2);
            let x = 2.4 + 19.6 * column;
            if i % 2 == 0 {
                [x, 3.2 + 0.7 * column]
            } else {
                [x + 1.3, 44.6 - 0.9 * column]
            }
        })
        .collect();
    let hexagon = (0..6)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 6.0 + 0.2;
            [32.2 + 29.0 * a.cos(), 23.9 + 21.0 * a.sin()]
        })
        .collect();
    [
        (Primitive::Quads, quads),
        (Primitive::QuadStrip, strip),
        (Primitive::Polygon, hexagon),
    ]
    .into_iter()
    .map(|(primitive, positions): (Primitive, Vec<P2>)| {
        let colours = (0..positions.len())
            .map(|i| COLOURS[i % COLOURS.len()])
            .collect();
        Fixture {
            primitive,
            positions,
            colours,
        }
    })
    .collect()
}

/// How the oracle splits each GL polygon (given in boundary order) into triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Split {
    /// GL's (Mesa's) smooth split: a fan from the polygon's first vertex.
    FanFromFirst,
    /// The known-wrong variant: a fan from its second vertex, i.e. a quad's other diagonal
    /// (v1–v3 for GL_QUADS, 2q+1–2q+2 for quad strips, Ashlar's smooth split before).
    FanFromSecond,
}

fn triangles(boundary: &[usize], split: Split) -> Vec<[usize; 3]> {
    let n = boundary.len();
    let start = match split {
        Split::FanFromFirst => 0,
        Split::FanFromSecond => 1,
    };
    let at = |k: usize| boundary[(start + k) % n];
    (1..n - 1).map(|k| [at(0), at(k), at(k + 1)]).collect()
}

/// A judged pixel (GL window coordinates) and the colour the oracle expects there, 0–255.
struct Expected {
    x: u32,
    y: u32,
    rgba: [f64; 4],
}

/// The CPU oracle of a smooth draw: at every pixel centre inside a polygon by more than
/// [`EDGE_MARGIN`], the barycentric mix of the vertex colours over the triangle of `split`
/// holding it (on a shared diagonal both give the same value).
fn smooth_oracle(fixture: &Fixture, split: Split) -> Vec<Expected> {
    let mut expected = Vec::new();
    for (boundary, _) in fixture.polygons() {
        let polygon: Vec<P2> = boundary.iter().map(|&k| fixture.positions[k]).collect();
        for y in 0..H {
            for x in 0..W {
                if convex_coverage(&polygon, x, y, EDGE_MARGIN) != Coverage::Inside {
                    continue;
                }
                let weights = triangles(&boundary, split).into_iter().find_map(|t| {
                    let b = barycentric(t.map(|k| fixture.positions[k]), x, y);
                    b.iter().all(|&w| w >= -1e-9).then_some((t, b))
                });
                let (t, b) =
                    weights.expect("a pixel inside a polygon lies in one of its triangles");
                let rgba = std::array::from_fn(|c| {
                    (0..3)
                        .map(|k| b[k] * f64::from(fixture.colours[t[k]][c]))
                        .sum::<f64>()
                        * 255.0
                });
                expected.push(Expected { x, y, rgba });
            }
        }
    }
    expected
}

/// The CPU oracle of a flat draw: every judged pixel of a polygon has its provoking vertex's
/// colour, exactly.
fn flat_oracle(fixture: &Fixture) -> Vec<Expected> {
    let mut expected = Vec::new();
    for (boundary, provoking) in fixture.polygons() {
        let polygon: Vec<P2> = boundary.iter().map(|&k| fixture.positions[k]).collect();
        let rgba = rgba8(fixture.colours[provoking]).map(f64::from);
        for y in 0..H {
            for x in 0..W {
                if convex_coverage(&polygon, x, y, EDGE_MARGIN) == Coverage::Inside {
                    expected.push(Expected { x, y, rgba });
                }
            }
        }
    }
    expected
}

/// The judged pixels of `image` that are further than `tolerance` from the oracle, with the
/// first few for the message.
fn oracle_misses(image: &RgbaImage, oracle: &[Expected], tolerance: f64) -> (usize, String) {
    let mut misses = 0;
    let mut first = String::new();
    for e in oracle {
        let got = gl_pixel(image, e.x, e.y);
        if (0..4).any(|c| (f64::from(got[c]) - e.rgba[c]).abs() > tolerance) {
            if misses < 4 {
                first += &format!(" ({}, {}): {got:?} vs {:.1?};", e.x, e.y, e.rgba);
            }
            misses += 1;
        }
    }
    (misses, first)
}

fn assert_matches_oracle(image: &RgbaImage, oracle: &[Expected], tolerance: f64, what: &str) {
    assert!(
        oracle.len() > 500,
        "{what}: only {} pixels judged",
        oracle.len()
    );
    let (misses, first) = oracle_misses(image, oracle, tolerance);
    assert_eq!(
        misses,
        0,
        "{what}: {misses} of {} pixels off:{first}",
        oracle.len()
    );
}

/// The start of a C body for [`render_gl`]: cleared to black (depth 1), glOrtho(0, W, 0, H,
/// -1, 1), the shade model, and the depth test when `depth_test`.
fn gl_setup(shade_model: ShadeModel, depth_test: bool) -> String {
    let shade_model = match shade_model {
        ShadeModel::Flat => "GL_FLAT",
        ShadeModel::Smooth => "GL_SMOOTH",
        ShadeModel::Phong => panic!("the phong shade model is Ashlar's: no GL equivalent"),
    };
    let depth_test = if depth_test { "glEnable" } else { "glDisable" };
    format!(
        "    glClearColor(0, 0, 0, 1);\n    glClearDepth(1);\n\
         glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);\n\
         glMatrixMode(GL_PROJECTION);\n    glLoadIdentity();\n    glOrtho(0, {W}, 0, {H}, -1, 1);\n\
         glMatrixMode(GL_MODELVIEW);\n    glLoadIdentity();\n    glShadeModel({shade_model});\n\
         {depth_test}(GL_DEPTH_TEST);\n"
    )
}

/// `vertices` as glBegin(primitive), glColor4f and glVertex3f per vertex, glEnd.
fn gl_draw(primitive: Primitive, vertices: &[Vertex]) -> String {
    let mut c = format!("    glBegin({});\n", gl_primitive(primitive));
    for vertex in vertices {
        c += &format!(
            "    glColor4f({});\n    glVertex3f({});\n",
            c_floats(&vertex.color),
            c_floats(&vertex.position)
        );
    }
    c + "    glEnd();\n"
}

/// The ways Ashlar can be given the same vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum DataPath {
    /// glBegin/glColor/glVertex/glEnd.
    Immediate,
    /// glDrawArrays from client arrays.
    ClientArrays,
    /// glDrawElements (16-bit) from client arrays holding the vertices in reverse order.
    ClientElements,
    /// glDrawArrays from a vertex buffer object, from vertex 3 (the quad pattern's path).
    BufferArrays,
    /// glDrawElements from buffer objects, vertices in reverse order, 32-bit indices.
    BufferElements,
    /// The buffer-object draw recorded on two threads (`ParallelRecorder`).
    BufferThreads,
    /// A display list replayed into the primary command buffer (glCallList).
    ListPrimary,
    /// A display list executed from its pre-recorded secondary command buffer.
    ListSecondary,
}

const DATA_PATHS: [DataPath; 8] = [
    DataPath::Immediate,
    DataPath::ClientArrays,
    DataPath::ClientElements,
    DataPath::BufferArrays,
    DataPath::BufferElements,
    DataPath::BufferThreads,
    DataPath::ListPrimary,
    DataPath::ListSecondary,
];

/// Records `body` into one pass over `target` cleared to black and reads the colours back.
fn frame(r: &mut Renderer, target: &Target, body: impl FnOnce(&mut Pass<'_>)) -> RgbaImage {
    {
        let clear = Clear {
            color: Some(BLACK),
            depth: Some(1.0),
            ..Clear::default()
        };
        let mut pass = r.begin_pass(target, &clear).expect("pass");
        body(&mut pass);
        pass.end().expect("end pass");
    }
    r.read_color(target).expect("readback")
}

/// Immediate mode: `vertices` as glColor4f + glVertex3f between glBegin and glEnd.
fn emit(gl: &mut GlContext, primitive: Primitive, vertices: &[Vertex]) {
    gl.begin(primitive).expect("begin");
    for vertex in vertices {
        let [r, g, b, a] = vertex.color;
        gl.color4(r, g, b, a);
        let [x, y, z] = vertex.position;
        gl.vertex3(x, y, z);
    }
}

/// `vertices` drawn by Ashlar through `path` under `state` (identity modelview, window
/// projection), then `overlay` as GL_TRIANGLES in immediate mode in the same pass; `None`
/// when the path cannot take this state (threads and the CPU paths).
fn draw_through(
    r: &mut Renderer,
    path: DataPath,
    primitive: Primitive,
    vertices: &[Vertex],
    overlay: &[Vertex],
    state: RasterState,
) -> Option<RgbaImage> {
    let target = r.create_target(W, H).expect("target");
    let projection = pixel_ortho(W, H);
    let mut gl = GlContext::new();
    gl.projection.load(projection);
    gl.state = state;
    let n = vertices.len();
    let reversed: Vec<Vertex> = vertices.iter().rev().copied().collect();
    let reversing_u16: Vec<u16> = (0..n).rev().map(|i| i as u16).collect();
    let reversing_u32: Vec<u32> = (0..n).rev().map(|i| i as u32).collect();
    let positions = |vs: &[Vertex]| -> Vec<f32> { vs.iter().flat_map(|v| v.position).collect() };
    let colours = |vs: &[Vertex]| -> Vec<f32> { vs.iter().flat_map(|v| v.color).collect() };
    let draw_overlay = |gl: &mut GlContext, pass: &mut Pass<'_>| {
        if !overlay.is_empty() {
            emit(gl, Primitive::Triangles, overlay);
            gl.end(pass).expect("end overlay");
        }
    };
    let image = match path {
        DataPath::Immediate => frame(r, &target, |pass| {
            emit(&mut gl, primitive, vertices);
            gl.end(pass).expect("end");
            draw_overlay(&mut gl, pass);
        }),
        DataPath::ClientArrays | DataPath::ClientElements => {
            let source = if path == DataPath::ClientArrays {
                vertices
            } else {
                &reversed
            };
            let (p, c) = (positions(source), colours(source));
            let arrays = VertexArrays {
                position: Some(ClientArray::f32(&p, 3)),
                color: Some(ClientArray::f32(&c, 4)),
                ..VertexArrays::default()
            };
            frame(r, &target, |pass| {
                if path == DataPath::ClientArrays {
                    gl.draw_arrays(pass, primitive, &arrays, 0, n)
                } else {
                    gl.draw_elements(pass, primitive, &arrays, Elements::U16(&reversing_u16))
                }
                .expect("client-array draw");
                draw_overlay(&mut gl, pass);
            })
        }
        DataPath::BufferArrays | DataPath::BufferElements | DataPath::BufferThreads => {
            // Three vertices before the draw's: its first vertex is 3 (the vertex offset).
            let padded: Vec<Vertex> = vertices[..3].iter().chain(vertices).copied().collect();
            let stored = if path == DataPath::BufferElements {
                &reversed
            } else {
                &padded
            };
            let vbo = r
                .create_buffer(
                    "quad split vertices",
                    BufferKind::Vertices,
                    UsageHint::Static,
                    bytemuck::cast_slice(stored),
                )
                .expect("vbo");
            let ibo = r
                .create_buffer(
                    "quad split indices",
                    BufferKind::Indices,
                    UsageHint::Static,
                    bytemuck::cast_slice(&reversing_u32),
                )
                .expect("ibo");
            let source = match path {
                DataPath::BufferElements => BufferSource::Elements {
                    indices: &ibo,
                    size: IndexSize::U32,
                    first: 0,
                    count: n as u32,
                },
                _ => BufferSource::Arrays {
                    first: 3,
                    count: n as u32,
                },
            };
            let draw = BufferDraw {
                primitive,
                vertices: &vbo,
                source,
                modelview: Mat4::IDENTITY,
                projection,
                state: &state,
            };
            let mut recorder = (path == DataPath::BufferThreads)
                .then(|| ParallelRecorder::new(r.device(), 2).expect("recorder"));
            let mut refused = false;
            let image = frame(r, &target, |pass| {
                match &mut recorder {
                    // The same draw twice, one per thread; it is opaque.
                    Some(recorder) => match pass.draw_buffers_parallel(&[draw, draw], recorder) {
                        Ok(()) => {}
                        Err(e) if e.to_string().contains("parallel recording") => refused = true,
                        Err(e) => panic!("parallel draw: {e}"),
                    },
                    None => pass.draw_buffers(&draw).expect("buffer draw"),
                }
                draw_overlay(&mut gl, pass);
            });
            if path == DataPath::BufferThreads {
                assert_eq!(
                    refused,
                    !drawn_as_stored(r, primitive, &state),
                    "{}: whether threads refuse the draw",
                    primitive.gl_name()
                );
            }
            if refused {
                return None;
            }
            image
        }
        DataPath::ListPrimary | DataPath::ListSecondary => {
            let mut lists = DisplayLists::default();
            let name = lists.gen_lists(1);
            gl.new_list(name, ListMode::Compile).expect("new list");
            emit(&mut gl, primitive, vertices);
            gl.end_recorded().expect("end");
            gl.end_list(r, &mut lists).expect("compile");
            lists.begin_frame(r).expect("begin frame");
            let image = frame(r, &target, |pass| {
                if path == DataPath::ListPrimary {
                    gl.call_list(pass, &lists, name).expect("call list");
                } else {
                    gl.call_list_replayed(pass, &mut lists, name)
                        .expect("replayed call");
                }
                draw_overlay(&mut gl, pass);
            });
            if path == DataPath::ListSecondary && drawn_as_stored(r, primitive, &state) {
                assert!(
                    lists.secondaries_recorded() > 0,
                    "{}: the list was replayed into the primary, not from a secondary",
                    primitive.gl_name()
                );
            }
            lists.delete_lists(name, 1);
            r.finish().expect("finish");
            image
        }
    };
    Some(image)
}

/// Whether a draw of `primitive` under `state` is recorded from the vertices as a buffer
/// holds them, which threads and display-list secondaries need: natively (no CPU path), with
/// no generated indices but the quad pattern. Native smooth fills of the fixtures are, polygons
/// where the device has triangle fans; flat conversions and the polygon-mode shader are not.
fn drawn_as_stored(r: &Renderer, primitive: Primitive, state: &RasterState) -> bool {
    state.shade_model == ShadeModel::Smooth
        && state.polygon_mode == FacePolygonModes::default()
        && (primitive != Primitive::Polygon || r.device().features().triangle_fans)
}

fn smooth_fill() -> RasterState {
    RasterState::default()
}

/// The states a fixture is drawn under: plain fill, and where the device has a geometry
/// shader the polygon-mode shader's fill (the fixture's facing filled, the other face in line
/// mode, so the modes differ per face; saying so when it is skipped).
fn fill_states(
    r: &Renderer,
    fixture: &Fixture,
    shade_model: ShadeModel,
) -> Vec<(&'static str, RasterState)> {
    let plain = RasterState {
        shade_model,
        ..RasterState::default()
    };
    let mut states = vec![("fill", plain)];
    if !r.device().features().geometry_shader {
        eprintln!("skipped: the polygon-mode shader path needs geometryShader");
        return states;
    }
    let first: Vec<P2> = fixture.polygons()[0]
        .0
        .iter()
        .map(|&k| fixture.positions[k])
        .collect();
    // glOrtho keeps window orientation: counter-clockwise here is front-facing (GL_CCW).
    let front = twice_signed_area(&first) > 0.0;
    let (filled, outlined) = (PolygonMode::Fill, PolygonMode::Line);
    let polygon_mode = if front {
        FacePolygonModes {
            front: filled,
            back: outlined,
        }
    } else {
        FacePolygonModes {
            front: outlined,
            back: filled,
        }
    };
    states.push((
        "polygon-mode shader",
        RasterState {
            polygon_mode,
            ..plain
        },
    ));
    states
}

/// Checks `fixture` drawn smooth under `state` through every data path against the
/// barycentric oracle over GL's split and against OSMesa, and that both reject the other
/// diagonal (drawn by Ashlar as explicit GL_TRIANGLES): this test can fail.
fn check_smooth_fixture(r: &mut Renderer, fixture: &Fixture, state: RasterState, name: &str) {
    let oracle = smooth_oracle(fixture, Split::FanFromFirst);
    let vertices = fixture.vertices();
    let program = gl_setup(ShadeModel::Smooth, false) + &gl_draw(fixture.primitive, &vertices);
    let gl = render_gl(&program, W, H);
    if let Some(gl) = &gl {
        let what = format!("{name}: OSMesa");
        assert_matches_oracle(gl, &oracle, SMOOTH_CHANNEL_TOLERANCE, &what);
    }
    for path in DATA_PATHS {
        let drawn = draw_through(r, path, fixture.primitive, &vertices, &[], state);
        let Some(image) = drawn else {
            continue;
        };
        let what = format!("{name} {path:?}");
        assert_matches_oracle(&image, &oracle, SMOOTH_CHANNEL_TOLERANCE, &what);
        if let Some(gl) = &gl {
            let d = distance(gl, &image, crate::demo::CHANNEL_TOLERANCE);
            println!("{what}: {} pixels judged, {d} from OSMesa", oracle.len());
            assert!(GL_TOLERANCE.accepts(d), "{what}: {d} from OSMesa");
        }
    }

    let wrong: Vec<Vertex> = fixture
        .polygons()
        .iter()
        .flat_map(|(boundary, _)| triangles(boundary, Split::FanFromSecond))
        .flatten()
        .map(|k| vertices[k])
        .collect();
    let triangles_drawn = draw_through(
        r,
        DataPath::Immediate,
        Primitive::Triangles,
        &wrong,
        &[],
        state,
    );
    let wrong_image = triangles_drawn.expect("immediate mode draws");
    let (misses, _) = oracle_misses(&wrong_image, &oracle, SMOOTH_CHANNEL_TOLERANCE);
    let share = misses as f64 / oracle.len() as f64;
    assert!(
        share > WRONG_SPLIT_MIN_SHARE,
        "{name}: the oracle takes the other diagonal ({misses} of {} off)",
        oracle.len()
    );
    let wrong_oracle = smooth_oracle(fixture, Split::FanFromSecond);
    let what = format!("{name}: the wrong variant against its own oracle");
    assert_matches_oracle(&wrong_image, &wrong_oracle, SMOOTH_CHANNEL_TOLERANCE, &what);
    if let Some(gl) = &gl {
        let d = distance(gl, &wrong_image, crate::demo::CHANNEL_TOLERANCE);
        println!("{name}: the other diagonal is {d} from OSMesa");
        assert!(
            d.outside_edge_band as f64 > WRONG_SPLIT_MIN_SHARE * oracle.len() as f64,
            "{name}: OSMesa does not reject the other diagonal ({d})"
        );
    }
}

/// Smooth quads, quad strips and polygons through every data path, natively and through the
/// polygon-mode shader's fill: each picture equals OSMesa's (llvmpipe, immediate mode) and
/// the barycentric oracle over GL's fans from the first vertex; the other diagonal (Ashlar's
/// split before) is rejected by both.
#[test]
fn smooth_polygons_interpolate_across_gls_diagonals_on_every_data_path() {
    gpu(|r| {
        for fixture in fixtures() {
            for (mode, state) in fill_states(r, &fixture, ShadeModel::Smooth) {
                let name = format!("{} smooth {mode}", fixture.name());
                check_smooth_fixture(r, &fixture, state, &name);
            }
        }
    });
}

/// Without triangle fans (portability devices) polygons become triangle lists on the CPU
/// and buffer-object draws take the CPU path: the same split, on every data path.
#[test]
fn smooth_polygons_split_the_same_without_triangle_fans() {
    let options = RendererOptions {
        disabled_features: vec!["triangleFans".to_owned()],
        ..RendererOptions::default()
    };
    with_renderer(options, |r| {
        assert!(
            !r.device().features().triangle_fans,
            "triangleFans disabled"
        );
        for fixture in fixtures() {
            let name = format!("{} smooth without triangleFans", fixture.name());
            check_smooth_fixture(r, &fixture, smooth_fill(), &name);
        }
    });
}

/// Flat-shaded quads, quad strips and polygons take their GL provoking vertex's colour (the
/// last of each quad, the first of a polygon) on every data path, natively with
/// `VK_EXT_provoking_vertex`, through the polygon-mode shader, and with the expansion that
/// replaces the extension (forced): exactly OSMesa's picture and the flat oracle.
#[test]
fn flat_polygons_take_gls_provoking_colour_on_every_data_path() {
    for force_flat_expansion in [false, true] {
        let overrides = PathOverrides {
            force_flat_expansion,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            for fixture in fixtures() {
                for (mode, state) in fill_states(r, &fixture, ShadeModel::Flat) {
                    let name = format!(
                        "{} flat {mode}, expansion forced: {force_flat_expansion}",
                        fixture.name()
                    );
                    let oracle = flat_oracle(&fixture);
                    let gl = render_gl(
                        &(gl_setup(ShadeModel::Flat, false)
                            + &gl_draw(fixture.primitive, &fixture.vertices())),
                        W,
                        H,
                    );
                    if let Some(gl) = &gl {
                        assert_matches_oracle(gl, &oracle, 0.0, &format!("{name}: OSMesa"));
                    }
                    let vertices = fixture.vertices();
                    for path in DATA_PATHS {
                        let what = format!("{name} {path:?}");
                        let drawn = draw_through(r, path, fixture.primitive, &vertices, &[], state);
                        let Some(image) = drawn else {
                            continue;
                        };
                        assert_matches_oracle(&image, &oracle, 0.0, &what);
                        if let Some(gl) = &gl {
                            let d = distance(gl, &image, 0);
                            let exact = Tolerance {
                                differing: 0,
                                outside_edge_band: 0,
                            };
                            assert!(exact.accepts(d), "{what}: {d} from OSMesa");
                        }
                    }
                }
            }
        });
    }
}

/// A quad whose depth is not planar (v1 and v3 behind v0 and v2) in front of a plane
/// halfway between: the split shows as which parts of the quad pass the depth test, also
/// flat-shaded. Mesa draws smooth GL_QUADS along v0–v2 and flat ones along v1–v3 (so that the
/// provoking vertex v3 is in both triangles), quad strips along 2q–2q+3 in both shadings;
/// Ashlar the same, natively and from buffer objects and display-list secondaries. The CPU
/// oracle interpolates window depth over the split's triangles; the other split is rejected.
#[test]
fn non_planar_depth_splits_as_mesa_in_both_shadings() {
    // Window positions and eye z (glOrtho(.., -1, 1): window depth (1 − z) / 2).
    let corners: [(P2, f64); 4] = [
        ([4.3, 3.7], 0.0),
        ([60.2, 5.1], -0.8),
        ([58.9, 44.6], 0.0),
        ([5.6, 42.2], -0.8),
    ];
    const PLANE_Z: f64 = -0.4;
    let window_depth = |z: f64| (1.0 - z) / 2.0;
    let quad = [0usize, 1, 2, 3];
    // The same quad as a quad strip: 0 3 1 2 in strip order, so its quad (s0, s1, s3, s2) is
    // corners (0, 3, 2, 1) and 2q–2q+3 is corners 0–2.
    let strip_order = [0usize, 3, 1, 2];
    // (primitive, corners in vertex order, boundary of its quad in vertex numbers)
    let quads = (Primitive::Quads, quad, [0, 1, 2, 3]);
    let strip = (Primitive::QuadStrip, strip_order, [0, 1, 3, 2]);
    let cases = [
        (quads, ShadeModel::Smooth, Split::FanFromFirst),
        (quads, ShadeModel::Flat, Split::FanFromSecond),
        (strip, ShadeModel::Smooth, Split::FanFromFirst),
        (strip, ShadeModel::Flat, Split::FanFromFirst),
    ];
    gpu(|r| {
        for ((primitive, order, boundary), shade_model, split) in cases {
            let name = format!("{} {shade_model:?}", primitive.gl_name());
            let vertices: Vec<Vertex> = order
                .iter()
                .map(|&k| {
                    let ([x, y], z) = corners[k];
                    v(x as f32, y as f32, z as f32, RED)
                })
                .collect();
            let plane = rect(0.0, 0.0, W as f32, H as f32, PLANE_Z as f32, WHITE);
            // Oracle: red where the quad's interpolated depth is nearer than the plane's.
            let oracle_for = |split: Split| -> Vec<Expected> {
                let positions: Vec<P2> = order.iter().map(|&k| corners[k].0).collect();
                let polygon: Vec<P2> = boundary.iter().map(|&k| positions[k]).collect();
                let mut expected = Vec::new();
                for y in 0..H {
                    for x in 0..W {
                        if convex_coverage(&polygon, x, y, EDGE_MARGIN) != Coverage::Inside {
                            continue;
                        }
                        let depth = triangles(&boundary, split).into_iter().find_map(|t| {
                            let b = barycentric(t.map(|k| positions[k]), x, y);
                            b.iter().all(|&w| w >= -1e-9).then(|| {
                                (0..3)
                                    .map(|k| b[k] * window_depth(corners[order[t[k]]].1))
                                    .sum::<f64>()
                            })
                        });
                        let depth = depth.expect("inside a triangle");
                        // Too close to the plane to call: depth-buffer rounding decides.
                        if (depth - window_depth(PLANE_Z)).abs() < 0.01 {
                            continue;
                        }
                        let colour = if depth < window_depth(PLANE_Z) {
                            RED
                        } else {
                            WHITE
                        };
                        let rgba = rgba8(colour).map(f64::from);
                        expected.push(Expected { x, y, rgba });
                    }
                }
                expected
            };
            let oracle = oracle_for(split);
            let other = match split {
                Split::FanFromFirst => Split::FanFromSecond,
                Split::FanFromSecond => Split::FanFromFirst,
            };
            let state = RasterState {
                shade_model,
                depth_test: true,
                ..RasterState::default()
            };
            let gl_body = gl_setup(shade_model, true)
                + &gl_draw(primitive, &vertices)
                + &gl_draw(Primitive::Triangles, &plane);
            let gl = render_gl(&gl_body, W, H);
            if let Some(gl) = &gl {
                assert_matches_oracle(gl, &oracle, 0.0, &format!("{name}: OSMesa"));
                let (misses, _) = oracle_misses(gl, &oracle_for(other), 0.0);
                assert!(misses > 100, "{name}: OSMesa fits the other split too");
            }
            for path in [
                DataPath::Immediate,
                DataPath::BufferArrays,
                DataPath::ListSecondary,
            ] {
                let what = format!("{name} {path:?}");
                // The plane drawn in immediate mode after the quad, in the same pass.
                let image = draw_through(r, path, primitive, &vertices, &plane, state)
                    .unwrap_or_else(|| panic!("{what}: refused"));
                assert_matches_oracle(&image, &oracle, 0.0, &what);
                let (misses, _) = oracle_misses(&image, &oracle_for(other), 0.0);
                assert!(misses > 100, "{what}: fits the other split too");
                if let Some(gl) = &gl {
                    let d = distance(gl, &image, 0);
                    assert!(GL_TOLERANCE.accepts(d), "{what}: {d} from OSMesa");
                }
            }
        }
    });
}
