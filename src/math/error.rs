//! The math layer's error: what was given and what was expected.

use glam::Vec4;

use super::affine::Axis;

/// Why a transformation could not be built, inverted, decomposed or blended.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A matrix stack refused an operation.
    #[error(transparent)]
    Stack(#[from] super::stack::StackError),

    /// An input contained NaN or an infinity.
    #[error("{what} is not finite (contains NaN or an infinity); a finite value was expected")]
    NotFinite {
        /// Which input.
        what: &'static str,
    },

    /// A direction (rotation axis, vector to rotate from or to) had zero length.
    #[error("{what} has zero length; a non-zero vector was expected")]
    ZeroVector {
        /// Which input.
        what: &'static str,
    },

    /// A zero quaternion, which represents no rotation.
    #[error("{what} is the zero quaternion; a non-zero quaternion was expected")]
    ZeroQuaternion {
        /// Which input.
        what: &'static str,
    },

    /// `H_ij` with `i == j` is a scale, not a shear.
    #[error("shear H_{changed}{by}: the changed coordinate and the one it depends on must differ")]
    ShearAxes {
        /// The coordinate the shear changes (first index).
        changed: Axis,
        /// The coordinate the change is proportional to (second index).
        by: Axis,
    },

    /// A scale of 0 cannot be expressed through w (it would need w = 1/0).
    #[error("uniform scale by w: factor {factor} given; a finite non-zero factor was expected")]
    ZeroScale {
        /// The factor given.
        factor: f32,
    },

    /// The frame of a directional scale was not orthonormal, so its transpose is not its inverse.
    #[error(
        "the scale frame is not orthonormal: |FᵀF − I| reaches {deviation}, \
         at most {tolerance} was expected"
    )]
    NotOrthonormal {
        /// The largest entry of |FᵀF − I|.
        deviation: f32,
        /// The tolerance allowed.
        tolerance: f32,
    },

    /// The bottom row of a matrix expected to be affine was not (0, 0, 0, 1).
    #[error("the bottom row is {row}; an affine matrix has (0, 0, 0, 1)")]
    NotAffine {
        /// The bottom row found.
        row: Vec4,
    },

    /// A matrix expected to be rigid (rotation + translation) was not.
    #[error(
        "not a rigid-body matrix: {reason} (deviation {deviation}, at most {tolerance} allowed)"
    )]
    NotRigid {
        /// What failed: orthonormality of the upper 3×3, its determinant, or the bottom row.
        reason: &'static str,
        /// How far the failing quantity is from its rigid value.
        deviation: f32,
        /// The tolerance allowed.
        tolerance: f32,
    },

    /// A matrix that has no inverse (or none representable in f32).
    #[error(
        "{what} is singular: determinant {determinant}, relative to its column lengths \
         {relative}; at least {threshold} was expected"
    )]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Its determinant.
        determinant: f32,
        /// |det| divided by the product of the column lengths (Hadamard's bound), in [0, 1].
        relative: f32,
        /// The smallest relative determinant accepted.
        threshold: f32,
    },

    /// A spline needs at least two keys.
    #[error("{what}: {given} keys given; at least {expected} were expected")]
    TooFewKeys {
        /// Which spline.
        what: &'static str,
        /// Keys given.
        given: usize,
        /// Keys needed.
        expected: usize,
    },

    /// More bone influences on a vertex than the GPU layout holds.
    #[error("vertex {vertex}: {given} bone influences; at most 4 were expected")]
    TooManyInfluences {
        /// The vertex index.
        vertex: usize,
        /// Influences given.
        given: usize,
    },

    /// A negative bone weight (3.69 requires w_i ≥ 0).
    #[error("vertex {vertex}: weight {slot} is {weight}; weights must be ≥ 0")]
    NegativeWeight {
        /// The vertex index.
        vertex: usize,
        /// The influence slot (0..4).
        slot: usize,
        /// The weight given.
        weight: f32,
    },

    /// A NaN or infinite bone weight.
    #[error("vertex {vertex}: weight {slot} is {weight}; a finite weight was expected")]
    NonFiniteWeight {
        /// The vertex index.
        vertex: usize,
        /// The influence slot (0..4).
        slot: usize,
        /// The weight given.
        weight: f32,
    },

    /// Weights that cannot be normalised to sum to 1.
    #[error(
        "vertex {vertex}: the weights sum to {sum}; a positive finite sum was expected \
         (at least one weight > 0)"
    )]
    WeightSum {
        /// The vertex index.
        vertex: usize,
        /// The sum of the weights given.
        sum: f32,
    },

    /// A bone index past the end of the skeleton.
    #[error("vertex {vertex}: influence {slot} names bone {bone}; the skeleton has bones 0..{bone_count}")]
    BoneOutOfRange {
        /// The vertex index.
        vertex: usize,
        /// The influence slot (0..4).
        slot: usize,
        /// The bone index given.
        bone: u32,
        /// Number of bones in the skeleton.
        bone_count: usize,
    },

    /// A parent that is not an earlier bone (which also rules out cycles).
    #[error("bone {bone}: parent {parent} must be an earlier bone (an index below {bone})")]
    ParentOrder {
        /// The bone index.
        bone: usize,
        /// The parent index given.
        parent: usize,
    },

    /// A bind matrix M_i that cannot be inverted.
    #[error("bone {bone}: the bind matrix M_{bone} cannot be inverted: {source}")]
    BindMatrix {
        /// The bone index.
        bone: usize,
        /// Why the inverse failed.
        source: Box<Error>,
    },

    /// A posed skinning matrix B_i·M_i⁻¹ without a normal matrix (e.g. a bone scaled to 0).
    #[error("bone {bone}: the skinning matrix B_{bone}·M_{bone}⁻¹ has no normal matrix: {source}")]
    SkinningMatrix {
        /// The bone index.
        bone: usize,
        /// Why the inverse failed.
        source: Box<Error>,
    },

    /// Two arrays that must have one entry per item differ in length.
    #[error("{what}: {given} given; {expected} expected")]
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        given: usize,
        /// The length required.
        expected: usize,
    },

    /// A configuration with no meaningful result (e.g. a light in the shadow's plane).
    #[error("{what}: {why}")]
    Degenerate {
        /// Which input.
        what: &'static str,
        /// Why it has no result.
        why: &'static str,
    },
}

/// Result with the math layer's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
