//! Inverses and normal matrices (3.1.5–3.1.6): the rigid-body fast inverse (3.18, 3.20), the
//! normal matrix by inverse transpose and by the adjoint, and a general inverse that takes the
//! cheapest strategy the matrix allows.

use glam::{Mat3, Mat4, Vec3, Vec4};

use super::affine::orthonormality_deviation;
use super::error::{Error, Result};

/// The smallest `|det| / ∏|column|` for which a matrix counts as invertible.
///
/// Hadamard's inequality bounds |det| by the product of the column lengths, and the rounding
/// error of a single-precision determinant is a small multiple of ε times that product; a
/// relative determinant below a few ε is therefore indistinguishable from zero. Being relative,
/// the test accepts `S(1e-3)` and `S(1e3)` alike. Textbook 3.1.6 (and 3.21, the singular
/// orthographic projection, as the example it must refuse).
pub const SINGULAR_THRESHOLD: f32 = 4.0 * f32::EPSILON;

/// Which strategy [`try_inverse`] used, cheapest first (textbook 3.1.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InverseStrategy {
    /// Rotation + translation: transpose and `−Rᵀt` (3.18, 3.20); no division at all.
    Rigid,
    /// Bottom row (0, 0, 0, 1): inverse of the upper 3×3 and `−A⁻¹t`.
    Affine,
    /// Anything else (projections, w-scales): the full 4×4 inverse.
    General,
}

/// An inverse and how it was computed (textbook 3.1.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inverse {
    /// The inverse matrix.
    pub matrix: Mat4,
    /// The strategy that produced it.
    pub strategy: InverseStrategy,
}

/// Refuses a determinant that is zero relative to the column lengths, naming the matrix
/// `what`.
fn check_relative_det(determinant: f32, column_lengths: f32, what: &'static str) -> Result<()> {
    let relative = determinant.abs() / column_lengths;
    // A zero column makes the quotient 0/0: NaN, refused like zero.
    if relative.is_nan() || relative <= SINGULAR_THRESHOLD {
        return Err(Error::Singular {
            what,
            determinant,
            relative: if relative.is_nan() { 0.0 } else { relative },
            threshold: SINGULAR_THRESHOLD,
        });
    }
    Ok(())
}

/// Refuses a singular 3×3 (see [`SINGULAR_THRESHOLD`]), naming it `what`; returns its
/// determinant otherwise.
pub(crate) fn check_invertible3(m: Mat3, what: &'static str) -> Result<f32> {
    let determinant = m.determinant();
    let lengths = m.x_axis.length() * m.y_axis.length() * m.z_axis.length();
    check_relative_det(determinant, lengths, what)?;
    Ok(determinant)
}

/// Checks that `m` is a rigid-body matrix: bottom row exactly (0, 0, 0, 1) (products of affine
/// matrices keep it exact), upper 3×3 orthonormal within `tolerance` (largest entry of
/// |RᵀR − I|) and not a mirror (det > 0, since a rigid motion is rotation + translation).
///
/// Textbook (3.17): X = T(t) R.
pub fn check_rigid(m: Mat4, tolerance: f32) -> Result<()> {
    if !m.is_finite() {
        return Err(Error::NotFinite { what: "matrix" });
    }
    let bottom = m.row(3);
    if bottom != Vec4::W {
        return Err(Error::NotRigid {
            reason: "the bottom row is not (0, 0, 0, 1)",
            deviation: (bottom - Vec4::W).abs().max_element(),
            tolerance: 0.0,
        });
    }
    let r = Mat3::from_mat4(m);
    let deviation = orthonormality_deviation(r);
    // A NaN tolerance accepts nothing.
    if deviation.partial_cmp(&tolerance).is_none_or(|o| o.is_gt()) {
        return Err(Error::NotRigid {
            reason: "the upper 3×3 is not orthonormal (|RᵀR − I| too large)",
            deviation,
            tolerance,
        });
    }
    let det = r.determinant();
    if det < 0.0 {
        return Err(Error::NotRigid {
            reason: "the upper 3×3 mirrors (det −1), a rigid motion has det +1",
            deviation: (det - 1.0).abs(),
            tolerance,
        });
    }
    Ok(())
}

/// Whether [`check_rigid`] accepts `m`: a rigid-body matrix X = T(t) R (textbook 3.17).
pub fn is_rigid(m: Mat4, tolerance: f32) -> bool {
    check_rigid(m, tolerance).is_ok()
}

/// The rigid-body inverse without checks: upper 3×3 transposed, translation `−Rᵀt`.
fn rigid_inverse_unchecked(m: Mat4) -> Mat4 {
    let rt = Mat3::from_mat4(m).transpose();
    let t = m.w_axis.truncate();
    let mut inv = Mat4::from_mat3(rt);
    inv.w_axis = (-(rt * t)).extend(1.0);
    inv
}

/// The fast inverse of a rigid-body matrix X = T(t) R: `X⁻¹ = Rᵀ T(−t)`, i.e. the upper 3×3
/// transposed (its rows become columns) and the translation `−Rᵀt`. Refuses (see
/// [`check_rigid`]) when `m` is not rigid within `tolerance`, because the transpose is then
/// not the inverse.
///
/// Textbook (3.18), in the form of (3.20).
pub fn try_rigid_inverse(m: Mat4, tolerance: f32) -> Result<Mat4> {
    check_rigid(m, tolerance)?;
    Ok(rigid_inverse_unchecked(m))
}

/// The normal matrix `N = (A⁻¹)ᵀ` of the upper 3×3 A of `m`: normals transformed by it stay
/// perpendicular to transformed surfaces under non-uniform scale and shear, and keep pointing
/// to the same side of the surface even under a mirror. Renormalise after use. Translation
/// does not affect normals and is ignored.
///
/// Textbook (3.1.5, "Normálvektor transzformációja"): N = (M⁻¹)ᵀ. An error when A is singular.
pub fn try_normal_matrix(m: Mat4) -> Result<Mat3> {
    if !m.is_finite() {
        return Err(Error::NotFinite { what: "matrix" });
    }
    let a = Mat3::from_mat4(m);
    check_invertible3(a, "upper 3×3 (normal matrix)")?;
    Ok(a.inverse().transpose())
}

/// The cofactor matrix of a 3×3: entry (i, j) is (−1)^(i+j) times the minor with row i and
/// column j removed. It is the transpose of the adjugate, `det(A)·(A⁻¹)ᵀ`; its columns are
/// `a₁×a₂, a₂×a₀, a₀×a₁` for the columns a₀, a₁, a₂ of A.
///
/// Textbook (footnote 10 of 3.1.5).
pub fn cofactor(a: Mat3) -> Mat3 {
    Mat3::from_cols(
        a.y_axis.cross(a.z_axis),
        a.z_axis.cross(a.x_axis),
        a.x_axis.cross(a.y_axis),
    )
}

/// The normal matrix without a division: the transposed adjoint (the cofactor matrix) of the
/// upper 3×3 A, which is `det(A)·(A⁻¹)ᵀ`, so it gives the same directions as
/// [`try_normal_matrix`] up to the positive factor det(A) — and the opposite directions for a
/// mirror (det < 0): it transforms a triangle's edge cross product into the transformed
/// triangle's edge cross product, which flips with the winding. Normalise after use. Never
/// fails; for a singular A some normals map to zero.
///
/// Textbook (3.1.5: "elegendő a ... 3×3-as mátrixának adjungáltjának a transzponáltját").
pub fn normal_matrix_adjoint(m: Mat4) -> Mat3 {
    cofactor(Mat3::from_mat4(m))
}

/// The inverse of `m` by the cheapest strategy that is valid for it, reporting which one
/// (3.1.6, "Inverzek kiszámítása"): rigid (bottom row (0, 0, 0, 1) and orthonormal upper 3×3
/// within `tolerance`) → transpose (3.18/3.20); affine (bottom row (0, 0, 0, 1)) → 3×3
/// inverse and `−A⁻¹t`; otherwise the general 4×4 inverse. An error for NaN/infinite input and
/// for singular matrices (see [`SINGULAR_THRESHOLD`]).
///
/// Textbook (3.18), (3.20) and 3.1.6.
pub fn try_inverse(m: Mat4, tolerance: f32) -> Result<Inverse> {
    if !m.is_finite() {
        return Err(Error::NotFinite { what: "matrix" });
    }
    if m.row(3) == Vec4::W {
        if is_rigid(m, tolerance) {
            return Ok(Inverse {
                matrix: rigid_inverse_unchecked(m),
                strategy: InverseStrategy::Rigid,
            });
        }
        let a = Mat3::from_mat4(m);
        check_invertible3(a, "upper 3×3 of the affine matrix")?;
        let a_inv = a.inverse();
        let t: Vec3 = m.w_axis.truncate();
        let mut matrix = Mat4::from_mat3(a_inv);
        matrix.w_axis = (-(a_inv * t)).extend(1.0);
        return Ok(Inverse {
            matrix,
            strategy: InverseStrategy::Affine,
        });
    }
    let lengths = m.x_axis.length() * m.y_axis.length() * m.z_axis.length() * m.w_axis.length();
    check_relative_det(m.determinant(), lengths, "4×4 matrix")?;
    Ok(Inverse {
        matrix: m.inverse(),
        strategy: InverseStrategy::General,
    })
}
