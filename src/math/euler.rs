//! The Euler transform E(h, p, r) = R_z(r) R_x(p) R_y(h) (3.28) and the extraction of its
//! parameters (3.30–3.34), gimbal lock included.

use std::f32::consts::FRAC_PI_2;

use glam::{EulerRot, Mat3, Mat4, Quat};

use super::error::{Error, Result};

/// glam's rotation order equal to the textbook's E(h, p, r) = R_z(r) R_x(p) R_y(h) with the
/// angles passed in the order (h, p, r): extrinsic y, then x, then z (static axes, so the
/// first rotation is the rightmost factor). The intrinsic `EulerRot::ZXY` gives the same
/// matrix with the angles in the order (r, p, h).
///
/// Textbook (3.28).
pub const EULER_HPR: EulerRot = EulerRot::YXZEx;

/// Below this |cos p| (computed as √(f₀₁² + f₁₁²)) the extraction treats the matrix as
/// gimbal-locked: h and r then appear only as r ± h, and atan2 of the two tiny entries f₀₁,
/// f₁₁ (and f₂₀, f₂₂) would be dominated by rounding. 16 ε matches glam's own threshold.
///
/// Textbook (3.34).
pub const GIMBAL_LOCK_COS: f32 = 16.0 * f32::EPSILON;

/// Head (yaw, about y), pitch (about x) and roll (about z), in radians.
///
/// Textbook (3.28): h is applied first, r last.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EulerAngles {
    /// h: rotation about y, applied first.
    pub head: f32,
    /// p: rotation about x.
    pub pitch: f32,
    /// r: rotation about z, applied last.
    pub roll: f32,
}

impl EulerAngles {
    /// The angles h, p, r in radians, for E(h, p, r) of (3.28).
    pub fn new(head: f32, pitch: f32, roll: f32) -> Self {
        Self { head, pitch, roll }
    }

    /// E(h, p, r) = R_z(r) R_x(p) R_y(h), by glam's `Mat3::from_euler` with [`EULER_HPR`].
    ///
    /// Textbook (3.28), expanded in (3.31).
    pub fn to_mat3(self) -> Mat3 {
        Mat3::from_euler(EULER_HPR, self.head, self.pitch, self.roll)
    }

    /// E(h, p, r) as a homogeneous matrix.
    ///
    /// Textbook (3.28).
    pub fn to_mat4(self) -> Mat4 {
        Mat4::from_euler(EULER_HPR, self.head, self.pitch, self.roll)
    }

    /// E(h, p, r) as a unit quaternion.
    ///
    /// Textbook (3.28).
    pub fn to_quat(self) -> Quat {
        Quat::from_euler(EULER_HPR, self.head, self.pitch, self.roll)
    }

    /// Whether cos p = 0 (within [`GIMBAL_LOCK_COS`]), where only r ± h is determined.
    ///
    /// Textbook (3.29), (3.34).
    pub fn is_gimbal_locked(self) -> bool {
        self.pitch.cos().abs() < GIMBAL_LOCK_COS
    }

    /// Extracts h, p, r from a rotation matrix F = E(h, p, r):
    /// `p = arcsin f₂₁`, `h = atan2(−f₂₀, f₂₂)`, `r = atan2(−f₀₁, f₁₁)` (3.33; atan2 rather
    /// than arctan of the quotient so the quadrant is kept and cos p may be tiny). p is
    /// computed as `atan2(f₂₁, √(f₀₁² + f₁₁²))`, which equals arcsin f₂₁ for a rotation and
    /// stays accurate near ±π/2 where arcsin is ill-conditioned; so p ∈ [−π/2, π/2].
    ///
    /// Gimbal lock (cos p = 0, 3.34): F depends only on r ± h; as the textbook does, h is set
    /// to 0, p to ±π/2 exactly and `r = atan2(f₁₀, f₀₀)`, which reproduces F.
    ///
    /// `m` must be a rotation (use [`super::Decomposition`] for matrices with scale or shear);
    /// for other matrices the angles are those of no particular rotation. An error for NaN or
    /// infinite entries.
    ///
    /// Textbook (3.30)–(3.34).
    pub fn try_from_mat3(m: Mat3) -> Result<Self> {
        if !m.is_finite() {
            return Err(Error::NotFinite {
                what: "rotation matrix",
            });
        }
        // f_ij is row i, column j; glam stores columns.
        let f = |i: usize, j: usize| m.col(j)[i];
        let cos_p = f(0, 1).hypot(f(1, 1));
        if cos_p < GIMBAL_LOCK_COS {
            let pitch = if f(2, 1) >= 0.0 {
                FRAC_PI_2
            } else {
                -FRAC_PI_2
            };
            return Ok(Self {
                head: 0.0,
                pitch,
                roll: f(1, 0).atan2(f(0, 0)),
            });
        }
        Ok(Self {
            head: (-f(2, 0)).atan2(f(2, 2)),
            pitch: f(2, 1).atan2(cos_p),
            roll: (-f(0, 1)).atan2(f(1, 1)),
        })
    }
}
