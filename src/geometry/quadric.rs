//! GLU quadrics (SPEC G3, textbook 4.2.1 and table 4.2): sphere, cylinder/cone, disk and
//! partial disk, with GLU's draw styles, normals, orientation and generated texture
//! coordinates.
//!
//! Each surface is emitted as the GL calls SGI's reference GLU (`libutil/quad.c`) makes — the
//! same primitives, vertex order, angles and texture coordinates — recorded with
//! [`Immediate`], so [`Quadric::sphere_draws`] and friends are what a GLU user's program sends
//! to GL, and [`Quadric::sphere`] and friends are the meshes GL rasterizes from them. Angles
//! run from +y towards +x (`x = r·sin φ`, `y = r·cos φ`), as in GLU and the textbook.
//!
//! Where the reference implementation reads caches it never filled or writes non-unit normals,
//! Ashlar writes what the surrounding code evidently intends; each such place says so. SGI's
//! GLU also silently clamps slices and stacks to 239 (its cache size); Ashlar does not, since
//! that limit belongs to a fixed-size array, not to the definition.

// The loops run over GLU's slice and stack indices, which address several caches at once.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

use crate::geometry::draw::{Draw, Immediate};
use crate::geometry::error::{
    at_least, finite, grid_size, invalid, non_negative, positive, Result,
};
use crate::geometry::mesh::Mesh;
use crate::geometry::Primitive;
use crate::gpu::state::ShadeModel;

/// How a quadric is drawn (table 4.2).
///
/// GL: gluQuadricDrawStyle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DrawStyle {
    /// GLU_FILL: solid polygons.
    #[default]
    Fill,
    /// GLU_LINE: the polygons' edges as lines.
    Line,
    /// GLU_POINT: the vertices as points.
    Point,
    /// GLU_SILHOUETTE: lines, without the edges between coplanar faces.
    Silhouette,
}

/// Which normals a quadric gets.
///
/// GL: gluQuadricNormals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normals {
    /// GLU_NONE: no normals.
    None,
    /// GLU_FLAT: one normal per face (meshes are flat shaded).
    Flat,
    /// GLU_SMOOTH: one normal per vertex, the surface's own.
    #[default]
    Smooth,
}

/// Which side is the outside (front faces and normals).
///
/// GL: gluQuadricOrientation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// GLU_OUTSIDE: normals point away from the axis / centre, disks face +z.
    #[default]
    Outside,
    /// GLU_INSIDE: normals and winding reversed.
    Inside,
}

/// A quadric's drawing state; `Quadric::default()` is gluNewQuadric's (fill, smooth, outside,
/// no texture coordinates).
///
/// GL: GLUquadricObj (gluNewQuadric).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default)]
pub struct Quadric {
    /// GL: gluQuadricDrawStyle.
    pub draw_style: DrawStyle,
    /// GL: gluQuadricNormals.
    pub normals: Normals,
    /// GL: gluQuadricOrientation.
    pub orientation: Orientation,
    /// GL: gluQuadricTexture.
    pub texture: bool,
}

/// `sin` and `cos` of `angle` computed as GLU does: the angle rounded to `GLfloat` first.
fn sin_cos(angle: f64) -> (f32, f32) {
    let a = angle as f32 as f64;
    (a.sin() as f32, a.cos() as f32)
}

impl Quadric {
    /// A quadric with the given draw style and gluNewQuadric's other defaults.
    pub fn with_style(draw_style: DrawStyle) -> Self {
        Self {
            draw_style,
            ..Self::default()
        }
    }

    fn sign(&self) -> f32 {
        match self.orientation {
            Orientation::Outside => 1.0,
            Orientation::Inside => -1.0,
        }
    }

    /// The mesh GL rasterizes from `draws`: flat shaded when the normals are GLU_FLAT.
    fn mesh(&self, draws: &[Draw]) -> Result<Mesh> {
        let shade = if self.normals == Normals::Flat {
            ShadeModel::Flat
        } else {
            ShadeModel::Smooth
        };
        Mesh::from_draws(draws, shade)
    }

    /// A sphere of `radius` around the origin, `slices` around the z axis and `stacks` from
    /// +z (stack 0) to −z, in GLU's call order. Texture coordinates are s = 1 − i/slices along the
    /// slices and t = 1 − j/stacks from the north pole (t = 1) down. Filled without texture
    /// coordinates the poles are triangle fans, otherwise every stack is a quad strip.
    ///
    /// Errors: slices < 2, stacks < 1, a negative or non-finite radius.
    ///
    /// GL: gluSphere (textbook 4.2.1).
    pub fn sphere_draws(&self, radius: f32, slices: i32, stacks: i32) -> Result<Vec<Draw>> {
        self.sphere_impl("gluSphere", radius, slices, stacks)
    }

    pub(crate) fn sphere_impl(
        &self,
        function: &'static str,
        radius: f32,
        slices: i32,
        stacks: i32,
    ) -> Result<Vec<Draw>> {
        let f = function;
        at_least(f, "slices", slices, 2, "an integer ≥ 2")?;
        at_least(f, "stacks", stacks, 1, "an integer ≥ 1")?;
        grid_size(f, "slices × stacks", slices.into(), stacks.into(), 1)?;
        non_negative(f, "radius", radius)?;
        let (ns, nt) = (slices as usize, stacks as usize);
        let sign = self.sign();
        let outside = self.orientation == Orientation::Outside;
        // Longitude φ_i (slices) and colatitude θ_j (stacks); the seam column repeats
        // column 0 exactly.
        let mut phi: Vec<(f32, f32)> = (0..ns)
            .map(|i| sin_cos(2.0 * PI * i as f64 / ns as f64))
            .collect();
        phi.push(phi[0]);
        let theta: Vec<(f32, f32)> = (0..=nt)
            .map(|j| sin_cos(PI * j as f64 / nt as f64))
            .collect();
        // Face-centre angles for GLU_FLAT: φ'_i between columns i − 1 and i, θ'_j between
        // rings j − 1 and j.
        let mut phi_face: Vec<(f32, f32)> = (0..ns)
            .map(|i| sin_cos(2.0 * PI * (i as f64 - 0.5) / ns as f64))
            .collect();
        phi_face.push(phi_face[0]);
        let theta_face: Vec<(f32, f32)> = (0..=nt)
            .map(|j| sin_cos(PI * (j as f64 - 0.5) / nt as f64))
            .collect();
        let ring_radius = |j: usize| {
            if j == 0 || j == nt {
                // GLU forces the poles to a point.
                0.0
            } else {
                radius * theta[j].0
            }
        };
        let pos = |i: usize, j: usize| {
            let r = ring_radius(j);
            Vec3::new(r * phi[i].0, r * phi[i].1, radius * theta[j].1)
        };
        let dir = |(sp, cp): (f32, f32), (st, ct): (f32, f32)| {
            Vec3::new(sp * st * sign, cp * st * sign, ct * sign)
        };
        let smooth = |i: usize, j: usize| dir(phi[i], theta[j]);
        let tex =
            |i: usize, j: usize| Vec2::new(1.0 - i as f32 / ns as f32, 1.0 - j as f32 / nt as f32);
        let mut gl = Immediate::new();
        let texture = self.texture;
        let emit = |gl: &mut Immediate, i: usize, j: usize| {
            if texture {
                gl.tex_coord(tex(i, j));
            }
            gl.vertex(pos(i, j));
        };
        match self.draw_style {
            DrawStyle::Fill => {
                let (start, finish) = if texture {
                    (0, nt)
                } else {
                    (1, nt.saturating_sub(1))
                };
                if !texture {
                    // North cap: ring 1 around the pole, counter-clockwise from the front.
                    if self.normals == Normals::Smooth {
                        gl.normal(smooth(0, 0));
                    }
                    gl.begin(Primitive::TriangleFan);
                    gl.vertex(Vec3::new(0.0, 0.0, radius));
                    let order: Vec<usize> = if outside {
                        (0..=ns).rev().collect()
                    } else {
                        (0..=ns).collect()
                    };
                    for i in order {
                        match self.normals {
                            Normals::Smooth => gl.normal(smooth(i, 1)),
                            // The normal of the face each fan triangle ends on.
                            Normals::Flat if outside && i != ns => {
                                gl.normal(dir(phi_face[i + 1], theta_face[1]))
                            }
                            Normals::Flat if !outside => gl.normal(dir(phi_face[i], theta_face[1])),
                            _ => {}
                        }
                        gl.vertex(pos(i, 1));
                    }
                    gl.end();
                    // South cap around ring stacks − 1. (GLU's pole normal reads its slice
                    // cache at index `stacks`; that term is multiplied by sin π ≈ 0, so the
                    // pole normal is ±z, written here directly.)
                    if self.normals == Normals::Smooth {
                        gl.normal(smooth(0, nt));
                    }
                    gl.begin(Primitive::TriangleFan);
                    gl.vertex(Vec3::new(0.0, 0.0, -radius));
                    let order: Vec<usize> = if outside {
                        (0..=ns).collect()
                    } else {
                        (0..=ns).rev().collect()
                    };
                    for i in order {
                        match self.normals {
                            Normals::Smooth => gl.normal(smooth(i, nt - 1)),
                            Normals::Flat if outside => gl.normal(dir(phi_face[i], theta_face[nt])),
                            Normals::Flat if i != ns => {
                                gl.normal(dir(phi_face[i + 1], theta_face[nt]))
                            }
                            _ => {}
                        }
                        gl.vertex(pos(i, nt - 1));
                    }
                    gl.end();
                }
                for j in start..finish {
                    // Outside: the lower ring (j + 1) first, which makes the strip's quads
                    // counter-clockwise seen from outside; inside the other way round.
                    let (first, second) = if outside { (j + 1, j) } else { (j, j + 1) };
                    gl.begin(Primitive::QuadStrip);
                    for i in 0..=ns {
                        if self.normals == Normals::Smooth {
                            gl.normal(smooth(i, first));
                        }
                        emit(&mut gl, i, first);
                        match self.normals {
                            Normals::Smooth => gl.normal(smooth(i, second)),
                            // Set before the quad's provoking vertex: the face between
                            // columns i − 1 and i of stack j.
                            Normals::Flat => gl.normal(dir(phi_face[i], theta_face[j + 1])),
                            Normals::None => {}
                        }
                        emit(&mut gl, i, second);
                    }
                    gl.end();
                }
            }
            DrawStyle::Point => {
                gl.begin(Primitive::Points);
                for j in 0..=nt {
                    for i in 0..ns {
                        if self.normals != Normals::None {
                            gl.normal(smooth(i, j));
                        }
                        emit(&mut gl, i, j);
                    }
                }
                gl.end();
            }
            DrawStyle::Line | DrawStyle::Silhouette => {
                // A sphere has no coplanar neighbours, so GLU draws both styles alike:
                // the inner latitude circles, then the meridians.
                for j in 1..nt {
                    gl.begin(Primitive::LineStrip);
                    for i in 0..=ns {
                        match self.normals {
                            Normals::Smooth => gl.normal(smooth(i, j)),
                            Normals::Flat => gl.normal(dir(phi_face[i], theta[j])),
                            Normals::None => {}
                        }
                        emit(&mut gl, i, j);
                    }
                    gl.end();
                }
                for i in 0..ns {
                    gl.begin(Primitive::LineStrip);
                    for j in 0..=nt {
                        match self.normals {
                            Normals::Smooth => gl.normal(smooth(i, j)),
                            Normals::Flat => gl.normal(dir(phi[i], theta_face[j])),
                            Normals::None => {}
                        }
                        emit(&mut gl, i, j);
                    }
                    gl.end();
                }
            }
        }
        gl.finish()
    }

    /// [`Quadric::sphere_draws`] as a mesh.
    ///
    /// GL: gluSphere.
    pub fn sphere(&self, radius: f32, slices: i32, stacks: i32) -> Result<Mesh> {
        self.mesh(&self.sphere_draws(radius, slices, stacks)?)
    }

    /// A cylinder along +z from z = 0 (radius `base`) to z = `height` (radius `top`), open at
    /// both ends; a cone when `top` is 0. `slices` around the axis, `stacks` along it. Texture
    /// coordinates are s = 1 − i/slices, t = j/stacks (t = 0 at the base). GLU_LINE draws
    /// every stack circle and the slice lines; GLU_SILHOUETTE only the end circles and the
    /// slice lines (faces of one slice are coplanar).
    ///
    /// Errors: slices < 2, stacks < 1, a negative or non-finite radius or height, or
    /// `base = top` with `height = 0` (no surface to take a normal of).
    ///
    /// Where the reference GLU differs: its GLU_INSIDE negates only the normals' xy part (a
    /// cone's inside normals keep the outside's z); its slice lines get normals with z = 0
    /// (not unit for cones); GLU_POINT and GLU_SILHOUETTE with GLU_FLAT read a normal cache it
    /// did not fill. Here inside normals are the outside ones negated, and those lines and
    /// points get the smooth normal.
    ///
    /// GL: gluCylinder (textbook 4.2.1).
    pub fn cylinder_draws(
        &self,
        base: f32,
        top: f32,
        height: f32,
        slices: i32,
        stacks: i32,
    ) -> Result<Vec<Draw>> {
        self.cylinder_impl("gluCylinder", base, top, height, slices, stacks)
    }

    pub(crate) fn cylinder_impl(
        &self,
        function: &'static str,
        base: f32,
        top: f32,
        height: f32,
        slices: i32,
        stacks: i32,
    ) -> Result<Vec<Draw>> {
        let f = function;
        at_least(f, "slices", slices, 2, "an integer ≥ 2")?;
        at_least(f, "stacks", stacks, 1, "an integer ≥ 1")?;
        grid_size(f, "slices × stacks", slices.into(), stacks.into(), 1)?;
        non_negative(f, "baseRadius", base)?;
        non_negative(f, "topRadius", top)?;
        non_negative(f, "height", height)?;
        let delta = base - top;
        let length = (delta * delta + height * height).sqrt();
        if length == 0.0 {
            return Err(invalid(
                f,
                "height",
                height,
                "> 0 when baseRadius = topRadius (otherwise the surface has no extent)",
            ));
        }
        let (ns, nt) = (slices as usize, stacks as usize);
        let sign = self.sign();
        let outside = self.orientation == Orientation::Outside;
        let z_normal = delta / length;
        let xy_ratio = height / length;
        let mut around: Vec<(f32, f32)> = (0..ns)
            .map(|i| sin_cos(2.0 * PI * i as f64 / ns as f64))
            .collect();
        around.push(around[0]);
        let mut around_face: Vec<(f32, f32)> = (0..ns)
            .map(|i| sin_cos(2.0 * PI * (i as f64 - 0.5) / ns as f64))
            .collect();
        around_face.push(around_face[0]);
        let normal_at = |(s, c): (f32, f32)| {
            Vec3::new(xy_ratio * s * sign, xy_ratio * c * sign, z_normal * sign)
        };
        let z = |j: usize| j as f32 * height / nt as f32;
        let r = |j: usize| base - delta * (j as f32 / nt as f32);
        let pos = |i: usize, j: usize| Vec3::new(r(j) * around[i].0, r(j) * around[i].1, z(j));
        let tex = |i: usize, j: usize| Vec2::new(1.0 - i as f32 / ns as f32, j as f32 / nt as f32);
        let texture = self.texture;
        let emit = |gl: &mut Immediate, i: usize, j: usize| {
            if texture {
                gl.tex_coord(tex(i, j));
            }
            gl.vertex(pos(i, j));
        };
        let line_normal = |gl: &mut Immediate, i: usize| match self.normals {
            Normals::Flat => gl.normal(normal_at(around_face[i])),
            Normals::Smooth => gl.normal(normal_at(around[i])),
            Normals::None => {}
        };
        let mut gl = Immediate::new();
        match self.draw_style {
            DrawStyle::Fill => {
                for j in 0..nt {
                    let (first, second) = if outside { (j, j + 1) } else { (j + 1, j) };
                    gl.begin(Primitive::QuadStrip);
                    for i in 0..=ns {
                        // GLU_FLAT: the normal current at column i's vertices is the face
                        // between columns i − 1 and i, whose provoking vertex they are.
                        line_normal(&mut gl, i);
                        emit(&mut gl, i, first);
                        emit(&mut gl, i, second);
                    }
                    gl.end();
                }
            }
            DrawStyle::Point => {
                gl.begin(Primitive::Points);
                for i in 0..ns {
                    if self.normals != Normals::None {
                        gl.normal(normal_at(around[i]));
                    }
                    for j in 0..=nt {
                        emit(&mut gl, i, j);
                    }
                }
                gl.end();
            }
            DrawStyle::Line | DrawStyle::Silhouette => {
                let circles: Vec<usize> = if self.draw_style == DrawStyle::Line {
                    (1..nt).chain([0, nt]).collect()
                } else {
                    vec![0, nt]
                };
                for j in circles {
                    gl.begin(Primitive::LineStrip);
                    for i in 0..=ns {
                        line_normal(&mut gl, i);
                        emit(&mut gl, i, j);
                    }
                    gl.end();
                }
                for i in 0..ns {
                    if self.normals != Normals::None {
                        gl.normal(normal_at(around[i]));
                    }
                    gl.begin(Primitive::LineStrip);
                    for j in 0..=nt {
                        emit(&mut gl, i, j);
                    }
                    gl.end();
                }
            }
        }
        gl.finish()
    }

    /// [`Quadric::cylinder_draws`] as a mesh.
    ///
    /// GL: gluCylinder.
    pub fn cylinder(
        &self,
        base: f32,
        top: f32,
        height: f32,
        slices: i32,
        stacks: i32,
    ) -> Result<Mesh> {
        self.mesh(&self.cylinder_draws(base, top, height, slices, stacks)?)
    }

    /// A disk in the z = 0 plane from radius `inner` to `outer`, `slices` around and `loops`
    /// rings; facing +z outside. Texture coordinates map the outer circle onto the unit
    /// square's inscribed circle: s = 0.5 + x / (2·outer), t = 0.5 + y / (2·outer).
    ///
    /// Errors: as [`Quadric::partial_disk_draws`].
    ///
    /// GL: gluDisk (textbook 4.2.1).
    pub fn disk_draws(&self, inner: f32, outer: f32, slices: i32, loops: i32) -> Result<Vec<Draw>> {
        self.partial_disk_impl("gluDisk", inner, outer, slices, loops, 0.0, 360.0)
    }

    /// [`Quadric::disk_draws`] as a mesh.
    ///
    /// GL: gluDisk.
    pub fn disk(&self, inner: f32, outer: f32, slices: i32, loops: i32) -> Result<Mesh> {
        self.mesh(&self.disk_draws(inner, outer, slices, loops)?)
    }

    /// The part of a disk from `start_degrees` (0 = +y, increasing towards +x) sweeping
    /// `sweep_degrees`. As in GLU a negative sweep is turned into a positive one starting at
    /// `start + sweep`, and a sweep beyond ±360° is a full disk. GLU_SILHOUETTE draws the
    /// outer and inner circles and, for a partial sweep, the two radial end edges.
    ///
    /// Errors: slices < 2, loops < 1, `outer` not > 0, `inner` negative or greater than
    /// `outer`, non-finite angles.
    ///
    /// GL: gluPartialDisk.
    pub fn partial_disk_draws(
        &self,
        inner: f32,
        outer: f32,
        slices: i32,
        loops: i32,
        start_degrees: f32,
        sweep_degrees: f32,
    ) -> Result<Vec<Draw>> {
        self.partial_disk_impl(
            "gluPartialDisk",
            inner,
            outer,
            slices,
            loops,
            start_degrees,
            sweep_degrees,
        )
    }

    /// [`Quadric::partial_disk_draws`] as a mesh.
    ///
    /// GL: gluPartialDisk.
    pub fn partial_disk(
        &self,
        inner: f32,
        outer: f32,
        slices: i32,
        loops: i32,
        start_degrees: f32,
        sweep_degrees: f32,
    ) -> Result<Mesh> {
        self.mesh(&self.partial_disk_draws(
            inner,
            outer,
            slices,
            loops,
            start_degrees,
            sweep_degrees,
        )?)
    }

    #[allow(clippy::too_many_arguments)]
    fn partial_disk_impl(
        &self,
        function: &'static str,
        inner: f32,
        outer: f32,
        slices: i32,
        loops: i32,
        start_degrees: f32,
        sweep_degrees: f32,
    ) -> Result<Vec<Draw>> {
        at_least(function, "slices", slices, 2, "an integer ≥ 2")?;
        at_least(function, "loops", loops, 1, "an integer ≥ 1")?;
        grid_size(function, "slices × loops", slices.into(), loops.into(), 1)?;
        positive(function, "outerRadius", outer)?;
        non_negative(function, "innerRadius", inner)?;
        if inner > outer {
            return Err(invalid(
                function,
                "innerRadius",
                inner,
                "at most outerRadius",
            ));
        }
        finite(function, "startAngle", start_degrees)?;
        finite(function, "sweepAngle", sweep_degrees)?;
        let (ns, nl) = (slices as usize, loops as usize);
        let (mut start, mut sweep) = (start_degrees as f64, sweep_degrees as f64);
        if !(-360.0..=360.0).contains(&sweep) {
            sweep = 360.0;
        }
        if sweep < 0.0 {
            start += sweep;
            sweep = -sweep;
        }
        let full = sweep == 360.0;
        let columns = if full { ns } else { ns + 1 };
        let offset = start / 180.0 * PI;
        let mut around: Vec<(f32, f32)> = (0..=ns)
            .map(|i| sin_cos(offset + (PI * sweep / 180.0) * i as f64 / ns as f64))
            .collect();
        if full {
            around[ns] = around[0];
        }
        let outside = self.orientation == Orientation::Outside;
        let delta = outer - inner;
        let r = |j: usize| outer - delta * (j as f32 / nl as f32);
        let texture = self.texture;
        let emit = |gl: &mut Immediate, i: usize, radius: f32| {
            let (s, c) = around[i];
            if texture {
                let scale = radius / outer / 2.0;
                gl.tex_coord(Vec2::new(scale * s + 0.5, scale * c + 0.5));
            }
            gl.vertex(Vec3::new(radius * s, radius * c, 0.0));
        };
        let mut gl = Immediate::new();
        if self.normals != Normals::None {
            gl.normal(Vec3::new(0.0, 0.0, self.sign()));
        }
        match self.draw_style {
            DrawStyle::Fill => {
                let finish = if inner == 0.0 {
                    // The innermost loop is a fan around the centre.
                    gl.begin(Primitive::TriangleFan);
                    if texture {
                        gl.tex_coord(Vec2::splat(0.5));
                    }
                    gl.vertex(Vec3::ZERO);
                    let radius = r(nl - 1);
                    let order: Vec<usize> = if outside {
                        (0..=ns).rev().collect()
                    } else {
                        (0..=ns).collect()
                    };
                    for i in order {
                        emit(&mut gl, i, radius);
                    }
                    gl.end();
                    nl - 1
                } else {
                    nl
                };
                for j in 0..finish {
                    let (first, second) = if outside {
                        (r(j), r(j + 1))
                    } else {
                        (r(j + 1), r(j))
                    };
                    gl.begin(Primitive::QuadStrip);
                    for i in 0..=ns {
                        emit(&mut gl, i, first);
                        emit(&mut gl, i, second);
                    }
                    gl.end();
                }
            }
            DrawStyle::Point => {
                gl.begin(Primitive::Points);
                for i in 0..columns {
                    for j in 0..=nl {
                        emit(&mut gl, i, r(j));
                    }
                }
                gl.end();
            }
            DrawStyle::Line => {
                if inner == outer {
                    gl.begin(Primitive::LineStrip);
                    for i in 0..=ns {
                        emit(&mut gl, i, inner);
                    }
                    gl.end();
                } else {
                    for j in 0..=nl {
                        gl.begin(Primitive::LineStrip);
                        for i in 0..=ns {
                            emit(&mut gl, i, r(j));
                        }
                        gl.end();
                    }
                    for i in 0..columns {
                        gl.begin(Primitive::LineStrip);
                        for j in 0..=nl {
                            emit(&mut gl, i, r(j));
                        }
                        gl.end();
                    }
                }
            }
            DrawStyle::Silhouette => {
                if !full {
                    for i in [0, ns] {
                        gl.begin(Primitive::LineStrip);
                        for j in 0..=nl {
                            emit(&mut gl, i, r(j));
                        }
                        gl.end();
                    }
                }
                let circles: &[usize] = if inner == outer { &[0] } else { &[0, nl] };
                for &j in circles {
                    gl.begin(Primitive::LineStrip);
                    for i in 0..=ns {
                        emit(&mut gl, i, r(j));
                    }
                    gl.end();
                }
            }
        }
        gl.finish()
    }
}
