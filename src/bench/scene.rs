//! The benchmark scene: coloured tori on a grid, unlit (the data paths) or lit by positional
//! lights with a material per torus (`ashlar bench lighting`).

use std::ops::Range;

use glam::Mat4;

use crate::geometry::Primitive;
use crate::gpu::Vertex;
use crate::render::{GlContext, RasterState};

/// A torus as quad strips (one per ring segment) over one vertex array, plus the same
/// triangles as a GL_TRIANGLES index list.
#[derive(Clone, Debug)]
pub struct Torus {
    /// All strips' vertices, strip after strip.
    pub vertices: Vec<Vertex>,
    /// Each strip's range in `vertices`.
    pub strips: Vec<Range<usize>>,
    /// Each strip's vertex indices (for glMultiDrawElements).
    pub strip_indices: Vec<Vec<u16>>,
}

impl Torus {
    /// The torus in immediate mode (for compiling display lists), with a glNormal per vertex
    /// when `with_normals` (lit frames; unlit ones send only colours, as a GL program would).
    pub fn immediate(&self, gl: &mut GlContext, with_normals: bool) {
        for strip in &self.strips {
            if gl.begin(Primitive::QuadStrip).is_err() {
                return;
            }
            for v in &self.vertices[strip.clone()] {
                vertex(gl, v, with_normals);
            }
            let _ = gl.end_recorded();
        }
    }
}

/// One glColor (glNormal) glVertex sequence of immediate mode.
pub fn vertex(gl: &mut GlContext, v: &Vertex, with_normal: bool) {
    gl.color4(v.color[0], v.color[1], v.color[2], v.color[3]);
    if with_normal {
        gl.normal3(v.normal[0], v.normal[1], v.normal[2]);
    }
    gl.vertex3(v.position[0], v.position[1], v.position[2]);
}

/// A torus of tube radius 0.35 around a ring of radius 1, `sides` tube segments and `rings`
/// ring segments, coloured by position on the ring and around the tube, with the surface's
/// unit normal at every vertex.
pub fn torus(sides: usize, rings: usize) -> Torus {
    let (sides, rings) = (sides.max(3), rings.max(3));
    let mut vertices = Vec::new();
    let mut strips = Vec::new();
    let mut strip_indices = Vec::new();
    let point = |ring: usize, side: usize| {
        let u = ring as f32 / rings as f32 * std::f32::consts::TAU;
        let v = side as f32 / sides as f32 * std::f32::consts::TAU;
        let r = 1.0 + 0.35 * v.cos();
        let position = [r * u.cos(), r * u.sin(), 0.35 * v.sin()];
        let color = [
            0.5 + 0.5 * u.cos(),
            0.5 + 0.5 * v.sin(),
            0.5 + 0.5 * (u + v).sin(),
            1.0,
        ];
        // The tube's centre is (cos u, sin u, 0): the normal points from it to the vertex.
        let normal = [v.cos() * u.cos(), v.cos() * u.sin(), v.sin()];
        Vertex::new(position, color).with_normal(normal)
    };
    for ring in 0..rings {
        let start = vertices.len();
        for side in 0..=sides {
            vertices.push(point(ring, side));
            vertices.push(point(ring + 1, side));
        }
        strip_indices.push((start as u16..vertices.len() as u16).collect());
        strips.push(start..vertices.len());
    }
    Torus {
        vertices,
        strips,
        strip_indices,
    }
}

/// Placements of `n` objects on a grid filling a `width × height` target.
pub fn grid(n: usize, width: u32, height: u32) -> Vec<Mat4> {
    (0..n)
        .map(|i| super::placement(i, n, width, height))
        .collect()
}

/// The state every torus of an unlit frame is drawn with: GL's defaults and the depth test.
pub fn unlit_state() -> RasterState {
    RasterState {
        depth_test: true,
        ..RasterState::default()
    }
}
