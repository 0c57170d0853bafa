//! GL line stipple for devices whose rasterizer cannot stipple: per segment, where its first
//! drawn fragment lies in the window and what the stipple counter is there. Pure CPU; the
//! per-fragment test is `shaders/color_stipple.frag`.
//!
//! GL numbers the fragments of a line from the start of each independent line (GL_LINES) or
//! of the whole strip or loop, one number per step along the segment's major axis. A Bresenham
//! segment from window x0 to x1 (x-major) steps through the pixel columns `floor(x0)` to
//! `floor(x1) − 1` (diamond-exit rule), so fragment k of the segment has
//! `floor(x) − floor(x0) = k` and the segment contributes `|floor(x1) − floor(x0)|` numbers.
//! Only the part inside the view volume counts: GL never generates the clipped fragments.

use glam::{Vec2, Vec4};

use crate::gpu::StippleVertex;

/// Clips the clip-space segment `a`–`b` to Vulkan's view volume (−w ≤ x, y ≤ w, 0 ≤ z ≤ w)
/// by Liang–Barsky; `None` when nothing of it is inside.
pub fn clip_segment(a: Vec4, b: Vec4) -> Option<(Vec4, Vec4)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    // Each plane as the signed distance p(t) = p0 + t·dp, inside when ≥ 0.
    let planes = [
        (a.w + a.x, d.w + d.x),
        (a.w - a.x, d.w - d.x),
        (a.w + a.y, d.w + d.y),
        (a.w - a.y, d.w - d.y),
        (a.z, d.z),
        (a.w - a.z, d.w - d.z),
    ];
    for (p0, dp) in planes {
        if dp == 0.0 {
            if p0 < 0.0 {
                return None;
            }
            continue;
        }
        let t = -p0 / dp;
        if dp > 0.0 {
            t0 = t0.max(t);
        } else {
            t1 = t1.min(t);
        }
        if t0 > t1 {
            return None;
        }
    }
    Some((a + d * t0, a + d * t1))
}

/// Window (Vulkan framebuffer) coordinates of a clip-space point inside the volume, for the
/// viewport `[x, y, width, height]`.
pub fn to_window(clip: Vec4, viewport: [f32; 4]) -> Vec2 {
    let [x, y, w, h] = viewport;
    let ndc = Vec2::new(clip.x, clip.y) / clip.w;
    Vec2::new(x + (ndc.x + 1.0) * 0.5 * w, y + (ndc.y + 1.0) * 0.5 * h)
}

/// Stipple data of consecutive segments, given in clip space. `restart_each` restarts the
/// counter at every segment (GL_LINES); otherwise it runs on through them (a strip or loop).
pub fn segment_stipple(
    segments: &[[Vec4; 2]],
    restart_each: bool,
    viewport: [f32; 4],
) -> Vec<StippleVertex> {
    let mut counter = 0.0f32;
    segments
        .iter()
        .map(|&[a, b]| {
            if restart_each {
                counter = 0.0;
            }
            let Some((a, b)) = clip_segment(a, b) else {
                return StippleVertex {
                    counter,
                    ..StippleVertex::default()
                };
            };
            let (p, q) = (to_window(a, viewport), to_window(b, viewport));
            let y_major = (q.y - p.y).abs() > (q.x - p.x).abs();
            // GL's y runs upwards: stepping the negated framebuffer y numbers the same rows.
            let (from, to) = if y_major { (-p.y, -q.y) } else { (p.x, q.x) };
            let stipple = StippleVertex {
                origin: p.to_array(),
                counter,
                y_major: f32::from(u8::from(y_major)),
            };
            counter += (to.floor() - from.floor()).abs();
            stipple
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const VIEWPORT: [f32; 4] = [0.0, 0.0, 64.0, 32.0];

    /// Clip coordinates of window point (x, y) with w = 1 in VIEWPORT.
    fn at(x: f32, y: f32) -> Vec4 {
        Vec4::new(x / 32.0 - 1.0, y / 16.0 - 1.0, 0.5, 1.0)
    }

    #[test]
    fn a_strip_counts_on_and_independent_lines_restart() {
        let segments = [
            [at(2.0, 5.5), at(20.0, 5.5)],
            [at(20.0, 5.5), at(20.5, 25.0)],
        ];
        let strip = segment_stipple(&segments, false, VIEWPORT);
        assert_eq!(strip[0].counter, 0.0);
        assert_eq!(strip[0].y_major, 0.0);
        assert!((strip[0].origin[0] - 2.0).abs() < 1e-4);
        // 18 columns (2..20) before the second, y-major segment.
        assert_eq!(strip[1].counter, 18.0);
        assert_eq!(strip[1].y_major, 1.0);
        let lines = segment_stipple(&segments, true, VIEWPORT);
        assert_eq!(lines[1].counter, 0.0);
    }

    #[test]
    fn only_the_visible_part_counts() {
        // Starts 10 pixels left of the window: the first drawn fragment is at x = 0.
        let segments = [
            [at(-10.0, 3.5), at(6.0, 3.5)],
            [at(6.0, 3.5), at(12.0, 3.5)],
        ];
        let s = segment_stipple(&segments, false, VIEWPORT);
        assert!(s[0].origin[0].abs() < 1e-4, "{:?}", s[0]);
        assert_eq!(s[1].counter, 6.0);
    }

    #[test]
    fn segments_outside_the_volume_add_nothing() {
        let behind = [
            Vec4::new(0.0, 0.0, -1.0, 1.0),
            Vec4::new(0.5, 0.0, -2.0, 1.0),
        ];
        assert!(clip_segment(behind[0], behind[1]).is_none());
        let s = segment_stipple(&[behind, [at(1.0, 1.5), at(9.0, 1.5)]], false, VIEWPORT);
        assert_eq!(s[1].counter, 0.0);
    }
}
