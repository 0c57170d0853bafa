//! The affine building blocks of 3.1 that glam lacks: shears (3.13–3.14), uniform scale through
//! w (3.10), scale along an orthonormal frame (3.11–3.12), rotation about a point (3.8),
//! rotation about an arbitrary axis by a change of frame (3.35–3.36) and by Goldman's formula
//! (3.37), and mirror detection.
//!
//! T, R_x/R_y/R_z and S (3.2–3.9) are glam's `Mat4::from_translation`,
//! `Mat4::from_rotation_x/y/z` and `Mat4::from_scale`; `tests/math.rs` checks them against the
//! textbook's matrices.

use glam::{Mat3, Mat4, Quat, Vec3, Vec4};

use super::error::{Error, Result};

/// How far FᵀF may be from I (largest entry) for the frame of [`from_scale_along_frame`] to
/// count as orthonormal (textbook 3.11–3.12); also the `tolerance` to pass to the rigid-body
/// functions (3.17) when nothing better is known, and what [`super::Skeleton`] uses.
///
/// Single-precision products of unit vectors are off by a few 1e-7; 1e-4 accepts frames built
/// from rounded inputs (a few digits in a scene file) and refuses anything visibly skewed.
pub const DEFAULT_TOLERANCE: f32 = 1e-4;

/// A coordinate axis, used to name the indices of shears (`H_xz` of 3.13) and the like.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x, index 0.
    X,
    /// y, index 1.
    Y,
    /// z, index 2.
    Z,
}

impl Axis {
    /// The row/column index of the axis: x → 0, y → 1, z → 2 (as in 3.15–3.16).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The axis that is neither `a` nor `b`, or `None` when `a == b`: the k of
    /// `H'_ij = H_ik H_jk` (3.14).
    pub fn third(a: Axis, b: Axis) -> Option<Axis> {
        match (a, b) {
            (Axis::X, Axis::Y) | (Axis::Y, Axis::X) => Some(Axis::Z),
            (Axis::X, Axis::Z) | (Axis::Z, Axis::X) => Some(Axis::Y),
            (Axis::Y, Axis::Z) | (Axis::Z, Axis::Y) => Some(Axis::X),
            _ => None,
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        })
    }
}

/// `v / |v|`, refusing NaN, infinities and the zero vector.
///
/// The vector is first divided by its largest component so that tiny (denormal) and huge
/// directions normalise instead of underflowing or overflowing in the squared length.
pub(crate) fn try_normalize(v: Vec3, what: &'static str) -> Result<Vec3> {
    if !v.is_finite() {
        return Err(Error::NotFinite { what });
    }
    let largest = v.abs().max_element();
    if largest == 0.0 {
        return Err(Error::ZeroVector { what });
    }
    Ok((v / largest).normalize())
}

/// The shear `H_ij(s)`: coordinate `changed` (i) grows by `s` times coordinate `by` (j), so
/// `H_xz(s)` takes (x, y, z) to (x + s z, y, z). Its determinant is 1 and its inverse is
/// `H_ij(−s)`.
///
/// Textbook (3.13). An error when `changed == by` (that entry is a scale, not a shear).
pub fn from_shear(changed: Axis, by: Axis, s: f32) -> Result<Mat4> {
    if changed == by {
        return Err(Error::ShearAxes { changed, by });
    }
    let mut m = Mat4::IDENTITY;
    // Column `by`, row `changed`: glam is column-major.
    m.col_mut(by.index())[changed.index()] = s;
    Ok(m)
}

/// The shear `H'_ij(s, t)`: coordinates i and j are both sheared by the third coordinate k,
/// `H'_ij(s, t) = H_ik(s) H_jk(t)`; `H'_xy(s, t)` takes (x, y, z) to (x + s z, y + t z, z).
///
/// Textbook (3.14). An error when `i == j`.
pub fn from_shear_pair(i: Axis, j: Axis, s: f32, t: f32) -> Result<Mat4> {
    let k = Axis::third(i, j).ok_or(Error::ShearAxes { changed: i, by: j })?;
    let mut m = Mat4::IDENTITY;
    m.col_mut(k.index())[i.index()] = s;
    m.col_mut(k.index())[j.index()] = t;
    Ok(m)
}

/// A uniform scale by `factor` expressed through the homogeneous coordinate:
/// `diag(1, 1, 1, 1/factor)`, which after the division by w equals `S(factor, factor, factor)`.
///
/// Textbook (3.10). An error for a zero or non-finite factor. The matrix is not affine (its
/// bottom row is not (0, 0, 0, 1)): use `transform_point3` only after dividing by w.
pub fn from_uniform_scale_w(factor: f32) -> Result<Mat4> {
    if !factor.is_finite() || factor == 0.0 {
        return Err(Error::ZeroScale { factor });
    }
    Ok(Mat4::from_diagonal(Vec4::new(1.0, 1.0, 1.0, 1.0 / factor)))
}

/// Largest entry of |FᵀF − I|: 0 for an orthonormal frame, NaN if F has NaN.
pub(crate) fn orthonormality_deviation(f: Mat3) -> f32 {
    let d = f.transpose() * f - Mat3::IDENTITY;
    d.x_axis
        .abs()
        .max_element()
        .max(d.y_axis.abs().max_element())
        .max(d.z_axis.abs().max_element())
}

/// Scale by `scale.x`, `scale.y`, `scale.z` along the axes of an orthonormal frame whose
/// columns are f^x, f^y, f^z: `X = F S(s) Fᵀ`. The frame's transpose serves as its inverse,
/// which is why the frame must be orthonormal (within [`DEFAULT_TOLERANCE`]); it may be
/// left-handed.
///
/// Textbook (3.11–3.12).
pub fn from_scale_along_frame(frame: Mat3, scale: Vec3) -> Result<Mat4> {
    if !frame.is_finite() {
        return Err(Error::NotFinite {
            what: "scale frame",
        });
    }
    if !scale.is_finite() {
        return Err(Error::NotFinite { what: "scale" });
    }
    let deviation = orthonormality_deviation(frame);
    if deviation > DEFAULT_TOLERANCE {
        return Err(Error::NotOrthonormal {
            deviation,
            tolerance: DEFAULT_TOLERANCE,
        });
    }
    Ok(Mat4::from_mat3(
        frame * Mat3::from_diagonal(scale) * frame.transpose(),
    ))
}

/// Rotation by `rotation` about the point `point` rather than the origin:
/// `X = T(p) R T(−p)`, computed as `[R | p − R p]` without the two extra products.
///
/// Textbook (3.8), with any rotation in place of R_z.
pub fn from_rotation_about_point(point: Vec3, rotation: Quat) -> Mat4 {
    Mat4::from_rotation_translation(rotation, point - rotation * point)
}

/// Rotation by `angle` radians about the line through `point` parallel to the z axis:
/// `X = T(p) R_z(φ) T(−p)`.
///
/// Textbook (3.8).
pub fn from_rotation_z_about_point(point: Vec3, angle: f32) -> Mat4 {
    from_rotation_about_point(point, Quat::from_rotation_z(angle))
}

/// The second axis s of the frame of 3.35 for the unit axis `r`: the component of `r`
/// smallest in absolute value is set to 0, the other two are swapped and the first of them
/// negated, then the result is normalised. It is perpendicular to `r` by construction, and
/// since the two components kept are the largest its length before normalising is at least
/// √(2/3)·|r|, so the division never amplifies rounding.
///
/// Textbook (3.35), the numerically stable choice of s. `r` should be a unit vector; for the
/// zero vector the result is NaN.
pub fn stable_perpendicular(r: Vec3) -> Vec3 {
    let a = r.abs();
    let s = if a.x <= a.y && a.x <= a.z {
        Vec3::new(0.0, -r.z, r.y)
    } else if a.y <= a.z {
        Vec3::new(-r.z, 0.0, r.x)
    } else {
        Vec3::new(-r.y, r.x, 0.0)
    };
    s.normalize()
}

/// The matrix M of 3.35 whose rows are r (the normalised `axis`), s
/// ([`stable_perpendicular`]) and t = r × s: it takes r to the x axis, s to y and t to z, and
/// it is a proper rotation (det +1).
///
/// Textbook (3.35). An error for a zero or non-finite axis.
pub fn try_axis_frame(axis: Vec3) -> Result<Mat3> {
    let r = try_normalize(axis, "rotation axis")?;
    let s = stable_perpendicular(r);
    let t = r.cross(s);
    // glam takes columns; M has r, s, t as rows.
    Ok(Mat3::from_cols(r, s, t).transpose())
}

/// Rotation by `angle` radians about `axis` (normalised here) by a change of frame:
/// `X = Mᵀ R_x(α) M` with M of [`try_axis_frame`]: rotate the axis onto x, rotate about x,
/// rotate back.
///
/// Textbook (3.36). An error for a zero or non-finite axis.
pub fn try_from_axis_angle_frame_change(axis: Vec3, angle: f32) -> Result<Mat4> {
    let m = try_axis_frame(axis)?;
    Ok(Mat4::from_mat3(
        m.transpose() * Mat3::from_rotation_x(angle) * m,
    ))
}

/// Rotation by `angle` radians counter-clockwise about `axis` (normalised here), by Goldman's
/// formula `R = cos φ I + (1 − cos φ) r rᵀ + sin φ [r]×`. glam's `Mat4::from_axis_angle`
/// evaluates exactly this matrix; this wrapper adds the normalisation and refuses zero and
/// non-finite axes, which glam would turn into NaN.
///
/// Textbook (3.37), Goldman's formula.
pub fn try_from_axis_angle(axis: Vec3, angle: f32) -> Result<Mat4> {
    let r = try_normalize(axis, "rotation axis")?;
    Ok(Mat4::from_axis_angle(r, angle))
}

/// Whether the linear part mirrors: the determinant of the upper-left 3×3 is negative, so
/// the transformation reverses triangle winding (front faces become back faces). False for
/// NaN input.
///
/// Textbook (3.9–3.10, the paragraph on mirror matrices).
pub fn is_mirror(m: Mat4) -> bool {
    Mat3::from_mat4(m).determinant() < 0.0
}
