//! Polygon rasterization against CPU oracles: culling and facing, polygon modes on the native
//! and geometry-shader paths (hidden diagonals, edge flags, mixed modes per face), smooth and
//! flat shading with GL's provoking vertices, and converted topologies against their native
//! equivalents.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{CullFace, FrontFace, PolygonMode, ShadeModel};
use ashlar::gpu::Vertex;
use ashlar::render::{
    Clear, Draw, FacePolygonModes, PathOverrides, RasterState, Renderer, RendererOptions,
};
use common::oracle::{
    barycentric, convex_coverage, nearest_segment_distance, segment_distance, twice_signed_area,
    Coverage,
};
use common::*;

type P2 = [f64; 2];

/// One draw: primitive, vertices, edge flags, state.
type FlaggedDraw<'a> = (Primitive, &'a [Vertex], Option<&'a [bool]>, RasterState);

fn clear_black() -> Clear {
    Clear {
        color: Some(BLACK),
        ..Clear::default()
    }
}

/// Draws `(primitive, vertices, edge flags, state)` in order into a fresh `w × h` target with
/// [`pixel_ortho`] and returns the picture.
fn draw_with_flags(
    r: &mut Renderer,
    (w, h): (u32, u32),
    draws: &[FlaggedDraw<'_>],
) -> image::RgbaImage {
    let target = r.create_target(w, h).expect("target");
    {
        let mut pass = r.begin_pass(&target, &clear_black()).expect("begin pass");
        for (primitive, vertices, edge_flags, state) in draws {
            pass.draw(&Draw {
                primitive: *primitive,
                vertices,
                edge_flags: *edge_flags,
                modelview: glam::Mat4::IDENTITY,
                projection: pixel_ortho(w, h),
                state,
            })
            .expect("draw");
        }
        pass.end().expect("end pass");
    }
    r.read_color(&target).expect("readback")
}

fn draw(
    r: &mut Renderer,
    size: (u32, u32),
    draws: &[(Primitive, &[Vertex], RasterState)],
) -> image::RgbaImage {
    let with_flags: Vec<_> = draws.iter().map(|&(p, v, s)| (p, v, None, s)).collect();
    draw_with_flags(r, size, &with_flags)
}

fn verts(points: &[P2], color: [f32; 4]) -> Vec<Vertex> {
    points
        .iter()
        .map(|p| v(p[0] as f32, p[1] as f32, 0.0, color))
        .collect()
}

fn colored(points: &[P2], colors: &[[f32; 4]]) -> Vec<Vertex> {
    points
        .iter()
        .zip(colors)
        .map(|(p, &c)| v(p[0] as f32, p[1] as f32, 0.0, c))
        .collect()
}

fn mode(m: PolygonMode) -> RasterState {
    RasterState {
        polygon_mode: FacePolygonModes::both(m),
        ..RasterState::default()
    }
}

/// Distinct colours whose channels (0, 0.25, 0.75, 1) convert to 8 bits without ties.
pub(crate) const PALETTE: [[f32; 4]; 12] = [
    [1.0, 0.0, 0.0, 1.0],
    [0.0, 1.0, 0.0, 1.0],
    [0.0, 0.0, 1.0, 1.0],
    [1.0, 1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0, 1.0],
    [1.0, 0.0, 1.0, 1.0],
    [1.0, 0.25, 0.0, 1.0],
    [0.25, 0.75, 1.0, 1.0],
    [0.75, 0.25, 0.75, 1.0],
    [0.25, 1.0, 0.25, 1.0],
    [1.0, 0.75, 0.25, 1.0],
    [0.75, 0.75, 0.75, 1.0],
];

fn edges_of(poly: &[P2]) -> Vec<(P2, P2)> {
    (0..poly.len())
        .map(|i| (poly[i], poly[(i + 1) % poly.len()]))
        .collect()
}

/// A GL_FILL picture of one-coloured convex polygons: pixels inside one of them (by more than
/// 0.01 px) have its colour, pixels outside all of them the background.
fn check_fill(image: &image::RgbaImage, polys: &[(Vec<P2>, [u8; 4])], what: &str) {
    let mut inside = 0;
    for y in 0..image.height() {
        for x in 0..image.width() {
            let got = gl_pixel(image, x, y);
            let cov: Vec<_> = polys
                .iter()
                .map(|(p, _)| convex_coverage(p, x, y, 0.01))
                .collect();
            if let Some(i) = cov.iter().position(|&c| c == Coverage::Inside) {
                inside += 1;
                assert_eq!(got, polys[i].1, "{what}: ({x},{y}) inside polygon {i}");
            } else if cov.iter().all(|&c| c == Coverage::Outside) {
                assert_eq!(got, rgba8(BLACK), "{what}: ({x},{y}) outside");
            }
        }
    }
    assert!(inside > 0 || polys.is_empty(), "{what}: nothing judged");
}

/// A GL_LINE picture: every lit pixel lies within 1 px of one of `edges`; every edge is
/// covered (a lit pixel within 1 px of every point along it); pixels inside `polys` that are
/// more than 1.5 px from every edge stay background. With `color`, lit pixels have it.
fn check_outline(
    image: &image::RgbaImage,
    edges: &[(P2, P2)],
    polys: &[Vec<P2>],
    color: Option<[u8; 4]>,
    what: &str,
) {
    let (w, h) = (image.width(), image.height());
    let background = rgba8(BLACK);
    let lit = |x: u32, y: u32| gl_pixel(image, x, y) != background;
    for y in 0..h {
        for x in 0..w {
            if !lit(x, y) {
                continue;
            }
            let d = nearest_segment_distance(edges, x, y);
            assert!(d <= 1.0, "{what}: ({x},{y}) lit {d:.2} px from every edge");
            if let Some(c) = color {
                assert_eq!(gl_pixel(image, x, y), c, "{what}: colour at ({x},{y})");
            }
            for (i, poly) in polys.iter().enumerate() {
                if convex_coverage(poly, x, y, 0.0) == Coverage::Inside && d > 1.5 {
                    panic!("{what}: ({x},{y}) lit inside polygon {i}");
                }
            }
        }
    }
    for &(a, b) in edges {
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let steps = len.floor() as usize;
        for k in 1..steps {
            let t = k as f64 / len;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let (px, py) = (p[0].floor() as i64, p[1].floor() as i64);
            let covered = (px - 2..=px + 2).any(|x| {
                (py - 2..=py + 2).any(|y| {
                    (0..i64::from(w)).contains(&x)
                        && (0..i64::from(h)).contains(&y)
                        && lit(x as u32, y as u32)
                        && segment_distance(p, p, x as u32, y as u32) <= 1.0
                })
            });
            assert!(covered, "{what}: edge {a:?}-{b:?} has a gap at {p:?}");
        }
    }
}

/// A GL_POINT picture: exactly the pixels whose centres lie inside a `size`-wide square centred
/// at one of `points` are lit (vertices at pixel centres and odd sizes leave no ties).
fn check_points(image: &image::RgbaImage, points: &[P2], size: f64, what: &str) {
    let mut lit_count = 0;
    for y in 0..image.height() {
        for x in 0..image.width() {
            let c = [f64::from(x) + 0.5, f64::from(y) + 0.5];
            let expected = points
                .iter()
                .any(|p| (c[0] - p[0]).abs() < size / 2.0 && (c[1] - p[1]).abs() < size / 2.0);
            let lit = gl_pixel(image, x, y) != rgba8(BLACK);
            lit_count += usize::from(lit);
            assert_eq!(lit, expected, "{what}: ({x},{y})");
        }
    }
    assert!(lit_count > 0, "{what}: no point drawn");
}

// ---------------------------------------------------------------------------------------------
// Culling and facing

/// A counter-clockwise and a clockwise triangle side by side, for every glCullFace ×
/// glFrontFace; which one is visible follows from the sign of its area in GL window
/// coordinates. In GL_FILL (native), GL_LINE (native) and GL_LINE through the geometry shader,
/// which decides facing itself.
#[test]
fn cull_face_and_front_face_select_the_visible_triangle() {
    let left: Vec<P2> = vec![[4.5, 4.5], [28.5, 6.5], [14.5, 28.5]];
    let right: Vec<P2> = vec![[36.5, 4.5], [46.5, 28.5], [60.5, 8.5]];
    let ccw = [left.clone(), right.clone()].map(|t| twice_signed_area(&t) > 0.0);
    assert_eq!(
        ccw,
        [true, false],
        "the fixture has one triangle of each winding"
    );
    let shapes = [left, right];
    let colors = [RED, GREEN];
    for (force, polygon_mode) in [
        (false, PolygonMode::Fill),
        (false, PolygonMode::Line),
        (true, PolygonMode::Line),
    ] {
        let overrides = PathOverrides {
            force_polygon_mode_shader: force,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            for cull in [
                CullFace::None,
                CullFace::Front,
                CullFace::Back,
                CullFace::FrontAndBack,
            ] {
                for front_face in [FrontFace::Ccw, FrontFace::Cw] {
                    let state = RasterState {
                        cull_face: cull,
                        front_face,
                        ..mode(polygon_mode)
                    };
                    let vs: Vec<_> = (0..2).map(|i| verts(&shapes[i], colors[i])).collect();
                    let image = draw(
                        r,
                        (64, 32),
                        &[
                            (Primitive::Triangles, &vs[0], state),
                            (Primitive::Triangles, &vs[1], state),
                        ],
                    );
                    let visible: Vec<bool> = (0..2)
                        .map(|i| {
                            let front = ccw[i] == (front_face == FrontFace::Ccw);
                            match cull {
                                CullFace::None => true,
                                CullFace::Front => !front,
                                CullFace::Back => front,
                                CullFace::FrontAndBack => false,
                            }
                        })
                        .collect();
                    let what = format!("{polygon_mode:?} forced={force} {cull:?} {front_face:?}");
                    let shown: Vec<_> = (0..2).filter(|&i| visible[i]).collect();
                    if polygon_mode == PolygonMode::Fill {
                        let polys: Vec<_> = shown
                            .iter()
                            .map(|&i| (shapes[i].clone(), rgba8(colors[i])))
                            .collect();
                        // Culled triangles must leave their area background.
                        check_fill(&image, &polys, &what);
                        for i in (0..2).filter(|&i| !visible[i]) {
                            for y in 0..32 {
                                for x in 0..64 {
                                    if convex_coverage(&shapes[i], x, y, 0.0) != Coverage::Outside {
                                        assert_eq!(
                                            gl_pixel(&image, x, y),
                                            rgba8(BLACK),
                                            "{what}: culled triangle {i} drawn at ({x},{y})"
                                        );
                                    }
                                }
                            }
                        }
                    } else {
                        let edges: Vec<_> =
                            shown.iter().flat_map(|&i| edges_of(&shapes[i])).collect();
                        let polys: Vec<_> = shapes.to_vec();
                        check_outline(&image, &edges, &polys, None, &what);
                    }
                }
            }
        });
    }
}

// ---------------------------------------------------------------------------------------------
// Polygon modes

const TRI: [P2; 3] = [[6.5, 5.5], [57.5, 14.5], [22.5, 58.5]];

/// GL_FILL, GL_LINE and GL_POINT on a triangle: as planned (point mode takes the geometry
/// shader where the device has one, to snap the points), forced through the shader, and
/// native (the device's geometry shader masked; point sizes other than 1 need the shader).
#[test]
fn polygon_modes_on_a_triangle() {
    let paths = [
        ("planned", RendererOptions::default()),
        (
            "shader",
            RendererOptions {
                overrides: PathOverrides {
                    force_polygon_mode_shader: true,
                    ..PathOverrides::default()
                },
                ..RendererOptions::default()
            },
        ),
        (
            "native",
            RendererOptions {
                disabled_features: vec!["geometryShader".into()],
                ..RendererOptions::default()
            },
        ),
    ];
    for (path, options) in paths {
        with_renderer(options, |r| {
            let vs = verts(&TRI, WHITE);
            let what = |m: &str| format!("{m} path={path}");
            let image = draw(
                r,
                (64, 64),
                &[(Primitive::Triangles, &vs, mode(PolygonMode::Fill))],
            );
            check_fill(&image, &[(TRI.to_vec(), rgba8(WHITE))], &what("fill"));
            let image = draw(
                r,
                (64, 64),
                &[(Primitive::Triangles, &vs, mode(PolygonMode::Line))],
            );
            check_outline(
                &image,
                &edges_of(&TRI),
                &[TRI.to_vec()],
                Some(rgba8(WHITE)),
                &what("line"),
            );
            let sizes: &[f32] = if path == "native" {
                &[1.0]
            } else {
                &[1.0, 5.0]
            };
            for &size in sizes {
                let state = RasterState {
                    point_size: size,
                    ..mode(PolygonMode::Point)
                };
                let image = draw(r, (64, 64), &[(Primitive::Triangles, &vs, state)]);
                check_points(
                    &image,
                    &TRI,
                    f64::from(size),
                    &what(&format!("point {size}")),
                );
            }
        });
    }
}

/// GL_POINTS with glPointSize: squares of the point size centred at the vertices.
#[test]
fn points_are_squares_of_the_point_size() {
    gpu(|r| {
        let points: Vec<P2> = vec![[5.5, 5.5], [20.5, 9.5], [30.5, 25.5], [9.5, 27.5]];
        for size in [1.0f32, 3.0, 5.0, 7.0] {
            let state = RasterState {
                point_size: size,
                ..RasterState::default()
            };
            let vs = verts(&points, WHITE);
            let image = draw(r, (40, 36), &[(Primitive::Points, &vs, state)]);
            check_points(&image, &points, f64::from(size), &format!("size {size}"));
        }
    });
}

/// GL_LINE on quads, quad strips and polygons draws the GL polygons' edges, never the
/// diagonals of their triangulation; GL_POINT draws their vertices. With default options
/// (which pick the geometry shader for these) and forced.
#[test]
fn line_mode_hides_the_diagonals_of_quads_and_polygons() {
    let quad: Vec<P2> = vec![[8.5, 6.5], [56.5, 10.5], [52.5, 44.5], [12.5, 40.5]];
    let strip: Vec<P2> = vec![
        [6.5, 6.5],
        [6.5, 42.5],
        [30.5, 4.5],
        [30.5, 44.5],
        [58.5, 6.5],
        [58.5, 42.5],
    ];
    let strip_quads: Vec<Vec<P2>> = (0..2)
        .map(|q| {
            vec![
                strip[2 * q],
                strip[2 * q + 1],
                strip[2 * q + 3],
                strip[2 * q + 2],
            ]
        })
        .collect();
    let hexagon: Vec<P2> = (0..6)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 6.0 + 0.2;
            [32.0 + 20.0 * a.cos(), 24.0 + 20.0 * a.sin()]
        })
        .collect();
    // Every diagonal a triangulation could use, which must stay background in the middle.
    let diagonals = |poly: &[P2]| -> Vec<(P2, P2)> {
        let n = poly.len();
        (0..n)
            .flat_map(|i| (i + 2..n).map(move |j| (i, j)))
            .filter(|&(i, j)| !(i == 0 && j == n - 1))
            .map(|(i, j)| (poly[i], poly[j]))
            .collect()
    };
    let cases: Vec<(Primitive, Vec<P2>, Vec<Vec<P2>>)> = vec![
        (Primitive::Quads, quad.clone(), vec![quad.clone()]),
        (Primitive::QuadStrip, strip.clone(), strip_quads.clone()),
        (Primitive::Polygon, hexagon.clone(), vec![hexagon.clone()]),
    ];
    for force in [false, true] {
        let overrides = PathOverrides {
            force_polygon_mode_shader: force,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            for (primitive, points, polys) in &cases {
                let what = format!("{primitive:?} forced={force}");
                let vs = verts(points, WHITE);
                let image = draw(r, (64, 48), &[(*primitive, &vs, mode(PolygonMode::Line))]);
                let edges: Vec<_> = polys.iter().flat_map(|p| edges_of(p)).collect();
                check_outline(&image, &edges, polys, Some(rgba8(WHITE)), &what);
                for poly in polys {
                    for (a, b) in diagonals(poly) {
                        for k in 3..8 {
                            let t = f64::from(k) / 10.0;
                            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                            let (x, y) = (p[0].floor() as u32, p[1].floor() as u32);
                            if nearest_segment_distance(&edges, x, y) > 1.5 {
                                assert_eq!(
                                    gl_pixel(&image, x, y),
                                    rgba8(BLACK),
                                    "{what}: diagonal {a:?}-{b:?} drawn at ({x},{y})"
                                );
                            }
                        }
                    }
                }
                let state = RasterState {
                    point_size: 3.0,
                    ..mode(PolygonMode::Point)
                };
                let image = draw(r, (64, 48), &[(*primitive, &vs, state)]);
                let corners: Vec<P2> = polys.iter().flatten().copied().collect();
                let rounded: Vec<P2> = corners
                    .iter()
                    .map(|p| [p[0].floor() + 0.5, p[1].floor() + 0.5])
                    .collect();
                if rounded == corners {
                    check_points(&image, &corners, 3.0, &format!("{what} points"));
                }
            }
        });
    }
}

/// glEdgeFlag: a boundary edge whose starting vertex has the flag off is not drawn in GL_LINE
/// mode, and such a vertex is not drawn in GL_POINT mode, for GL_TRIANGLES, GL_QUADS and
/// GL_POLYGON; other edges are drawn.
#[test]
fn edge_flags_hide_edges_in_line_and_point_mode() {
    let tri: Vec<P2> = vec![[6.5, 6.5], [56.5, 10.5], [24.5, 42.5]];
    let quad: Vec<P2> = vec![[8.5, 6.5], [56.5, 6.5], [56.5, 42.5], [8.5, 42.5]];
    let pentagon: Vec<P2> = vec![
        [10.5, 6.5],
        [54.5, 8.5],
        [58.5, 30.5],
        [32.5, 44.5],
        [6.5, 30.5],
    ];
    let cases: Vec<(Primitive, Vec<P2>, Vec<bool>)> = vec![
        (Primitive::Triangles, tri, vec![true, false, true]),
        (Primitive::Quads, quad, vec![true, true, false, true]),
        (
            Primitive::Polygon,
            pentagon,
            vec![false, true, true, false, true],
        ),
    ];
    for force in [false, true] {
        let overrides = PathOverrides {
            force_polygon_mode_shader: force,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            for (primitive, points, flags) in &cases {
                let what = format!("{primitive:?} forced={force} flags {flags:?}");
                let vs = verts(points, WHITE);
                let image = draw_with_flags(
                    r,
                    (64, 48),
                    &[(*primitive, &vs, Some(flags), mode(PolygonMode::Line))],
                );
                let n = points.len();
                let shown: Vec<_> = (0..n)
                    .filter(|&i| flags[i])
                    .map(|i| (points[i], points[(i + 1) % n]))
                    .collect();
                check_outline(
                    &image,
                    &shown,
                    std::slice::from_ref(points),
                    Some(rgba8(WHITE)),
                    &what,
                );
                // The hidden edge's middle stays background.
                for i in (0..n).filter(|&i| !flags[i]) {
                    let (a, b) = (points[i], points[(i + 1) % n]);
                    for k in 3..8 {
                        let t = f64::from(k) / 10.0;
                        let (x, y) = (
                            (a[0] + t * (b[0] - a[0])).floor() as u32,
                            (a[1] + t * (b[1] - a[1])).floor() as u32,
                        );
                        if nearest_segment_distance(&shown, x, y) > 1.5 {
                            assert_eq!(
                                gl_pixel(&image, x, y),
                                rgba8(BLACK),
                                "{what}: hidden edge {i} drawn at ({x},{y})"
                            );
                        }
                    }
                }
                let state = RasterState {
                    point_size: 3.0,
                    ..mode(PolygonMode::Point)
                };
                let image = draw_with_flags(r, (64, 48), &[(*primitive, &vs, Some(flags), state)]);
                let drawn: Vec<P2> = (0..n).filter(|&i| flags[i]).map(|i| points[i]).collect();
                check_points(&image, &drawn, 3.0, &format!("{what} points"));
            }
        });
    }
}

/// glPolygonMode(GL_FRONT, GL_FILL) + glPolygonMode(GL_BACK, GL_LINE): of a pair with opposite
/// windings the front one is filled and the back one outlined; and the reverse with
/// glFrontFace(GL_CW).
#[test]
fn front_fill_back_line_on_opposite_windings() {
    let ccw: Vec<P2> = vec![[4.5, 4.5], [28.5, 6.5], [14.5, 28.5]];
    let cw: Vec<P2> = vec![[36.5, 4.5], [46.5, 28.5], [60.5, 8.5]];
    assert!(twice_signed_area(&ccw) > 0.0 && twice_signed_area(&cw) < 0.0);
    gpu(|r| {
        for front_face in [FrontFace::Ccw, FrontFace::Cw] {
            let state = RasterState {
                front_face,
                polygon_mode: FacePolygonModes {
                    front: PolygonMode::Fill,
                    back: PolygonMode::Line,
                },
                ..RasterState::default()
            };
            let (a, b) = (verts(&ccw, RED), verts(&cw, GREEN));
            let image = draw(
                r,
                (64, 32),
                &[
                    (Primitive::Triangles, &a, state),
                    (Primitive::Triangles, &b, state),
                ],
            );
            let (filled, outlined, fill_color, line_color) = if front_face == FrontFace::Ccw {
                (&ccw, &cw, RED, GREEN)
            } else {
                (&cw, &ccw, GREEN, RED)
            };
            let what = format!("{front_face:?}");
            // Split the picture: the filled triangle's half and the outlined one's.
            let mut fill_half = image.clone();
            let mut line_half = image.clone();
            for (x, _, p) in fill_half.enumerate_pixels_mut() {
                if (x < 32) != (filled[0][0] < 32.0) {
                    p.0 = rgba8(BLACK);
                }
            }
            for (x, _, p) in line_half.enumerate_pixels_mut() {
                if (x < 32) != (outlined[0][0] < 32.0) {
                    p.0 = rgba8(BLACK);
                }
            }
            check_fill(&fill_half, &[(filled.clone(), rgba8(fill_color))], &what);
            check_outline(
                &line_half,
                &edges_of(outlined),
                std::slice::from_ref(outlined),
                Some(rgba8(line_color)),
                &what,
            );
        }
    });
}

// ---------------------------------------------------------------------------------------------
// Shading

/// GL_SMOOTH: inside the triangle the colour is the barycentric mix of the vertex colours
/// (with w = 1 perspective-correct interpolation is linear), ±2 steps; at the centroid it is a
/// third of each.
#[test]
fn smooth_shading_interpolates_barycentrically() {
    // Centroid (27.5, 23.5): the centre of pixel (27, 23).
    let tri: [P2; 3] = [[4.5, 4.5], [58.5, 10.5], [19.5, 55.5]];
    let colors = [RED, GREEN, BLUE];
    assert!(twice_signed_area(&tri) > 0.0);
    gpu(|r| {
        // Natively, and filled by the geometry shader (different modes per face need it).
        for through_shader in [false, true] {
            let state = if through_shader {
                RasterState {
                    polygon_mode: FacePolygonModes {
                        front: PolygonMode::Fill,
                        back: PolygonMode::Line,
                    },
                    ..RasterState::default()
                }
            } else {
                RasterState::default()
            };
            let vs = colored(&tri, &colors);
            let image = draw(r, (64, 64), &[(Primitive::Triangles, &vs, state)]);
            let centroid = gl_pixel(&image, 27, 23);
            for c in 0..3 {
                assert!(
                    (i32::from(centroid[c]) - 85).abs() <= 2,
                    "shader={through_shader} centroid {centroid:?}"
                );
            }
            let mut judged = 0;
            for y in 0..64 {
                for x in 0..64 {
                    if convex_coverage(&tri, x, y, 0.01) != Coverage::Inside {
                        continue;
                    }
                    judged += 1;
                    let b = barycentric(tri, x, y);
                    let expected: [f64; 4] = std::array::from_fn(|c| {
                        (0..3).map(|k| b[k] * f64::from(colors[k][c])).sum::<f64>() * 255.0
                    });
                    let got = gl_pixel(&image, x, y);
                    for c in 0..4 {
                        assert!(
                            (f64::from(got[c]) - expected[c]).abs() <= 2.0,
                            "shader={through_shader} ({x},{y}) {got:?} vs {expected:?}"
                        );
                    }
                }
            }
            assert!(judged > 1000);
        }
    });
}

/// The GL polygons of a draw (vertex indices in boundary order) with each one's provoking
/// vertex, straight from the GL specification's table: the last vertex of each triangle,
/// strip or fan triangle, quad and quad-strip quad; the first vertex of a GL_POLYGON.
pub(crate) fn gl_polygons(primitive: Primitive, n: usize) -> Vec<(Vec<usize>, usize)> {
    match primitive {
        Primitive::Triangles => (0..n / 3)
            .map(|i| (vec![3 * i, 3 * i + 1, 3 * i + 2], 3 * i + 2))
            .collect(),
        // Odd strip triangles are (i + 1, i, i + 2) for facing, so all share one winding.
        Primitive::TriangleStrip => (0..n - 2)
            .map(|i| {
                let v = if i % 2 == 0 {
                    vec![i, i + 1, i + 2]
                } else {
                    vec![i + 1, i, i + 2]
                };
                (v, i + 2)
            })
            .collect(),
        Primitive::TriangleFan => (0..n - 2).map(|i| (vec![0, i + 1, i + 2], i + 2)).collect(),
        Primitive::Quads => (0..n / 4)
            .map(|i| ((4 * i..4 * i + 4).collect(), 4 * i + 3))
            .collect(),
        Primitive::QuadStrip => (0..(n - 2) / 2)
            .map(|i| (vec![2 * i, 2 * i + 1, 2 * i + 3, 2 * i + 2], 2 * i + 3))
            .collect(),
        Primitive::Polygon => vec![((0..n).collect(), 0)],
        _ => vec![],
    }
}

/// The segments of a line draw with each one's provoking vertex (GL: the second vertex of each
/// segment; the first vertex for the segment that closes a line loop).
fn gl_segments(primitive: Primitive, n: usize) -> Vec<([usize; 2], usize)> {
    match primitive {
        Primitive::Lines => (0..n / 2)
            .map(|i| ([2 * i, 2 * i + 1], 2 * i + 1))
            .collect(),
        Primitive::LineStrip => (0..n - 1).map(|i| ([i, i + 1], i + 1)).collect(),
        Primitive::LineLoop => (0..n).map(|i| ([i, (i + 1) % n], (i + 1) % n)).collect(),
        _ => vec![],
    }
}

fn polygonal_fixtures() -> Vec<(Primitive, Vec<P2>)> {
    let strip: Vec<P2> = (0..7)
        .map(|i| {
            [
                8.0 + 17.0 * f64::from(i),
                if i % 2 == 0 { 8.0 } else { 56.0 },
            ]
        })
        .collect();
    let quad_strip: Vec<P2> = (0..8)
        .map(|i| {
            [
                8.0 + 36.0 * f64::from(i / 2),
                if i % 2 == 0 { 8.0 } else { 56.0 },
            ]
        })
        .collect();
    let hexagon: Vec<P2> = (0..6)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 6.0 + 0.3;
            [64.0 + 40.0 * a.cos(), 32.0 + 26.0 * a.sin()]
        })
        .collect();
    vec![
        (
            Primitive::Triangles,
            vec![
                [8.0, 8.0],
                [56.0, 8.0],
                [30.0, 56.0],
                [70.0, 8.0],
                [120.0, 16.0],
                [90.0, 56.0],
            ],
        ),
        (Primitive::TriangleStrip, strip),
        (
            Primitive::TriangleFan,
            vec![
                [64.0, 6.0],
                [120.0, 12.0],
                [104.0, 46.0],
                [64.0, 58.0],
                [24.0, 46.0],
                [8.0, 12.0],
            ],
        ),
        (
            Primitive::Quads,
            vec![
                [8.0, 8.0],
                [56.0, 8.0],
                [56.0, 56.0],
                [8.0, 56.0],
                [70.0, 12.0],
                [120.0, 8.0],
                [116.0, 52.0],
                [74.0, 56.0],
            ],
        ),
        (Primitive::QuadStrip, quad_strip),
        (Primitive::Polygon, hexagon),
    ]
}

/// GL_FLAT on every polygonal primitive: every pixel inside exactly one GL polygon has the
/// colour of that polygon's provoking vertex, exactly. Every vertex has a distinct colour. Also
/// in GL_LINE mode for the primitives whose polygons do not share edges. With
/// VK_EXT_provoking_vertex (default) and with the expansion fallback.
#[test]
fn flat_shading_uses_gls_provoking_vertex_for_polygons() {
    // (force the expansion fallback, fill through the geometry shader)
    for (force, through_shader) in [(false, false), (true, false), (false, true)] {
        let overrides = PathOverrides {
            force_flat_expansion: force,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            for (primitive, points) in polygonal_fixtures() {
                let n = points.len();
                let vs = colored(&points, &PALETTE[..n]);
                let polys: Vec<(Vec<P2>, usize)> = gl_polygons(primitive, n)
                    .into_iter()
                    .map(|(ix, p)| (ix.iter().map(|&i| points[i]).collect(), p))
                    .collect();
                let flat = RasterState {
                    shade_model: ShadeModel::Flat,
                    ..RasterState::default()
                };
                // Through the shader: the fixture's polygons are made front faces, filled,
                // and back faces get another mode, which only the shader path can do.
                let ccw: Vec<bool> = polys
                    .iter()
                    .map(|(p, _)| twice_signed_area(p) > 0.0)
                    .collect();
                assert!(
                    ccw.iter().all(|&c| c == ccw[0]),
                    "{primitive:?} fixture facing"
                );
                let fill = if through_shader {
                    RasterState {
                        front_face: if ccw[0] {
                            FrontFace::Ccw
                        } else {
                            FrontFace::Cw
                        },
                        polygon_mode: FacePolygonModes {
                            front: PolygonMode::Fill,
                            back: PolygonMode::Line,
                        },
                        ..flat
                    }
                } else {
                    flat
                };
                let what = format!("{primitive:?} expansion={force} shader={through_shader}");
                let image = draw(r, (128, 64), &[(primitive, &vs, fill)]);
                let mut judged = vec![0; polys.len()];
                for y in 0..64 {
                    for x in 0..128 {
                        let cov: Vec<_> = polys
                            .iter()
                            .map(|(p, _)| convex_coverage(p, x, y, 0.01))
                            .collect();
                        let inside: Vec<_> = (0..polys.len())
                            .filter(|&i| cov[i] == Coverage::Inside)
                            .collect();
                        let edge = cov.contains(&Coverage::Edge);
                        let got = gl_pixel(&image, x, y);
                        if inside.len() == 1 && !edge {
                            let i = inside[0];
                            judged[i] += 1;
                            assert_eq!(
                                got,
                                rgba8(PALETTE[polys[i].1]),
                                "{what}: ({x},{y}) in polygon {i}, provoking vertex {}",
                                polys[i].1
                            );
                        } else if inside.is_empty() && !edge {
                            assert_eq!(got, rgba8(BLACK), "{what}: ({x},{y}) outside");
                        }
                    }
                }
                assert!(judged.iter().all(|&j| j > 20), "{what}: judged {judged:?}");

                if matches!(
                    primitive,
                    Primitive::Triangles | Primitive::Quads | Primitive::Polygon
                ) {
                    let lines = RasterState {
                        polygon_mode: FacePolygonModes::both(PolygonMode::Line),
                        ..flat
                    };
                    let image = draw(r, (128, 64), &[(primitive, &vs, lines)]);
                    let all_edges: Vec<_> = polys.iter().flat_map(|(p, _)| edges_of(p)).collect();
                    check_outline(
                        &image,
                        &all_edges,
                        &polys.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>(),
                        None,
                        &format!("{what} line"),
                    );
                    for y in 0..64 {
                        for x in 0..128 {
                            let got = gl_pixel(&image, x, y);
                            if got == rgba8(BLACK) {
                                continue;
                            }
                            let near: Vec<_> = (0..polys.len())
                                .filter(|&i| {
                                    nearest_segment_distance(&edges_of(&polys[i].0), x, y) <= 2.0
                                })
                                .collect();
                            if near.len() == 1 {
                                assert_eq!(
                                    got,
                                    rgba8(PALETTE[polys[near[0]].1]),
                                    "{what} line: ({x},{y})"
                                );
                            }
                        }
                    }
                }
            }
        });
    }
}

/// GL_FLAT on lines, line strips and line loops: each segment has its provoking vertex's
/// colour (the closing segment of a loop: the first vertex's).
#[test]
fn flat_shading_uses_gls_provoking_vertex_for_lines() {
    let fixtures: Vec<(Primitive, Vec<P2>)> = vec![
        (
            Primitive::Lines,
            vec![[8.5, 8.5], [56.5, 40.5], [70.5, 50.5], [120.5, 10.5]],
        ),
        (
            Primitive::LineStrip,
            vec![[8.5, 8.5], [40.5, 56.5], [72.5, 8.5], [104.5, 56.5]],
        ),
        (
            Primitive::LineLoop,
            vec![[10.5, 10.5], [118.5, 10.5], [118.5, 54.5], [10.5, 54.5]],
        ),
    ];
    for force in [false, true] {
        let overrides = PathOverrides {
            force_flat_expansion: force,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            for (primitive, points) in &fixtures {
                let n = points.len();
                let vs = colored(points, &PALETTE[..n]);
                let flat = RasterState {
                    shade_model: ShadeModel::Flat,
                    ..RasterState::default()
                };
                let image = draw(r, (128, 64), &[(*primitive, &vs, flat)]);
                let segments = gl_segments(*primitive, n);
                let what = format!("{primitive:?} expansion={force}");
                let mut matched = vec![0; segments.len()];
                for y in 0..64 {
                    for x in 0..128 {
                        let got = gl_pixel(&image, x, y);
                        if got == rgba8(BLACK) {
                            continue;
                        }
                        let dist: Vec<f64> = segments
                            .iter()
                            .map(|&([a, b], _)| segment_distance(points[a], points[b], x, y))
                            .collect();
                        let nearest = dist.iter().copied().fold(f64::INFINITY, f64::min);
                        assert!(nearest <= 1.0, "{what}: stray pixel at ({x},{y})");
                        let near_vertex =
                            points.iter().any(|p| segment_distance(*p, *p, x, y) <= 2.0);
                        let near: Vec<_> =
                            (0..segments.len()).filter(|&i| dist[i] <= 1.5).collect();
                        if near.len() == 1 && !near_vertex {
                            let (_, provoking) = segments[near[0]];
                            assert_eq!(
                                got,
                                rgba8(PALETTE[provoking]),
                                "{what}: ({x},{y}) on segment {}",
                                near[0]
                            );
                            matched[near[0]] += 1;
                        }
                    }
                }
                for (i, &([a, b], _)) in segments.iter().enumerate() {
                    let length = ((points[b][0] - points[a][0]).powi(2)
                        + (points[b][1] - points[a][1]).powi(2))
                    .sqrt();
                    assert!(
                        f64::from(matched[i]) > length * 0.5,
                        "{what}: segment {i} has {} pixels of its colour, length {length}",
                        matched[i]
                    );
                }
            }
        });
    }
}

// ---------------------------------------------------------------------------------------------
// Converted topologies against native equivalents

fn assert_same(a: &image::RgbaImage, b: &image::RgbaImage, what: &str) {
    let differing = a
        .enumerate_pixels()
        .filter(|(x, y, p)| b.get_pixel(*x, *y) != *p)
        .count();
    assert_eq!(differing, 0, "{what}: {differing} pixels differ");
    assert!(
        a.pixels().any(|p| p.0 != rgba8(BLACK)),
        "{what}: nothing drawn"
    );
}

/// GL_QUADS against the same quads as two GL_TRIANGLES each, split along the other diagonal
/// (v1–v3; smooth quads are split along v0–v2, see `quad_split`), pixel for pixel: in one
/// colour the two triangulations of a convex quad cover the same pixels.
#[test]
fn quads_equal_their_triangles() {
    gpu(|r| {
        let quads: Vec<[P2; 4]> = vec![
            [[4.3, 5.1], [40.7, 3.2], [44.1, 30.6], [6.9, 36.4]],
            [[50.2, 6.6], [92.8, 12.1], [86.4, 50.3], [58.9, 44.2]],
            [[20.5, 40.5], [52.5, 38.0], [60.0, 60.0], [18.0, 58.0]],
        ];
        let mut quad_vs = Vec::new();
        let mut tri_vs = Vec::new();
        for (i, q) in quads.iter().enumerate() {
            let c = PALETTE[i];
            quad_vs.extend(verts(q, c));
            for k in [0, 1, 3, 1, 2, 3] {
                tri_vs.extend(verts(&[q[k]], c));
            }
        }
        let s = RasterState::default();
        let a = draw(r, (96, 64), &[(Primitive::Quads, &quad_vs, s)]);
        let b = draw(r, (96, 64), &[(Primitive::Triangles, &tri_vs, s)]);
        assert_same(&a, &b, "quads vs triangles");
    });
}

/// Twice the signed area of the triangle a, b, c (positive when counter-clockwise).
fn cross(a: P2, b: P2, c: P2) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

/// Whether a polygon is strictly convex (every turn the same way), so that any triangulation
/// covers the same pixels.
fn strictly_convex(poly: &[P2]) -> bool {
    let n = poly.len();
    let turns: Vec<f64> = (0..n)
        .map(|i| cross(poly[i], poly[(i + 1) % n], poly[(i + 2) % n]))
        .collect();
    turns.iter().all(|&t| t > 0.0) || turns.iter().all(|&t| t < 0.0)
}

/// GL_QUAD_STRIP and GL_POLYGON against references built here from the GL spec's definitions
/// and triangulated differently from the library, pixel for pixel:
///
/// - quad strip: quad i is vertices (2i, 2i+1, 2i+3, 2i+2); the reference draws each quad as
///   two GL_TRIANGLES split along the diagonal 2i+1–2i+2, where the library splits along
///   2i–2i+3 as GL does (`quad_split`). In one colour (smooth) the two triangulations of a convex quad cover the same
///   pixels; with GL_FLAT every quad has the colour of its provoking vertex 2i+3 (GL's table
///   of provoking vertices), which the reference gives all three vertices of both triangles.
/// - polygon: a convex heptagon against GL_TRIANGLES fanned from vertex 2 (the library's
///   polygon is a fan from vertex 0), in one colour, and flat-shaded with the polygon's
///   provoking vertex 0.
///
/// The references are also checked against the analytic coverage of the GL polygons.
#[test]
fn quad_strips_and_polygons_equal_differently_split_triangles() {
    gpu(|r| {
        let strip: Vec<P2> = (0..10)
            .map(|i| {
                let x = 4.3 + 10.9 * f64::from(i / 2);
                [
                    x + f64::from(i % 2) * 2.7,
                    if i % 2 == 0 {
                        6.2 + f64::from(i)
                    } else {
                        57.8 - f64::from(i)
                    },
                ]
            })
            .collect();
        let quads: Vec<[usize; 4]> = (0..strip.len() / 2 - 1)
            .map(|i| [2 * i, 2 * i + 1, 2 * i + 3, 2 * i + 2])
            .collect();
        for q in &quads {
            let poly: Vec<P2> = q.iter().map(|&k| strip[k]).collect();
            assert!(strictly_convex(&poly), "fixture quad {q:?} is convex");
        }
        let colors: Vec<_> = (0..strip.len())
            .map(|i| PALETTE[i % PALETTE.len()])
            .collect();
        let flat = RasterState {
            shade_model: ShadeModel::Flat,
            ..RasterState::default()
        };
        let smooth = RasterState::default();
        // (shading, colour of each quad in the reference, colour of each strip vertex)
        let provoking: Vec<_> = (0..quads.len()).map(|i| colors[2 * i + 3]).collect();
        for (state, quad_colours, vertex_colours) in [
            (
                smooth,
                vec![PALETTE[7]; quads.len()],
                vec![PALETTE[7]; strip.len()],
            ),
            (flat, provoking, colors.clone()),
        ] {
            let vs = colored(&strip, &vertex_colours);
            let mut reference = Vec::new();
            for (i, q) in quads.iter().enumerate() {
                let [a, b, c, d] = *q; // 2i, 2i+1, 2i+3, 2i+2
                for k in [a, b, d, b, c, d] {
                    reference.push(v(
                        strip[k][0] as f32,
                        strip[k][1] as f32,
                        0.0,
                        quad_colours[i],
                    ));
                }
            }
            let what = format!("quad strip {:?}", state.shade_model);
            let got = draw(r, (64, 64), &[(Primitive::QuadStrip, &vs, state)]);
            let want = draw(r, (64, 64), &[(Primitive::Triangles, &reference, smooth)]);
            let polys: Vec<_> = quads
                .iter()
                .enumerate()
                .map(|(i, q)| {
                    (
                        q.iter().map(|&k| strip[k]).collect::<Vec<P2>>(),
                        rgba8(quad_colours[i]),
                    )
                })
                .collect();
            check_fill(&want, &polys, &format!("{what} reference"));
            assert_same(
                &got,
                &want,
                &format!("{what} vs quads split along 2i+1-2i+2"),
            );
        }

        let polygon: Vec<P2> = (0..7)
            .map(|i| {
                let a = f64::from(i) * std::f64::consts::TAU / 7.0 + 0.1;
                [32.3 + 27.0 * a.cos(), 31.7 + 25.0 * a.sin()]
            })
            .collect();
        assert!(strictly_convex(&polygon));
        let n = polygon.len();
        let colors: Vec<_> = (0..n).map(|i| PALETTE[i]).collect();
        // Fan from vertex 2: (2, k, k+1) for the other vertices in order.
        let fan: Vec<usize> = (1..n - 1)
            .flat_map(|j| [2, (2 + j) % n, (3 + j) % n])
            .collect();
        for (state, polygon_colour, vertex_colour) in [
            (smooth, PALETTE[7], vec![PALETTE[7]; n]),
            (flat, colors[0], colors.clone()),
        ] {
            let vs = colored(&polygon, &vertex_colour);
            let reference: Vec<_> = fan
                .iter()
                .map(|&k| {
                    v(
                        polygon[k][0] as f32,
                        polygon[k][1] as f32,
                        0.0,
                        polygon_colour,
                    )
                })
                .collect();
            let what = format!("polygon {:?}", state.shade_model);
            let got = draw(r, (64, 64), &[(Primitive::Polygon, &vs, state)]);
            let want = draw(r, (64, 64), &[(Primitive::Triangles, &reference, smooth)]);
            check_fill(
                &want,
                &[(polygon.clone(), rgba8(polygon_colour))],
                &format!("{what} reference"),
            );
            assert_same(&got, &want, &format!("{what} vs a fan from vertex 2"));
        }
    });
}

/// GL_LINE_LOOP against GL_LINE_STRIP plus the closing segment as GL_LINES, pixel for pixel.
#[test]
fn line_loop_equals_strip_plus_closing_segment() {
    gpu(|r| {
        let points: Vec<P2> = vec![
            [5.3, 6.1],
            [58.2, 9.7],
            [49.6, 55.4],
            [20.1, 40.8],
            [8.8, 57.3],
        ];
        let colors: Vec<_> = (0..points.len()).map(|i| PALETTE[i]).collect();
        let vs = colored(&points, &colors);
        let n = vs.len();
        let closing = [vs[n - 1], vs[0]];
        let s = RasterState::default();
        let a = draw(r, (64, 64), &[(Primitive::LineLoop, &vs, s)]);
        let b = draw(
            r,
            (64, 64),
            &[
                (Primitive::LineStrip, &vs, s),
                (Primitive::Lines, &closing, s),
            ],
        );
        assert_same(&a, &b, "line loop vs strip + closing line");
    });
}
