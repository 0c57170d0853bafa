//! Transformations on top of glam (SPEC M, textbook chapter 3): GL-convention projections and
//! the one conversion from GL clip space to Vulkan's (M4), matrix stacks (M2), the affine
//! building blocks glam lacks (M1), inverses and normal matrices (M3), Euler angles and matrix
//! decomposition (M5), quaternion operations (M6) and vertex blending on the CPU (M7).
//!
//! glam supplies the types and everything it already does (T, R_x/R_y/R_z, S, the quaternion
//! product, `look_at_rh`, `from_euler`, …); the functions here add what it lacks, and
//! `tests/math.rs` checks both sides against the textbook's formulas written out.

pub mod affine;
pub mod decompose;
pub mod error;
pub mod euler;
pub mod inverse;
pub mod planar;
pub mod projection;
pub mod quaternion;
pub mod skinning;
pub mod stack;

pub use affine::{
    from_rotation_about_point, from_rotation_z_about_point, from_scale_along_frame, from_shear,
    from_shear_pair, from_uniform_scale_w, is_mirror, stable_perpendicular, try_axis_frame,
    try_from_axis_angle, try_from_axis_angle_frame_change, Axis, DEFAULT_TOLERANCE,
};
pub use decompose::Decomposition;
pub use error::{Error, Result};
pub use euler::{EulerAngles, EULER_HPR, GIMBAL_LOCK_COS};
pub use inverse::{
    check_rigid, cofactor, is_rigid, normal_matrix_adjoint, try_inverse, try_normal_matrix,
    try_rigid_inverse, Inverse, InverseStrategy, SINGULAR_THRESHOLD,
};
pub use planar::{
    plane_in, shadow_clip_planes, try_normalize_plane, try_reflection_matrix, try_shadow_matrix,
};
pub use projection::{frustum, gl_to_vulkan_clip, look_at, ortho, perspective, viewport_to_vulkan};
pub use quaternion::{
    compose, quat_exp, quat_log, quat_pow, rotate_point, slerp, squad, squad_keys, squad_tangent,
    try_mat3_from_rotation_arc, try_quat_from_mat3, try_quat_from_rotation_arc, try_quat_inverse,
    try_quat_to_mat3, QuatSpline, NLERP_ANGLE,
};
pub use skinning::{Bone, Influence, Skeleton, SkinWeights, MAX_INFLUENCES};
pub use stack::{MatrixMode, MatrixStack, MatrixStacks, StackError};
