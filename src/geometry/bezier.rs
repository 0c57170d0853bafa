//! Bézier curves and tensor-product surfaces of any order (SPEC G4, textbook 4.2.2) and GL's
//! evaluators on them: glMap1/glMap2 (domain and control points), glEvalCoord1/2,
//! glMapGrid1/2 and glEvalMesh1/2 in point, line and fill mode, with GL_AUTO_NORMAL's normals
//! from the partial derivatives.
//!
//! Both classic evaluation methods are public: [`BezierCurve::de_casteljau`] (repeated linear
//! interpolation, the stable one GL implementations use) and [`BezierCurve::bernstein`] (the
//! explicit sum over Bernstein polynomials), so each can check the other. Arithmetic is done
//! in `f64` and rounded once to the control points' `f32` type, so the two agree to the last
//! bit or so at any order.
//!
//! In GL's vocabulary the *order* of a curve is its number of control points (degree + 1).

use std::fmt::Debug;

use glam::{DVec3, DVec4, Vec2, Vec3, Vec4};
use serde::{Deserialize, Serialize};

use crate::geometry::draw::{Draw, Immediate, Vertex};
use crate::geometry::error::{grid_size, invalid, Error, Result};
use crate::geometry::mesh::{unit_or_zero, Mesh};
use crate::geometry::Primitive;
use crate::gpu::state::ShadeModel;

/// A control point type: scalars and glam vectors of up to four components.
pub trait ControlPoint: Copy + Debug + PartialEq {
    /// Number of components.
    const DIMENSION: usize;
    /// The point widened to `f64`, unused components zero.
    fn to_wide(self) -> DVec4;
    /// The point rounded back from `f64`.
    fn from_wide(wide: DVec4) -> Self;
}

impl ControlPoint for f32 {
    const DIMENSION: usize = 1;
    fn to_wide(self) -> DVec4 {
        DVec4::new(self as f64, 0.0, 0.0, 0.0)
    }
    fn from_wide(wide: DVec4) -> Self {
        wide.x as f32
    }
}

impl ControlPoint for Vec2 {
    const DIMENSION: usize = 2;
    fn to_wide(self) -> DVec4 {
        DVec4::new(self.x as f64, self.y as f64, 0.0, 0.0)
    }
    fn from_wide(wide: DVec4) -> Self {
        wide.truncate().truncate().as_vec2()
    }
}

impl ControlPoint for Vec3 {
    const DIMENSION: usize = 3;
    fn to_wide(self) -> DVec4 {
        self.as_dvec3().extend(0.0)
    }
    fn from_wide(wide: DVec4) -> Self {
        wide.truncate().as_vec3()
    }
}

impl ControlPoint for Vec4 {
    const DIMENSION: usize = 4;
    fn to_wide(self) -> DVec4 {
        self.as_dvec4()
    }
    fn from_wide(wide: DVec4) -> Self {
        wide.as_vec4()
    }
}

/// The binomial coefficient C(n, k) for k ≤ n in `f64` (exact while it fits 53 bits).
fn binomial(n: usize, k: usize) -> f64 {
    let k = k.min(n - k);
    (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
}

/// The Bernstein polynomial B_{i,n}(t) = C(n, i) tⁱ (1 − t)ⁿ⁻ⁱ; zero for i > n.
pub fn bernstein_basis(n: usize, i: usize, t: f64) -> f64 {
    if i > n {
        return 0.0;
    }
    binomial(n, i) * t.powi(i as i32) * (1.0 - t).powi((n - i) as i32)
}

/// De Casteljau's algorithm on widened points (consumes its scratch copy).
fn de_casteljau_wide(mut points: Vec<DVec4>, t: f64) -> DVec4 {
    let n = points.len();
    for level in 1..n {
        for i in 0..n - level {
            points[i] = points[i].lerp(points[i + 1], t);
        }
    }
    points.first().copied().unwrap_or(DVec4::ZERO)
}

fn bernstein_wide(points: &[DVec4], t: f64) -> DVec4 {
    let n = points.len().saturating_sub(1);
    points
        .iter()
        .enumerate()
        .map(|(i, &p)| p * bernstein_basis(n, i, t))
        .sum()
}

/// The control points of the k-th derivative (hodograph) of a Bézier curve.
fn hodograph_wide(points: &[DVec4], k: usize) -> Vec<DVec4> {
    let mut pts = points.to_vec();
    for _ in 0..k {
        if pts.len() <= 1 {
            return vec![DVec4::ZERO];
        }
        let degree = (pts.len() - 1) as f64;
        pts = pts.windows(2).map(|w| (w[1] - w[0]) * degree).collect();
    }
    pts
}

fn check_finite<P: ControlPoint>(function: &'static str, points: &[P]) -> Result<Vec<DVec4>> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let w = p.to_wide();
            if w.is_finite() {
                Ok(w)
            } else {
                Err(Error::NonFinite {
                    context: function,
                    what: format!("control point {i}"),
                    value: format!("{p:?}"),
                })
            }
        })
        .collect()
}

/// A Bézier curve over `[0, 1]`.
///
/// GL: the curve a glMap1f evaluator evaluates (textbook 4.2.2, fig. 4.8).
#[derive(Clone, Debug, PartialEq)]
pub struct BezierCurve<P> {
    points: Vec<P>,
    wide: Vec<DVec4>,
}

impl<P: ControlPoint> BezierCurve<P> {
    /// A curve through its control polygon. Errors: no points, or a non-finite one.
    pub fn new(points: Vec<P>) -> Result<Self> {
        if points.is_empty() {
            return Err(Error::EmptyControlNet {
                function: "BezierCurve::new",
                what: "polygon",
            });
        }
        let wide = check_finite("BezierCurve::new", &points)?;
        Ok(Self { points, wide })
    }

    /// The control points.
    pub fn points(&self) -> &[P] {
        &self.points
    }

    /// GL's order: the number of control points.
    pub fn order(&self) -> usize {
        self.points.len()
    }

    /// The polynomial degree, order − 1.
    pub fn degree(&self) -> usize {
        self.points.len() - 1
    }

    /// The point at `t` by de Casteljau's repeated interpolation.
    pub fn de_casteljau(&self, t: f32) -> P {
        P::from_wide(de_casteljau_wide(self.wide.clone(), t as f64))
    }

    /// The point at `t` as the sum of the control points weighted by the Bernstein
    /// polynomials. (Its binomial coefficients are exact up to order 57 and overflow `f64`
    /// beyond order ~1000; de Casteljau has no such limit.)
    pub fn bernstein(&self, t: f32) -> P {
        P::from_wide(bernstein_wide(&self.wide, t as f64))
    }

    /// The point at `t` (de Casteljau).
    pub fn evaluate(&self, t: f32) -> P {
        self.de_casteljau(t)
    }

    /// The derivative curve (hodograph): degree one lower, control points
    /// degree · (P_{i+1} − P_i); a constant curve's derivative is the zero point.
    pub fn derivative(&self) -> BezierCurve<P> {
        let wide = hodograph_wide(&self.wide, 1);
        BezierCurve {
            points: wide.iter().map(|&w| P::from_wide(w)).collect(),
            wide,
        }
    }

    /// The `k`-th derivative at `t` (`k = 0` is the point).
    pub fn derivative_at(&self, t: f32, k: usize) -> P {
        P::from_wide(self.derivative_wide(t as f64, k))
    }

    fn derivative_wide(&self, t: f64, k: usize) -> DVec4 {
        de_casteljau_wide(hodograph_wide(&self.wide, k), t)
    }

    /// The two halves at `t`, each reparametrized over `[0, 1]` (de Casteljau's subdivision):
    /// the left half's points are the first points of each interpolation level, the right
    /// half's the last ones.
    pub fn split(&self, t: f32) -> (Self, Self) {
        let t = t as f64;
        let n = self.wide.len();
        let mut level = self.wide.clone();
        let mut left = vec![level[0]];
        let mut right = vec![level[n - 1]];
        for _ in 1..n {
            level = level.windows(2).map(|w| w[0].lerp(w[1], t)).collect();
            left.push(level[0]);
            right.push(level[level.len() - 1]);
        }
        right.reverse();
        let make = |wide: Vec<DVec4>| BezierCurve {
            points: wide.iter().map(|&w| P::from_wide(w)).collect(),
            wide,
        };
        (make(left), make(right))
    }
}

/// How smoothly two curves join (textbook 4.2.2, "Folytonosság"): parametric continuity, each
/// curve on its own `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Continuity {
    /// The curves do not meet.
    None,
    /// C0: the first curve's end is the second's start.
    C0,
    /// C1: and the first derivatives there are equal.
    C1,
    /// C2: and the second derivatives are equal too.
    C2,
}

/// The continuity of the join of `first`'s end (t = 1) to `second`'s start (t = 0): the
/// highest k ≤ 2 such that the 0th…k-th derivatives agree within `tolerance` (Euclidean
/// distance, in the control points' units per parameter unitᵏ). Computed from the control
/// points: a'(1) = n(aₙ − aₙ₋₁), a''(1) = n(n − 1)(aₙ − 2aₙ₋₁ + aₙ₋₂), likewise at b's start.
pub fn continuity<P: ControlPoint>(
    first: &BezierCurve<P>,
    second: &BezierCurve<P>,
    tolerance: f32,
) -> Continuity {
    let tol = tolerance as f64;
    let agree = |k: usize| {
        first
            .derivative_wide(1.0, k)
            .distance(second.derivative_wide(0.0, k))
            <= tol
    };
    if !agree(0) {
        Continuity::None
    } else if !agree(1) {
        Continuity::C0
    } else if !agree(2) {
        Continuity::C1
    } else {
        Continuity::C2
    }
}

/// A tensor-product Bézier surface over `[0, 1]²`: `P(u, v) = Σᵢ Σⱼ Bᵢ(u) Bⱼ(v) Pᵢⱼ`.
///
/// GL: the surface a glMap2f evaluator evaluates (textbook 4.2.2, fig. 4.9).
#[derive(Clone, Debug, PartialEq)]
pub struct BezierSurface<P> {
    u_order: usize,
    v_order: usize,
    /// Row-major: `points[j * u_order + i]` is Pᵢⱼ (u index i, v index j).
    points: Vec<P>,
    wide: Vec<DVec4>,
}

impl<P: ControlPoint> BezierSurface<P> {
    /// A surface from its control net as rows of constant v: `rows[j][i]` is Pᵢⱼ, i along u —
    /// the layout of a C array `P[vorder][uorder]` given to glMap2f with ustride = one point.
    /// Errors: no rows, an empty or ragged row, a non-finite point.
    pub fn new(rows: Vec<Vec<P>>) -> Result<Self> {
        const F: &str = "BezierSurface::new";
        let first = rows.first().ok_or(Error::EmptyControlNet {
            function: F,
            what: "net",
        })?;
        let u_order = first.len();
        if u_order == 0 {
            return Err(Error::EmptyControlNet {
                function: F,
                what: "net row",
            });
        }
        if let Some((row, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != u_order) {
            return Err(Error::RaggedControlNet {
                function: F,
                row,
                len: r.len(),
                expected: u_order,
            });
        }
        let v_order = rows.len();
        let points: Vec<P> = rows.into_iter().flatten().collect();
        let wide = check_finite(F, &points)?;
        Ok(Self {
            u_order,
            v_order,
            points,
            wide,
        })
    }

    /// Number of control points along u.
    pub fn u_order(&self) -> usize {
        self.u_order
    }

    /// Number of control points along v.
    pub fn v_order(&self) -> usize {
        self.v_order
    }

    /// Control point Pᵢⱼ, if it exists.
    pub fn point(&self, i: usize, j: usize) -> Option<P> {
        (i < self.u_order && j < self.v_order).then(|| self.points[j * self.u_order + i])
    }

    /// The control points, row-major (rows of constant v).
    pub fn points(&self) -> &[P] {
        &self.points
    }

    fn row(&self, j: usize) -> &[DVec4] {
        &self.wide[j * self.u_order..(j + 1) * self.u_order]
    }

    /// ∂ᵏ/∂uᵏ ∂ˡ/∂vˡ at (u, v) by de Casteljau along u in every row, then along v.
    fn partial_wide(&self, u: f64, v: f64, ku: usize, kv: usize) -> DVec4 {
        let column: Vec<DVec4> = (0..self.v_order)
            .map(|j| de_casteljau_wide(hodograph_wide(self.row(j), ku), u))
            .collect();
        de_casteljau_wide(hodograph_wide(&column, kv), v)
    }

    /// The point at (u, v) by de Casteljau (rows along u, then the column along v).
    pub fn de_casteljau(&self, u: f32, v: f32) -> P {
        P::from_wide(self.partial_wide(u as f64, v as f64, 0, 0))
    }

    /// The point at (u, v) as the double Bernstein sum.
    pub fn bernstein(&self, u: f32, v: f32) -> P {
        let (u, v) = (u as f64, v as f64);
        let (nu, nv) = (self.u_order - 1, self.v_order - 1);
        let mut sum = DVec4::ZERO;
        for j in 0..self.v_order {
            let bv = bernstein_basis(nv, j, v);
            for (i, &p) in self.row(j).iter().enumerate() {
                sum += p * (bernstein_basis(nu, i, u) * bv);
            }
        }
        P::from_wide(sum)
    }

    /// The point at (u, v) (de Casteljau).
    pub fn evaluate(&self, u: f32, v: f32) -> P {
        self.de_casteljau(u, v)
    }

    /// ∂P/∂u at (u, v).
    pub fn partial_u(&self, u: f32, v: f32) -> P {
        P::from_wide(self.partial_wide(u as f64, v as f64, 1, 0))
    }

    /// ∂P/∂v at (u, v).
    pub fn partial_v(&self, u: f32, v: f32) -> P {
        P::from_wide(self.partial_wide(u as f64, v as f64, 0, 1))
    }

    fn scale(&self) -> f64 {
        let (lo, hi) = self.wide.iter().fold(
            (DVec4::splat(f64::INFINITY), DVec4::splat(f64::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        (hi - lo).length()
    }
}

/// The unit normal from partials returned by `partials(u, v)`, or the limit normal approached
/// from inside the patch where the cross product vanishes. See [`BezierSurface::normal`].
fn normal_with_fallback(
    u: f64,
    v: f64,
    scale: f64,
    partials: impl Fn(f64, f64) -> (DVec3, DVec3),
) -> Vec3 {
    let threshold = (scale * 1e-6).powi(2);
    let at = |u: f64, v: f64| {
        let (pu, pv) = partials(u, v);
        pu.cross(pv)
    };
    let n = at(u, v);
    if n.length() > threshold {
        return unit_or_zero(n.as_vec3());
    }
    let toward = |x: f64| {
        if x < 0.5 {
            1.0
        } else if x > 0.5 {
            -1.0
        } else {
            0.0
        }
    };
    for step in [1e-4, 1e-3, 1e-2] {
        let n = at(u + step * toward(u), v + step * toward(v));
        if n.length() > threshold {
            return unit_or_zero(n.as_vec3());
        }
    }
    Vec3::ZERO
}

impl BezierSurface<Vec3> {
    /// The unit normal ∂P/∂u × ∂P/∂v at (u, v) (GL_AUTO_NORMAL's direction). Where the cross
    /// product vanishes — a collapsed edge such as the teapot lid's apex row, or a corner with
    /// parallel tangents — the normal is taken a short way inside the patch (parameter steps of
    /// 10⁻⁴, 10⁻³, 10⁻² towards the centre), which converges to the limit normal at the
    /// degenerate point; if the surface is degenerate there too the result is zero.
    pub fn normal(&self, u: f32, v: f32) -> Vec3 {
        normal_with_fallback(u as f64, v as f64, self.scale(), |u, v| {
            (
                self.partial_wide(u, v, 1, 0).truncate(),
                self.partial_wide(u, v, 0, 1).truncate(),
            )
        })
    }
}

impl BezierSurface<Vec4> {
    /// Partials of the projected point (x, y, z) / w by the quotient rule.
    fn projected_partials(&self, u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
        let p = self.partial_wide(u, v, 0, 0);
        let pu = self.partial_wide(u, v, 1, 0);
        let pv = self.partial_wide(u, v, 0, 1);
        let w = p.w;
        let q = p.truncate() / w;
        let du = (pu.truncate() - q * pu.w) / w;
        let dv = (pv.truncate() - q * pv.w) / w;
        (q, du, dv)
    }

    /// The rational surface's point (x, y, z) / w at (u, v) (GL_MAP2_VERTEX_4).
    pub fn projected(&self, u: f32, v: f32) -> Vec3 {
        self.projected_partials(u as f64, v as f64).0.as_vec3()
    }

    /// The unit normal of the projected surface, with [`BezierSurface::<Vec3>::normal`]'s
    /// fallback.
    pub fn normal(&self, u: f32, v: f32) -> Vec3 {
        normal_with_fallback(u as f64, v as f64, self.scale(), |u, v| {
            let (_, du, dv) = self.projected_partials(u, v);
            (du, dv)
        })
    }
}

/// A one-dimensional evaluator map: a curve over the domain `[u1, u2]`.
///
/// GL: glMap1f (target, u1, u2, stride, order, points).
#[derive(Clone, Debug, PartialEq)]
pub struct Map1<P> {
    /// Domain start (maps to the first control point).
    pub u1: f32,
    /// Domain end (maps to the last control point).
    pub u2: f32,
    /// The curve; its order is the map's order.
    pub curve: BezierCurve<P>,
}

impl<P: ControlPoint> Map1<P> {
    /// Errors: `u1 = u2` or non-finite (GL_INVALID_VALUE), an empty or non-finite control
    /// polygon.
    pub fn new(u1: f32, u2: f32, points: Vec<P>) -> Result<Self> {
        check_domain("glMap1", "u1", "u2", u1, u2)?;
        Ok(Self {
            u1,
            u2,
            curve: BezierCurve::new(points)?,
        })
    }

    fn t(&self, u: f32) -> f32 {
        (u - self.u1) / (self.u2 - self.u1)
    }

    /// The map at domain value `u`.
    pub fn evaluate(&self, u: f32) -> P {
        self.curve.evaluate(self.t(u))
    }

    /// d/du at domain value `u` (the curve's derivative divided by the domain length).
    pub fn derivative(&self, u: f32) -> P {
        let d = self.curve.derivative_wide(self.t(u) as f64, 1);
        P::from_wide(d / (self.u2 - self.u1) as f64)
    }
}

/// A two-dimensional evaluator map: a surface over `[u1, u2] × [v1, v2]`.
///
/// GL: glMap2f (target, u1, u2, ustride, uorder, v1, v2, vstride, vorder, points).
#[derive(Clone, Debug, PartialEq)]
pub struct Map2<P> {
    /// u domain start.
    pub u1: f32,
    /// u domain end.
    pub u2: f32,
    /// v domain start.
    pub v1: f32,
    /// v domain end.
    pub v2: f32,
    /// The surface; its orders are the map's orders.
    pub surface: BezierSurface<P>,
}

fn check_domain(
    function: &'static str,
    p1: &'static str,
    p2: &'static str,
    a: f32,
    b: f32,
) -> Result<()> {
    if !a.is_finite() {
        return Err(invalid(function, p1, a, "a finite number"));
    }
    if !b.is_finite() || a == b {
        return Err(invalid(
            function,
            p2,
            b,
            "a finite number different from the domain start",
        ));
    }
    Ok(())
}

impl<P: ControlPoint> Map2<P> {
    /// `rows[j][i]` as for [`BezierSurface::new`]. Errors: an empty domain (GL_INVALID_VALUE),
    /// an empty, ragged or non-finite control net.
    pub fn new(u1: f32, u2: f32, v1: f32, v2: f32, rows: Vec<Vec<P>>) -> Result<Self> {
        check_domain("glMap2", "u1", "u2", u1, u2)?;
        check_domain("glMap2", "v1", "v2", v1, v2)?;
        Ok(Self {
            u1,
            u2,
            v1,
            v2,
            surface: BezierSurface::new(rows)?,
        })
    }

    fn st(&self, u: f32, v: f32) -> (f32, f32) {
        (
            (u - self.u1) / (self.u2 - self.u1),
            (v - self.v1) / (self.v2 - self.v1),
        )
    }

    /// The map at domain point (u, v).
    pub fn evaluate(&self, u: f32, v: f32) -> P {
        let (s, t) = self.st(u, v);
        self.surface.evaluate(s, t)
    }

    /// ∂/∂u at (u, v) in domain units.
    pub fn partial_u(&self, u: f32, v: f32) -> P {
        let (s, t) = self.st(u, v);
        P::from_wide(
            self.surface.partial_wide(s as f64, t as f64, 1, 0) / (self.u2 - self.u1) as f64,
        )
    }

    /// ∂/∂v at (u, v) in domain units.
    pub fn partial_v(&self, u: f32, v: f32) -> P {
        let (s, t) = self.st(u, v);
        P::from_wide(
            self.surface.partial_wide(s as f64, t as f64, 0, 1) / (self.v2 - self.v1) as f64,
        )
    }
}

impl Map2<Vec3> {
    /// GL_AUTO_NORMAL's normal ∂P/∂u × ∂P/∂v in domain units, normalized (reversing a domain
    /// reverses it), with [`BezierSurface::<Vec3>::normal`]'s fallback.
    pub fn normal(&self, u: f32, v: f32) -> Vec3 {
        let (s, t) = self.st(u, v);
        let flip = (self.u2 - self.u1).signum() * (self.v2 - self.v1).signum();
        self.surface.normal(s, t) * flip
    }
}

impl Map2<Vec4> {
    /// The projected normal in domain units, as [`Map2::<Vec3>::normal`].
    pub fn normal(&self, u: f32, v: f32) -> Vec3 {
        let (s, t) = self.st(u, v);
        let flip = (self.u2 - self.u1).signum() * (self.v2 - self.v1).signum();
        self.surface.normal(s, t) * flip
    }
}

/// The evaluated vertex map of a 1D evaluator.
#[derive(Clone, Debug, PartialEq)]
pub enum VertexMap1 {
    /// GL_MAP1_VERTEX_3.
    Vertex3(Map1<Vec3>),
    /// GL_MAP1_VERTEX_4 (homogeneous; vertices are (x, y, z) / w).
    Vertex4(Map1<Vec4>),
}

/// The evaluated vertex map of a 2D evaluator.
#[derive(Clone, Debug, PartialEq)]
pub enum VertexMap2 {
    /// GL_MAP2_VERTEX_3.
    Vertex3(Map2<Vec3>),
    /// GL_MAP2_VERTEX_4 (homogeneous; vertices are (x, y, z) / w).
    Vertex4(Map2<Vec4>),
}

/// An evenly spaced grid over a 1D domain: `un` steps from `u1` to `u2`.
///
/// GL: glMapGrid1f.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapGrid1 {
    /// Number of steps.
    pub un: i32,
    /// Grid start.
    pub u1: f32,
    /// Grid end.
    pub u2: f32,
}

impl MapGrid1 {
    /// Errors: `un` < 1 (GL_INVALID_VALUE), non-finite ends.
    pub fn new(un: i32, u1: f32, u2: f32) -> Result<Self> {
        grid_check("glMapGrid1", "un", un, "u1", u1, "u2", u2)?;
        Ok(Self { un, u1, u2 })
    }

    /// The domain value of grid index `i`; index `un` is `u2` exactly, as GL specifies.
    pub fn u(&self, i: i32) -> f32 {
        grid_value(i, self.un, self.u1, self.u2)
    }
}

fn grid_value(i: i32, n: i32, a: f32, b: f32) -> f32 {
    if i == n {
        b
    } else {
        a + i as f32 * (b - a) / n as f32
    }
}

fn grid_check(
    function: &'static str,
    pn: &'static str,
    n: i32,
    p1: &'static str,
    a: f32,
    p2: &'static str,
    b: f32,
) -> Result<()> {
    if n < 1 {
        return Err(invalid(function, pn, n, "an integer ≥ 1"));
    }
    if !a.is_finite() {
        return Err(invalid(function, p1, a, "a finite number"));
    }
    if !b.is_finite() {
        return Err(invalid(function, p2, b, "a finite number"));
    }
    Ok(())
}

/// An evenly spaced grid over a 2D domain.
///
/// GL: glMapGrid2f.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapGrid2 {
    /// Steps along u.
    pub un: i32,
    /// u start.
    pub u1: f32,
    /// u end.
    pub u2: f32,
    /// Steps along v.
    pub vn: i32,
    /// v start.
    pub v1: f32,
    /// v end.
    pub v2: f32,
}

impl MapGrid2 {
    /// Errors: `un` or `vn` < 1 (GL_INVALID_VALUE), non-finite ends.
    pub fn new(un: i32, u1: f32, u2: f32, vn: i32, v1: f32, v2: f32) -> Result<Self> {
        grid_check("glMapGrid2", "un", un, "u1", u1, "u2", u2)?;
        grid_check("glMapGrid2", "vn", vn, "v1", v1, "v2", v2)?;
        Ok(Self {
            un,
            u1,
            u2,
            vn,
            v1,
            v2,
        })
    }

    /// The domain point of grid indices (i, j).
    pub fn uv(&self, i: i32, j: i32) -> (f32, f32) {
        (
            grid_value(i, self.un, self.u1, self.u2),
            grid_value(j, self.vn, self.v1, self.v2),
        )
    }
}

impl Default for MapGrid1 {
    /// GL's initial grid: one step over [0, 1].
    fn default() -> Self {
        Self {
            un: 1,
            u1: 0.0,
            u2: 1.0,
        }
    }
}

impl Default for MapGrid2 {
    /// GL's initial grid: one step over [0, 1]².
    fn default() -> Self {
        Self {
            un: 1,
            u1: 0.0,
            u2: 1.0,
            vn: 1,
            v1: 0.0,
            v2: 1.0,
        }
    }
}

/// How glEvalMesh connects the grid.
///
/// GL: glEvalMesh1/2's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EvalMode {
    /// GL_POINT.
    Point,
    /// GL_LINE: line strips along the grid lines.
    Line,
    /// GL_FILL (2D only): one quad strip per grid row.
    Fill,
}

/// GL's 1D evaluator state: the enabled maps and the grid. A `None` map is disabled.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Evaluator1 {
    /// GL_MAP1_VERTEX_3 / GL_MAP1_VERTEX_4: without it glEvalCoord1 emits no vertex.
    pub vertex: Option<VertexMap1>,
    /// GL_MAP1_NORMAL.
    pub normal: Option<Map1<Vec3>>,
    /// GL_MAP1_COLOR_4.
    pub color: Option<Map1<Vec4>>,
    /// GL_MAP1_TEXTURE_COORD_2.
    pub tex_coord: Option<Map1<Vec2>>,
    /// GL: glMapGrid1f.
    pub grid: MapGrid1,
}

impl Evaluator1 {
    /// Evaluates the enabled maps at `u` and issues them as the current attributes and a
    /// vertex.
    ///
    /// GL: glEvalCoord1f.
    pub fn eval_coord(&self, gl: &mut Immediate, u: f32) {
        if let Some(m) = &self.color {
            gl.color(m.evaluate(u));
        }
        if let Some(m) = &self.normal {
            gl.normal(m.evaluate(u));
        }
        if let Some(m) = &self.tex_coord {
            gl.tex_coord(m.evaluate(u));
        }
        match &self.vertex {
            Some(VertexMap1::Vertex3(m)) => gl.vertex(m.evaluate(u)),
            Some(VertexMap1::Vertex4(m)) => {
                let p = m.evaluate(u);
                gl.vertex(p.truncate() / p.w);
            }
            None => {}
        }
    }

    /// glEvalCoord1 at grid index `i`.
    ///
    /// GL: glEvalPoint1.
    pub fn eval_point(&self, gl: &mut Immediate, i: i32) {
        self.eval_coord(gl, self.grid.u(i));
    }

    /// Records the grid from index `i1` to `i2` as one line strip or a set of points.
    /// Errors: GL_FILL, which 1D meshes do not have.
    ///
    /// GL: glEvalMesh1.
    pub fn eval_mesh_into(
        &self,
        gl: &mut Immediate,
        mode: EvalMode,
        i1: i32,
        i2: i32,
    ) -> Result<()> {
        let primitive = match mode {
            EvalMode::Point => Primitive::Points,
            EvalMode::Line => Primitive::LineStrip,
            EvalMode::Fill => {
                return Err(invalid(
                    "glEvalMesh1",
                    "mode",
                    "GL_FILL",
                    "GL_POINT or GL_LINE",
                ))
            }
        };
        grid_size(
            "glEvalMesh1",
            "i2 − i1",
            i64::from(i2) - i64::from(i1),
            0,
            1,
        )?;
        gl.begin(primitive);
        for i in i1..=i2 {
            self.eval_point(gl, i);
        }
        gl.end();
        Ok(())
    }

    /// [`Evaluator1::eval_mesh_into`] on a fresh recorder.
    ///
    /// GL: glEvalMesh1.
    pub fn eval_mesh(&self, mode: EvalMode, i1: i32, i2: i32) -> Result<Vec<Draw>> {
        let mut gl = Immediate::new();
        self.eval_mesh_into(&mut gl, mode, i1, i2)?;
        gl.finish()
    }

    /// The line or point mesh of [`Evaluator1::eval_mesh`].
    ///
    /// GL: glEvalMesh1.
    pub fn mesh(&self, mode: EvalMode, i1: i32, i2: i32) -> Result<Mesh> {
        Mesh::from_draws(&self.eval_mesh(mode, i1, i2)?, ShadeModel::Smooth)
    }
}

/// GL's 2D evaluator state: the enabled maps, GL_AUTO_NORMAL and the grid.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Evaluator2 {
    /// GL_MAP2_VERTEX_3 / GL_MAP2_VERTEX_4: without it glEvalCoord2 emits no vertex.
    pub vertex: Option<VertexMap2>,
    /// GL_MAP2_NORMAL (ignored while `auto_normal` is on and a vertex map exists).
    pub normal: Option<Map2<Vec3>>,
    /// GL_MAP2_COLOR_4.
    pub color: Option<Map2<Vec4>>,
    /// GL_MAP2_TEXTURE_COORD_2.
    pub tex_coord: Option<Map2<Vec2>>,
    /// GL: glEnable(GL_AUTO_NORMAL): normals from the vertex map's partial derivatives,
    /// normalized here (GL leaves that to GL_NORMALIZE), with the degenerate-point fallback of
    /// [`BezierSurface::<Vec3>::normal`].
    pub auto_normal: bool,
    /// GL: glMapGrid2f.
    pub grid: MapGrid2,
}

impl Evaluator2 {
    /// An evaluator with only a 3-component vertex map, auto normals on.
    pub fn with_vertex_map(map: Map2<Vec3>) -> Self {
        Self {
            vertex: Some(VertexMap2::Vertex3(map)),
            auto_normal: true,
            ..Self::default()
        }
    }

    /// The vertex glEvalCoord2 would emit at (u, v) (GL's initial current attributes where no
    /// map applies), or `None` without a vertex map.
    pub fn evaluate(&self, u: f32, v: f32) -> Option<Vertex> {
        let mut gl = Immediate::new();
        gl.begin(Primitive::Points);
        self.eval_coord(&mut gl, u, v);
        gl.end();
        gl.finish()
            .ok()?
            .into_iter()
            .next()
            .and_then(|d| d.vertices.first().copied())
    }

    /// Evaluates the enabled maps at (u, v) and issues them as the current attributes and a
    /// vertex.
    ///
    /// GL: glEvalCoord2f.
    pub fn eval_coord(&self, gl: &mut Immediate, u: f32, v: f32) {
        if let Some(m) = &self.color {
            gl.color(m.evaluate(u, v));
        }
        match (&self.vertex, self.auto_normal) {
            (Some(VertexMap2::Vertex3(m)), true) => gl.normal(m.normal(u, v)),
            (Some(VertexMap2::Vertex4(m)), true) => gl.normal(m.normal(u, v)),
            _ => {
                if let Some(m) = &self.normal {
                    gl.normal(m.evaluate(u, v));
                }
            }
        }
        if let Some(m) = &self.tex_coord {
            gl.tex_coord(m.evaluate(u, v));
        }
        match &self.vertex {
            Some(VertexMap2::Vertex3(m)) => gl.vertex(m.evaluate(u, v)),
            Some(VertexMap2::Vertex4(m)) => {
                let p = m.evaluate(u, v);
                gl.vertex(p.truncate() / p.w);
            }
            None => {}
        }
    }

    /// glEvalCoord2 at grid indices (i, j).
    ///
    /// GL: glEvalPoint2.
    pub fn eval_point(&self, gl: &mut Immediate, i: i32, j: i32) {
        let (u, v) = self.grid.uv(i, j);
        self.eval_coord(gl, u, v);
    }

    /// Records the grid block `i1..=i2` × `j1..=j2` as GL does: GL_FILL one quad strip per row
    /// j (vertices (i, j), (i, j + 1) for each i), GL_LINE line strips along every row and
    /// then every column, GL_POINT all points.
    ///
    /// Errors: a block of more than [`crate::geometry::error::MAX_GRID_VERTICES`] points.
    ///
    /// GL: glEvalMesh2.
    pub fn eval_mesh_into(
        &self,
        gl: &mut Immediate,
        mode: EvalMode,
        i1: i32,
        i2: i32,
        j1: i32,
        j2: i32,
    ) -> Result<()> {
        grid_size(
            "glEvalMesh2",
            "(i2 − i1) × (j2 − j1)",
            i64::from(i2) - i64::from(i1),
            i64::from(j2) - i64::from(j1),
            1,
        )?;
        match mode {
            EvalMode::Fill => {
                for j in j1..j2 {
                    gl.begin(Primitive::QuadStrip);
                    for i in i1..=i2 {
                        self.eval_point(gl, i, j);
                        self.eval_point(gl, i, j + 1);
                    }
                    gl.end();
                }
            }
            EvalMode::Line => {
                for j in j1..=j2 {
                    gl.begin(Primitive::LineStrip);
                    for i in i1..=i2 {
                        self.eval_point(gl, i, j);
                    }
                    gl.end();
                }
                for i in i1..=i2 {
                    gl.begin(Primitive::LineStrip);
                    for j in j1..=j2 {
                        self.eval_point(gl, i, j);
                    }
                    gl.end();
                }
            }
            EvalMode::Point => {
                gl.begin(Primitive::Points);
                for j in j1..=j2 {
                    for i in i1..=i2 {
                        self.eval_point(gl, i, j);
                    }
                }
                gl.end();
            }
        }
        Ok(())
    }

    /// [`Evaluator2::eval_mesh_into`] on a fresh recorder.
    ///
    /// GL: glEvalMesh2.
    pub fn eval_mesh(
        &self,
        mode: EvalMode,
        i1: i32,
        i2: i32,
        j1: i32,
        j2: i32,
    ) -> Result<Vec<Draw>> {
        let mut gl = Immediate::new();
        self.eval_mesh_into(&mut gl, mode, i1, i2, j1, j2)?;
        gl.finish()
    }

    /// The mesh of [`Evaluator2::eval_mesh`]: triangles for GL_FILL (counter-clockwise front
    /// is GL's: glEvalMesh2's quads run (i, j) → (i, j + 1) → (i + 1, j + 1), clockwise in the
    /// (u, v) plane, so their front faces away from ∂P/∂u × ∂P/∂v), lines or points otherwise.
    ///
    /// GL: glEvalMesh2.
    pub fn mesh(&self, mode: EvalMode, i1: i32, i2: i32, j1: i32, j2: i32) -> Result<Mesh> {
        Mesh::from_draws(&self.eval_mesh(mode, i1, i2, j1, j2)?, ShadeModel::Smooth)
    }
}
