//! Matrix decomposition (3.2.3): an affine matrix split into translation, rotation, shear,
//! scale and a mirror flag, and put back together.

use glam::{Mat3, Mat4, Quat, Vec3, Vec4};

use super::error::{Error, Result};
use super::inverse::check_invertible3;

/// An affine matrix as `M = T(translation) · R(rotation) · H(shear) · S(scale) · F`, where
/// F = S(−1, 1, 1) when `mirror` is set and the identity otherwise.
///
/// H is the unit upper-triangular shear
/// `[[1, xy, xz], [0, 1, yz], [0, 0, 1]] = H_yz(shear.z) · H_xz(shear.y) · H_xy(shear.x)`
/// (3.13), so a vertex is mirrored (if at all), scaled, sheared, rotated and translated, in
/// that order. The scale factors are positive: the mirror is the flag, not a sign.
///
/// Textbook 3.2.3 ("Mátrix felbontás"): translation from the last column, mirror from the sign
/// of the determinant, and rotation, scale and shear separated from the rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decomposition {
    /// T: the last column of the matrix.
    pub translation: Vec3,
    /// R: a unit quaternion.
    pub rotation: Quat,
    /// H: (xy, xz, yz), the above-diagonal entries of the unit upper-triangular shear.
    pub shear: Vec3,
    /// S: positive scale factors.
    pub scale: Vec3,
    /// Whether the matrix mirrors (det < 0): F = S(−1, 1, 1) is applied first.
    pub mirror: bool,
}

impl Decomposition {
    /// Decomposes an affine matrix by Gram–Schmidt on the columns of its upper 3×3 A:
    /// A = Q U with Q orthonormal and U upper triangular with a positive diagonal. The
    /// diagonal of U is the scale, U with its columns divided by it is the shear. If Q mirrors,
    /// F is moved out of it: Q U = (Q F)(F H F) S F, so R = Q F is a proper rotation and the
    /// shear's xy and xz change sign.
    ///
    /// An error when the bottom row is not (0, 0, 0, 1) (a projective matrix has no such
    /// decomposition), for NaN/infinite entries, and for a singular A (a zero scale).
    ///
    /// Textbook 3.2.3.
    pub fn try_from_mat4(m: Mat4) -> Result<Self> {
        if !m.is_finite() {
            return Err(Error::NotFinite { what: "matrix" });
        }
        let row = m.row(3);
        if row != Vec4::W {
            return Err(Error::NotAffine { row });
        }
        let a = Mat3::from_mat4(m);
        let determinant = check_invertible3(a, "upper 3×3 (decomposition)")?;

        // Modified Gram–Schmidt: each projection is taken from the already-reduced vector,
        // which keeps Q orthogonal to working precision for moderately sheared input.
        let u00 = a.x_axis.length();
        let q0 = a.x_axis / u00;
        let u01 = q0.dot(a.y_axis);
        let y = a.y_axis - u01 * q0;
        let u11 = y.length();
        let q1 = y / u11;
        let u02 = q0.dot(a.z_axis);
        let z = a.z_axis - u02 * q0;
        let u12 = q1.dot(z);
        let z = z - u12 * q1;
        let u22 = z.length();
        let q2 = z / u22;

        let scale = Vec3::new(u00, u11, u22);
        let mut shear = Vec3::new(u01 / u11, u02 / u22, u12 / u22);
        let mut q = Mat3::from_cols(q0, q1, q2);
        let mirror = determinant < 0.0;
        if mirror {
            q.x_axis = -q.x_axis;
            shear.x = -shear.x;
            shear.y = -shear.y;
        }
        Ok(Self {
            translation: m.w_axis.truncate(),
            rotation: Quat::from_mat3(&q).normalize(),
            shear,
            scale,
            mirror,
        })
    }

    /// The shear H as a matrix, `H_yz(shear.z) · H_xz(shear.y) · H_xy(shear.x)` (3.13).
    pub fn shear_matrix(&self) -> Mat3 {
        Mat3::from_cols(
            Vec3::X,
            Vec3::new(self.shear.x, 1.0, 0.0),
            Vec3::new(self.shear.y, self.shear.z, 1.0),
        )
    }

    /// Recomposes `T · R · H · S · F`.
    ///
    /// Textbook 3.2.3.
    pub fn to_mat4(&self) -> Mat4 {
        let mut s = self.scale;
        if self.mirror {
            // S · F = S(−s_x, s_y, s_z): the two diagonal matrices commute.
            s.x = -s.x;
        }
        let a = Mat3::from_quat(self.rotation) * self.shear_matrix() * Mat3::from_diagonal(s);
        let mut m = Mat4::from_mat3(a);
        m.w_axis = self.translation.extend(1.0);
        m
    }
}
