//! GL-convention projection and viewing matrices (NDC z in [−1, 1], y up), and the conversion
//! to Vulkan clip space that the renderer applies to every one of them.

use glam::{Mat4, Vec3, Vec4};

/// The matrix taking GL clip coordinates to Vulkan clip coordinates:
/// `x' = x`, `y' = −y`, `z' = (z + w) / 2`, `w' = w`.
///
/// GL's NDC has y up and z in [−1, 1]; Vulkan's framebuffer has y down and clips z to [0, w].
/// Flipping y keeps the picture upright (row 0 of the framebuffer is GL's top row), and since
/// both the projection and the framebuffer's y are flipped, a winding that is counter-clockwise
/// in GL window coordinates is counter-clockwise by Vulkan's rule too: glFrontFace maps
/// directly. The z remap makes Vulkan's viewport depth `minDepth + z'·(maxDepth − minDepth)`
/// equal GL's `n + (z_ndc + 1)/2 · (f − n)` with glDepthRange(n, f) as minDepth/maxDepth.
///
/// The renderer multiplies every GL projection by this matrix and nothing else converts clip
/// spaces.
pub fn gl_to_vulkan_clip() -> Mat4 {
    Mat4::from_cols(
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, -1.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 0.5, 0.0),
        Vec4::new(0.0, 0.0, 0.5, 1.0),
    )
}

/// GL: glOrtho(left, right, bottom, top, near, far).
pub fn ortho(left: f32, right: f32, bottom: f32, top: f32, near: f32, far: f32) -> Mat4 {
    Mat4::orthographic_rh_gl(left, right, bottom, top, near, far)
}

/// GL: glFrustum(left, right, bottom, top, near, far).
pub fn frustum(left: f32, right: f32, bottom: f32, top: f32, near: f32, far: f32) -> Mat4 {
    Mat4::frustum_rh_gl(left, right, bottom, top, near, far)
}

/// GL: gluPerspective(fovy in degrees, aspect, near, far).
pub fn perspective(fovy_degrees: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    Mat4::perspective_rh_gl(fovy_degrees.to_radians(), aspect, near, far)
}

/// GL: gluLookAt(eye, center, up).
pub fn look_at(eye: Vec3, center: Vec3, up: Vec3) -> Mat4 {
    Mat4::look_at_rh(eye, center, up)
}

/// GL: glViewport(x, y, width, height) in GL window coordinates (origin bottom-left) → the
/// Vulkan viewport rectangle (origin top-left) of a framebuffer `framebuffer_height` tall.
pub fn viewport_to_vulkan(gl: [i32; 4], framebuffer_height: u32) -> [f32; 4] {
    let [x, y, w, h] = gl.map(i64::from);
    // i64: y + h may overflow i32 for extreme (but valid) GL viewports.
    [
        x as f32,
        (i64::from(framebuffer_height) - (y + h)) as f32,
        w as f32,
        h as f32,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn clip_conversion_maps_gl_corners_to_vulkan_corners() {
        let c = gl_to_vulkan_clip();
        // GL's top-left-near corner is Vulkan's top-left (y = -1) at depth 0.
        assert!(close(
            c * Vec4::new(-1.0, 1.0, -1.0, 1.0),
            Vec4::new(-1.0, -1.0, 0.0, 1.0)
        ));
        // Far plane maps to depth 1; homogeneous points scale with w.
        assert!(close(
            c * Vec4::new(2.0, -2.0, 2.0, 2.0),
            Vec4::new(2.0, 2.0, 2.0, 2.0)
        ));
    }

    #[test]
    fn gl_depth_range_formula_holds_after_conversion() {
        // glDepthRange(n, f): window z = n + (z_ndc + 1) / 2 (f - n).
        let (n, f) = (0.25f32, 0.75f32);
        for z_ndc in [-1.0f32, -0.3, 0.0, 0.6, 1.0] {
            let v = gl_to_vulkan_clip() * Vec4::new(0.0, 0.0, z_ndc, 1.0);
            let vulkan_window_z = n + v.z * (f - n);
            let gl_window_z = n + (z_ndc + 1.0) / 2.0 * (f - n);
            assert!((vulkan_window_z - gl_window_z).abs() < 1e-6);
        }
    }

    #[test]
    fn perspective_is_glu_perspective() {
        // gluPerspective: f = cot(fovy/2); m00 = f/aspect, m11 = f, m22 = (far+near)/(near-far),
        // m32 = 2 far near / (near - far), m23 = -1.
        let (fovy, aspect, near, far) = (60.0f32, 1.5f32, 1.0f32, 100.0f32);
        let m = perspective(fovy, aspect, near, far);
        let f = 1.0 / (fovy.to_radians() / 2.0).tan();
        assert!((m.x_axis.x - f / aspect).abs() < 1e-5);
        assert!((m.y_axis.y - f).abs() < 1e-5);
        assert!((m.z_axis.z - (far + near) / (near - far)).abs() < 1e-5);
        assert!((m.w_axis.z - 2.0 * far * near / (near - far)).abs() < 1e-4);
        assert_eq!(m.z_axis.w, -1.0);
    }

    #[test]
    fn viewport_origin_moves_to_the_top() {
        assert_eq!(
            viewport_to_vulkan([0, 0, 100, 50], 50),
            [0.0, 0.0, 100.0, 50.0]
        );
        assert_eq!(
            viewport_to_vulkan([10, 5, 20, 10], 100),
            [10.0, 85.0, 20.0, 10.0]
        );
    }
}
