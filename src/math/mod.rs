//! Transformations on top of glam: GL-convention projections and the one conversion from GL
//! clip space to Vulkan's.

pub mod affine;
pub mod decompose;
pub mod error;
pub mod euler;
pub mod inverse;
pub mod projection;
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
pub use projection::{frustum, gl_to_vulkan_clip, look_at, ortho, perspective, viewport_to_vulkan};
pub use stack::{MatrixMode, MatrixStack, MatrixStacks, StackError};
