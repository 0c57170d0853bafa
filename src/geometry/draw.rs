//! GL immediate mode on the CPU: the textbook's models and GLU/GLUT are written as sequences of
//! glBegin / glNormal / glTexCoord / glColor / glEdgeFlag / glVertex / glEnd calls, and
//! [`Immediate`] records those calls into [`Draw`]s with GL's current-attribute semantics
//! (each vertex takes the normal, colour, texture coordinate and edge flag current when it is
//! issued). The draws keep GL's primitive and vertex order, so the rendering side can submit
//! them as the textbook does; [`crate::geometry::Mesh::from_draws`] turns them into meshes.

use glam::{Vec2, Vec3, Vec4};

use crate::geometry::error::{Error, Result};
use crate::geometry::Primitive;
use crate::gpu::state::FrontFace;

/// One vertex with the attributes GL attaches to it when glVertex is called.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// GL: glVertex3f.
    pub position: Vec3,
    /// GL: glNormal3f (current normal; GL's initial one is (0, 0, 1)).
    pub normal: Vec3,
    /// GL: glColor4f (current colour; GL's initial one is opaque white).
    pub color: Vec4,
    /// GL: glTexCoord2f (current texture coordinate; GL's initial one is (0, 0)).
    pub tex_coord: Vec2,
}

impl Default for Vertex {
    /// GL's initial current attributes at the origin.
    fn default() -> Self {
        Self {
            position: Vec3::ZERO,
            normal: Vec3::Z,
            color: Vec4::ONE,
            tex_coord: Vec2::ZERO,
        }
    }
}

/// Which attributes a generator set explicitly (the others carry GL's initial values and are
/// left out of meshes made from the draws).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Attributes {
    /// glNormal was called.
    pub normal: bool,
    /// glColor was called.
    pub color: bool,
    /// glTexCoord was called.
    pub tex_coord: bool,
}

impl Attributes {
    /// Attributes set by either.
    pub fn union(self, other: Self) -> Self {
        Self {
            normal: self.normal || other.normal,
            color: self.color || other.color,
            tex_coord: self.tex_coord || other.tex_coord,
        }
    }
}

/// One glBegin/glEnd pair.
///
/// GL: glBegin(mode) … glEnd.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    /// glBegin's mode.
    pub primitive: Primitive,
    /// The vertices in call order.
    pub vertices: Vec<Vertex>,
    /// GL: glEdgeFlag, one per vertex (the edge starting at that vertex is a boundary edge);
    /// `None` when every flag was TRUE.
    pub edge_flags: Option<Vec<bool>>,
    /// The glFrontFace in effect when the draw was recorded (the textbook's glass draws its
    /// inner wall with GL_CW).
    pub front_face: FrontFace,
    /// Attributes the generator set by the end of this draw.
    pub attributes: Attributes,
}

impl Draw {
    /// The positions, for callers that only need the shape.
    pub fn positions(&self) -> Vec<Vec3> {
        self.vertices.iter().map(|v| v.position).collect()
    }
}

/// A recorder of immediate-mode calls. Call-order errors (glVertex outside glBegin/glEnd,
/// nested glBegin, glEnd without glBegin) are remembered as GL's error flag is and reported by
/// [`Immediate::finish`], so generator code reads like the GL it replaces.
///
/// GL: glBegin / glEnd and the current-attribute calls between them.
#[derive(Clone, Debug)]
pub struct Immediate {
    current: Vertex,
    edge_flag: bool,
    front_face: FrontFace,
    set: Attributes,
    open: Option<Draw>,
    draws: Vec<Draw>,
    error: Option<Error>,
}

impl Default for Immediate {
    fn default() -> Self {
        Self::new()
    }
}

impl Immediate {
    /// A recorder in GL's initial state.
    pub fn new() -> Self {
        Self {
            current: Vertex::default(),
            edge_flag: true,
            front_face: FrontFace::Ccw,
            set: Attributes::default(),
            open: None,
            draws: Vec::new(),
            error: None,
        }
    }

    fn fail(&mut self, call: &'static str, problem: &'static str) {
        // GL keeps the first error until it is queried.
        if self.error.is_none() {
            self.error = Some(Error::InvalidOperation { call, problem });
        }
    }

    /// GL: glBegin.
    pub fn begin(&mut self, primitive: Primitive) {
        if self.open.is_some() {
            self.fail("glBegin", "called between glBegin and glEnd");
            return;
        }
        self.open = Some(Draw {
            primitive,
            vertices: Vec::new(),
            edge_flags: None,
            front_face: self.front_face,
            attributes: self.set,
        });
    }

    /// GL: glEnd.
    pub fn end(&mut self) {
        match self.open.take() {
            Some(mut draw) => {
                draw.attributes = self.set;
                if draw
                    .edge_flags
                    .as_ref()
                    .is_some_and(|flags| flags.iter().all(|&f| f))
                {
                    draw.edge_flags = None;
                }
                self.draws.push(draw);
            }
            None => self.fail("glEnd", "called without glBegin"),
        }
    }

    /// GL: glNormal3f.
    pub fn normal(&mut self, normal: Vec3) {
        self.current.normal = normal;
        self.set.normal = true;
    }

    /// GL: glColor4f.
    pub fn color(&mut self, color: Vec4) {
        self.current.color = color;
        self.set.color = true;
    }

    /// GL: glTexCoord2f.
    pub fn tex_coord(&mut self, tex_coord: Vec2) {
        self.current.tex_coord = tex_coord;
        self.set.tex_coord = true;
    }

    /// GL: glEdgeFlag.
    pub fn edge_flag(&mut self, flag: bool) {
        self.edge_flag = flag;
    }

    /// GL: glFrontFace (outside glBegin/glEnd, as GL requires).
    pub fn front_face(&mut self, front_face: FrontFace) {
        if self.open.is_some() {
            self.fail("glFrontFace", "called between glBegin and glEnd");
            return;
        }
        self.front_face = front_face;
    }

    /// GL: glVertex3f: emits a vertex with the current attributes.
    pub fn vertex(&mut self, position: Vec3) {
        let vertex = Vertex {
            position,
            ..self.current
        };
        let flag = self.edge_flag;
        match self.open.as_mut() {
            Some(draw) => {
                if !flag && draw.edge_flags.is_none() {
                    draw.edge_flags = Some(vec![true; draw.vertices.len()]);
                }
                if let Some(flags) = draw.edge_flags.as_mut() {
                    flags.push(flag);
                }
                draw.vertices.push(vertex);
            }
            None => self.fail("glVertex", "called outside glBegin/glEnd"),
        }
    }

    /// The draws recorded so far, or the first call-order error (a draw still open is one).
    pub fn finish(self) -> Result<Vec<Draw>> {
        if let Some(error) = self.error {
            return Err(error);
        }
        if self.open.is_some() {
            return Err(Error::InvalidOperation {
                call: "glBegin",
                problem: "has no matching glEnd",
            });
        }
        Ok(self.draws)
    }
}
