//! Quaternions (3.3) on top of glam's `Quat`: glam supplies the product (3.39), conjugate,
//! norm, `from_axis_angle` and friends; this module adds what it lacks — the general inverse
//! (3.42), log/exp/pow (3.49–3.51), the sandwich rotation of a point (3.52) and composition
//! (3.53), matrix conversion for non-unit quaternions (3.54) and back by the stable branch
//! (3.56–3.61), slerp with a documented near-parallel fallback (3.63), squad over a key
//! sequence (3.64–3.65), and the rotation from one vector to another as a quaternion (3.66)
//! and as a matrix (3.67–3.68) with the antiparallel case.
//!
//! glam's `Quat` is (x, y, z, w) = (q_v, q_w) in the textbook's notation.

use std::f32::consts::PI;

use glam::{Mat3, Quat, Vec3};

use super::affine::try_normalize;
use super::error::{Error, Result};

/// Below this angle between two unit quaternions (on the 4D sphere, half the rotation angle
/// between them) [`slerp`] uses the normalised linear interpolation.
///
/// At φ = 0 the sin formula is 0/0; below this angle the cheaper nlerp differs from it by
/// O(φ³), under 1e-9 here, far below single-precision resolution. Textbook (3.63).
pub const NLERP_ANGLE: f32 = 1e-3;

/// The multiplicative inverse `q⁻¹ = q* / n(q)²`. For a unit quaternion this is the
/// conjugate, which is all glam's `Quat::inverse` computes.
///
/// Textbook (3.42). An error for the zero quaternion or non-finite input.
pub fn try_quat_inverse(q: Quat) -> Result<Quat> {
    if !q.is_finite() {
        return Err(Error::NotFinite { what: "quaternion" });
    }
    let largest = largest_component(q);
    if largest == 0.0 {
        return Err(Error::ZeroQuaternion { what: "quaternion" });
    }
    // q⁻¹ = (q/k)* / (n(q/k)² k): scaling by the largest component k keeps the squared norm
    // from overflowing or underflowing.
    let scaled = q / largest;
    let inverse = scaled.conjugate() / (scaled.length_squared() * largest);
    if !inverse.is_finite() {
        return Err(Error::NotFinite {
            what: "quaternion inverse (beyond the f32 range)",
        });
    }
    Ok(inverse)
}

/// The largest |component| of q.
fn largest_component(q: Quat) -> f32 {
    q.xyz().abs().max_element().max(q.w.abs())
}

/// The logarithm: for a unit quaternion `q = (sin φ u, cos φ) = e^{φu}`, `log q = (φ u, 0)`
/// (3.50), with φ = atan2(|q_v|, q_w) ∈ [0, π]. For a non-unit quaternion the real part is
/// `ln n(q)`, so that `quat_exp(quat_log(q)) = q` for every non-zero q.
///
/// `log(−1)` is π times any unit vector; this returns (π, 0, 0, 0). The zero quaternion gives
/// (0, 0, 0, −∞), NaN gives NaN.
///
/// Textbook (3.50).
pub fn quat_log(q: Quat) -> Quat {
    let v = q.xyz();
    let v_len = v.length();
    let phi = v_len.atan2(q.w);
    let vector = if v_len > 0.0 {
        v * (phi / v_len)
    } else if q.w >= 0.0 {
        Vec3::ZERO
    } else {
        Vec3::new(PI, 0.0, 0.0)
    };
    Quat::from_xyzw(vector.x, vector.y, vector.z, q.length().ln())
}

/// The exponential: for a pure quaternion `(φ u, 0)`, `e^{φu} = (sin φ u, cos φ)` (3.49); a
/// real part w scales the result by e^w. Inverse of [`quat_log`].
///
/// Textbook (3.49).
pub fn quat_exp(q: Quat) -> Quat {
    let v = q.xyz();
    let phi = v.length();
    // sin φ / φ by its series near 0, where the quotient would be 0/0.
    let sinc = if phi > 1e-4 {
        phi.sin() / phi
    } else {
        1.0 - phi * phi / 6.0
    };
    let scale = q.w.exp();
    let xyz = v * (sinc * scale);
    Quat::from_xyzw(xyz.x, xyz.y, xyz.z, phi.cos() * scale)
}

/// The power `q^t = e^{t log q}`; for a unit quaternion `(sin(φt) u, cos(φt))`, the rotation
/// by t times the angle about the same axis.
///
/// Textbook (3.51).
pub fn quat_pow(q: Quat, t: f32) -> Quat {
    quat_exp(quat_log(q) * t)
}

/// Rotates the point (or vector) `p` by the sandwich product `q p̂ q⁻¹`, with p̂ = (p, 0): a
/// rotation by 2φ about u for q = (sin φ u, cos φ). Any non-zero multiple of q gives the same
/// rotation, so q need not be unit; the zero quaternion gives NaN.
///
/// Textbook (3.52). glam's `Quat::mul_vec3` is the same rotation for unit q, optimised.
pub fn rotate_point(q: Quat, p: Vec3) -> Vec3 {
    let p_hat = Quat::from_xyzw(p.x, p.y, p.z, 0.0);
    // q⁻¹ = q*/n², applied after the products so a single division suffices.
    (q * p_hat * q.conjugate()).xyz() / q.length_squared()
}

/// The rotation `first` followed by `then`: `c = then · first`, since
/// `then (first p first*) then* = (then first) p (then first)*`.
///
/// Textbook (3.53).
pub fn compose(first: Quat, then: Quat) -> Quat {
    then * first
}

/// The rotation matrix M^q of any non-zero quaternion, with `s = 2 / n(q)²` (3.54; the seed
/// prints `2/n(q)` with n the norm, but the quotient must be by the squared norm, as 3.57
/// uses it). For a unit quaternion this is (3.55), glam's `Mat3::from_quat`, which assumes
/// a unit input.
///
/// Textbook (3.54)–(3.55). An error for the zero quaternion or non-finite input.
pub fn try_quat_to_mat3(q: Quat) -> Result<Mat3> {
    if !q.is_finite() {
        return Err(Error::NotFinite { what: "quaternion" });
    }
    let largest = largest_component(q);
    if largest == 0.0 {
        return Err(Error::ZeroQuaternion { what: "quaternion" });
    }
    // M^q does not depend on the scale of q; dividing by the largest component first keeps
    // the squared norm away from overflow and underflow.
    let q = q / largest;
    let s = 2.0 / q.length_squared();
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    // Columns of M^q (glam is column-major); row i of column j is m_ij of (3.54).
    Ok(Mat3::from_cols(
        Vec3::new(
            1.0 - s * (y * y + z * z),
            s * (x * y + w * z),
            s * (x * z - w * y),
        ),
        Vec3::new(
            s * (x * y - w * z),
            1.0 - s * (x * x + z * z),
            s * (y * z + w * x),
        ),
        Vec3::new(
            s * (x * z + w * y),
            s * (y * z - w * x),
            1.0 - s * (x * x + y * y),
        ),
    ))
}

/// The unit quaternion of a rotation matrix, by the numerically stable branch: with
/// `m_ii = t + 2q_i²` and `u = m₀₀ + m₁₁ + m₂₂ = t + 2q_w²` (3.59–3.60, t = q_w² − q_x² −
/// q_y² − q_z²) the largest of m₀₀, m₁₁, m₂₂, u tells which component of q is largest. That one
/// comes from its square in (3.61) — at least 1/4, so its square root is never tiny — and the
/// others are divided by it: q_w·q_i from the differences of (3.56), q_i·q_j (i ≠ j) from the
/// sums `m_ij + m_ji = 4 q_i q_j` of the same entries (the seed leaves the sums implicit).
///
/// The result has its largest component positive (q and −q are the same rotation) and is
/// normalised. `m` must be a rotation; for other finite matrices the result is a unit
/// quaternion of no particular meaning. An error for NaN or infinite entries.
///
/// Textbook (3.56)–(3.61).
pub fn try_quat_from_mat3(m: Mat3) -> Result<Quat> {
    if !m.is_finite() {
        return Err(Error::NotFinite {
            what: "rotation matrix",
        });
    }
    let e = |i: usize, j: usize| m.col(j)[i];
    let (m00, m11, m22) = (e(0, 0), e(1, 1), e(2, 2));
    let u = m00 + m11 + m22;
    // With m₃₃ = 1, every square root below has an argument ≥ 1 in its branch, for any finite
    // matrix: no NaN and no division by a small number.
    let q = if u >= m00 && u >= m11 && u >= m22 {
        let w4 = 2.0 * (u + 1.0).sqrt(); // 4 q_w
        Quat::from_xyzw(
            (e(2, 1) - e(1, 2)) / w4,
            (e(0, 2) - e(2, 0)) / w4,
            (e(1, 0) - e(0, 1)) / w4,
            0.25 * w4,
        )
    } else if m00 >= m11 && m00 >= m22 {
        let x4 = 2.0 * (1.0 + m00 - m11 - m22).sqrt(); // 4 q_x
        Quat::from_xyzw(
            0.25 * x4,
            (e(0, 1) + e(1, 0)) / x4,
            (e(0, 2) + e(2, 0)) / x4,
            (e(2, 1) - e(1, 2)) / x4,
        )
    } else if m11 >= m22 {
        let y4 = 2.0 * (1.0 - m00 + m11 - m22).sqrt(); // 4 q_y
        Quat::from_xyzw(
            (e(0, 1) + e(1, 0)) / y4,
            0.25 * y4,
            (e(1, 2) + e(2, 1)) / y4,
            (e(0, 2) - e(2, 0)) / y4,
        )
    } else {
        let z4 = 2.0 * (1.0 - m00 - m11 + m22).sqrt(); // 4 q_z
        Quat::from_xyzw(
            (e(0, 2) + e(2, 0)) / z4,
            (e(1, 2) + e(2, 1)) / z4,
            0.25 * z4,
            (e(1, 0) - e(0, 1)) / z4,
        )
    };
    Ok(q.normalize())
}

/// The angle φ between two unit quaternions as 4D vectors, `2 atan2(|q − r|, |q + r|)`:
/// unlike `acos(q·r)` it keeps full accuracy when q ≈ ±r.
fn arc_angle(q: Quat, r: Quat) -> f32 {
    2.0 * (q - r).length().atan2((q + r).length())
}

/// Slerp along the great arc from q to r as given, without choosing the shorter of q, −q.
fn slerp_arc(q: Quat, r: Quat, t: f32) -> Quat {
    let phi = arc_angle(q, r);
    if phi < NLERP_ANGLE {
        return (q * (1.0 - t) + r * t).normalize();
    }
    if PI - phi < NLERP_ANGLE {
        // q ≈ −r: every great circle through them is a shortest arc; the plane is undefined.
        // Take the rotation's shortest path instead (the caller's curve has no continuous
        // choice here anyway).
        return slerp(q, r, t);
    }
    let s = phi.sin();
    q * ((phi * (1.0 - t)).sin() / s) + r * ((phi * t).sin() / s)
}

/// Spherical linear interpolation of unit quaternions,
/// `slerp(q, r, t) = sin(φ(1−t))/sin φ · q + sin(φt)/sin φ · r` with cos φ = q·r (3.63, as
/// corrected in SPEC: the seed prints φ(q−t)). It takes the shortest arc: r is replaced by
/// −r (the same rotation) when q·r < 0. Below [`NLERP_ANGLE`] it falls back to the normalised
/// lerp. The angle is computed as `2 atan2(|q − r|, |q + r|)`, accurate at every angle, where
/// glam's `Quat::slerp` uses an approximate acos.
///
/// q and r should be unit; t outside [0, 1] extrapolates along the same circle. NaN input
/// gives NaN.
///
/// Textbook (3.62)–(3.63).
pub fn slerp(q: Quat, r: Quat, t: f32) -> Quat {
    let r = if q.dot(r) < 0.0 { -r } else { r };
    slerp_arc(q, r, t)
}

/// The tangent quaternion a_i of squad at key `current` between `previous` and `next`:
/// `a_i = q_i exp(−(log(q_i⁻¹ q_{i−1}) + log(q_i⁻¹ q_{i+1})) / 4)`.
///
/// Keys should be unit. Each relative rotation q_i⁻¹ q_{i±1} is taken with a non-negative
/// real part (the short way round), whatever the signs of the keys.
///
/// Textbook (3.64).
pub fn squad_tangent(previous: Quat, current: Quat, next: Quat) -> Quat {
    let inv = current.conjugate();
    let short = |q: Quat| if q.w < 0.0 { -q } else { q };
    let to_prev = quat_log(short(inv * previous));
    let to_next = quat_log(short(inv * next));
    let mut sum = to_prev + to_next;
    // The keys are unit, so the logs are pure; drop the rounding left in the real part.
    sum.w = 0.0;
    (current * quat_exp(sum * -0.25)).normalize()
}

/// Spherical cubic interpolation between keys q_i and q_{i+1} with tangents a_i and a_{i+1}:
/// `squad = slerp(slerp(q_i, q_{i+1}, t), slerp(a_i, a_{i+1}, t), 2t(1−t))` (3.65).
///
/// The slerps here follow the arcs as given (no sign flips, which would make the curve jump
/// where a dot product changes sign): pass keys with `q_i · q_{i+1} ≥ 0`, as [`QuatSpline`]
/// arranges.
///
/// Textbook (3.65).
pub fn squad(q_i: Quat, q_next: Quat, a_i: Quat, a_next: Quat, t: f32) -> Quat {
    slerp_arc(
        slerp_arc(q_i, q_next, t),
        slerp_arc(a_i, a_next, t),
        2.0 * t * (1.0 - t),
    )
}

/// A squad spline through key orientations q_0 … q_n, one unit of parameter per segment.
///
/// Construction normalises the keys and flips the sign of each key whose dot product with
/// the previous one is negative (the same rotation), so every segment takes the short way;
/// [`QuatSpline::keys`] returns these aligned keys. The inner tangents follow (3.64). The two
/// end keys have no neighbour on one side and are their own tangents (a_0 = q_0,
/// a_n = q_n), so the curve leaves q_0 and arrives at q_n with the velocity of plain slerp on
/// the end segments; with two keys the spline is exactly slerp.
///
/// Textbook (3.64)–(3.65).
#[derive(Clone, Debug, PartialEq)]
pub struct QuatSpline {
    keys: Vec<Quat>,
    tangents: Vec<Quat>,
}

impl QuatSpline {
    /// A spline through `keys` (at least two, each finite and non-zero), with the tangents
    /// a_i of (3.64).
    pub fn new(keys: &[Quat]) -> Result<Self> {
        if keys.len() < 2 {
            return Err(Error::TooFewKeys {
                what: "squad spline",
                given: keys.len(),
                expected: 2,
            });
        }
        let mut aligned: Vec<Quat> = Vec::with_capacity(keys.len());
        for &key in keys {
            if !key.is_finite() {
                return Err(Error::NotFinite { what: "squad key" });
            }
            let largest = largest_component(key);
            if largest == 0.0 {
                return Err(Error::ZeroQuaternion { what: "squad key" });
            }
            let mut key = (key / largest).normalize();
            if let Some(&previous) = aligned.last() {
                if previous.dot(key) < 0.0 {
                    key = -key;
                }
            }
            aligned.push(key);
        }
        let last = aligned.len() - 1;
        let tangents = (0..aligned.len())
            .map(|i| {
                if i == 0 || i == last {
                    aligned[i]
                } else {
                    squad_tangent(aligned[i - 1], aligned[i], aligned[i + 1])
                }
            })
            .collect();
        Ok(Self {
            keys: aligned,
            tangents,
        })
    }

    /// The keys q_i of (3.64)–(3.65), normalised and sign-aligned.
    pub fn keys(&self) -> &[Quat] {
        &self.keys
    }

    /// The tangent quaternions a_i of (3.64), one per key.
    pub fn tangents(&self) -> &[Quat] {
        &self.tangents
    }

    /// Number of segments, n for keys q_0 … q_n; each is one squad (3.65).
    pub fn segment_count(&self) -> usize {
        self.keys.len() - 1
    }

    /// The orientation at `t` ∈ [0, n]: segment ⌊t⌋ at local parameter t − ⌊t⌋, so t = i is
    /// key i. t is clamped to [0, n]; NaN gives NaN.
    ///
    /// Textbook (3.65).
    pub fn evaluate(&self, t: f32) -> Quat {
        let n = self.segment_count();
        let t = t.clamp(0.0, n as f32);
        // NaN becomes 0 in the cast; the NaN then survives in `local`.
        let i = (t.floor() as usize).min(n - 1);
        let local = t - i as f32;
        squad(
            self.keys[i],
            self.keys[i + 1],
            self.tangents[i],
            self.tangents[i + 1],
            local,
        )
    }
}

/// Squad through `keys` evaluated at `t` ∈ [0, n]; see [`QuatSpline`], which to prefer when
/// evaluating the same keys more than once.
///
/// Textbook (3.64)–(3.65).
pub fn squad_keys(keys: &[Quat], t: f32) -> Result<Quat> {
    Ok(QuatSpline::new(keys)?.evaluate(t))
}

/// An axis perpendicular to s for a half turn taking s to −s: the direction of s × t made
/// exactly perpendicular to s, so that the half turn followed by the short rotation from −s to
/// t is the minimal rotation about s × t. When s × t vanishes (t = −s exactly) any
/// perpendicular axis will do and, as the textbook says, it is the cross product of s with a
/// vector not parallel to s: the coordinate axis least parallel to it.
fn half_turn_axis(s: Vec3, t: Vec3) -> Vec3 {
    let w = s.cross(t);
    let w = w - s * w.dot(s);
    let largest = w.abs().max_element();
    if largest > 0.0 {
        return (w / largest).normalize();
    }
    let a = s.abs();
    let other = if a.x <= a.y && a.x <= a.z {
        Vec3::X
    } else if a.y <= a.z {
        Vec3::Y
    } else {
        Vec3::Z
    };
    s.cross(other).normalize()
}

/// Normalised s and t.
fn arc_inputs(s: Vec3, t: Vec3) -> Result<(Vec3, Vec3)> {
    let s = try_normalize(s, "direction s to rotate from")?;
    let t = try_normalize(t, "direction t to rotate to")?;
    Ok((s, t))
}

/// (3.66) for unit s, t with s·t ≥ 0, where 1 + e ≥ 1 and nothing cancels.
fn quat_arc_acute(s: Vec3, t: Vec3) -> Quat {
    let k = (2.0 * (1.0 + s.dot(t))).sqrt();
    let v = s.cross(t) / k;
    Quat::from_xyzw(v.x, v.y, v.z, 0.5 * k).normalize()
}

/// (3.67)–(3.68) for unit s, t with s·t ≥ 0.
fn mat3_arc_acute(s: Vec3, t: Vec3) -> Mat3 {
    let v = s.cross(t);
    let e = s.dot(t);
    let h = 1.0 / (1.0 + e);
    let (x, y, z) = (v.x, v.y, v.z);
    // Columns; row 3, column 1 is h v_x v_z − v_y (the seed drops the − v_y).
    Mat3::from_cols(
        Vec3::new(e + h * x * x, h * x * y + z, h * x * z - y),
        Vec3::new(h * x * y - z, e + h * y * y, h * y * z + x),
        Vec3::new(h * x * z + y, h * y * z - x, e + h * z * z),
    )
}

/// The unit quaternion rotating direction s to direction t (both normalised here) the short
/// way, about s × t: `q = (s × t / √(2(1+e)), √(2(1+e)) / 2)` with e = s·t (3.66).
///
/// The formula divides by √(2(1+e)), which goes to 0 as t → −s, and the textbook warns that
/// the (nearly) antiparallel case needs a half turn about an axis perpendicular to s. For
/// obtuse angles (e < 0) the rotation is therefore built as that half turn, about s × t made
/// perpendicular to s (about the textbook's perpendicular of s when t = −s exactly), followed
/// by (3.66) from −s to t, which is acute. In exact arithmetic this is the same rotation; in
/// floating point it stays a unit quaternion taking s to t to a few ε at every angle, where
/// the formula alone loses ε/√(1+e). The axis of a nearly antiparallel pair is inherently
/// ill-determined (a tiny change of t turns it), the image of s is not.
///
/// Textbook (3.66) and the antiparallel case after (3.68). glam's `Quat::from_rotation_arc` is
/// the same rotation for unit inputs away from the antiparallel case. An error for zero or
/// non-finite vectors.
pub fn try_quat_from_rotation_arc(s: Vec3, t: Vec3) -> Result<Quat> {
    let (s, t) = arc_inputs(s, t)?;
    if s.dot(t) >= 0.0 {
        return Ok(quat_arc_acute(s, t));
    }
    let u = half_turn_axis(s, t);
    let half_turn = Quat::from_xyzw(u.x, u.y, u.z, 0.0);
    Ok((quat_arc_acute(-s, t) * half_turn).normalize())
}

/// The matrix R(s, t) rotating direction s to direction t (both normalised here), without
/// square roots or trigonometry: with v = s × t, e = s·t and h = 1/(1 + e),
///
/// ```text
/// R = | e + h vx²      h vx vy − vz   h vx vz + vy |
///     | h vx vy + vz   e + h vy²      h vy vz − vx |
///     | h vx vz − vy   h vy vz + vx   e + h vz²    |
/// ```
///
/// (3.67–3.68; row 3, column 1 as corrected in SPEC: the seed drops the −v_y). Near t = −s,
/// h = 1/(1+e) explodes and v ≈ 0, and the formula degrades towards the identity instead of
/// a half turn; as for [`try_quat_from_rotation_arc`], an obtuse pair is rotated by the half
/// turn `2uuᵀ − I` about u ⊥ s (s × t made perpendicular to s, or the textbook's
/// perpendicular when t = −s exactly) followed by R(−s, t), which is acute. The result equals
/// `Mat3::from_quat(try_quat_from_rotation_arc(s, t))` up to rounding.
///
/// Textbook (3.67)–(3.68) and the antiparallel case after them. An error for zero or
/// non-finite vectors.
pub fn try_mat3_from_rotation_arc(s: Vec3, t: Vec3) -> Result<Mat3> {
    let (s, t) = arc_inputs(s, t)?;
    if s.dot(t) >= 0.0 {
        return Ok(mat3_arc_acute(s, t));
    }
    let u = half_turn_axis(s, t);
    let half_turn =
        Mat3::from_cols(u * (2.0 * u.x), u * (2.0 * u.y), u * (2.0 * u.z)) - Mat3::IDENTITY;
    Ok(mat3_arc_acute(-s, t) * half_turn)
}
