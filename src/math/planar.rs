//! Matrices of the planar multi-pass techniques (textbook 9.3.1 and 9.4.1): the reflection in a
//! plane (9.6–9.7) and the projection onto a plane from a light (9.13–9.15).
//!
//! Planes are `[a, b, c, d]` with `a x + b y + c z + d = 0`; the signed distance-like value
//! `plane · (x, y, z, 1)` is positive on the side the normal `(a, b, c)` points to.

use glam::{Mat4, Vec3, Vec4};

use super::error::{Error, Result};
use super::quaternion::try_mat3_from_rotation_arc;

/// A plane `[a, b, c, d]` with `(a, b, c)` scaled to unit length: the normal and the offset
/// `d`, so `n · x + d` is the signed distance of x.
pub fn try_normalize_plane(plane: Vec4) -> Result<(Vec3, f32)> {
    if !plane.is_finite() {
        return Err(Error::NotFinite { what: "plane" });
    }
    let normal = plane.truncate();
    let length = normal.length();
    if length == 0.0 || !length.is_finite() {
        return Err(Error::ZeroVector {
            what: "plane normal",
        });
    }
    Ok((normal / length, plane.w / length))
}

/// The reflection in `plane`, built as the textbook does: F = R(n, (0,1,0)) T(−p) (9.6) moves
/// the plane onto y = 0 (p is the plane's point nearest the origin, R the rotation of 3.67),
/// S(1, −1, 1) mirrors, and M = F⁻¹ S(1, −1, 1) F (9.7). Equal, up to rounding, to the
/// Householder form `I − 2 n nᵀ` with translation `−2 d n` (tested).
pub fn try_reflection_matrix(plane: Vec4) -> Result<Mat4> {
    let (n, d) = try_normalize_plane(plane)?;
    let p = -d * n;
    let rotation = Mat4::from_mat3(try_mat3_from_rotation_arc(n, Vec3::Y)?);
    let f = rotation * Mat4::from_translation(-p);
    // F is rigid: F⁻¹ = T(p) Rᵀ.
    let f_inverse = Mat4::from_translation(p) * rotation.transpose();
    Ok(f_inverse * Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0)) * f)
}

/// The projection onto `plane` from `light` (x, y, z, w): a point light at (x, y, z)/w, or a
/// directional light shining from direction (x, y, z) when w = 0. With L = light and
/// P = plane, M = (P·L) I − L Pᵀ. For w = 1 this is the textbook's 9.15 written out (9.14 as a
/// matrix); for P = (0, 1, 0, 0) it is 9.13. Points on the light's side of the plane map to
/// their shadow on it; the caller discards what is not between the light and the plane (see
/// [`shadow_clip_planes`]).
///
/// An error for a non-finite input, a zero plane normal, a zero light, or a light on the
/// plane (P·L = 0: every shadow would be at infinity or degenerate).
pub fn try_shadow_matrix(plane: Vec4, light: Vec4) -> Result<Mat4> {
    let (n, d) = try_normalize_plane(plane)?;
    if !light.is_finite() {
        return Err(Error::NotFinite { what: "light" });
    }
    if light == Vec4::ZERO {
        return Err(Error::ZeroVector { what: "light" });
    }
    let light = normalize_light(light);
    if !light.is_finite() {
        return Err(Error::NotFinite {
            what: "light / w (w too small)",
        });
    }
    // The plane's sign is free; the one facing the light keeps every projected w positive
    // (the GPU discards what has w < 0), so shadows come out whichever way the normal points.
    let mut p = n.extend(d);
    if p.dot(light) < 0.0 {
        p = -p;
    }
    let dot = p.dot(light);
    if dot.abs() <= f32::EPSILON * light.abs().max_element().max(1.0) {
        return Err(Error::Degenerate {
            what: "shadow light",
            why: "the light lies in the receiver plane (or a directional light is parallel to it)",
        });
    }
    let outer = Mat4::from_cols(light * p.x, light * p.y, light * p.z, light * p.w);
    let matrix = Mat4::from_diagonal(Vec4::splat(dot)) - outer;
    if !matrix.is_finite() {
        return Err(Error::NotFinite {
            what: "shadow matrix (light too far for f32)",
        });
    }
    Ok(matrix)
}

/// World-space planes that keep exactly the parts of an occluder between the receiver plane
/// and the light: on the light's side of the receiver and, for a point light, nearer to the
/// plane than the light is (beyond it the projection flips through infinity: the textbook's
/// "false shadows" of 9.4.1, which it clips on the CPU before projecting). The second plane
/// is `None` for a directional light (nothing lies beyond it).
pub fn shadow_clip_planes(plane: Vec4, light: Vec4) -> Result<(Vec4, Option<Vec4>)> {
    let (n, d) = try_normalize_plane(plane)?;
    let p = n.extend(d);
    let light = normalize_light(light);
    let side = p.dot(light);
    let towards_light = if side >= 0.0 { p } else { -p };
    let below_light = (light.w != 0.0).then(|| {
        // Signed distance of the light from the plane, measured on its side: keep points with
        // |distance| < |light distance|.
        let light_distance = side.abs();
        Vec4::new(0.0, 0.0, 0.0, light_distance) - towards_light
    });
    Ok((towards_light, below_light))
}

/// The plane in the coordinates that `matrix` maps into world space: for world = M x,
/// `plane · (M x) = (Mᵀ plane) · x`.
pub fn plane_in(plane: Vec4, matrix: Mat4) -> Vec4 {
    matrix.transpose() * plane
}

/// A point light scaled to w = 1 (a negative w would flip the sign of every projected w and
/// put the shadow behind the camera's clip volume); directional lights as they are.
fn normalize_light(light: Vec4) -> Vec4 {
    if light.w == 0.0 {
        light
    } else {
        light / light.w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat3;

    fn close(a: Mat4, b: Mat4, tolerance: f32) -> bool {
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array())
            .all(|(x, y)| (x - y).abs() <= tolerance)
    }

    #[test]
    fn reflection_equals_the_householder_form() {
        for plane in [
            Vec4::new(0.0, 1.0, 0.0, 0.0),
            Vec4::new(0.0, 2.0, 0.0, 1.0),
            Vec4::new(1.0, 1.0, 0.0, -3.0),
            Vec4::new(0.3, -0.5, 0.8, 2.0),
            Vec4::new(0.0, -1.0, 0.0, 0.5),
        ] {
            let (n, d) = try_normalize_plane(plane).expect("plane");
            let linear =
                Mat3::IDENTITY - Mat3::from_cols(n * (2.0 * n.x), n * (2.0 * n.y), n * (2.0 * n.z));
            let householder = Mat4::from_translation(-2.0 * d * n) * Mat4::from_mat3(linear);
            let m = try_reflection_matrix(plane).expect("reflection");
            assert!(close(m, householder, 1e-5), "{plane}: {m} vs {householder}");
            // Involution, and points of the plane stay.
            assert!(close(m * m, Mat4::IDENTITY, 1e-5));
            let on_plane = -d * n + n.any_orthonormal_vector() * 3.0;
            assert!((m.transform_point3(on_plane) - on_plane).length() < 1e-4);
        }
    }

    #[test]
    fn shadow_matrix_reduces_to_9_13_and_solves_9_14() {
        let l = Vec3::new(1.5, 4.0, -2.0);
        let m = try_shadow_matrix(Vec4::Y, l.extend(1.0)).expect("matrix");
        // (9.13), rows written out.
        let expected = Mat4::from_cols_array_2d(&[
            [l.y, 0.0, 0.0, 0.0],
            [-l.x, 0.0, -l.z, -1.0],
            [0.0, 0.0, l.y, 0.0],
            [0.0, 0.0, 0.0, l.y],
        ]);
        assert!(close(m, expected, 1e-6), "{m} vs {expected}");
        // (9.14) for a general plane: p = l − (d + n·l)/(n·(v − l)) (v − l).
        let plane = Vec4::new(0.2, 1.0, -0.3, 0.7);
        let (n, d) = try_normalize_plane(plane).expect("plane");
        let m = try_shadow_matrix(plane, l.extend(1.0)).expect("matrix");
        for v in [Vec3::new(0.3, 1.0, 0.2), Vec3::new(-1.0, 2.5, 1.0)] {
            let p = l - (d + n.dot(l)) / n.dot(v - l) * (v - l);
            let projected = m * v.extend(1.0);
            let projected = projected.truncate() / projected.w;
            assert!((projected - p).length() < 1e-4, "{projected} vs {p}");
            assert!((n.dot(projected) + d).abs() < 1e-4);
        }
    }

    #[test]
    fn the_plane_s_sign_does_not_flip_projected_w() {
        let light = Vec4::new(0.5, 3.0, -0.2, 1.0);
        let v = Vec4::new(0.1, 1.0, 0.3, 1.0);
        for plane in [Vec4::Y, -Vec4::Y, Vec4::Y * 2.5] {
            let m = try_shadow_matrix(plane, light).expect("matrix");
            let projected = m * v;
            assert!(projected.w > 0.0, "{plane}: w = {}", projected.w);
            assert!((projected.y / projected.w).abs() < 1e-6);
        }
    }

    #[test]
    fn directional_shadow_moves_points_along_the_light() {
        let direction = Vec3::new(1.0, 2.0, 0.5);
        let m = try_shadow_matrix(Vec4::Y, direction.extend(0.0)).expect("matrix");
        let v = Vec3::new(0.5, 2.0, -1.0);
        let projected = m * v.extend(1.0);
        let projected = projected.truncate() / projected.w;
        assert!(projected.y.abs() < 1e-6);
        let moved = v - projected;
        assert!(
            moved.cross(direction).length() < 1e-5,
            "{moved} ∥ {direction}"
        );
    }

    #[test]
    fn clip_planes_keep_the_slab_between_plane_and_light() {
        let light = Vec4::new(0.0, 4.0, 0.0, 1.0);
        let (a, b) = shadow_clip_planes(Vec4::Y, light).expect("planes");
        let b = b.expect("a point light has a far plane");
        let keep = |y: f32| {
            let p = Vec4::new(0.3, y, -0.2, 1.0);
            a.dot(p) >= 0.0 && b.dot(p) >= 0.0
        };
        assert!(keep(1.0) && keep(3.9));
        assert!(!keep(-0.5) && !keep(4.5));
        // A light below a flipped plane: the same slab.
        let (a, b) = shadow_clip_planes(-Vec4::Y, light * 2.0).expect("planes");
        let p = Vec4::new(0.0, 2.0, 0.0, 1.0);
        assert!(a.dot(p) > 0.0 && b.is_some_and(|b| b.dot(p) > 0.0));
        let (a, b) = shadow_clip_planes(Vec4::Y, Vec4::new(0.0, 1.0, 0.0, 0.0)).expect("planes");
        assert_eq!(b, None);
        assert!(a.dot(Vec4::new(0.0, 100.0, 0.0, 1.0)) > 0.0);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        assert!(try_reflection_matrix(Vec4::new(0.0, 0.0, 0.0, 1.0)).is_err());
        assert!(try_reflection_matrix(Vec4::new(f32::NAN, 1.0, 0.0, 0.0)).is_err());
        assert!(try_shadow_matrix(Vec4::Y, Vec4::ZERO).is_err());
        // w so small that the light's position overflows.
        assert!(try_shadow_matrix(Vec4::Y, Vec4::new(0.0, 1.0, 0.0, 1e-39)).is_err());
        // A point light on the plane, a directional light parallel to it.
        assert!(try_shadow_matrix(Vec4::Y, Vec4::new(1.0, 0.0, 0.0, 1.0)).is_err());
        assert!(try_shadow_matrix(Vec4::Y, Vec4::new(1.0, 0.0, 0.0, 0.0)).is_err());
    }
}
