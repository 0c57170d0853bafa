//! The Utah teapot of table 4.3 (SPEC G5): Martin Newell's 1975 bicubic Bézier patches,
//! tessellated as GLUT does — every patch through a glMap2 evaluator with GL_AUTO_NORMAL and a
//! bilinear texture-coordinate map, then glEvalMesh2 over a `grid × grid` glMapGrid2 (7 for
//! the solid teapot, 10 for the wire one).

use glam::{Vec2, Vec3};

use crate::geometry::bezier::{BezierSurface, EvalMode, Evaluator2, Map2, MapGrid2, VertexMap2};
use crate::geometry::draw::{Draw, Immediate};
use crate::geometry::error::{at_least, grid_size, non_negative, Result};
use crate::geometry::mesh::Mesh;
use crate::geometry::solids::{to_mesh, Style};
use crate::gpu::state::FrontFace;

/// The patch table: control point indices of ten bicubic patches, row by row (4 rows of
/// constant v, 4 points along u each). Rim, body, lid and bottom (the first six) are
/// mirrored across both the xz and yz planes, handle and spout (the last four) across the xz
/// plane only, which makes Newell's 32 patches.
///
/// Public-domain data: Martin Newell's 1975 teapot (University of Utah), in the compact form
/// distributed with Mark Kilgard's GLUT (`glut_teapot.c`) and freeglut, typed in.
const PATCHES: [[u8; 16]; 10] = [
    // rim
    [102, 103, 104, 105, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
    // body
    [
        12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27,
    ],
    [
        24, 25, 26, 27, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40,
    ],
    // lid
    [
        96, 96, 96, 96, 97, 98, 99, 100, 101, 101, 101, 101, 0, 1, 2, 3,
    ],
    [
        0, 1, 2, 3, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117,
    ],
    // bottom
    [
        118, 118, 118, 118, 124, 122, 119, 121, 123, 126, 125, 120, 40, 39, 38, 37,
    ],
    // handle
    [
        41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56,
    ],
    [
        53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64, 28, 65, 66, 67,
    ],
    // spout
    [
        68, 69, 70, 71, 72, 73, 74, 75, 76, 77, 78, 79, 80, 81, 82, 83,
    ],
    [
        80, 81, 82, 83, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95,
    ],
];

/// Number of patches of [`PATCHES`] that are mirrored four ways (the rest two ways).
const FOUR_WAY: usize = 6;

/// The control points (x, y, z), z up, the teapot standing on z = 0, spout towards +x.
/// Source as for [`PATCHES`].
const POINTS: [[f32; 3]; 127] = [
    [0.2, 0.0, 2.7],
    [0.2, -0.112, 2.7],
    [0.112, -0.2, 2.7],
    [0.0, -0.2, 2.7],
    [1.3375, 0.0, 2.53125],
    [1.3375, -0.749, 2.53125],
    [0.749, -1.3375, 2.53125],
    [0.0, -1.3375, 2.53125],
    [1.4375, 0.0, 2.53125],
    [1.4375, -0.805, 2.53125],
    [0.805, -1.4375, 2.53125],
    [0.0, -1.4375, 2.53125],
    [1.5, 0.0, 2.4],
    [1.5, -0.84, 2.4],
    [0.84, -1.5, 2.4],
    [0.0, -1.5, 2.4],
    [1.75, 0.0, 1.875],
    [1.75, -0.98, 1.875],
    [0.98, -1.75, 1.875],
    [0.0, -1.75, 1.875],
    [2.0, 0.0, 1.35],
    [2.0, -1.12, 1.35],
    [1.12, -2.0, 1.35],
    [0.0, -2.0, 1.35],
    [2.0, 0.0, 0.9],
    [2.0, -1.12, 0.9],
    [1.12, -2.0, 0.9],
    [0.0, -2.0, 0.9],
    [-2.0, 0.0, 0.9],
    [2.0, 0.0, 0.45],
    [2.0, -1.12, 0.45],
    [1.12, -2.0, 0.45],
    [0.0, -2.0, 0.45],
    [1.5, 0.0, 0.225],
    [1.5, -0.84, 0.225],
    [0.84, -1.5, 0.225],
    [0.0, -1.5, 0.225],
    [1.5, 0.0, 0.15],
    [1.5, -0.84, 0.15],
    [0.84, -1.5, 0.15],
    [0.0, -1.5, 0.15],
    [-1.6, 0.0, 2.025],
    [-1.6, -0.3, 2.025],
    [-1.5, -0.3, 2.25],
    [-1.5, 0.0, 2.25],
    [-2.3, 0.0, 2.025],
    [-2.3, -0.3, 2.025],
    [-2.5, -0.3, 2.25],
    [-2.5, 0.0, 2.25],
    [-2.7, 0.0, 2.025],
    [-2.7, -0.3, 2.025],
    [-3.0, -0.3, 2.25],
    [-3.0, 0.0, 2.25],
    [-2.7, 0.0, 1.8],
    [-2.7, -0.3, 1.8],
    [-3.0, -0.3, 1.8],
    [-3.0, 0.0, 1.8],
    [-2.7, 0.0, 1.575],
    [-2.7, -0.3, 1.575],
    [-3.0, -0.3, 1.35],
    [-3.0, 0.0, 1.35],
    [-2.5, 0.0, 1.125],
    [-2.5, -0.3, 1.125],
    [-2.65, -0.3, 0.9375],
    [-2.65, 0.0, 0.9375],
    [-2.0, -0.3, 0.9],
    [-1.9, -0.3, 0.6],
    [-1.9, 0.0, 0.6],
    [1.7, 0.0, 1.425],
    [1.7, -0.66, 1.425],
    [1.7, -0.66, 0.6],
    [1.7, 0.0, 0.6],
    [2.6, 0.0, 1.425],
    [2.6, -0.66, 1.425],
    [3.1, -0.66, 0.825],
    [3.1, 0.0, 0.825],
    [2.3, 0.0, 2.1],
    [2.3, -0.25, 2.1],
    [2.4, -0.25, 2.025],
    [2.4, 0.0, 2.025],
    [2.7, 0.0, 2.4],
    [2.7, -0.25, 2.4],
    [3.3, -0.25, 2.4],
    [3.3, 0.0, 2.4],
    [2.8, 0.0, 2.475],
    [2.8, -0.25, 2.475],
    [3.525, -0.25, 2.49375],
    [3.525, 0.0, 2.49375],
    [2.9, 0.0, 2.475],
    [2.9, -0.15, 2.475],
    [3.45, -0.15, 2.5125],
    [3.45, 0.0, 2.5125],
    [2.8, 0.0, 2.4],
    [2.8, -0.15, 2.4],
    [3.2, -0.15, 2.4],
    [3.2, 0.0, 2.4],
    [0.0, 0.0, 3.15],
    [0.8, 0.0, 3.15],
    [0.8, -0.45, 3.15],
    [0.45, -0.8, 3.15],
    [0.0, -0.8, 3.15],
    [0.0, 0.0, 2.85],
    [1.4, 0.0, 2.4],
    [1.4, -0.784, 2.4],
    [0.784, -1.4, 2.4],
    [0.0, -1.4, 2.4],
    [0.4, 0.0, 2.55],
    [0.4, -0.224, 2.55],
    [0.224, -0.4, 2.55],
    [0.0, -0.4, 2.55],
    [1.3, 0.0, 2.55],
    [1.3, -0.728, 2.55],
    [0.728, -1.3, 2.55],
    [0.0, -1.3, 2.55],
    [1.3, 0.0, 2.4],
    [1.3, -0.728, 2.4],
    [0.728, -1.3, 2.4],
    [0.0, -1.3, 2.4],
    [0.0, 0.0, 0.0],
    [1.425, -0.798, 0.0],
    [1.5, 0.0, 0.075],
    [1.425, 0.0, 0.0],
    [0.798, -1.425, 0.0],
    [0.0, -1.5, 0.075],
    [0.0, -1.425, 0.0],
    [1.5, -0.84, 0.075],
    [0.84, -1.5, 0.075],
];

/// GLUT's vertical centring of the data (glTranslatef(0, 0, −1.5)).
const DATA_CENTRE_Z: f32 = 1.5;

/// GLUT's placement of the data: glRotatef(270, 1, 0, 0) · glScalef(s/2) ·
/// glTranslatef(0, 0, −1.5), i.e. (x, y, z) ↦ s/2 · (x, z − 1.5, −y): y up, spout towards +x.
fn place(p: Vec3, size: f32) -> Vec3 {
    Vec3::new(p.x, p.z - DATA_CENTRE_Z, -p.y) * (0.5 * size)
}

/// Newell's 32 patches as GLUT orders them (for each of the ten table patches: as given,
/// mirrored in y with u reversed, and for the first six also mirrored in x with u reversed and
/// turned by 180° about the vertical axis), placed for a teapot of `size`. Every patch keeps
/// the data's orientation: ∂P/∂u × ∂P/∂v points out of the teapot.
///
/// GL: the patches glutSolidTeapot hands to glMap2f.
pub fn teapot_patches(size: f32) -> Result<Vec<BezierSurface<Vec3>>> {
    non_negative("glutSolidTeapot", "size", size)?;
    let mut out = Vec::with_capacity(32);
    for (p, patch) in PATCHES.iter().enumerate() {
        let point =
            |row: usize, col: usize| Vec3::from_array(POINTS[patch[row * 4 + col] as usize]);
        let net = |f: &dyn Fn(usize, usize) -> Vec3| -> Vec<Vec<Vec3>> {
            (0..4)
                .map(|row| (0..4).map(|col| place(f(row, col), size)).collect())
                .collect()
        };
        let mut nets = vec![
            net(&|r, c| point(r, c)),
            net(&|r, c| point(r, 3 - c) * Vec3::new(1.0, -1.0, 1.0)),
        ];
        if p < FOUR_WAY {
            nets.push(net(&|r, c| point(r, 3 - c) * Vec3::new(-1.0, 1.0, 1.0)));
            nets.push(net(&|r, c| point(r, c) * Vec3::new(-1.0, -1.0, 1.0)));
        }
        for rows in nets {
            out.push(BezierSurface::new(rows)?);
        }
    }
    Ok(out)
}

/// The teapot tessellated over a `grid × grid` mesh per patch, as GLUT's `teapot(grid, scale,
/// type)` does: GL_FILL quad strips (`EvalMode::Fill`), GL_LINE line strips or GL_POINT.
/// Texture coordinates are (u, v) over each patch (GLUT's bilinear glMap2 of
/// GL_MAP2_TEXTURE_COORD_2). GLUT's patch quads are clockwise seen from outside (the teapot's
/// well-known winding: programs that cull set glFrontFace(GL_CW) around it), so the draws
/// carry `FrontFace::Cw`, their front being the outside, and meshes made from them are
/// counter-clockwise outside like every other Ashlar mesh. Normals are GL_AUTO_NORMAL's,
/// normalized, with the degenerate-point fallback of [`BezierSurface::<Vec3>::normal`] at the
/// collapsed rows of the lid's knob and the bottom's centre (where GL's own normal is zero).
/// Errors: a negative or non-finite size, grid < 1.
///
/// GL: the tessellation inside glutSolidTeapot / glutWireTeapot.
pub fn teapot_grid_draws(size: f32, grid: i32, mode: EvalMode) -> Result<Vec<Draw>> {
    at_least("glutSolidTeapot", "grid", grid, 1, "an integer ≥ 1")?;
    grid_size(
        "glutSolidTeapot",
        "grid × grid",
        grid.into(),
        grid.into(),
        32,
    )?;
    let tex = Map2::new(
        0.0,
        1.0,
        0.0,
        1.0,
        vec![
            vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)],
            vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)],
        ],
    )?;
    let grid_state = MapGrid2::new(grid, 0.0, 1.0, grid, 0.0, 1.0)?;
    let mut gl = Immediate::new();
    gl.front_face(FrontFace::Cw);
    for surface in teapot_patches(size)? {
        let evaluator = Evaluator2 {
            vertex: Some(VertexMap2::Vertex3(Map2 {
                u1: 0.0,
                u2: 1.0,
                v1: 0.0,
                v2: 1.0,
                surface,
            })),
            tex_coord: Some(tex.clone()),
            auto_normal: true,
            grid: grid_state,
            ..Evaluator2::default()
        };
        evaluator.eval_mesh_into(&mut gl, mode, 0, grid, 0, grid)?;
    }
    gl.finish()
}

/// The teapot of edge scale `size` as GLUT draws it: solid with a 7 × 7 grid per patch, wire
/// with 10 × 10 line strips.
///
/// GL: glutSolidTeapot / glutWireTeapot (table 4.3).
pub fn teapot_draws(style: Style, size: f32) -> Result<Vec<Draw>> {
    match style {
        Style::Solid => teapot_grid_draws(size, 7, EvalMode::Fill),
        Style::Wire => teapot_grid_draws(size, 10, EvalMode::Line),
    }
}

/// [`teapot_draws`] as a mesh.
///
/// GL: glutSolidTeapot / glutWireTeapot.
pub fn teapot(style: Style, size: f32) -> Result<Mesh> {
    to_mesh(&teapot_draws(style, size)?)
}
