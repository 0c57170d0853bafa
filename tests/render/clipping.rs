//! Clipping at the near and far planes under a perspective projection (glFrustum), against a
//! CPU oracle written here: each primitive is clipped in eye space against the view volume's
//! near and far planes (taken from the oracle's own copy of glFrustum's matrix) and any user
//! clip planes (Sutherland–Hodgman), projected, and rasterized with edge functions; the window
//! depth of a pixel is where the ray through its centre meets the primitive, mapped by GL's
//! z_w = n + (z_ndc + 1) / 2 · (f − n) with glDepthRange(n, f).
//!
//! Every fixture has a vertex behind the eye (clip w < 0; never w = 0, whose projection GL
//! leaves undefined) or beyond the far plane, or both, and is drawn on every path that can
//! see it: native, the polygon-mode geometry shader (`shaders/polygon_modes.geom`), flat
//! shading by expansion, user clip planes in the rasterizer and per fragment.
//!
//! What GL draws of a clipped polygon in GL_LINE and GL_POINT mode: GL 2.1 §2.12 (Clipping)
//! flags the edges that clipping introduces along the clip volume's boundary as boundary edges
//! (the cut-off original edges keep their flags; §2.14.8 gives the new vertices their colours),
//! and §3.6.4 rasterizes the boundary edges (GL_LINE) or the vertices that begin one (GL_POINT).
//! Read literally, a polygon cut by the near plane shows a line along the cut and points at
//! the vertices the cut made. Drivers do not draw the former (NVIDIA's, and Mesa's draw module
//! since its commit f6572017 "fix edge flag handling in clipper", draw edges along user clip
//! planes but none along the view volume's planes). Ashlar's geometry shader, deliberately,
//! draws the visible parts of the polygon's own edges and its own vertices that lie inside
//! the clip volume, which is what GL_LINES of its edges and GL_POINTS of its vertices would
//! draw, and nothing along the near or far plane (just as the rasterizer's clipping at the
//! side planes adds nothing). The tests below hold the shader path to exactly that, and show
//! that the literal reading of the spec is a different picture.

use crate::common;
use crate::polygon::PALETTE;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{PolygonMode, ShadeModel};
use ashlar::gpu::Vertex;
use ashlar::render::{
    Clear, Draw, FacePolygonModes, PathOverrides, RasterState, Renderer, RendererOptions,
};
use common::oracle::{clip_polygon, convex_coverage, segment_distance, Coverage};
use common::*;
use glam::{DMat4, DVec3, DVec4, Mat4};

/// Window width and height in pixels.
const SIZE: u32 = 96;

/// Pixel centres nearer than this (in pixels) to the edge of what GL draws may go either way:
/// the GPU clips and projects in f32, the oracle in f64; both agree to far less than this.
const BAND: f64 = 0.02;

type P2 = [f64; 2];
type P3 = [f64; 3];

// ---------------------------------------------------------------------------------------------
// The oracle: glFrustum, the view volume, the window transform

/// glFrustum(left, right, bottom, top, near, far), glDepthRange(n, f) and a viewport filling
/// the `SIZE × SIZE` window, in f64.
#[derive(Clone, Copy, Debug)]
struct Camera {
    frustum: [f64; 6],
    depth_range: [f64; 2],
}

/// A frustum from 1 to 10, about 90° wide: a point at eye (x, y, z) lands at about NDC
/// (x / −z, y / −z). Slightly off-axis, so that the fixtures' round coordinates do not put
/// vertices on pixel boundaries.
const CAMERA: Camera = Camera {
    frustum: [-0.99, 1.01, -1.013, 0.987, 1.0, 10.0],
    depth_range: [0.0, 1.0],
};

impl Camera {
    /// What the renderer is given as GL_PROJECTION.
    fn projection(&self) -> Mat4 {
        let [l, r, b, t, n, f] = self.frustum.map(|c| c as f32);
        ashlar::math::frustum(l, r, b, t, n, f)
    }

    /// glFrustum's matrix as the GL specification writes it (GL 2.1 §2.11.2).
    fn matrix(&self) -> DMat4 {
        let [l, r, b, t, n, f] = self.frustum;
        DMat4::from_cols(
            DVec4::new(2.0 * n / (r - l), 0.0, 0.0, 0.0),
            DVec4::new(0.0, 2.0 * n / (t - b), 0.0, 0.0),
            DVec4::new(
                (r + l) / (r - l),
                (t + b) / (t - b),
                -(f + n) / (f - n),
                -1.0,
            ),
            DVec4::new(0.0, 0.0, -2.0 * f * n / (f - n), 0.0),
        )
    }

    /// The view volume's near and far planes in eye space, each kept where
    /// `plane · (p, 1) ≥ 0`: −w_c ≤ z_c and z_c ≤ w_c are (row 3 ± row 2) · p ≥ 0.
    fn depth_planes(&self) -> [[f64; 4]; 2] {
        let m = self.matrix();
        [
            (m.row(3) + m.row(2)).to_array(),
            (m.row(3) - m.row(2)).to_array(),
        ]
    }

    /// The side planes (−w_c ≤ x_c ≤ w_c, −w_c ≤ y_c ≤ w_c) in the same form.
    fn side_planes(&self) -> [[f64; 4]; 4] {
        let m = self.matrix();
        [
            (m.row(3) + m.row(0)).to_array(),
            (m.row(3) - m.row(0)).to_array(),
            (m.row(3) + m.row(1)).to_array(),
            (m.row(3) - m.row(1)).to_array(),
        ]
    }

    fn clip(&self, p: P3) -> DVec4 {
        self.matrix() * DVec4::new(p[0], p[1], p[2], 1.0)
    }

    /// GL window coordinates and depth of an eye-space point, dividing by its clip w whatever
    /// its sign (what a renderer that projects before clipping would do).
    fn window(&self, p: P3) -> DVec3 {
        let c = self.clip(p);
        let ndc = c.truncate() / c.w;
        let [n, f] = self.depth_range;
        DVec3::new(
            (ndc.x + 1.0) / 2.0 * f64::from(SIZE),
            (ndc.y + 1.0) / 2.0 * f64::from(SIZE),
            n + (ndc.z + 1.0) / 2.0 * (f - n),
        )
    }

    fn window_xy(&self, p: P3) -> P2 {
        let w = self.window(p);
        [w.x, w.y]
    }

    /// Eye-space direction of the ray from the eye through the centre of pixel (x, y): towards
    /// the point of the plane z = −near that glFrustum maps there.
    fn pixel_ray(&self, x: u32, y: u32) -> DVec3 {
        let [l, r, b, t, n, _] = self.frustum;
        let unit = |p: u32| (f64::from(p) + 0.5) / f64::from(SIZE);
        DVec3::new(l + unit(x) * (r - l), b + unit(y) * (t - b), -n)
    }

    /// Window depth where the ray through pixel (x, y) meets the eye-space plane
    /// `normal · p = offset`.
    fn depth_at(&self, plane: (DVec3, f64), x: u32, y: u32) -> f64 {
        self.window(self.seen_at(plane, x, y).to_array()).z
    }

    /// The eye-space point of the plane `normal · p = offset` that pixel (x, y) shows.
    fn seen_at(&self, (normal, offset): (DVec3, f64), x: u32, y: u32) -> DVec3 {
        let ray = self.pixel_ray(x, y);
        ray * (offset / normal.dot(ray))
    }

    /// Whether an eye-space point lies inside the view volume.
    fn sees(&self, p: P3) -> bool {
        self.depth_planes()
            .iter()
            .chain(&self.side_planes())
            .all(|plane| side(plane, p) >= 0.0)
    }
}

fn side(plane: &[f64; 4], p: P3) -> f64 {
    plane[0] * p[0] + plane[1] * p[1] + plane[2] * p[2] + plane[3]
}

/// Eye-space position of a vertex (every draw here has the identity modelview).
fn eye(v: &Vertex) -> P3 {
    v.position.map(f64::from)
}

/// The polygon clipped against every plane in turn.
fn clip_against(polygon: &[P3], planes: &[[f64; 4]]) -> Vec<P3> {
    planes
        .iter()
        .fold(polygon.to_vec(), |poly, &plane| clip_polygon(&poly, plane))
}

/// The part of segment a–b kept by every plane (parametric clipping), if any.
fn clip_segment(a: P3, b: P3, planes: &[[f64; 4]]) -> Option<(P3, P3)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for plane in planes {
        let (sa, sb) = (side(plane, a), side(plane, b));
        if sa < 0.0 && sb < 0.0 {
            return None;
        }
        if sa < 0.0 {
            t0 = t0.max(sa / (sa - sb));
        } else if sb < 0.0 {
            t1 = t1.min(sa / (sa - sb));
        }
    }
    let at = |t: f64| std::array::from_fn(|k| a[k] + t * (b[k] - a[k]));
    (t0 < t1).then(|| (at(t0), at(t1)))
}

/// The edges of a polygon, each vertex to the next.
fn edges(polygon: &[P3]) -> Vec<(P3, P3)> {
    (0..polygon.len())
        .map(|i| (polygon[i], polygon[(i + 1) % polygon.len()]))
        .collect()
}

/// The edges of the clipped polygon that lie along the near or far plane: the edges clipping
/// introduces.
fn cut_edges(camera: &Camera, polygon: &[P3]) -> Vec<(P3, P3)> {
    let planes = camera.depth_planes();
    let on = |plane: &[f64; 4], p: P3| side(plane, p).abs() < 1e-9;
    edges(&clip_against(polygon, &planes))
        .into_iter()
        .filter(|&(p, q)| planes.iter().any(|plane| on(plane, p) && on(plane, q)))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// What GL draws, pixel by pixel

/// The window-space area a primitive covers, with its window depth.
#[derive(Clone, Debug)]
enum Footprint {
    /// A filled convex polygon in window coordinates, depth from its eye-space plane.
    Polygon {
        window: Vec<P2>,
        plane: (DVec3, f64),
    },
    /// A rectangle `2 · half_width` wide along a window-space segment (x, y, depth at each
    /// end): Vulkan's rectangular lines, and the edges the geometry shader draws. Its depth is
    /// linear along the segment (the quad's corners carry their end's depth).
    Rectangle { a: DVec3, b: DVec3, half_width: f64 },
    /// A point's square, `2 · half` wide, centred on (x, y) at the point's depth.
    Square { centre: DVec3, half: f64 },
}

impl Footprint {
    /// The footprint's outline in window coordinates, counter-clockwise or not.
    fn outline(&self) -> Vec<P2> {
        match self {
            Self::Polygon { window, .. } => window.clone(),
            Self::Rectangle { a, b, half_width } => {
                let d = (*b - *a).truncate();
                let n = d.perp() / d.length() * *half_width;
                let (a, b) = (a.truncate(), b.truncate());
                [a - n, b - n, b + n, a + n].map(|p| p.to_array()).to_vec()
            }
            Self::Square { centre, half } => [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
                .map(|[sx, sy]| [centre.x + sx * half, centre.y + sy * half])
                .to_vec(),
        }
    }

    fn coverage(&self, x: u32, y: u32) -> Coverage {
        let outline = self.outline();
        if outline.len() < 3 {
            return Coverage::Outside;
        }
        convex_coverage(&outline, x, y, BAND)
    }

    fn depth(&self, camera: &Camera, x: u32, y: u32) -> f64 {
        match self {
            Self::Polygon { plane, .. } => camera.depth_at(*plane, x, y),
            Self::Rectangle { a, b, .. } => {
                let p = DVec3::new(f64::from(x) + 0.5, f64::from(y) + 0.5, 0.0);
                let d = (*b - *a).truncate();
                let t = ((p - *a).truncate().dot(d) / d.length_squared()).clamp(0.0, 1.0);
                a.z + t * (b.z - a.z)
            }
            Self::Square { centre, .. } => centre.z,
        }
    }

    /// How much the depth changes over one pixel here.
    fn depth_slope(&self, camera: &Camera, x: u32, y: u32) -> f64 {
        match self {
            Self::Polygon { plane, .. } => {
                // The depth is affine in window x and y: finite differences are its gradient.
                let at = |x, y| camera.depth_at(*plane, x, y);
                (at(x + 1, y) - at(x, y)).abs() + (at(x, y + 1) - at(x, y)).abs()
            }
            Self::Rectangle { a, b, .. } => (b.z - a.z).abs() / (*b - *a).truncate().length(),
            Self::Square { .. } => 0.0,
        }
    }
}

/// How far a read-back depth may be from the oracle's.
#[derive(Clone, Copy, Debug)]
struct DepthTolerance {
    /// A few steps of the depth format (`common::depth_tolerance`).
    format: f64,
    /// The sub-pixel grid (2^−subPixelPrecisionBits px) vertex positions snap to before the
    /// rasterizer sets up depth: a pixel's depth may move by the depth's change over that.
    snap: f64,
}

/// What f32 arithmetic may cost the depth under a perspective projection where it barely
/// changes across a pixel: the GPU computes clip z and w in f32 from a projection rounded to
/// f32 (glFrustum's entries are no binary fractions), and near the near plane the window depth
/// comes from the cancellation in z_c + w_c. 16 steps of f32 at 1 (2^−20 ≈ 9.5e−7); on
/// lavapipe (D24, 8 sub-pixel bits) the other two terms alone already cover every pixel here.
const F32_PROJECTION: f64 = 1.0 / (1u32 << 20) as f64;

impl DepthTolerance {
    fn of(r: &Renderer) -> Self {
        Self {
            format: depth_tolerance(r),
            snap: f64::from(r.device().info().limits.sub_pixel_step()),
        }
    }

    /// The tolerance where the depth changes by `slope` per pixel.
    fn at(&self, slope: f64) -> f64 {
        self.format + F32_PROJECTION + slope * self.snap
    }
}

/// One primitive of the oracle's picture, in one colour; without a colour, an area where
/// either answer is right (what the device decides).
#[derive(Clone, Debug)]
struct Expected {
    footprint: Footprint,
    color: Option<[u8; 4]>,
}

impl Expected {
    /// A filled convex polygon (eye space) clipped against the near and far planes and
    /// `user_planes`.
    fn filled(camera: &Camera, polygon: &[P3], user_planes: &[[f64; 4]], color: [f32; 4]) -> Self {
        let planes: Vec<_> = camera
            .depth_planes()
            .into_iter()
            .chain(user_planes.iter().copied())
            .collect();
        let clipped = clip_against(polygon, &planes);
        Self::polygon(camera, &clipped, polygon, color)
    }

    /// A filled polygon whose window outline is `outline` (eye space, w > 0 or not), on the
    /// plane of `polygon`.
    fn polygon(camera: &Camera, outline: &[P3], polygon: &[P3], color: [f32; 4]) -> Self {
        let [a, b, c] = [polygon[0], polygon[1], polygon[2]].map(DVec3::from);
        let normal = (b - a).cross(c - a);
        Self {
            footprint: Footprint::Polygon {
                window: outline.iter().map(|&p| camera.window_xy(p)).collect(),
                plane: (normal, normal.dot(a)),
            },
            color: Some(rgba8(color)),
        }
    }

    /// The visible part of the eye-space segment a–b as a line `width` wide, if any.
    fn line(camera: &Camera, a: P3, b: P3, width: f64, color: [f32; 4]) -> Option<Self> {
        let (p, q) = clip_segment(a, b, &camera.depth_planes())?;
        Some(Self::segment(camera, p, q, width, color))
    }

    /// The eye-space segment p–q (both in front of the eye) as a line `width` wide.
    fn segment(camera: &Camera, p: P3, q: P3, width: f64, color: [f32; 4]) -> Self {
        Self {
            footprint: Footprint::Rectangle {
                a: camera.window(p),
                b: camera.window(q),
                half_width: width / 2.0,
            },
            color: Some(rgba8(color)),
        }
    }

    /// A point of `size` at eye-space `p`, if GL draws it: only when p is inside the clip
    /// volume (GL 2.1 §2.12: a point outside is discarded whole).
    fn point(camera: &Camera, p: P3, size: f64, color: [f32; 4]) -> Option<Self> {
        camera.sees(p).then(|| Self::square(camera, p, size, color))
    }

    fn square(camera: &Camera, p: P3, size: f64, color: [f32; 4]) -> Self {
        Self {
            footprint: Footprint::Square {
                centre: camera.window(p),
                half: size / 2.0,
            },
            color: Some(rgba8(color)),
        }
    }

    /// The same footprint, where the device may draw or not.
    fn either(self) -> Self {
        Self {
            color: None,
            ..self
        }
    }
}

/// Where a picture differs from the oracle's.
#[derive(Debug, Default)]
struct Report {
    /// Pixels judged inside something drawn.
    drawn: usize,
    /// (x, y, got, expected) of pixels whose colour differs.
    wrong_color: Vec<(u32, u32, [u8; 4], [u8; 4])>,
    /// (x, y, got, expected) of pixels whose depth differs by more than the tolerance.
    wrong_depth: Vec<(u32, u32, f64, f64)>,
    /// The largest depth difference seen.
    max_depth_error: f64,
}

impl Report {
    /// No pixel differs, and at least `min_drawn` pixels were judged drawn.
    fn assert_matches(&self, what: &str, min_drawn: usize) {
        eprintln!(
            "{what}: {} pixels drawn, depth within {:.2e}",
            self.drawn, self.max_depth_error
        );
        assert!(
            self.wrong_color.is_empty(),
            "{what}: {} pixels of the wrong colour (x, y, got, expected), first {:?}",
            self.wrong_color.len(),
            &self.wrong_color[..self.wrong_color.len().min(6)]
        );
        assert!(
            self.wrong_depth.is_empty(),
            "{what}: {} pixels at the wrong depth (x, y, got, expected), first {:?}",
            self.wrong_depth.len(),
            &self.wrong_depth[..self.wrong_depth.len().min(6)]
        );
        assert!(
            self.drawn >= min_drawn,
            "{what}: only {} pixels judged drawn",
            self.drawn
        );
    }

    /// For the known-wrong variants: the picture is not theirs.
    fn assert_rejects(&self, what: &str) {
        let wrong = self.wrong_color.len() + self.wrong_depth.len();
        assert!(
            wrong > 0,
            "{what}: the oracle's known-wrong variant matches the picture ({wrong} pixels differ)"
        );
    }
}

/// A rendered picture: colour and depth (row 0 the top row, as read back).
struct Picture {
    color: image::RgbaImage,
    depth: Vec<f32>,
}

impl Picture {
    fn color_at(&self, x: u32, y: u32) -> [u8; 4] {
        gl_pixel(&self.color, x, y)
    }

    fn depth_at(&self, x: u32, y: u32) -> f64 {
        f64::from(self.depth[gl_index(SIZE, SIZE, x, y)])
    }

    /// Pixel by pixel against `expected`: a pixel inside something has its colour and (with
    /// the depth test Less) the nearest depth; one outside everything keeps the clear values.
    /// Pixels in an edge band, and pixels where shapes of different colours overlap, are not
    /// judged.
    fn compare(&self, camera: &Camera, expected: &[Expected], tolerance: DepthTolerance) -> Report {
        let mut report = Report::default();
        for y in 0..SIZE {
            for x in 0..SIZE {
                let mut inside: Vec<(&Footprint, [u8; 4])> = Vec::new();
                let mut judged = true;
                for e in expected {
                    match (e.footprint.coverage(x, y), e.color) {
                        (Coverage::Outside, _) => {}
                        (Coverage::Inside, Some(color)) => inside.push((&e.footprint, color)),
                        _ => judged = false,
                    }
                }
                if !judged || inside.iter().any(|&(_, c)| c != inside[0].1) {
                    continue;
                }
                let (want_color, want_depth, slope) = match inside.first() {
                    Some(&(_, color)) => {
                        report.drawn += 1;
                        let (depth, slope) = inside
                            .iter()
                            .map(|(f, _)| (f.depth(camera, x, y), f.depth_slope(camera, x, y)))
                            .fold((f64::INFINITY, 0.0f64), |(d, s), (fd, fs)| {
                                (d.min(fd), s.max(fs))
                            });
                        (color, depth, slope)
                    }
                    None => (rgba8(BLACK), 1.0, 0.0),
                };
                let got = self.color_at(x, y);
                if got != want_color {
                    report.wrong_color.push((x, y, got, want_color));
                }
                let depth = self.depth_at(x, y);
                report.max_depth_error = report.max_depth_error.max((depth - want_depth).abs());
                if (depth - want_depth).abs() > tolerance.at(slope) {
                    report.wrong_depth.push((x, y, depth, want_depth));
                }
            }
        }
        report
    }

    /// Lines drawn by the device's own line rule (native polygon-mode edges, GL_LINES), where
    /// a pixel-exact oracle would pick one rule: what is wrong with the picture, if anything.
    /// Every lit pixel outside the `either` areas lies within 1 px of one of the `lines`'
    /// segments (Bresenham's diamond-exit pixels are within 0.71 px, a 1 px wide rectangle's
    /// within 0.71 px too), has that line's colour and its depth at the pixel centre's
    /// projection onto the segment, within the tolerance for the depth change along 1 px of
    /// the line (the device may sample a line's depth anywhere in the pixel). And
    /// every line is covered: a lit pixel within 1 px of each point along it, 1 px from its
    /// ends inwards.
    fn loose_line_faults(
        &self,
        camera: &Camera,
        lines: &[Expected],
        tolerance: DepthTolerance,
    ) -> Vec<String> {
        let mut faults = Vec::new();
        let segments: Vec<(DVec3, DVec3, Option<[u8; 4]>)> = lines
            .iter()
            .filter_map(|e| match e.footprint {
                Footprint::Rectangle { a, b, .. } => Some((a, b, e.color)),
                _ => None,
            })
            .collect();
        let xy = |p: DVec3| [p.x, p.y];
        for y in 0..SIZE {
            for x in 0..SIZE {
                let got = self.color_at(x, y);
                if got == rgba8(BLACK) {
                    continue;
                }
                let nearest = segments
                    .iter()
                    .map(|&(a, b, color)| (segment_distance(xy(a), xy(b), x, y), a, b, color))
                    .min_by(|p, q| p.0.total_cmp(&q.0));
                let Some((distance, a, b, color)) = nearest else {
                    faults.push(format!("({x},{y}) lit with nothing to draw"));
                    continue;
                };
                if distance > 1.0 {
                    faults.push(format!("({x},{y}) lit {distance:.2} px from every line"));
                    continue;
                }
                let Some(color) = color else { continue };
                if got != color {
                    faults.push(format!("({x},{y}) is {got:?}, the line {color:?}"));
                } else {
                    let line = Footprint::Rectangle {
                        a,
                        b,
                        half_width: 0.5,
                    };
                    let slope = line.depth_slope(camera, x, y);
                    let (want, depth) = (line.depth(camera, x, y), self.depth_at(x, y));
                    if (depth - want).abs() > tolerance.at(0.0) + slope {
                        faults.push(format!("({x},{y}) at depth {depth}, the line {want}"));
                    }
                }
            }
        }
        for &(a, b, color) in &segments {
            if color.is_none() {
                continue;
            }
            let len = (b - a).truncate().length();
            for k in 1..len.floor() as usize {
                let p = a.lerp(b, k as f64 / len);
                if !self.lit_near([p.x, p.y], 1.0) {
                    faults.push(format!(
                        "gap at {:?} in the line {:?}-{:?}",
                        xy(p),
                        xy(a),
                        xy(b)
                    ));
                }
            }
        }
        faults
    }

    /// Whether any pixel within `radius` of window point `p` is lit.
    fn lit_near(&self, p: P2, radius: f64) -> bool {
        (0..SIZE).any(|y| {
            (0..SIZE).any(|x| {
                segment_distance(p, p, x, y) <= radius && self.color_at(x, y) != rgba8(BLACK)
            })
        })
    }
}

/// Draws one primitive with `camera` (identity modelview, the depth test on, the camera's
/// depth range) after clearing colour to black and depth to 1.
fn draw(
    r: &mut Renderer,
    camera: &Camera,
    primitive: Primitive,
    vertices: &[Vertex],
    state: RasterState,
) -> Picture {
    draw_flagged(r, camera, primitive, vertices, None, state)
}

/// [`draw`] with glEdgeFlag per vertex.
fn draw_flagged(
    r: &mut Renderer,
    camera: &Camera,
    primitive: Primitive,
    vertices: &[Vertex],
    edge_flags: Option<&[bool]>,
    state: RasterState,
) -> Picture {
    let target = r.create_target(SIZE, SIZE).expect("target");
    let state = RasterState {
        depth_test: true,
        depth_range: camera.depth_range.map(|d| d as f32),
        ..state
    };
    let clear = Clear {
        color: Some(BLACK),
        depth: Some(1.0),
        stencil: Some(0),
    };
    {
        let mut pass = r.begin_pass(&target, &clear).expect("begin pass");
        pass.draw(&Draw {
            primitive,
            vertices,
            edge_flags,
            modelview: Mat4::IDENTITY,
            projection: camera.projection(),
            state: &state,
        })
        .expect("draw");
        pass.end().expect("end pass");
    }
    Picture {
        color: r.read_color(&target).expect("colour readback"),
        depth: r.read_depth(&target).expect("depth readback"),
    }
}

// ---------------------------------------------------------------------------------------------
// Fixtures, in eye coordinates

/// One polygonal fixture: a GL primitive holding one convex, planar polygon.
#[derive(Clone, Copy, Debug)]
struct Fixture {
    name: &'static str,
    primitive: Primitive,
    /// The polygon's vertices in GL order.
    polygon: &'static [P3],
}

impl Fixture {
    fn vertices(&self, colors: &[[f32; 4]]) -> Vec<Vertex> {
        self.polygon
            .iter()
            .zip(colors.iter().cycle())
            .map(|(p, &c)| v(p[0] as f32, p[1] as f32, p[2] as f32, c))
            .collect()
    }

    fn one_color(&self, color: [f32; 4]) -> Vec<Vertex> {
        self.vertices(&[color])
    }

    /// The polygon as the GPU sees it (the f32 vertex positions, widened).
    fn eye_polygon(&self) -> Vec<P3> {
        self.one_color(WHITE).iter().map(eye).collect()
    }

    /// GL's provoking vertex of the polygon: the last, or the first for GL_POLYGON.
    fn provoking(&self) -> usize {
        if self.primitive == Primitive::Polygon {
            0
        } else {
            self.polygon.len() - 1
        }
    }
}

/// A triangle whose last vertex is behind the eye (w = −0.5).
const NEAR_TRIANGLE: Fixture = Fixture {
    name: "triangle crossing the near plane",
    primitive: Primitive::Triangles,
    polygon: &[[-2.0, -1.5, -3.0], [2.2, -1.0, -4.0], [0.3, 1.6, 0.5]],
};

/// A floor quad (y = −0.6) whose first and last vertices are behind the eye (w = −2).
const NEAR_QUAD: Fixture = Fixture {
    name: "quad crossing the near plane",
    primitive: Primitive::Quads,
    polygon: &[
        [0.3, -0.6, 2.0],
        [1.2, -0.6, -6.0],
        [-1.2, -0.6, -6.0],
        [-0.3, -0.6, 2.0],
    ],
};

/// A triangle whose last vertex lies beyond the far plane.
const FAR_TRIANGLE: Fixture = Fixture {
    name: "triangle crossing the far plane",
    primitive: Primitive::Triangles,
    polygon: &[[-3.5, -3.0, -5.0], [4.0, -2.5, -6.0], [1.0, 9.0, -18.0]],
};

/// A tilted quad whose far edge lies beyond the far plane.
const FAR_QUAD: Fixture = Fixture {
    name: "quad crossing the far plane",
    primitive: Primitive::Quads,
    polygon: &[
        [-3.0, -2.5, -5.0],
        [3.0, -2.5, -5.0],
        [7.0, 6.0, -16.0],
        [-7.0, 6.0, -16.0],
    ],
};

/// A triangle with a vertex beyond the far plane and one behind the eye (w = −0.5).
const BOTH_TRIANGLE: Fixture = Fixture {
    name: "triangle crossing both planes",
    primitive: Primitive::Triangles,
    polygon: &[[-2.8, 1.5, -4.9], [-8.1, -11.1, -13.8], [1.9, 0.6, 0.5]],
};

/// A GL_POLYGON on the plane y = −0.8 − 0.05 z whose first vertex is behind the eye
/// (w = −1.5) and whose third and fourth lie beyond the far plane.
const BOTH_POLYGON: Fixture = Fixture {
    name: "polygon crossing both planes",
    primitive: Primitive::Polygon,
    polygon: &[
        [0.0, -0.875, 1.5],
        [1.2, -0.7, -2.0],
        [2.5, -0.15, -13.0],
        [-2.5, -0.15, -13.0],
        [-1.2, -0.7, -2.0],
    ],
};

const FIXTURES: [Fixture; 6] = [
    NEAR_TRIANGLE,
    NEAR_QUAD,
    FAR_TRIANGLE,
    FAR_QUAD,
    BOTH_TRIANGLE,
    BOTH_POLYGON,
];

/// The fixtures are what their names say, front-facing (counter-clockwise in the window after
/// clipping), and their visible parts inside the side planes, so that only the near and far
/// planes clip them.
#[test]
fn fixtures_cross_the_planes_they_are_named_after() {
    let [near, far] = CAMERA.depth_planes();
    for fixture in FIXTURES {
        let poly = fixture.eye_polygon();
        let behind = poly.iter().any(|p| CAMERA.clip(*p).w < 0.0);
        let beyond = poly.iter().any(|&p| side(&far, p) < 0.0);
        assert!(
            poly.iter().all(|p| CAMERA.clip(*p).w.abs() >= 0.5),
            "{}: |w| ≥ 0.5",
            fixture.name
        );
        assert_eq!(
            (behind, beyond),
            (
                fixture.name.contains("near") || fixture.name.contains("both"),
                fixture.name.contains("far") || fixture.name.contains("both")
            ),
            "{}",
            fixture.name
        );
        // What is behind the eye is behind the near plane too.
        assert!(poly
            .iter()
            .filter(|p| CAMERA.clip(**p).w < 0.0)
            .all(|&p| side(&near, p) < 0.0));
        let visible = clip_against(&poly, &CAMERA.depth_planes());
        let window: Vec<P2> = visible.iter().map(|&p| CAMERA.window_xy(p)).collect();
        assert!(
            common::oracle::twice_signed_area(&window) > 0.0,
            "{}: counter-clockwise",
            fixture.name
        );
        assert!(
            visible
                .iter()
                .all(|&p| CAMERA.side_planes().iter().all(|s| side(s, p) > 0.0)),
            "{}: the visible part is inside the side planes: {window:?}",
            fixture.name
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Filled polygons crossing the near plane, the far plane, both

/// The colour of one-coloured fixtures.
const FILL: [f32; 4] = PALETTE[4];

/// A known-wrong way to draw a clipped polygon, to show that the oracle notices it.
#[derive(Clone, Copy, Debug)]
enum Wrong {
    /// Every vertex divided by its own w and nothing clipped: a vertex behind the eye lands
    /// on the far side of the window.
    ProjectedUnclipped,
    /// Clipped at the near plane only: the part beyond the far plane drawn, as depthClamp
    /// would draw it.
    NotClippedAtFar,
}

impl Wrong {
    fn expected(self, camera: &Camera, polygon: &[P3]) -> Expected {
        let outline = match self {
            Self::ProjectedUnclipped => polygon.to_vec(),
            Self::NotClippedAtFar => clip_against(polygon, &camera.depth_planes()[..1]),
        };
        Expected::polygon(camera, &outline, polygon, FILL)
    }
}

fn filled(camera: &Camera, fixture: &Fixture) -> Vec<Expected> {
    vec![Expected::filled(camera, &fixture.eye_polygon(), &[], FILL)]
}

/// Draws each fixture filled in one colour with `state`, checks it against the oracle and
/// that the oracle rejects the fixture's known-wrong pictures.
fn check_filled(
    r: &mut Renderer,
    camera: &Camera,
    fixtures: &[(Fixture, &[Wrong])],
    state: RasterState,
    path: &str,
) {
    let tolerance = DepthTolerance::of(r);
    for (fixture, wrongs) in fixtures {
        let vertices = fixture.one_color(FILL);
        let picture = draw(r, camera, fixture.primitive, &vertices, state);
        let what = format!("{} filled, {path}", fixture.name);
        picture
            .compare(camera, &filled(camera, fixture), tolerance)
            .assert_matches(&what, 20);
        for wrong in *wrongs {
            picture
                .compare(
                    camera,
                    &[wrong.expected(camera, &fixture.eye_polygon())],
                    tolerance,
                )
                .assert_rejects(&format!("{what}, {wrong:?}"));
        }
    }
}

#[test]
fn filled_triangles_and_quads_crossing_the_near_plane_keep_the_part_in_front_of_it() {
    gpu(|r| {
        check_filled(
            r,
            &CAMERA,
            &[
                (NEAR_TRIANGLE, &[Wrong::ProjectedUnclipped]),
                (NEAR_QUAD, &[]),
            ],
            RasterState::default(),
            "native",
        );
    });
}

#[test]
fn filled_triangles_and_quads_crossing_the_far_plane_are_clipped_there() {
    gpu(|r| {
        check_filled(
            r,
            &CAMERA,
            &[
                (FAR_TRIANGLE, &[Wrong::NotClippedAtFar]),
                (FAR_QUAD, &[Wrong::NotClippedAtFar]),
            ],
            RasterState::default(),
            "native",
        );
    });
}

#[test]
fn filled_primitives_crossing_both_planes_keep_the_part_between_them() {
    gpu(|r| {
        check_filled(
            r,
            &CAMERA,
            &[
                (
                    BOTH_TRIANGLE,
                    &[Wrong::ProjectedUnclipped, Wrong::NotClippedAtFar],
                ),
                (BOTH_POLYGON, &[Wrong::NotClippedAtFar]),
            ],
            RasterState::default(),
            "native",
        );
    });
}

// ---------------------------------------------------------------------------------------------
// 2. GL_LINE and GL_POINT modes, and mixed modes per face

/// Ashlar's GL_LINE picture: the polygon's own edges, clipped at the near and far planes (what
/// GL_LINES of its edges would draw), `width` wide.
fn own_edges(camera: &Camera, polygon: &[P3], width: f64, color: [f32; 4]) -> Vec<Expected> {
    edges(polygon)
        .into_iter()
        .filter_map(|(p, q)| Expected::line(camera, p, q, width, color))
        .collect()
}

/// GL 2.1 read literally: the whole boundary of the clipped polygon, the edges along the near
/// and far planes included.
fn clipped_boundary(camera: &Camera, polygon: &[P3], width: f64, color: [f32; 4]) -> Vec<Expected> {
    edges(&clip_against(polygon, &camera.depth_planes()))
        .into_iter()
        .map(|(p, q)| Expected::segment(camera, p, q, width, color))
        .collect()
}

/// Ashlar's GL_POINT picture: the polygon's own vertices that lie inside the clip volume.
fn own_vertices(camera: &Camera, polygon: &[P3], size: f64, color: [f32; 4]) -> Vec<Expected> {
    polygon
        .iter()
        .filter_map(|&p| Expected::point(camera, p, size, color))
        .collect()
}

/// GL 2.1 read literally: every vertex of the clipped polygon, the ones clipping made too.
fn clipped_vertices(camera: &Camera, polygon: &[P3], size: f64, color: [f32; 4]) -> Vec<Expected> {
    clip_against(polygon, &camera.depth_planes())
        .iter()
        .map(|&p| Expected::square(camera, p, size, color))
        .collect()
}

/// The vertices clipping made (the clipped polygon's vertices on the near or far plane).
fn made_vertices(camera: &Camera, polygon: &[P3]) -> Vec<P3> {
    let planes = camera.depth_planes();
    clip_against(polygon, &planes)
        .into_iter()
        .filter(|&p| planes.iter().any(|plane| side(plane, p).abs() < 1e-9))
        .collect()
}

fn polygon_mode(front: PolygonMode, back: PolygonMode) -> RasterState {
    RasterState {
        polygon_mode: FacePolygonModes { front, back },
        ..RasterState::default()
    }
}

fn shader_path() -> PathOverrides {
    PathOverrides {
        force_polygon_mode_shader: true,
        ..PathOverrides::default()
    }
}

/// What the oracle expects a polygon-mode picture of a polygon to be: the polygon (eye space),
/// the line width or point size, the colour.
type ModePicture = fn(&Camera, &[P3], f64, [f32; 4]) -> Vec<Expected>;

/// Each fixture in one colour with `state`, through the geometry shader: the picture is
/// `ashlar`'s (`size`: the line width or point size) and not GL 2.1's read literally.
fn check_shader_mode(
    r: &mut Renderer,
    state: RasterState,
    size: f64,
    what: &str,
    ashlar: ModePicture,
    literal: ModePicture,
) {
    let tolerance = DepthTolerance::of(r);
    for fixture in FIXTURES {
        let vertices = fixture.one_color(FILL);
        let picture = draw(r, &CAMERA, fixture.primitive, &vertices, state);
        let polygon = fixture.eye_polygon();
        let what = format!("{} as {what}, geometry shader", fixture.name);
        let expected = ashlar(&CAMERA, &polygon, size, FILL);
        picture
            .compare(&CAMERA, &expected, tolerance)
            .assert_matches(&what, expected.len());
        picture
            .compare(&CAMERA, &literal(&CAMERA, &polygon, size, FILL), tolerance)
            .assert_rejects(&format!("{what}, GL 2.1 read literally"));
    }
}

/// Each triangle fixture in one colour with `state` on the device's native polygon mode
/// `mode`, handed to `check` with its eye-space polygon; `check` returns the window points
/// (eye space) where clipping made something the device may draw or not, and what this device
/// does there is printed.
fn on_native_triangles(
    r: &mut Renderer,
    state: RasterState,
    mode: &str,
    mut check: impl FnMut(&Fixture, &[P3], &Picture, DepthTolerance) -> Vec<P3>,
) {
    let tolerance = DepthTolerance::of(r);
    let triangles = FIXTURES
        .iter()
        .filter(|f| f.primitive == Primitive::Triangles);
    for fixture in triangles {
        let vertices = fixture.one_color(FILL);
        let picture = draw(r, &CAMERA, fixture.primitive, &vertices, state);
        let made = check(fixture, &fixture.eye_polygon(), &picture, tolerance);
        let drawn = made
            .iter()
            .any(|&p| picture.lit_near(CAMERA.window_xy(p), 0.75));
        eprintln!(
            "{}: native {mode} mode {} what clipping made",
            fixture.name,
            if drawn { "draws" } else { "does not draw" }
        );
    }
}

/// GL_LINE through the geometry shader: exactly the rectangles of the line width along the
/// visible parts of the polygon's own edges, nothing along the near or far plane (see the
/// module comment: GL 2.1 read literally would draw there, and that picture is rejected).
/// Natively (triangles, where the device has fillModeNonSolid): the same edges by the
/// device's line rule; along the planes the device decides.
#[test]
fn line_mode_draws_the_visible_parts_of_the_polygons_own_edges() {
    with_overrides(shader_path(), |r| {
        for width in [1.0f32, 2.5] {
            let state = RasterState {
                line_width: width,
                ..polygon_mode(PolygonMode::Line, PolygonMode::Line)
            };
            let what = format!("{width} px lines");
            check_shader_mode(
                r,
                state,
                f64::from(width),
                &what,
                own_edges,
                clipped_boundary,
            );
        }
    });
    gpu(|r| {
        if !r.device().features().fill_mode_non_solid {
            eprintln!("native line mode skipped: no fillModeNonSolid (the shader path is all)");
            return;
        }
        let state = polygon_mode(PolygonMode::Line, PolygonMode::Line);
        on_native_triangles(r, state, "line", |fixture, polygon, picture, tolerance| {
            let cuts = cut_edges(&CAMERA, polygon);
            let mut lines = own_edges(&CAMERA, polygon, 1.0, FILL);
            lines.extend(
                cuts.iter()
                    .map(|&(p, q)| Expected::segment(&CAMERA, p, q, 1.0, FILL).either()),
            );
            let faults = picture.loose_line_faults(&CAMERA, &lines, tolerance);
            assert!(
                faults.is_empty(),
                "{} as native lines: {faults:?}",
                fixture.name
            );
            cuts.iter()
                .map(|&(p, q)| std::array::from_fn(|k| (p[k] + q[k]) / 2.0))
                .collect()
        });
    });
}

/// GL_POINT through the geometry shader (a point size other than 1 takes it, and it is forced
/// for size 1): exactly the squares of the point size on the polygon's own vertices inside
/// the clip volume, none at the vertices clipping made (GL 2.1 read literally draws those; that
/// picture is rejected). Natively (size 1): the same, the made vertices left to the device.
#[test]
fn point_mode_draws_the_polygons_own_vertices_inside_the_clip_volume() {
    let state = |size: f32| RasterState {
        point_size: size,
        ..polygon_mode(PolygonMode::Point, PolygonMode::Point)
    };
    with_overrides(shader_path(), |r| {
        for size in [1.0f32, 3.0] {
            let what = format!("{size} px points");
            let size_f64 = f64::from(size);
            check_shader_mode(
                r,
                state(size),
                size_f64,
                &what,
                own_vertices,
                clipped_vertices,
            );
        }
    });
    gpu(|r| {
        let features = r.device().features();
        if !(features.fill_mode_non_solid && features.point_polygons) {
            eprintln!("native point mode skipped: no fillModeNonSolid or pointPolygons");
            return;
        }
        on_native_triangles(
            r,
            state(1.0),
            "point",
            |fixture, polygon, picture, tolerance| {
                let made = made_vertices(&CAMERA, polygon);
                let mut expected = own_vertices(&CAMERA, polygon, 1.0, FILL);
                expected.extend(
                    made.iter()
                        .map(|&p| Expected::square(&CAMERA, p, 1.0, FILL).either()),
                );
                let own = polygon.iter().filter(|&&p| CAMERA.sees(p)).count();
                picture
                    .compare(&CAMERA, &expected, tolerance)
                    .assert_matches(&format!("{} as native points", fixture.name), own);
                made
            },
        );
    });
}

/// Front faces filled, back faces as lines (only the geometry shader does both): each
/// front-facing fixture filled exactly as natively, depth included; reversed, so that it faces
/// back, its own visible edges.
#[test]
fn mixed_face_modes_fill_and_outline_clipped_polygons_in_the_geometry_shader() {
    gpu(|r| {
        let state = polygon_mode(PolygonMode::Fill, PolygonMode::Line);
        let all: Vec<(Fixture, &[Wrong])> = FIXTURES.iter().map(|&f| (f, &[][..])).collect();
        check_filled(r, &CAMERA, &all, state, "front fill, back line");
        let tolerance = DepthTolerance::of(r);
        for fixture in FIXTURES {
            let mut vertices = fixture.one_color(FILL);
            vertices.reverse();
            let picture = draw(r, &CAMERA, fixture.primitive, &vertices, state);
            let polygon: Vec<P3> = vertices.iter().map(eye).collect();
            picture
                .compare(&CAMERA, &own_edges(&CAMERA, &polygon, 1.0, FILL), tolerance)
                .assert_matches(
                    &format!("{} reversed, front fill, back line", fixture.name),
                    20,
                );
        }
    });
}

/// glEdgeFlag on a GL_POLYGON cut by both planes (through the geometry shader): where an edge
/// re-enters the view volume the vertex the clip makes keeps that edge's flag, so the visible
/// part of a hidden edge stays hidden and that of a shown edge is drawn, whichever plane cuts
/// it and in which direction; in GL_POINT mode only the visible vertices whose flag is set are
/// drawn (GL 2.1 §3.6.4: the vertices that begin a boundary edge).
#[test]
fn edge_flags_hold_for_the_visible_parts_of_clipped_edges() {
    let fixture = BOTH_POLYGON;
    let polygon = fixture.eye_polygon();
    let n = polygon.len();
    let vertices = fixture.one_color(FILL);
    let points = RasterState {
        point_size: 3.0,
        ..polygon_mode(PolygonMode::Point, PolygonMode::Point)
    };
    gpu(|r| {
        let tolerance = DepthTolerance::of(r);
        // Each flag pattern has one edge of each kind shown and the other kinds hidden.
        for flags in [
            [true, false, true, false, true],
            [false, true, false, true, false],
        ] {
            let what = format!("{} with edge flags {flags:?}", fixture.name);
            let flagged = |i: &usize| flags[*i];
            let lines: Vec<Expected> = (0..n)
                .filter(flagged)
                .filter_map(|i| {
                    Expected::line(&CAMERA, polygon[i], polygon[(i + 1) % n], 1.0, FILL)
                })
                .collect();
            let state = polygon_mode(PolygonMode::Line, PolygonMode::Line);
            let picture = draw_flagged(
                r,
                &CAMERA,
                fixture.primitive,
                &vertices,
                Some(&flags),
                state,
            );
            let report = picture.compare(&CAMERA, &lines, tolerance);
            report.assert_matches(&format!("{what}, line mode"), 20);
            picture
                .compare(&CAMERA, &own_edges(&CAMERA, &polygon, 1.0, FILL), tolerance)
                .assert_rejects(&format!("{what}, line mode, every edge"));

            let shown: Vec<Expected> = (0..n)
                .filter(flagged)
                .filter_map(|i| Expected::point(&CAMERA, polygon[i], 3.0, FILL))
                .collect();
            let picture = draw_flagged(
                r,
                &CAMERA,
                fixture.primitive,
                &vertices,
                Some(&flags),
                points,
            );
            picture
                .compare(&CAMERA, &shown, tolerance)
                .assert_matches(&format!("{what}, point mode"), 1);
            picture
                .compare(
                    &CAMERA,
                    &own_vertices(&CAMERA, &polygon, 3.0, FILL),
                    tolerance,
                )
                .assert_rejects(&format!("{what}, point mode, every vertex"));
        }
    });
}

// ---------------------------------------------------------------------------------------------
// 3. Flat shading

/// GL_FLAT with the provoking vertex clipped away (behind the eye or beyond the far plane in
/// every fixture): the whole visible polygon has its colour, exactly, on every flat-shading
/// path: VK_EXT_provoking_vertex, the expansion fallback (forced, and on a device without
/// provokingVertexLast), and the geometry shader (front fill, back line).
#[test]
fn flat_shading_colours_the_clipped_polygon_with_its_clipped_away_provoking_vertex() {
    let flat = RasterState {
        shade_model: ShadeModel::Flat,
        ..RasterState::default()
    };
    let mixed = RasterState {
        shade_model: ShadeModel::Flat,
        ..polygon_mode(PolygonMode::Fill, PolygonMode::Line)
    };
    let paths: [(&str, RendererOptions, RasterState); 4] = [
        ("default path", RendererOptions::default(), flat),
        (
            "expansion (forced)",
            RendererOptions {
                overrides: PathOverrides {
                    force_flat_expansion: true,
                    ..PathOverrides::default()
                },
                ..RendererOptions::default()
            },
            flat,
        ),
        (
            "expansion (provokingVertexLast masked)",
            RendererOptions {
                disabled_features: vec!["provokingVertexLast".into()],
                ..RendererOptions::default()
            },
            flat,
        ),
        ("geometry shader", RendererOptions::default(), mixed),
    ];
    for (path, options, state) in paths {
        with_renderer(options, |r| {
            if path == "default path" {
                let extension = r.device().features().provoking_vertex_last;
                eprintln!("default flat path: VK_EXT_provoking_vertex {extension}");
            }
            let tolerance = DepthTolerance::of(r);
            for fixture in FIXTURES {
                let polygon = fixture.eye_polygon();
                let provoking = fixture.provoking();
                assert!(
                    !CAMERA.sees(polygon[provoking]),
                    "{}: the provoking vertex is clipped away",
                    fixture.name
                );
                let vertices = fixture.vertices(&PALETTE);
                let picture = draw(r, &CAMERA, fixture.primitive, &vertices, state);
                let expected = Expected::filled(&CAMERA, &polygon, &[], PALETTE[provoking]);
                picture
                    .compare(&CAMERA, &[expected], tolerance)
                    .assert_matches(&format!("{} flat, {path}", fixture.name), 20);
            }
        });
    }
}

/// GL_SMOOTH across the cut, natively and through the geometry shader (which makes the cut
/// vertices' colours itself): a pixel's colour is the mix of the triangle's vertex colours by
/// the barycentric coordinates, in eye space, of the point the pixel shows (perspective-correct
/// interpolation), however much of the triangle is clipped away. Within 2 of 255 per channel:
/// the GPU interpolates in f32 and rounds to 8 bits, the oracle rounds the exact value.
#[test]
fn smooth_colours_are_perspective_correct_across_the_cut() {
    const COLOR_TOLERANCE: i32 = 2;
    let paths = [
        ("native", RasterState::default()),
        (
            "geometry shader",
            polygon_mode(PolygonMode::Fill, PolygonMode::Line),
        ),
    ];
    gpu(|r| {
        for (path, state) in paths {
            for fixture in [NEAR_TRIANGLE, FAR_TRIANGLE, BOTH_TRIANGLE] {
                let what = format!("{} smooth, {path}", fixture.name);
                let vertices = fixture.vertices(&PALETTE);
                let picture = draw(r, &CAMERA, fixture.primitive, &vertices, state);
                let [a, b, c] = [0, 1, 2].map(|i| DVec3::from(eye(&vertices[i])));
                let normal = (b - a).cross(c - a);
                let plane = (normal, normal.dot(a));
                let visible =
                    Expected::filled(&CAMERA, &[a, b, c].map(|p| p.to_array()), &[], WHITE);
                let mut judged = 0;
                for y in 0..SIZE {
                    for x in 0..SIZE {
                        if visible.footprint.coverage(x, y) != Coverage::Inside {
                            continue;
                        }
                        judged += 1;
                        let p = CAMERA.seen_at(plane, x, y);
                        // Each weight: the sub-triangle opposite its vertex over the whole.
                        let area = |u: DVec3, v: DVec3, w: DVec3| (v - u).cross(w - u).dot(normal);
                        let weights = [area(p, b, c), area(a, p, c), area(a, b, p)]
                            .map(|w| w / normal.length_squared());
                        let got = picture.color_at(x, y);
                        for (channel, &got) in got.iter().enumerate().take(3) {
                            let mixed: f64 = (0..3)
                                .map(|k| weights[k] * f64::from(vertices[k].color[channel]))
                                .sum();
                            let want = (mixed * 255.0).round() as i32;
                            assert!(
                                (i32::from(got) - want).abs() <= COLOR_TOLERANCE,
                                "{what}: ({x},{y}) channel {channel} is {got}, the mix {want}"
                            );
                        }
                    }
                }
                assert!(judged > 500, "{what}: only {judged} pixels judged");
            }
        }
    });
}

// ---------------------------------------------------------------------------------------------
// 4. GL_LINES and GL_POINTS

/// GL_LINES, each in its own colour: from inside to behind the eye, from inside to beyond the
/// far plane, from behind the eye to beyond the far plane, wholly behind the eye (its naive
/// projection would cross the window), wholly beyond the far plane.
const LINES: [[P3; 2]; 5] = [
    [[-2.4, 2.4, -4.0], [1.5, -0.15, 0.5]],
    [[-3.0, -1.0, -4.0], [4.0, 1.8, -12.4]],
    [[-0.6, -1.12, 0.8], [7.1, 2.52, -11.8]],
    [[0.6, 0.9, 1.0], [-0.9, 0.3, 2.0]],
    [[-5.0, -6.0, -12.0], [-2.0, -8.0, -14.0]],
];

/// GL_LINES crossing the near and far planes, natively: each line is cut where it leaves the
/// view volume and only the part between the planes is drawn, by the device's line rule (see
/// `loose_line_faults`), at the depth of the line. Drawn unclipped (each end divided by its own
/// w), the picture would differ.
#[test]
fn lines_crossing_the_near_and_far_planes_are_cut_at_them() {
    gpu(|r| {
        let tolerance = DepthTolerance::of(r);
        let vertices: Vec<Vertex> = LINES
            .iter()
            .zip(PALETTE)
            .flat_map(|(line, color)| line.map(|p| v(p[0] as f32, p[1] as f32, p[2] as f32, color)))
            .collect();
        let picture = draw(
            r,
            &CAMERA,
            Primitive::Lines,
            &vertices,
            RasterState::default(),
        );
        let ends: Vec<(P3, P3, [f32; 4])> = vertices
            .chunks(2)
            .map(|pair| (eye(&pair[0]), eye(&pair[1]), pair[0].color))
            .collect();
        let clipped: Vec<Expected> = ends
            .iter()
            .filter_map(|&(a, b, color)| Expected::line(&CAMERA, a, b, 1.0, color))
            .collect();
        assert_eq!(clipped.len(), 3, "three lines have a visible part");
        let faults = picture.loose_line_faults(&CAMERA, &clipped, tolerance);
        assert!(faults.is_empty(), "GL_LINES: {faults:?}");
        let unclipped: Vec<Expected> = ends
            .iter()
            .map(|&(a, b, color)| Expected::segment(&CAMERA, a, b, 1.0, color))
            .collect();
        assert!(
            !picture
                .loose_line_faults(&CAMERA, &unclipped, tolerance)
                .is_empty(),
            "GL_LINES: the unclipped lines would pass too"
        );
    });
}

/// A stippled GL_LINES line that starts behind the eye, on every line-stipple path: GL counts
/// only the fragments it generates, so the pattern starts at the near-plane cut, the first
/// visible fragment (the shader path clips on the CPU to find it; the rasterizer clips before
/// it counts). The line lies in a plane through the eye, on window row 40's centre line, so
/// the oracle is exact: Bresenham's x-major fragments are the columns from floor(x_cut) to
/// floor(x_end) − 1, each lit when its stipple bit is set.
#[test]
fn line_stipple_starts_at_the_near_plane_cut() {
    use crate::raster_states::{on_both_line_stipple_paths, stipple_bit, PATTERN};
    // Window row 40's centre is y_ndc = 40.5 / 48 − 1; CAMERA adds 0.013 to y / −z.
    let slope = 40.5 / 48.0 - 1.0 - 0.013;
    let at = |x: f64, z: f64| [x, slope * -z, z];
    let (behind, end) = (at(-1.2, 0.5), at(2.4, -4.0));
    on_both_line_stipple_paths(|r, path| {
        let vertices = [behind, end].map(|p| v(p[0] as f32, p[1] as f32, p[2] as f32, WHITE));
        let state = RasterState {
            line_stipple: Some(PATTERN),
            ..RasterState::default()
        };
        let picture = draw(r, &CAMERA, Primitive::Lines, &vertices, state);
        let (cut, end) = clip_segment(eye(&vertices[0]), eye(&vertices[1]), &CAMERA.depth_planes())
            .expect("a visible part");
        let [x0, x1] = [cut, end].map(|p| CAMERA.window_xy(p)[0].floor() as u32);
        assert!(x1 > x0 + 20, "{path}: a long visible part");
        // The pixels that differ from the pattern with the counter at `phase` in column x0.
        let differing = |phase: u32| {
            let mut wrong = Vec::new();
            for y in 0..SIZE {
                for x in 0..SIZE {
                    let on_line = y == 40 && (x0..x1).contains(&x);
                    let want = on_line && stipple_bit(PATTERN, x - x0 + phase);
                    if (picture.color_at(x, y) == rgba8(WHITE)) != want {
                        wrong.push((x, y));
                    }
                }
            }
            wrong
        };
        let wrong = differing(0);
        assert!(
            wrong.is_empty(),
            "{path}: pixels {wrong:?} differ from the pattern from column {x0}"
        );
        assert!(
            !differing(1).is_empty(),
            "{path}: a counter one fragment off would pass too"
        );
    });
}

/// GL_POINTS: a point is drawn whole when its centre lies between the near and far planes,
/// even just inside them, and not at all when it lies just outside, between the eye and the
/// near plane, behind the eye (where its naive projection is inside the window) or beyond the
/// far plane. Pixel-exact squares of the point size (3 where the device has largePoints,
/// else 1) at the vertex's depth.
#[test]
fn points_are_drawn_whole_or_not_at_all_by_the_depth_of_their_centre() {
    let points: [P3; 7] = [
        [-0.5, 0.5, -1.05],
        [0.3, 0.3, -0.95],
        [0.5, -0.25, 1.0],
        [-4.0, -4.0, -9.9],
        [4.0, -3.0, -10.1],
        [2.0, 1.0, -4.0],
        [-0.2, -0.6, 2.0],
    ];
    gpu(|r| {
        let [lo, hi] = r.device().info().limits.point_size_range;
        let size = if r.device().features().large_points && (lo..=hi).contains(&3.0) {
            3.0
        } else {
            1.0
        };
        let tolerance = DepthTolerance::of(r);
        let vertices: Vec<Vertex> = points
            .iter()
            .zip(PALETTE.iter().cycle())
            .map(|(p, &c)| v(p[0] as f32, p[1] as f32, p[2] as f32, c))
            .collect();
        let state = RasterState {
            point_size: size,
            ..RasterState::default()
        };
        let picture = draw(r, &CAMERA, Primitive::Points, &vertices, state);
        let size = f64::from(size);
        let expected: Vec<Expected> = vertices
            .iter()
            .filter_map(|p| Expected::point(&CAMERA, eye(p), size, p.color))
            .collect();
        assert_eq!(expected.len(), 3, "three points lie inside the view volume");
        picture
            .compare(&CAMERA, &expected, tolerance)
            .assert_matches(&format!("GL_POINTS of size {size}"), 3);
        let unclipped: Vec<Expected> = vertices
            .iter()
            .map(|p| Expected::square(&CAMERA, eye(p), size, p.color))
            .collect();
        picture
            .compare(&CAMERA, &unclipped, tolerance)
            .assert_rejects("GL_POINTS drawn whatever their depth");
    });
}

// ---------------------------------------------------------------------------------------------
// 5. User clip planes and the near plane

/// Two eye-space clip planes across the fixtures' visible parts.
const USER_PLANES: [[f64; 4]; 2] = [[1.0, 0.5, 0.0, 0.5], [-0.3, 1.0, 0.2, 1.0]];

/// glClipPlane together with the near and far planes, on the rasterizer's path
/// (gl_ClipDistance, with shaderClipDistance) and the fragment-discard fallback (forced, and on
/// a device without the feature): exactly the part of each fixture inside all four planes, at
/// its depth. The vertices behind the eye are where the fallback's interpolated plane distances
/// could go wrong: they are interpolated in clip space, after the near-plane clip.
#[test]
fn user_clip_planes_clip_together_with_the_near_and_far_planes_on_every_path() {
    let mut clip_planes = [None; 6];
    for (slot, p) in clip_planes.iter_mut().zip(USER_PLANES) {
        *slot = Some(p.map(|c| c as f32));
    }
    let state = RasterState {
        clip_planes,
        ..RasterState::default()
    };
    let fixtures = [NEAR_TRIANGLE, NEAR_QUAD, BOTH_TRIANGLE, BOTH_POLYGON];
    crate::techniques::on_all_clip_paths(|r, path| {
        let tolerance = DepthTolerance::of(r);
        for fixture in fixtures {
            let vertices = fixture.one_color(FILL);
            let picture = draw(r, &CAMERA, fixture.primitive, &vertices, state);
            let polygon = fixture.eye_polygon();
            let expected = Expected::filled(&CAMERA, &polygon, &USER_PLANES, FILL);
            let what = format!("{} with two clip planes, {path}", fixture.name);
            let report = picture.compare(&CAMERA, &[expected], tolerance);
            report.assert_matches(&what, 20);
            // The planes cut: the picture without them is another one.
            picture
                .compare(&CAMERA, &filled(&CAMERA, &fixture), tolerance)
                .assert_rejects(&format!("{what}, planes ignored"));
        }
    });
}

// ---------------------------------------------------------------------------------------------
// 6. Depth range, and no depth clamp

/// glDepthRange(n, f) other than (0, 1), reversed too: the window depth of the clipped polygon
/// is n + (z_ndc + 1) / 2 · (f − n), on the native and the geometry-shader path, and what lies
/// beyond the far plane is clipped, not clamped (GL 1.x has no depth clamp; Ashlar never
/// enables depthClamp for GL draws, even where the device offers it).
#[test]
fn depth_range_maps_clipped_depths_and_nothing_is_clamped() {
    let fixtures = [NEAR_QUAD, FAR_TRIANGLE, BOTH_TRIANGLE, BOTH_POLYGON];
    let paths = [
        ("native", RasterState::default()),
        (
            "geometry shader",
            polygon_mode(PolygonMode::Fill, PolygonMode::Line),
        ),
    ];
    gpu(|r| {
        let clamp = r.device().features().depth_clamp;
        eprintln!("depthClamp available: {clamp} (never used for GL draws)");
        let tolerance = DepthTolerance::of(r);
        for depth_range in [[0.25, 0.75], [0.875, 0.125]] {
            let camera = Camera {
                depth_range,
                ..CAMERA
            };
            for (path, state) in paths {
                for fixture in fixtures {
                    let vertices = fixture.one_color(FILL);
                    let picture = draw(r, &camera, fixture.primitive, &vertices, state);
                    let what = format!("{} glDepthRange{depth_range:?}, {path}", fixture.name);
                    picture
                        .compare(&camera, &filled(&camera, &fixture), tolerance)
                        .assert_matches(&what, 20);
                    picture
                        .compare(&CAMERA, &filled(&CAMERA, &fixture), tolerance)
                        .assert_rejects(&format!("{what}, depth range ignored"));
                    if fixture.name.contains("far") || fixture.name.contains("both") {
                        let polygon = fixture.eye_polygon();
                        picture
                            .compare(
                                &camera,
                                &[Wrong::NotClippedAtFar.expected(&camera, &polygon)],
                                tolerance,
                            )
                            .assert_rejects(&format!("{what}, clamped at the far plane"));
                    }
                }
            }
        }
    });
}

// ---------------------------------------------------------------------------------------------
// 7. A frustum with near > far

/// glFrustum(l, r, b, t, 10, 1): legal GL (only n, f ≤ 0 and n = f are errors), the same view
/// volume as [`CAMERA`] with the depth reversed (0 at eye z = −10, 1 at −1). Here the plane
/// z_c = −w_c is the far one, so a vertex behind the eye (w_c < 0) passes it and only the
/// plane z_c = w_c removes it.
const REVERSED: Camera = Camera {
    frustum: [-9.9, 10.1, -10.13, 9.87, 10.0, 1.0],
    depth_range: [0.0, 1.0],
};

/// Every polygon-mode path under [`REVERSED`]: filled natively and through the geometry
/// shader (front fill, back line), its own edges and vertices through the shader, exactly as
/// the oracle has them. The shader must clip at both planes before it works in window space:
/// a vertex with w < 0 there projects to the wrong side of the eye.
#[test]
fn polygon_modes_clip_at_both_planes_of_a_frustum_with_near_beyond_far() {
    for fixture in FIXTURES {
        let polygon = fixture.eye_polygon();
        let reversed = clip_against(&polygon, &REVERSED.depth_planes());
        let plain = clip_against(&polygon, &CAMERA.depth_planes());
        let same = |p: &P3, q: &P3| (0..3).all(|k| (p[k] - q[k]).abs() < 1e-9);
        assert!(
            reversed.len() == plain.len() && reversed.iter().zip(&plain).all(|(p, q)| same(p, q)),
            "{}: the same visible part as under CAMERA",
            fixture.name
        );
    }
    gpu(|r| {
        let all: Vec<(Fixture, &[Wrong])> = FIXTURES.iter().map(|&f| (f, &[][..])).collect();
        check_filled(
            r,
            &REVERSED,
            &all,
            RasterState::default(),
            "near > far, native",
        );
    });
    with_overrides(shader_path(), |r| {
        let tolerance = DepthTolerance::of(r);
        for fixture in FIXTURES {
            let polygon = fixture.eye_polygon();
            let vertices = fixture.one_color(FILL);
            let modes = [
                (
                    "filled, front fill, back line",
                    polygon_mode(PolygonMode::Fill, PolygonMode::Line),
                    filled(&REVERSED, &fixture),
                ),
                (
                    "as lines",
                    polygon_mode(PolygonMode::Line, PolygonMode::Line),
                    own_edges(&REVERSED, &polygon, 1.0, FILL),
                ),
                (
                    "as 3 px points",
                    RasterState {
                        point_size: 3.0,
                        ..polygon_mode(PolygonMode::Point, PolygonMode::Point)
                    },
                    own_vertices(&REVERSED, &polygon, 3.0, FILL),
                ),
            ];
            for (mode, state, expected) in modes {
                let picture = draw(r, &REVERSED, fixture.primitive, &vertices, state);
                picture
                    .compare(&REVERSED, &expected, tolerance)
                    .assert_matches(
                        &format!("{} {mode}, near > far, geometry shader", fixture.name),
                        expected.len(),
                    );
            }
        }
    });
}
