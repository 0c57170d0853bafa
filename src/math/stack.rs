//! GL's matrix stacks (GL: glMatrixMode, glPushMatrix, glPopMatrix, glLoadMatrix,
//! glLoadTransposeMatrix, glMultMatrix, glMultTransposeMatrix, glTranslate, glRotate,
//! glScale), in GL's post-multiply order, with a maximum depth (SPEC M2, textbook 3.15–3.16).

use glam::{Mat4, Vec3};

/// GL_MAX_MODELVIEW_STACK_DEPTH's minimum in GL 1.x.
pub const MODELVIEW_DEPTH: usize = 32;
/// GL_MAX_PROJECTION_STACK_DEPTH's minimum.
pub const PROJECTION_DEPTH: usize = 2;
/// GL_MAX_TEXTURE_STACK_DEPTH's minimum.
pub const TEXTURE_DEPTH: usize = 2;

/// glRotatef's matrix: `degrees` counter-clockwise about the axis (x, y, z), which is
/// normalised as GL does; `None` for a zero axis (GL leaves that undefined).
pub fn gl_rotation(degrees: f32, x: f32, y: f32, z: f32) -> Option<Mat4> {
    let axis = Vec3::new(x, y, z);
    (axis.length_squared() > 0.0)
        .then(|| Mat4::from_axis_angle(axis.normalize(), degrees.to_radians()))
}

/// A stack operation GL would refuse.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StackError {
    /// GL_STACK_OVERFLOW: push beyond the maximum depth.
    #[error("matrix stack overflow: push beyond the maximum depth of {max}")]
    Overflow {
        /// The stack's maximum depth.
        max: usize,
    },
    /// GL_STACK_UNDERFLOW: pop of the last matrix.
    #[error("matrix stack underflow: pop with only the current matrix left")]
    Underflow,
}

/// A matrix stack whose top is the current matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixStack {
    stack: Vec<Mat4>,
    max_depth: usize,
}

impl MatrixStack {
    /// A stack holding the identity, at most `max_depth` (≥ 1) matrices deep.
    pub fn new(max_depth: usize) -> Self {
        Self {
            stack: vec![Mat4::IDENTITY],
            max_depth: max_depth.max(1),
        }
    }

    /// The current matrix.
    pub fn top(&self) -> Mat4 {
        self.stack.last().copied().unwrap_or(Mat4::IDENTITY)
    }

    fn top_mut(&mut self) -> &mut Mat4 {
        if self.stack.is_empty() {
            self.stack.push(Mat4::IDENTITY);
        }
        let last = self.stack.len() - 1;
        &mut self.stack[last]
    }

    /// Number of matrices on the stack (GL_*_STACK_DEPTH).
    pub fn depth(&self) -> usize {
        self.stack.len()
    }

    /// glPushMatrix: duplicates the current matrix.
    pub fn push(&mut self) -> Result<(), StackError> {
        if self.stack.len() >= self.max_depth {
            return Err(StackError::Overflow {
                max: self.max_depth,
            });
        }
        let top = self.top();
        self.stack.push(top);
        Ok(())
    }

    /// glPopMatrix.
    pub fn pop(&mut self) -> Result<(), StackError> {
        if self.stack.len() <= 1 {
            return Err(StackError::Underflow);
        }
        self.stack.pop();
        Ok(())
    }

    /// glLoadIdentity.
    pub fn load_identity(&mut self) {
        *self.top_mut() = Mat4::IDENTITY;
    }

    /// glLoadMatrix (column-major, as GL).
    pub fn load(&mut self, m: Mat4) {
        *self.top_mut() = m;
    }

    /// glLoadTransposeMatrix (row-major).
    pub fn load_transpose(&mut self, m: Mat4) {
        *self.top_mut() = m.transpose();
    }

    /// glMultMatrix: current = current × m.
    pub fn mult(&mut self, m: Mat4) {
        let top = self.top_mut();
        *top *= m;
    }

    /// glMultTransposeMatrix (row-major): current = current × mᵀ.
    pub fn mult_transpose(&mut self, m: Mat4) {
        self.mult(m.transpose());
    }

    /// glTranslatef.
    pub fn translate(&mut self, x: f32, y: f32, z: f32) {
        self.mult(Mat4::from_translation(Vec3::new(x, y, z)));
    }

    /// glRotatef(angle in degrees, axis); the axis is normalised as GL does. A zero axis
    /// leaves the matrix unchanged.
    pub fn rotate(&mut self, degrees: f32, x: f32, y: f32, z: f32) {
        if let Some(m) = gl_rotation(degrees, x, y, z) {
            self.mult(m);
        }
    }

    /// glScalef.
    pub fn scale(&mut self, x: f32, y: f32, z: f32) {
        self.mult(Mat4::from_scale(Vec3::new(x, y, z)));
    }
}

/// Which stack matrix operations apply to (GL: glMatrixMode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MatrixMode {
    /// GL_MODELVIEW, the initial mode.
    #[default]
    Modelview,
    /// GL_PROJECTION.
    Projection,
    /// GL_TEXTURE.
    Texture,
}

/// GL's three matrix stacks with their minimum depths ([`MODELVIEW_DEPTH`],
/// [`PROJECTION_DEPTH`], [`TEXTURE_DEPTH`]) and the current matrix mode.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixStacks {
    /// The modelview stack.
    pub modelview: MatrixStack,
    /// The projection stack.
    pub projection: MatrixStack,
    /// The texture stack (one per texture unit in GL; one here).
    pub texture: MatrixStack,
    mode: MatrixMode,
}

impl Default for MatrixStacks {
    fn default() -> Self {
        Self::new()
    }
}

impl MatrixStacks {
    /// Three identity stacks, in GL_MODELVIEW mode.
    pub fn new() -> Self {
        Self {
            modelview: MatrixStack::new(MODELVIEW_DEPTH),
            projection: MatrixStack::new(PROJECTION_DEPTH),
            texture: MatrixStack::new(TEXTURE_DEPTH),
            mode: MatrixMode::Modelview,
        }
    }

    /// glMatrixMode.
    pub fn set_mode(&mut self, mode: MatrixMode) {
        self.mode = mode;
    }

    /// The current matrix mode (GL_MATRIX_MODE).
    pub fn mode(&self) -> MatrixMode {
        self.mode
    }

    /// The stack of `mode`.
    pub fn stack(&self, mode: MatrixMode) -> &MatrixStack {
        match mode {
            MatrixMode::Modelview => &self.modelview,
            MatrixMode::Projection => &self.projection,
            MatrixMode::Texture => &self.texture,
        }
    }

    /// The stack the current mode selects, which GL's matrix calls operate on.
    pub fn current(&mut self) -> &mut MatrixStack {
        match self.mode {
            MatrixMode::Modelview => &mut self.modelview,
            MatrixMode::Projection => &mut self.projection,
            MatrixMode::Texture => &mut self.texture,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn operations_post_multiply_as_gl() {
        // glTranslate then glRotate: a point is rotated first, then translated.
        let mut s = MatrixStack::new(MODELVIEW_DEPTH);
        s.translate(10.0, 0.0, 0.0);
        s.rotate(90.0, 0.0, 0.0, 1.0);
        let p = s.top() * Vec4::new(1.0, 0.0, 0.0, 1.0);
        assert!(
            (p - Vec4::new(10.0, 1.0, 0.0, 1.0)).abs().max_element() < 1e-6,
            "{p}"
        );
    }

    #[test]
    fn push_pop_restore_and_limits_are_errors() {
        let mut s = MatrixStack::new(PROJECTION_DEPTH);
        s.scale(2.0, 2.0, 2.0);
        s.push().expect("depth 2 allowed");
        s.translate(1.0, 2.0, 3.0);
        assert_eq!(s.push(), Err(StackError::Overflow { max: 2 }));
        s.pop().expect("pop to 1");
        assert_eq!(s.top(), Mat4::from_scale(Vec3::splat(2.0)));
        assert_eq!(s.pop(), Err(StackError::Underflow));
        assert_eq!(s.depth(), 1);
    }

    #[test]
    fn load_transpose_takes_row_major() {
        let mut s = MatrixStack::new(4);
        let m = Mat4::from_cols_array(&[
            1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0,
        ]);
        s.load_transpose(m);
        assert_eq!(s.top(), m.transpose());
        s.rotate(30.0, 0.0, 0.0, 0.0);
        assert_eq!(s.top(), m.transpose(), "zero axis: unchanged");
    }

    #[test]
    fn mult_transpose_takes_row_major() {
        let mut s = MatrixStack::new(1);
        let m = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
        s.mult_transpose(m.transpose());
        assert_eq!(s.top(), m);
    }

    #[test]
    fn three_stacks_with_gl_depths_and_mode() {
        let mut stacks = MatrixStacks::new();
        assert_eq!(stacks.mode(), MatrixMode::Modelview);
        stacks.set_mode(MatrixMode::Texture);
        stacks.current().scale(2.0, 2.0, 2.0);
        stacks.current().push().expect("texture depth 2");
        assert_eq!(
            stacks.current().push(),
            Err(StackError::Overflow { max: TEXTURE_DEPTH })
        );
        assert_eq!(stacks.texture.depth(), 2);
        // The other stacks were not touched.
        assert_eq!(stacks.stack(MatrixMode::Modelview).top(), Mat4::IDENTITY);
        assert_eq!(stacks.projection.depth(), 1);
        stacks.set_mode(MatrixMode::Modelview);
        for _ in 1..MODELVIEW_DEPTH {
            stacks.current().push().expect("modelview depth 32");
        }
        assert_eq!(
            stacks.current().push(),
            Err(StackError::Overflow {
                max: MODELVIEW_DEPTH
            })
        );
        stacks.set_mode(MatrixMode::Projection);
        stacks.current().push().expect("projection depth 2");
        assert!(stacks.current().push().is_err());
        assert_eq!(stacks.current().pop(), Ok(()));
        assert_eq!(stacks.current().pop(), Err(StackError::Underflow));
    }
}
