//! Coverage rules against rules written out here (issue 13 B.6): filled primitives under a
//! perspective projection cover every pixel of their union exactly once (the top-left rule on
//! edges through pixel centres), smooth colours are interpolated with 1/w-weighted
//! barycentrics, GL_POINTS follow GL 2.1 §3.4's aliased-point grid, GL_LINES the diamond-exit
//! rule of §3.5.1 and the wide-line spans of §3.5.2.
//!
//! Coordinates are GL window coordinates (y up, pixel (x, y) has its centre at
//! (x + ½, y + ½)); Ashlar's image row 0 is GL's top row ([`gl_pixel`]).

use crate::common;
use crate::polygon::gl_polygons;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{BlendFactor, BlendState, PolygonMode};
use ashlar::gpu::Vertex;
use ashlar::render::{
    Clear, DisplayLists, FacePolygonModes, GlContext, ListMode, PathOverrides, RasterState,
    Renderer, RendererOptions,
};
use common::oracle::{barycentric, convex_coverage, gl_point_covers, twice_signed_area, Coverage};
use common::*;
use glam::Mat4;

type P2 = [f64; 2];

/// Width and height of every window here: a power of two, so positions on a 1/16 grid stay
/// exact through [`pixel_ortho`] and the viewport transform.
const SIZE: u32 = 64;

fn clear_transparent() -> Clear {
    Clear {
        color: Some([0.0; 4]),
        ..Clear::default()
    }
}

/// Draws `vertices` as `primitive` under `projection` (identity modelview) into a fresh
/// SIZE × SIZE target cleared to transparent black.
fn draw_one(
    r: &mut Renderer,
    primitive: Primitive,
    vertices: &[Vertex],
    projection: Mat4,
    state: RasterState,
) -> image::RgbaImage {
    let target = r.create_target(SIZE, SIZE).expect("target");
    render(
        r,
        &target,
        clear_transparent(),
        projection,
        &[Object {
            primitive,
            vertices,
            state,
        }],
    )
}

/// Front faces filled, back faces as lines: different modes per face force the polygon-mode
/// geometry shader, which then fills every (front-facing) polygon itself.
fn fill_through_geometry_shader(state: RasterState) -> RasterState {
    RasterState {
        polygon_mode: FacePolygonModes {
            front: PolygonMode::Fill,
            back: PolygonMode::Line,
        },
        ..state
    }
}

/// The two ways a filled polygon is drawn: natively, and by the polygon-mode geometry shader
/// (skipped, with a message, on devices without `geometryShader`).
fn fill_paths(r: &Renderer, state: RasterState) -> Vec<(&'static str, RasterState)> {
    let mut paths = vec![("native", state)];
    if r.device().features().geometry_shader {
        paths.push(("geometry shader", fill_through_geometry_shader(state)));
    } else {
        eprintln!("skipped: the polygon-mode geometry shader path needs geometryShader");
    }
    paths
}

// ---------------------------------------------------------------------------------------------
// Perspective: object positions from desired window positions

/// glFrustum(left, right, bottom, top, near, far) of the perspective tests, off-centre on
/// purpose.
const FRUSTUM: [f64; 6] = [-0.007, 0.009, -0.006, 0.008, 0.01, 100.0];

/// The library's glFrustum of [`FRUSTUM`], as drawn.
fn frustum_projection() -> Mat4 {
    let [l, r, b, t, n, f] = FRUSTUM.map(|c| c as f32);
    ashlar::math::frustum(l, r, b, t, n, f)
}

/// GL's transformation of an eye-space point by glFrustum([`FRUSTUM`]) and the SIZE × SIZE
/// viewport: x_c = 2n/(r−l)·x_e + (r+l)/(r−l)·z_e (y likewise), w_c = −z_e, then
/// x_w = (x_c/w_c + 1)/2 · SIZE.
fn window_of(eye: [f64; 3]) -> P2 {
    let [l, r, b, t, n, _] = FRUSTUM;
    let x_c = 2.0 * n / (r - l) * eye[0] + (r + l) / (r - l) * eye[2];
    let y_c = 2.0 * n / (t - b) * eye[1] + (t + b) / (t - b) * eye[2];
    let w_c = -eye[2];
    [x_c, y_c].map(|c| (c / w_c + 1.0) / 2.0 * f64::from(SIZE))
}

/// The eye-space (= object, the modelview is the identity) point at depth `eye_z` that
/// [`window_of`] puts at `window`: its formulas solved for x_e and y_e. For a point behind the
/// eye (eye_z > 0, w_c < 0) the window position is where the projective line through it
/// lands; its visible neighbours lie on the far side of the window point.
fn eye_at(window: P2, eye_z: f64) -> [f64; 3] {
    let [l, r, b, t, n, _] = FRUSTUM;
    let w_c = -eye_z;
    let [x_c, y_c] = window.map(|c| (2.0 * c / f64::from(SIZE) - 1.0) * w_c);
    let x = (x_c - (r + l) / (r - l) * eye_z) * (r - l) / (2.0 * n);
    let y = (y_c - (t + b) / (t - b) * eye_z) * (t - b) / (2.0 * n);
    let eye = [x, y, eye_z];
    let back = window_of(eye);
    assert!(
        (back[0] - window[0]).abs() < 1e-9 && (back[1] - window[1]).abs() < 1e-9,
        "eye_at inverts window_of"
    );
    eye
}

/// A vertex of colour `color` drawn at `window` from eye depth `eye_z`.
fn vertex_at(window: P2, eye_z: f64, color: [f32; 4]) -> Vertex {
    let [x, y, z] = eye_at(window, eye_z);
    v(x as f32, y as f32, z as f32, color)
}

// ---------------------------------------------------------------------------------------------
// Exactly once: the top-left rule

/// How a pixel centre exactly on a polygon's edge is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TieRule {
    /// The rule Vulkan implementations use (Direct3D's), which Ashlar is held to: the centre
    /// belongs to the polygon when the edge is a top edge (horizontal, interior below) or a
    /// left edge (interior to its right). GL only demands that exactly one of two polygons
    /// sharing the edge owns it (GL 2.1 §3.6.1). "Top" is the top of the picture, GL's larger
    /// y: Ashlar's image row 0 is GL's top row, and a rule stated in Vulkan's framebuffer
    /// (y down, row 0 at the top) names the same edges.
    TopLeft,
    /// The mirror rule (bottom and right edges): as watertight, but a different picture at the
    /// outer boundary. Only to show the outer ties are decided, not lucky.
    BottomRight,
}

/// The edge functions of pixel (x, y)'s centre for the convex polygon `poly` (window
/// coordinates, either winding), positive inside, each with whether its edge is a top or left
/// edge. Exact for vertices on a ½ grid: every product is exact in f64. Empty for a
/// degenerate polygon.
fn edge_functions(poly: &[P2], x: u32, y: u32) -> Vec<(f64, bool)> {
    let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    let area = twice_signed_area(poly);
    if area == 0.0 {
        return Vec::new();
    }
    let n = poly.len();
    (0..n)
        .map(|i| {
            // Walked counter-clockwise (y up), the interior lies left of every edge.
            let (a, b) = if area > 0.0 {
                (poly[i], poly[(i + 1) % n])
            } else {
                (poly[(i + 1) % n], poly[i])
            };
            let d = [b[0] - a[0], b[1] - a[1]];
            let e = d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0]);
            // Counter-clockwise, a left edge runs downwards and a top edge leftwards.
            (e, d[1] < 0.0 || (d[1] == 0.0 && d[0] < 0.0))
        })
        .collect()
}

/// Whether the centre of pixel (x, y) belongs to the convex polygon `poly` under `rule`.
fn covers(poly: &[P2], x: u32, y: u32, rule: TieRule) -> bool {
    let edges = edge_functions(poly, x, y);
    !edges.is_empty()
        && edges.iter().all(|&(e, top_or_left)| {
            e > 0.0
                || (e == 0.0
                    && match rule {
                        TieRule::TopLeft => top_or_left,
                        TieRule::BottomRight => !top_or_left,
                    })
        })
}

/// Whether the centre of pixel (x, y) lies exactly on the boundary of `poly`.
fn on_boundary(poly: &[P2], x: u32, y: u32) -> bool {
    let edges = edge_functions(poly, x, y);
    edges.iter().all(|&(e, _)| e >= 0.0) && edges.iter().any(|&(e, _)| e == 0.0)
}

/// Whether the centre of pixel (x, y) lies on a diagonal of `poly` (a segment between two
/// vertices that are not neighbours), where a triangulation of the polygon puts a shared edge.
fn on_diagonal(poly: &[P2], x: u32, y: u32) -> bool {
    let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    let n = poly.len();
    (0..n).any(|i| {
        (i + 2..n).filter(|&j| (j + 1) % n != i).any(|j| {
            let (a, b) = (poly[i], poly[j]);
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            let dot = (p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1]);
            let len2 = (b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2);
            cross == 0.0 && dot > 0.0 && dot < len2
        })
    })
}

/// One polygonal primitive of the exactly-once test: GL vertices as window positions (on the
/// ½ grid, so edges between them pass exactly through pixel centres), counter-clockwise GL
/// polygons that tile a region without overlapping.
fn tiling_fixtures() -> Vec<(Primitive, Vec<P2>)> {
    // Zig-zag: rungs (±8, 48) pass through a pixel centre every (1, 6).
    let strip: Vec<P2> = (0..8)
        .map(|i| {
            let k = f64::from(i / 2);
            if i % 2 == 0 {
                [4.5 + 16.0 * k, 56.5]
            } else {
                [12.5 + 16.0 * k, 8.5]
            }
        })
        .collect();
    // Around (32.5, 30.5), closed by repeating the first rim vertex; spokes along the axes and
    // the diagonals.
    let fan: Vec<P2> = vec![
        [32.5, 30.5],
        [56.5, 30.5],
        [50.5, 48.5],
        [32.5, 57.5],
        [14.5, 48.5],
        [6.5, 30.5],
        [14.5, 12.5],
        [32.5, 4.5],
        [50.5, 12.5],
        [56.5, 30.5],
    ];
    let quads: Vec<P2> = vec![
        [6.5, 8.5],
        [30.5, 4.5],
        [34.5, 40.5],
        [8.5, 52.5],
        // Shares the edge (30.5, 4.5)–(34.5, 40.5) with the first quad.
        [30.5, 4.5],
        [58.5, 10.5],
        [54.5, 50.5],
        [34.5, 40.5],
    ];
    // Rungs (top, bottom) with a pixel centre every (1, 25), (1, 12), exactly vertical.
    let quad_strip: Vec<P2> = vec![
        [6.5, 56.5],
        [4.5, 6.5],
        [16.5, 56.5],
        [20.5, 8.5],
        [36.5, 58.5],
        [36.5, 6.5],
        [60.5, 50.5],
        [58.5, 12.5],
    ];
    // Convex octagon: its fan diagonals from vertex 0 include a horizontal one.
    let polygon: Vec<P2> = vec![
        [8.5, 20.5],
        [20.5, 6.5],
        [44.5, 6.5],
        [58.5, 20.5],
        [58.5, 44.5],
        [44.5, 58.5],
        [20.5, 58.5],
        [8.5, 44.5],
    ];
    let triangles: Vec<P2> = vec![
        [10.5, 10.5],
        [30.5, 10.5],
        [30.5, 50.5],
        [30.5, 10.5],
        [54.5, 30.5],
        [30.5, 50.5],
    ];
    vec![
        (Primitive::Triangles, triangles),
        (Primitive::TriangleStrip, strip),
        (Primitive::TriangleFan, fan),
        (Primitive::Quads, quads),
        (Primitive::QuadStrip, quad_strip),
        (Primitive::Polygon, polygon),
    ]
}

/// Eye depth of vertex `i`: between −1.5 and −12.75, different for neighbours, so each
/// primitive spans a wide range of w.
fn eye_depth(i: usize) -> f64 {
    -(1.5 + (i * 7 % 10) as f64 * 1.25)
}

/// 0.25 per channel: one layer is unorm8(0.25) = round(63.75) = 64, two layers under
/// glBlendFunc(GL_ONE, GL_ONE) 64/255 + 0.25 → round(127.75) = 128.
const QUARTER: [f32; 4] = [0.25; 4];

/// glBlendFunc(GL_ONE, GL_ONE): every layer adds [`QUARTER`].
fn additive() -> RasterState {
    RasterState {
        blend: Some(BlendState::func(BlendFactor::One, BlendFactor::One)),
        ..RasterState::default()
    }
}

/// Checks a picture of [`QUARTER`]s drawn additively against the GL polygons (window
/// coordinates) they tile: every pixel reads exactly as many layers as polygons owning its
/// centre by the top-left rule — one inside the union (shared edges and vertices included),
/// none outside it. Also checks that the fixture tests something: centres lie on inner edges
/// (shared by two polygons, or on a diagonal where a polygon is split into triangles) and on
/// outer ones, and the mirrored tie rule would be rejected. Centres exactly on one of the
/// `loose` lines (through two points each) may read either 0 or 1 layer.
fn check_exactly_once(
    image: &image::RgbaImage,
    polygons: &[Vec<P2>],
    loose: &[(P2, P2)],
    what: &str,
) {
    let one_layer = unorm8(QUARTER[0]);
    assert_eq!(one_layer, 64);
    let (mut covered, mut inner_ties, mut outer_ties) = (0, 0, 0);
    let mut bottom_right_differs = 0;
    let mut wrong = Vec::new();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let owners = |rule| polygons.iter().filter(|p| covers(p, x, y, rule)).count();
            let layers = owners(TieRule::TopLeft);
            assert!(layers <= 1, "{what}: fixture polygons overlap at ({x},{y})");
            let on_edges = polygons.iter().filter(|p| on_boundary(p, x, y)).count();
            let inside_diagonal = polygons.iter().any(|p| on_diagonal(p, x, y));
            inner_ties += usize::from(on_edges >= 2 || inside_diagonal);
            outer_ties += usize::from(on_edges == 1 && !inside_diagonal);
            covered += layers;
            let got = gl_pixel(image, x, y);
            let mirrored = owners(TieRule::BottomRight) as u8;
            bottom_right_differs += usize::from(got != [one_layer * mirrored; 4]);
            let on_loose_line = loose.iter().any(|&(a, b)| {
                let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                (b[0] - a[0]) * (p[1] - a[1]) == (b[1] - a[1]) * (p[0] - a[0])
            });
            let either = on_loose_line && (got == [0; 4] || got == [one_layer; 4]);
            if got != [one_layer * layers as u8; 4] && !either {
                wrong.push(((x, y), got, layers));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{what}: {} pixels differ from the top-left oracle (pixel, got, layers expected): {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(12)]
    );
    assert!(covered > 500, "{what}: {covered} pixels covered");
    assert!(
        inner_ties >= 5,
        "{what}: {inner_ties} centres on inner edges"
    );
    assert!(
        outer_ties >= 10,
        "{what}: {outer_ties} centres on outer edges"
    );
    assert!(
        bottom_right_differs > 0,
        "{what}: the bottom-right rule would pass too"
    );
}

/// Each polygonal primitive under a perspective projection, drawn with additive blending of a
/// quarter over transparent black, covers each pixel of its union exactly once
/// ([`check_exactly_once`]), natively and through the polygon-mode geometry shader.
#[test]
fn filled_primitives_cover_each_pixel_exactly_once() {
    gpu(|r| {
        for (path, state) in fill_paths(r, additive()) {
            for (primitive, window) in tiling_fixtures() {
                let what = format!("{primitive:?} ({path})");
                let polygons: Vec<Vec<P2>> = gl_polygons(primitive, window.len())
                    .into_iter()
                    .map(|(indices, _)| indices.iter().map(|&i| window[i]).collect())
                    .collect();
                for poly in &polygons {
                    // The geometry shader fills front faces only (back faces are lines).
                    assert!(twice_signed_area(poly) > 0.0, "{what}: {poly:?} is CCW");
                }
                let vertices: Vec<Vertex> = window
                    .iter()
                    .enumerate()
                    .map(|(i, &p)| vertex_at(p, eye_depth(i), QUARTER))
                    .collect();
                let image = draw_one(r, primitive, &vertices, frustum_projection(), state);
                check_exactly_once(&image, &polygons, &[], &what);
            }
        }
    });
}

/// A fan whose centre lies far behind the eye: every spoke crosses the near plane, so every
/// fan triangle is clipped, and the clipped spokes are shared edges whose new vertices lie
/// ~10⁵ px away, where f32 rounding is coarser than the sub-pixel grid. The visible union
/// still covers each pixel exactly once, natively (Vulkan's clipper) and through the
/// polygon-mode geometry shader (its own near-plane clip): both triangles of a spoke must cut
/// it at the same point. The two outer spokes end at such a vertex too, so their direction is
/// only known to ~10⁻⁷: centres exactly on them may go either way.
#[test]
fn clipped_fan_covers_each_pixel_exactly_once() {
    // In window coordinates: the centre projects (through w < 0) to `hub`, the rim vertices
    // lie at hub + d, and each spoke's visible part is the ray from the rim away from the hub.
    let hub: P2 = [32.5, 12.5];
    // Clockwise around the hub, which makes the clipped polygons counter-clockwise (front).
    let spokes: [[f64; 2]; 11] = [
        [-24.0, 6.0],
        [-16.0, 8.0],
        [-8.0, 8.0],
        [-5.0, 10.0],
        [-3.0, 9.0],
        [0.0, 10.0],
        [4.0, 8.0],
        [6.0, 9.0],
        [9.0, 9.0],
        [16.0, 8.0],
        [27.0, 9.0],
    ];
    let rim: Vec<P2> = spokes
        .iter()
        .map(|d| [hub[0] + d[0], hub[1] + d[1]])
        .collect();
    // Where the spokes leave the window: far enough along the same rays.
    let far: Vec<P2> = rim
        .iter()
        .zip(&spokes)
        .map(|(p, d)| [p[0] + 100.0 * d[0], p[1] + 100.0 * d[1]])
        .collect();
    // GL's polygon i after the near-plane clip: (far_i, rim_i, rim_i+1, far_i+1).
    let polygons: Vec<Vec<P2>> = (0..spokes.len() - 1)
        .map(|i| vec![far[i], rim[i], rim[i + 1], far[i + 1]])
        .collect();
    for poly in &polygons {
        assert!(twice_signed_area(poly) > 0.0, "{poly:?} is CCW");
    }
    gpu(|r| {
        for (path, state) in fill_paths(r, additive()) {
            let mut vertices = vec![vertex_at(hub, 1000.0, QUARTER)];
            vertices.extend(rim.iter().map(|&p| vertex_at(p, -80.0, QUARTER)));
            let image = draw_one(
                r,
                Primitive::TriangleFan,
                &vertices,
                frustum_projection(),
                state,
            );
            let outer_spokes = [(rim[0], far[0]), (rim[rim.len() - 1], far[far.len() - 1])];
            check_exactly_once(
                &image,
                &polygons,
                &outer_spokes,
                &format!("clipped fan ({path})"),
            );
        }
    });
}

// ---------------------------------------------------------------------------------------------
// Perspective-correct smooth shading

/// GL_SMOOTH on a triangle slanted in depth (w from 1.25 to 16): each pixel's colour is
/// Σ b_i c_i / w_i / Σ b_i / w_i with the screen-space barycentrics b_i of its centre,
/// natively and through the polygon-mode geometry shader. The affine Σ b_i c_i, what a
/// rasterizer without the perspective divide would show, is many steps off.
#[test]
fn smooth_colours_are_interpolated_perspective_correctly() {
    let window: [P2; 3] = [[4.5, 5.5], [60.5, 18.5], [22.5, 60.5]];
    let eye_z = [-1.25, -16.0, -4.0];
    let colors = [RED, GREEN, BLUE];
    gpu(|r| {
        for (path, state) in fill_paths(r, RasterState::default()) {
            let vertices: Vec<Vertex> = (0..3)
                .map(|i| vertex_at(window[i], eye_z[i], colors[i]))
                .collect();
            let image = draw_one(
                r,
                Primitive::Triangles,
                &vertices,
                frustum_projection(),
                state,
            );
            let (mut judged, mut worst, mut worst_affine) = (0, 0.0f64, 0.0f64);
            for y in 0..SIZE {
                for x in 0..SIZE {
                    if convex_coverage(&window, x, y, 0.01) != Coverage::Inside {
                        continue;
                    }
                    judged += 1;
                    let b = barycentric(window, x, y);
                    let weights: [f64; 3] = std::array::from_fn(|i| b[i] / -eye_z[i]);
                    let total: f64 = weights.iter().sum();
                    let got = gl_pixel(&image, x, y);
                    for c in 0..3 {
                        let perspective = (0..3)
                            .map(|i| weights[i] * f64::from(colors[i][c]))
                            .sum::<f64>()
                            / total;
                        let affine = (0..3).map(|i| b[i] * f64::from(colors[i][c])).sum::<f64>();
                        let got = f64::from(got[c]);
                        worst = worst.max((got - perspective * 255.0).abs());
                        worst_affine = worst_affine.max((got - affine * 255.0).abs());
                    }
                }
            }
            assert!(judged > 1000, "{path}: {judged} pixels judged");
            // ±1 step: 0.5 from rounding to 8 bits, up to 0.5 more from evaluating at vertices
            // snapped to the sub-pixel grid and interpolating in f32.
            assert!(
                worst <= 1.0,
                "{path}: {worst:.3} steps from the perspective oracle"
            );
            assert!(
                worst_affine >= 20.0,
                "{path}: affine interpolation would pass ({worst_affine:.1} steps)"
            );
        }
    });
}

// ---------------------------------------------------------------------------------------------
// Aliased points (GL 2.1 §3.4)

/// What a rasterizer that centres the square on the vertex without snapping shows, with
/// centres on its boundary left out: Vulkan's point rule.
fn unsnapped_point_covers(p: P2, size: f64, x: u32, y: u32) -> bool {
    let pixel = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    (0..2).all(|k| (pixel[k] - p[k]).abs() < size / 2.0)
}

/// Fractions of a pixel the point positions take, per axis: on a pixel edge, off-centre,
/// on the centre, off-centre.
const POINT_FRACTIONS: [f64; 4] = [0.0, 0.3, 0.5, 0.7];

/// A 4 × 4 grid of window positions 15 px apart, point (i, j) offset by fractions
/// (POINT_FRACTIONS[i], POINT_FRACTIONS[j]): every combination once.
fn point_grid() -> Vec<P2> {
    (0..4)
        .flat_map(|j| {
            (0..4).map(move |i| {
                [
                    8.0 + 15.0 * i as f64 + POINT_FRACTIONS[i],
                    8.0 + 15.0 * j as f64 + POINT_FRACTIONS[j],
                ]
            })
        })
        .collect()
}

/// The grid as GL_TRIANGLES, two per 2 × 2 cell of it (every position a vertex), for
/// glPolygonMode(GL_POINT).
fn point_grid_triangles(grid: &[P2]) -> Vec<P2> {
    let at = |i: usize, j: usize| grid[4 * j + i];
    [(0, 0), (2, 0), (0, 2), (2, 2)]
        .into_iter()
        .flat_map(|(i, j)| {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            [a, b, c, a, c, d]
        })
        .collect()
}

/// Point sizes: odd and even, and two that GL rounds (to 2 and 4).
const POINT_SIZES: [f32; 8] = [1.0, 2.0, 3.0, 4.0, 7.0, 8.0, 2.4, 3.6];

/// Compares a picture of points at `positions` with GL's aliased-point oracle, exactly.
fn check_gl_points(image: &image::RgbaImage, positions: &[P2], size: f32, what: &str) {
    let mut lit = 0;
    let mut wrong = Vec::new();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let expected = positions
                .iter()
                .any(|&p| gl_point_covers(p, f64::from(size), x, y));
            let got = gl_pixel(image, x, y) != [0; 4];
            lit += usize::from(got);
            if got != expected {
                wrong.push((x, y, got));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{what}: {} pixels differ from GL's aliased points (x, y, lit): {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(12)]
    );
    assert!(lit > 0, "{what}: nothing drawn");
}

/// GL_POINTS and glPolygonMode(GL_POINT) triangles, at positions on pixel edges, centres and
/// in between, for odd, even and rounded sizes: exactly GL's fragments. Point mode is drawn as
/// planned (by the polygon-mode geometry shader where the device has one) and with the shader
/// forced.
#[test]
fn aliased_points_snap_to_gls_pixel_grid() {
    let grid = point_grid();
    // The fixture distinguishes the rules: at every size an unsnapped square differs from
    // GL's somewhere.
    assert!(POINT_SIZES.iter().all(|&size| {
        (0..SIZE).any(|y| {
            (0..SIZE).any(|x| {
                grid.iter()
                    .any(|&p| gl_point_covers(p, f64::from(size), x, y))
                    != grid
                        .iter()
                        .any(|&p| unsnapped_point_covers(p, f64::from(size), x, y))
            })
        })
    }));
    let white = |points: &[P2]| -> Vec<Vertex> {
        points
            .iter()
            .map(|p| v(p[0] as f32, p[1] as f32, 0.0, WHITE))
            .collect()
    };
    let (points, triangles) = (white(&grid), white(&point_grid_triangles(&grid)));
    for force_polygon_mode_shader in [false, true] {
        let overrides = PathOverrides {
            force_polygon_mode_shader,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            let features = *r.device().features();
            for size in POINT_SIZES {
                let state = RasterState {
                    point_size: size,
                    ..RasterState::default()
                };
                if force_polygon_mode_shader {
                    // GL_POINTS do not depend on it.
                } else if features.large_points || size.round() <= 1.0 {
                    let image = draw_one(
                        r,
                        Primitive::Points,
                        &points,
                        pixel_ortho(SIZE, SIZE),
                        state,
                    );
                    check_gl_points(&image, &grid, size, &format!("GL_POINTS size {size}"));
                } else {
                    eprintln!("skipped: GL_POINTS of size {size} need largePoints");
                }
                if !features.geometry_shader {
                    // Native point-mode polygons (size 1 only) keep Vulkan's unsnapped points,
                    // which break ties differently from GL.
                    eprintln!("skipped: GL's point mode needs geometryShader");
                    continue;
                }
                let point_mode = RasterState {
                    polygon_mode: FacePolygonModes::both(PolygonMode::Point),
                    ..state
                };
                let image = draw_one(
                    r,
                    Primitive::Triangles,
                    &triangles,
                    pixel_ortho(SIZE, SIZE),
                    point_mode,
                );
                let what = format!(
                    "GL_POINT mode size {size}, shader forced: {force_polygon_mode_shader}"
                );
                check_gl_points(&image, &grid, size, &what);
            }
        });
    }
}

/// With a clip plane the polygon-mode shader is not available, so point-mode polygons of size
/// 1 stay native and keep Vulkan's unsnapped points: still drawn, and GL's fragments wherever
/// the position is not a tie (an integer coordinate for size 1).
#[test]
fn point_mode_with_a_clip_plane_stays_native() {
    let untied: Vec<P2> = point_grid()
        .into_iter()
        .filter(|p| p.iter().all(|c| c.fract() != 0.0))
        .collect();
    assert_eq!(untied.len(), 9);
    let vertices: Vec<Vertex> = untied
        .iter()
        .map(|p| v(p[0] as f32, p[1] as f32, 0.0, WHITE))
        .collect();
    gpu(|r| {
        let state = RasterState {
            polygon_mode: FacePolygonModes::both(PolygonMode::Point),
            // Keeps everything: 0·x + 0·y + 0·z + 1 ≥ 0.
            clip_planes: [Some([0.0, 0.0, 0.0, 1.0]), None, None, None, None, None],
            ..RasterState::default()
        };
        let image = draw_one(
            r,
            Primitive::Triangles,
            &vertices,
            pixel_ortho(SIZE, SIZE),
            state,
        );
        check_gl_points(&image, &untied, 1.0, "point mode with a clip plane");
    });
}

/// GL_POINTS compiled into a display list and replayed from a secondary command buffer (the
/// per-instance-matrix program) snap like immediate ones: GL's fragments exactly, for an odd
/// and an even size.
#[test]
fn aliased_points_snap_in_display_lists_replayed_from_secondaries() {
    gpu(|r| {
        if !r.device().features().large_points {
            eprintln!("skipped: points larger than 1 need largePoints");
            return;
        }
        let grid = point_grid();
        let target = r.create_target(SIZE, SIZE).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::Compile).expect("new list");
        gl.begin(Primitive::Points).expect("begin");
        for p in &grid {
            gl.vertex2(p[0] as f32, p[1] as f32);
        }
        gl.end_recorded().expect("end");
        gl.end_list(r, &mut lists).expect("compile");
        gl.projection.load(pixel_ortho(SIZE, SIZE));
        for size in [3.0, 4.0] {
            gl.state.point_size = size;
            lists.begin_frame(r).expect("begin frame");
            {
                let mut pass = r.begin_pass(&target, &clear_transparent()).expect("pass");
                gl.call_list_replayed(&mut pass, &mut lists, name)
                    .expect("replayed call");
                pass.end().expect("end pass");
            }
            let image = r.read_color(&target).expect("readback");
            check_gl_points(&image, &grid, size, &format!("replayed list size {size}"));
        }
        assert!(lists.secondaries_recorded() > 0, "drawn from secondaries");
        lists.delete_lists(name, 1);
        r.finish().expect("finish");
    });
}

// ---------------------------------------------------------------------------------------------
// Aliased lines (GL 2.1 §3.5)

/// A quantity a + b·ε + c·ε² for an infinitesimal ε > 0, ordered lexicographically: exact
/// decisions for GL's "perturb the endpoints by a tiny amount".
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
struct Infinitesimal(f64, f64, f64);

impl Infinitesimal {
    fn real(a: f64) -> Self {
        Self(a, 0.0, 0.0)
    }
    fn add(self, o: Self) -> Self {
        Self(self.0 + o.0, self.1 + o.1, self.2 + o.2)
    }
    fn scale(self, k: f64) -> Self {
        Self(self.0 * k, self.1 * k, self.2 * k)
    }
    fn abs(self) -> Self {
        if self < Self::real(0.0) {
            self.scale(-1.0)
        } else {
            self
        }
    }
}

/// The direction of the endpoint perturbation −(ε, ε²).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Perturbation {
    /// GL's, in window coordinates (y up).
    Gl,
    /// Vulkan's, stated in framebuffer coordinates (y down): −(ε, −ε²) in GL's window
    /// coordinates once Ashlar's y flip is undone.
    Vulkan,
}

/// The diamond-exit rule (GL 2.1 §3.5.1; Vulkan's Bresenham lines): the segment a→b (window
/// coordinates) produces pixel (x, y) when it intersects the open diamond
/// |x − x_c| + |y − y_c| < ½ around the pixel's centre and b is not inside it, both
/// endpoints perturbed by −(ε, ε²). Moving the endpoints by −(ε, ε²) is moving the diamond
/// by +(ε, ε²); the segment meets the open diamond unless the separating-axis test finds a
/// gap on one of the diamond's two edge normals or the segment's normal.
fn diamond_exit(a: P2, b: P2, x: i64, y: i64, perturbation: Perturbation) -> bool {
    let y_sign = match perturbation {
        Perturbation::Gl => 1.0,
        Perturbation::Vulkan => -1.0,
    };
    let centre = [
        Infinitesimal(x as f64 + 0.5, 1.0, 0.0),
        Infinitesimal(y as f64 + 0.5, 0.0, y_sign),
    ];
    let half = Infinitesimal::real(0.5);
    let end_inside = Infinitesimal::real(b[0])
        .add(centre[0].scale(-1.0))
        .abs()
        .add(Infinitesimal::real(b[1]).add(centre[1].scale(-1.0)).abs())
        < half;
    if end_inside {
        return false;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    let axes = [[1.0, 1.0], [1.0, -1.0], [-d[1], d[0]]];
    axes.iter().filter(|n| n[0] != 0.0 || n[1] != 0.0).all(|n| {
        let (pa, pb) = (n[0] * a[0] + n[1] * a[1], n[0] * b[0] + n[1] * b[1]);
        let (lo, hi) = (pa.min(pb), pa.max(pb));
        let c = centre[0].scale(n[0]).add(centre[1].scale(n[1]));
        let reach = Infinitesimal::real(0.5 * n[0].abs().max(n[1].abs()));
        Infinitesimal::real(hi) > c.add(reach.scale(-1.0)) && Infinitesimal::real(lo) < c.add(reach)
    })
}

/// Whether a segment is x-major: slope in [−1, 1] (GL 2.1 §3.5.1; Vulkan's definition too).
fn x_major(a: P2, b: P2) -> bool {
    (b[0] - a[0]).abs() >= (b[1] - a[1]).abs()
}

/// The pixels of the SIZE × SIZE window a line of `width` from a to b produces. GL (§3.5.2):
/// the width rounds to the nearest integer (at least 1); an x-major segment moves by
/// −(w−1)/2 in y and each of its fragments grows into a column of w fragments upwards (a
/// y-major one by −(w−1)/2 in x, rows to the right). Vulkan's Bresenham lines state the same
/// in framebuffer coordinates, whose y runs down: in GL's window coordinates its x-major
/// segments move by +(w−1)/2 and their columns grow downwards.
fn wide_line_pixels(a: P2, b: P2, width: f64, perturbation: Perturbation) -> Vec<(u32, u32)> {
    let w = width.round().max(1.0);
    let offset = (w - 1.0) / 2.0;
    let x_major = x_major(a, b);
    let (shift, step): (P2, [i64; 2]) = match (x_major, perturbation) {
        (true, Perturbation::Gl) => ([0.0, -offset], [0, 1]),
        (true, Perturbation::Vulkan) => ([0.0, offset], [0, -1]),
        (false, _) => ([-offset, 0.0], [1, 0]),
    };
    let (a, b) = (
        [a[0] + shift[0], a[1] + shift[1]],
        [b[0] + shift[0], b[1] + shift[1]],
    );
    let reach = w as i64 + 1;
    let mut pixels = Vec::new();
    for y in -reach..i64::from(SIZE) + reach {
        for x in -reach..i64::from(SIZE) + reach {
            if !diamond_exit(a, b, x, y, perturbation) {
                continue;
            }
            for k in 0..w as i64 {
                let (px, py) = (x + k * step[0], y + k * step[1]);
                if (0..i64::from(SIZE)).contains(&px) && (0..i64::from(SIZE)).contains(&py) {
                    pixels.push((px as u32, py as u32));
                }
            }
        }
    }
    pixels.sort_unstable();
    pixels.dedup();
    pixels
}

/// Whether a line endpoint is in general position: neither on a pixel centre nor on the
/// boundary of a pixel's diamond (L1 distance ½ from its centre). Vulkan lets Bresenham
/// implementations differ from the diamond-exit rule by one fragment, and lavapipe does at such
/// ends (see `line_ends_on_diamond_boundaries_differ_at_most_by_their_end_fragment`).
fn general_position(p: P2) -> bool {
    let (x, y) = (p[0].floor() as i64, p[1].floor() as i64);
    (x - 1..=x + 1).all(|cx| {
        (y - 1..=y + 1).all(|cy| {
            let l1 = (p[0] - cx as f64 - 0.5).abs() + (p[1] - cy as f64 - 0.5).abs();
            l1 != 0.0 && l1 != 0.5
        })
    })
}

/// How closely a line picture must match its oracle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ends {
    /// Every fragment.
    Exact,
    /// Every fragment except those at the first and the last position along the major axis,
    /// where a whole span of the line's width may be missing or extra: what Vulkan allows a
    /// Bresenham implementation ("must not differ … by more than one" fragment, a span for
    /// wide lines), and what lavapipe does at ends on diamond boundaries and, for wide lines,
    /// where the end's diamond test differs before and after the minor-axis offset.
    MayGainOrLoseASpan,
}

/// Compares the lit pixels of a picture of the line a–b of rounded width `w` with the
/// oracle's `expected`, per position along the major axis: the same span of pixels, at each
/// position w pixels (fewer only where the window cuts it), except at the ends under
/// [`Ends::MayGainOrLoseASpan`].
fn check_line(
    image: &image::RgbaImage,
    (a, b): (P2, P2),
    w: u32,
    expected: &[(u32, u32)],
    ends: Ends,
) {
    let x_major = x_major(a, b);
    let split = |p: &(u32, u32)| if x_major { (p.0, p.1) } else { (p.1, p.0) };
    let spans = |pixels: &[(u32, u32)]| {
        let mut spans = std::collections::BTreeMap::<u32, Vec<u32>>::new();
        for p in pixels {
            let (major, minor) = split(p);
            spans.entry(major).or_default().push(minor);
        }
        spans.values_mut().for_each(|s| s.sort_unstable());
        spans
    };
    let got = spans(&lit_pixels(image));
    let want = spans(expected);
    assert!(!want.is_empty(), "{a:?}–{b:?}: the oracle draws nothing");
    let majors: std::collections::BTreeSet<u32> = got.keys().chain(want.keys()).copied().collect();
    let (first, last) = (majors.first().copied(), majors.last().copied());
    let mut differing_ends = 0;
    for &m in &majors {
        let (g, e) = (got.get(&m), want.get(&m));
        if let Some(span) = g {
            let contiguous = span.windows(2).all(|p| p[1] == p[0] + 1);
            let clipped = span.first() == Some(&0) || span.last() == Some(&(SIZE - 1));
            assert!(
                contiguous && (span.len() == w as usize || clipped && span.len() < w as usize),
                "{a:?}–{b:?} width {w}: span {span:?} at {m}"
            );
        }
        if g == e {
            continue;
        }
        let at_end = Some(m) == first || Some(m) == last;
        assert!(
            ends == Ends::MayGainOrLoseASpan && at_end && (g.is_none() || e.is_none()),
            "{a:?}–{b:?} width {w}: at {} {m} got {g:?}, expected {e:?}",
            if x_major { "x" } else { "y" }
        );
        differing_ends += 1;
    }
    assert!(differing_ends <= 2);
}

/// The lit pixels of a picture, sorted as [`wide_line_pixels`].
fn lit_pixels(image: &image::RgbaImage) -> Vec<(u32, u32)> {
    let mut lit: Vec<(u32, u32)> = (0..SIZE)
        .flat_map(|x| (0..SIZE).map(move |y| (x, y)))
        .filter(|&(x, y)| gl_pixel(image, x, y) != [0; 4])
        .collect();
    lit.sort_unstable();
    lit
}

/// Segments in general position on a 1/16 grid (exact through [`pixel_ortho`]): x on odd
/// sixteenths, y on even ones, so |x − x_c| + |y − y_c| is an odd number of sixteenths and
/// never ½, also after a ½-pixel offset. Shallow, steep, at exactly ±45°, in all four
/// directions.
const SEGMENTS: [(P2, P2); 10] = [
    ([2.3125, 10.75], [60.0625, 22.375]),
    ([60.0625, 22.375], [2.3125, 10.75]),
    ([12.6875, 2.125], [20.1875, 61.625]),
    ([20.1875, 61.625], [12.6875, 2.125]),
    ([3.0625, 4.25], [40.4375, 41.625]),
    ([50.8125, 6.25], [8.4375, 48.625]),
    ([6.0625, 50.25], [57.5625, 47.0]),
    ([40.3125, 60.5], [44.0625, 3.0]),
    ([4.4375, 30.125], [58.5625, 31.375]),
    ([30.1875, 3.375], [31.3125, 59.875]),
];

/// Segments with ends on pixel centres (Bresenham's classic case) or on diamond boundaries.
const DEGENERATE_SEGMENTS: [(P2, P2); 6] = [
    ([30.5, 3.5], [36.5, 59.5]),
    ([4.5, 30.5], [58.5, 41.5]),
    ([2.3125, 10.8125], [60.0625, 22.4375]),
    ([20.1875, 61.5625], [12.6875, 2.1875]),
    ([3.25, 4.75], [40.625, 42.125]),
    ([50.75, 6.25], [8.375, 48.625]),
];

/// A picture of one segment drawn as GL_LINES of `width` under [`pixel_ortho`].
fn draw_segment(r: &mut Renderer, (a, b): (P2, P2), width: f32) -> image::RgbaImage {
    let vertices = [
        v(a[0] as f32, a[1] as f32, 0.0, WHITE),
        v(b[0] as f32, b[1] as f32, 0.0, WHITE),
    ];
    let state = RasterState {
        line_width: width,
        ..RasterState::default()
    };
    draw_one(
        r,
        Primitive::Lines,
        &vertices,
        pixel_ortho(SIZE, SIZE),
        state,
    )
}

/// Aliased GL_LINES of width 1 with ends in general position produce exactly the
/// diamond-exit rule's pixels, last pixel excluded, with Vulkan's Bresenham lines
/// (`VK_EXT_line_rasterization`). Devices without them draw Vulkan's rectangular lines (when
/// `strictLines`): there the test checks the rectangle rule instead, a pixel lit exactly when
/// its centre lies inside the 1-px-wide rectangle along the segment (±0.01 px at its edges,
/// where the polygon tie rule decides). The fallback also runs here, with `bresenhamLines`
/// disabled.
#[test]
fn aliased_lines_follow_the_diamond_exit_rule() {
    for disabled in [vec![], vec!["bresenhamLines".to_string()]] {
        let options = RendererOptions {
            disabled_features: disabled,
            ..RendererOptions::default()
        };
        with_renderer(options, |r| {
            let bresenham = r.device().features().bresenham_lines;
            if !bresenham && !r.device().info().limits.strict_lines {
                eprintln!("skipped: non-strict lines without bresenhamLines follow no rule");
                return;
            }
            for segment in SEGMENTS {
                let (a, b) = segment;
                assert!(general_position(a) && general_position(b), "{segment:?}");
                let image = draw_segment(r, segment, 1.0);
                if bresenham {
                    let gl = wide_line_pixels(a, b, 1.0, Perturbation::Gl);
                    // Not a tie between the two perturbations (see
                    // `lines_between_pixel_rows_keep_vulkans_tie_break`).
                    assert_eq!(gl, wide_line_pixels(a, b, 1.0, Perturbation::Vulkan));
                    check_line(&image, segment, 1, &gl, Ends::Exact);
                } else {
                    check_rectangular_line(&image, a, b, 1.0);
                }
            }
        });
    }
}

/// Ends on pixel centres or diamond boundaries: the diamond-exit rule's pixels except,
/// possibly, the first or the last one (Vulkan allows one fragment of difference; lavapipe
/// leaves out a start on a y-major line's pixel centre and draws an end on a diamond's
/// boundary, which the perturbation puts inside). Bresenham lines only.
#[test]
fn line_ends_on_diamond_boundaries_differ_at_most_by_their_end_fragment() {
    gpu(|r| {
        if !r.device().features().bresenham_lines {
            eprintln!("skipped: needs bresenhamLines");
            return;
        }
        for segment in DEGENERATE_SEGMENTS {
            let (a, b) = segment;
            assert!(!(general_position(a) && general_position(b)), "{segment:?}");
            let image = draw_segment(r, segment, 1.0);
            let gl = wide_line_pixels(a, b, 1.0, Perturbation::Gl);
            check_line(&image, segment, 1, &gl, Ends::MayGainOrLoseASpan);
        }
    });
}

/// Vulkan's rectangular line rule: pixel centres inside the rectangle of `width` around the
/// segment a–b are lit, those outside are not (0.01 px of slack at its edges).
fn check_rectangular_line(image: &image::RgbaImage, a: P2, b: P2, width: f64) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let n = [d[1] / len * width / 2.0, -d[0] / len * width / 2.0];
    let rectangle = [
        [a[0] + n[0], a[1] + n[1]],
        [b[0] + n[0], b[1] + n[1]],
        [b[0] - n[0], b[1] - n[1]],
        [a[0] - n[0], a[1] - n[1]],
    ];
    let mut inside = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let lit = gl_pixel(image, x, y) != [0; 4];
            match convex_coverage(&rectangle, x, y, 0.01) {
                Coverage::Inside => {
                    inside += 1;
                    assert!(lit, "{a:?}–{b:?}: ({x},{y}) inside the rectangle is dark");
                }
                Coverage::Outside => {
                    assert!(!lit, "{a:?}–{b:?}: ({x},{y}) outside the rectangle is lit")
                }
                Coverage::Edge => {}
            }
        }
    }
    assert!(inside > 0, "{a:?}–{b:?}: nothing judged");
}

/// Wide aliased lines (glLineWidth 2, 3, 4 and 2.6, which rounds to 3) with Bresenham lines:
/// at every position along the major axis exactly GL's span — a column (x-major) or row
/// (y-major) of the rounded width along the offset segment — except that a whole span may be
/// missing or extra at either end (lavapipe decides the ends on the segment before the
/// offset). Needs `wideLines` and `bresenhamLines`; skipped with a message otherwise.
#[test]
fn wide_lines_are_spans_of_the_rounded_width() {
    gpu(|r| {
        let features = *r.device().features();
        if !(features.wide_lines && features.bresenham_lines) {
            eprintln!("skipped: wide Bresenham lines need wideLines and bresenhamLines");
            return;
        }
        let [_, max_width] = r.device().info().limits.line_width_range;
        for width in [2.0f32, 3.0, 4.0, 2.6] {
            if width > max_width {
                eprintln!("skipped: width {width} beyond lineWidthRange");
                continue;
            }
            for segment in SEGMENTS {
                let (a, b) = segment;
                let gl = wide_line_pixels(a, b, f64::from(width), Perturbation::Gl);
                assert_eq!(
                    gl,
                    wide_line_pixels(a, b, f64::from(width), Perturbation::Vulkan)
                );
                let image = draw_segment(r, segment, width);
                check_line(
                    &image,
                    segment,
                    width.round() as u32,
                    &gl,
                    Ends::MayGainOrLoseASpan,
                );
            }
        }
    });
}

/// A deliberate difference: lines exactly between two pixel rows. GL perturbs endpoints by
/// −(ε, ε²) in window coordinates (y up), Vulkan by −(ε, ε²) in framebuffer coordinates (y
/// down), so where only the ε² term decides — an x-major segment running along a pixel
/// boundary, a horizontal line at integer y or a width-2 line at half-integer y — GL takes the
/// row below and Ashlar (Vulkan after its y flip) the row above. Undoing it would mean
/// rendering upside down or moving vertices by less than the sub-pixel precision, so Ashlar
/// keeps Vulkan's choice; this test pins it (and that the two rules differ there).
#[test]
fn lines_between_pixel_rows_keep_vulkans_tie_break() {
    gpu(|r| {
        if !r.device().features().bresenham_lines {
            eprintln!("skipped: needs bresenhamLines");
            return;
        }
        let wide = r.device().features().wide_lines;
        for (width, segment) in [
            (1.0f32, ([4.3125, 30.0], [50.6875, 30.0])),
            (1.0, ([50.6875, 30.0], [4.3125, 30.0])),
            (3.0, ([4.3125, 30.0], [50.6875, 30.0])),
            (2.0, ([4.3125, 30.5], [50.6875, 30.5])),
        ] {
            if width != 1.0 && !wide {
                eprintln!("skipped: width {width} needs wideLines");
                continue;
            }
            let (a, b) = segment;
            let gl = wide_line_pixels(a, b, f64::from(width), Perturbation::Gl);
            let vulkan = wide_line_pixels(a, b, f64::from(width), Perturbation::Vulkan);
            let row = |pixels: &[(u32, u32)]| pixels.iter().map(|p| p.1).min();
            assert_eq!(
                row(&vulkan),
                row(&gl).map(|y| y + 1),
                "{segment:?}: a row apart"
            );
            let image = draw_segment(r, segment, width);
            check_line(
                &image,
                segment,
                width as u32,
                &vulkan,
                Ends::MayGainOrLoseASpan,
            );
        }
    });
}
