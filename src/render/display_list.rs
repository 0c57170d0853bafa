//! GL display lists (glGenLists, glNewList/glEndList, glCallList, glCallLists,
//! glDeleteLists; SPEC D2).
//!
//! A compiled list is its recorded operations plus one device-local vertex buffer holding
//! the vertices of all its draws (uploaded once, at glEndList). Calling a list replays the
//! operations with the state and matrices current at the call: each draw binds the list's
//! buffer and records a draw (no vertex data is streamed again), matrix and state operations
//! change the current matrix and state as GL's do (they persist after the call), and a list
//! may call other lists (up to GL_MAX_LIST_NESTING deep).
//!
//! This is the "re-recorded primary" strategy: the commands are recorded into the frame's
//! primary command buffer on every call, the geometry is not. Recording pre-built secondary
//! command buffers for replay is the next step (issue 3); GL's call-time matrices are what
//! make it hard, since a secondary inherits no push constants.

use std::collections::{BTreeMap, BTreeSet};

use glam::Mat4;

use super::buffer_object::{BufferKind, BufferObject, UsageHint};
use super::gl::MatrixMode;
use super::raster::StatePatch;
use crate::geometry::Primitive;
use crate::gpu::command::Commands;
use crate::gpu::vertex::Vertex;
use crate::gpu::{Error, Result};

/// GL_MAX_LIST_NESTING's minimum.
pub const MAX_NESTING: usize = 64;

/// glNewList's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ListMode {
    /// GL_COMPILE.
    Compile,
    /// GL_COMPILE_AND_EXECUTE. Vulkan uploads cannot happen inside a render pass, so the list
    /// is compiled at `end_list` and executed by the `call_list` the caller makes next (the
    /// same state and matrices apply, so the image is the same).
    CompileAndExecute,
}

/// A matrix operation recorded in a list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MatrixOp {
    /// glPushMatrix.
    Push,
    /// glPopMatrix.
    Pop,
    /// glLoadMatrix / glLoadIdentity.
    Load(Mat4),
    /// glMultMatrix, glTranslate, glRotate, glScale.
    Mult(Mat4),
}

/// One recorded operation.
#[derive(Clone, Debug, PartialEq)]
pub enum ListOp {
    /// A glBegin … glEnd: `count` vertices from `first` in the list's buffer.
    Draw {
        /// GL primitive.
        primitive: Primitive,
        /// First vertex in the list's buffer.
        first: u32,
        /// Vertex count.
        count: u32,
    },
    /// A matrix operation on the stack selected by the mode current at record time.
    Matrix(MatrixMode, MatrixOp),
    /// State changes.
    State(Box<StatePatch>),
    /// glColor: the current colour after the list ran.
    Color([f32; 4]),
    /// glCallList inside the list.
    Call(u32),
}

/// A list being recorded (between glNewList and glEndList).
#[derive(Clone, Debug)]
pub(crate) struct Recording {
    pub(crate) name: u32,
    pub(crate) mode: ListMode,
    pub(crate) ops: Vec<ListOp>,
    pub(crate) vertices: Vec<Vertex>,
    pub(crate) edge_flags: Vec<bool>,
    /// The context's current colour when compiling began, restored at glEndList.
    pub(crate) color_before: [f32; 4],
}

/// A compiled list.
pub struct DisplayList {
    pub(crate) ops: Vec<ListOp>,
    pub(crate) vertices: Option<BufferObject>,
    /// Per vertex; `None` when every flag is true.
    pub(crate) edge_flags: Option<Vec<bool>>,
}

impl DisplayList {
    /// Its operations.
    pub fn ops(&self) -> &[ListOp] {
        &self.ops
    }

    /// GPU bytes its geometry holds.
    pub fn gpu_bytes(&self) -> u64 {
        self.vertices.as_ref().map_or(0, BufferObject::gpu_bytes)
    }
}

/// The list namespace of a context (GL: display lists are shared per context).
#[derive(Default)]
pub struct DisplayLists {
    /// Secondary-command-buffer replay state, made on the first replayed call.
    pub(crate) replay: Option<super::list_secondary::Replay>,
    lists: BTreeMap<u32, DisplayList>,
    /// Names handed out by glGenLists (compiled or not) until glDeleteLists.
    reserved: BTreeSet<u32>,
}

impl DisplayLists {
    /// glGenLists(range): the first of `range` consecutive unused names, reserved; 0 when
    /// `range` is 0 (GL returns 0 then).
    pub fn gen_lists(&mut self, range: u32) -> u32 {
        if range == 0 {
            return 0;
        }
        let mut first = 1u32;
        loop {
            let Some(end) = first.checked_add(range) else {
                return 0;
            };
            match (first..end).find(|n| self.is_name_used(*n)) {
                None => {
                    self.reserved.extend(first..end);
                    return first;
                }
                Some(n) => first = n + 1,
            }
        }
    }

    fn is_name_used(&self, name: u32) -> bool {
        self.lists.contains_key(&name) || self.reserved.contains(&name)
    }

    /// glIsList.
    pub fn is_list(&self, name: u32) -> bool {
        self.lists.contains_key(&name)
    }

    /// A compiled list.
    pub fn get(&self, name: u32) -> Option<&DisplayList> {
        self.lists.get(&name)
    }

    /// glDeleteLists(first, range): the lists' GPU memory is freed once no submitted frame
    /// uses it any more.
    pub fn delete_lists(&mut self, first: u32, range: u32) {
        for name in first..first.saturating_add(range) {
            self.lists.remove(&name);
            self.reserved.remove(&name);
            if let Some(replay) = &mut self.replay {
                replay.forget_list(name);
            }
        }
    }

    /// Starts a frame for lists replayed from secondary command buffers
    /// ([`super::GlContext::call_list_replayed`]): call slots restart and the next copy of
    /// the matrix ring is used, after waiting for the frame that last read it (at most
    /// frames-in-flight frames back).
    pub fn begin_frame(&mut self, renderer: &mut super::Renderer) -> Result<()> {
        if let Some(replay) = &mut self.replay {
            let serial = replay.begin_frame();
            renderer.commands.wait(serial)?;
        }
        Ok(())
    }

    /// A list and the replay state, borrowed together.
    pub(crate) fn list_and_replay(
        &mut self,
        name: u32,
    ) -> (
        Option<&DisplayList>,
        &mut Option<super::list_secondary::Replay>,
    ) {
        (self.lists.get(&name), &mut self.replay)
    }

    /// Secondary command buffers recorded so far.
    pub fn secondaries_recorded(&self) -> u64 {
        self.replay.as_ref().map_or(0, |r| r.recorded)
    }

    /// Whether a list can be replayed from a secondary: only draws (and colours), no matrix
    /// or state operations or nested calls, no edge flags.
    pub(crate) fn replayable(list: &DisplayList) -> bool {
        list.vertices.is_some()
            && list.edge_flags.is_none()
            && list
                .ops
                .iter()
                .all(|op| matches!(op, ListOp::Draw { .. } | ListOp::Color(_)))
    }

    /// Number of compiled lists.
    pub fn len(&self) -> usize {
        self.lists.len()
    }

    /// Whether no list is compiled.
    pub fn is_empty(&self) -> bool {
        self.lists.is_empty()
    }

    /// GPU bytes held by all lists.
    pub fn gpu_bytes(&self) -> u64 {
        self.lists.values().map(DisplayList::gpu_bytes).sum()
    }

    /// glEndList: uploads the recorded vertices to device-local memory and stores the list
    /// (replacing one of the same name, as GL does).
    pub(crate) fn compile(&mut self, commands: &mut Commands, recording: Recording) -> Result<()> {
        if recording.name == 0 {
            return Err(Error::Usage(
                "display list name 0 is not a valid name".into(),
            ));
        }
        let vertices = if recording.vertices.is_empty() {
            None
        } else {
            Some(BufferObject::new(
                commands,
                &format!("display list {}", recording.name),
                BufferKind::Vertices,
                UsageHint::Static,
                bytemuck::cast_slice(&recording.vertices),
                1,
            )?)
        };
        let edge_flags = recording
            .edge_flags
            .contains(&false)
            .then_some(recording.edge_flags);
        self.reserved.insert(recording.name);
        if let Some(replay) = &mut self.replay {
            replay.forget_list(recording.name);
        }
        self.lists.insert(
            recording.name,
            DisplayList {
                ops: recording.ops,
                vertices,
                edge_flags,
            },
        );
        Ok(())
    }
}
