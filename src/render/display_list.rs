//! GL display lists (glGenLists, glNewList/glEndList, glCallList, glCallLists,
//! glDeleteLists; SPEC D2).
//!
//! A compiled list is its recorded operations plus one device-local vertex buffer holding
//! the vertices of all its draws (uploaded once, at glEndList; each [`Vertex`] with its
//! colour, normal, fog coordinate and texture coordinates). Calling a list replays the
//! operations with the state and matrices current at the call: each draw binds the list's
//! buffer and records a draw (no vertex data is streamed again), matrix and state operations
//! change the current matrix and state as GL's do (they persist after the call), lighting and
//! fog calls are applied then, so light positions and spot directions take the modelview
//! current at the call, not at compile time, and a list may call other lists (up to
//! GL_MAX_LIST_NESTING deep).
//!
//! A list records glVertex calls, not values: a vertex takes the colour, normal, fog
//! coordinate and texture coordinates the list itself set before it, and those it did not set
//! from the context at the call (glColor; glCallList(sphere) colours a list of glNormal and
//! glVertex calls). The buffer holds the compile-time current values in their place
//! ([`Inheritance`]); a call whose current values differ draws those vertices patched from the
//! buffer's CPU shadow and streamed, and a call whose values match binds the buffer as it is.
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
use super::shading::{ColorMaterial, ShadingOp};
use crate::geometry::Primitive;
use crate::gpu::command::Commands;
use crate::gpu::vertex::{Vertex, MAX_TEXTURE_UNITS};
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
    /// A lighting or fog call (glLight, glLightModel, glMaterial, glFog, glHint(GL_FOG_HINT),
    /// glEnable/glDisable of GL_LIGHTING, GL_LIGHTi, GL_NORMALIZE, GL_RESCALE_NORMAL,
    /// GL_FOG), applied with the modelview current when the list is called.
    Shading(ShadingOp),
    /// glColorMaterial or glEnable/glDisable(GL_COLOR_MATERIAL), which read the context's
    /// current colour and colour-material mode at the call.
    ColorMaterial(ColorMaterialCall),
    /// A current attribute (glColor, glNormal, glFogCoord, glTexCoord) the list leaves behind.
    Current(CurrentAttribute),
    /// glCallList inside the list.
    Call(u32),
    /// glMaterial calls between the glBegin and glEnd of the next `Draw`, which lights its
    /// vertices' material slots 1… (`render/gl/vertex_materials.rs`).
    VertexMaterials(Box<VertexMaterialCalls>),
}

/// The material slots 1… of a list's draw, as calls: applied in turn to the material current
/// when the list is called, each entry makes the next slot's material.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexMaterialCalls {
    /// Per slot from slot 1, the calls that make it from the slot before.
    pub slots: Vec<Vec<ShadingOp>>,
    /// Whether a primitive has vertices of different slots (refused under the phong shade
    /// model, which lights a primitive with one material).
    pub mixes_within_primitives: bool,
}

/// glColorMaterial's two calls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColorMaterialCall {
    /// glEnable(GL_COLOR_MATERIAL) (true) or glDisable.
    Enable(bool),
    /// glColorMaterial(faces, mode).
    Mode(ColorMaterial),
}

/// A current vertex attribute set by a list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CurrentAttribute {
    /// glColor4f.
    Color([f32; 4]),
    /// glNormal3f.
    Normal([f32; 3]),
    /// glFogCoordf.
    FogCoord(f32),
    /// glMultiTexCoord4f(unit, s, t, r, q).
    TexCoord(usize, [f32; 4]),
}

impl CurrentAttribute {
    /// Its slot: colour, normal, fog coordinate, then one per texture unit.
    fn slot(self) -> usize {
        match self {
            Self::Color(_) => 0,
            Self::Normal(_) => 1,
            Self::FogCoord(_) => 2,
            Self::TexCoord(unit, _) => 3 + unit,
        }
    }

    /// The attribute in `slot` of `vertex`.
    fn of(slot: usize, vertex: &Vertex) -> Self {
        match slot {
            0 => Self::Color(vertex.color),
            1 => Self::Normal(vertex.normal),
            2 => Self::FogCoord(vertex.fog_coord),
            unit => Self::TexCoord(unit - 3, vertex.tex_coords[unit - 3]),
        }
    }

    /// Writes the value into `vertex` (a unit beyond [`MAX_TEXTURE_UNITS`] changes nothing;
    /// the calls that make attributes check it).
    pub(crate) fn write(self, vertex: &mut Vertex) {
        match self {
            Self::Color(c) => vertex.color = c,
            Self::Normal(n) => vertex.normal = n,
            Self::FogCoord(f) => vertex.fog_coord = f,
            Self::TexCoord(unit, t) => {
                if let Some(slot) = vertex.tex_coords.get_mut(unit) {
                    *slot = t;
                }
            }
        }
    }

    /// The attributes of `after` whose values differ from `before`'s.
    pub(crate) fn changed(before: &Vertex, after: &Vertex) -> Vec<Self> {
        (0..ATTRIBUTE_SLOTS)
            .map(|slot| Self::of(slot, after))
            .filter(|&attribute| attribute != Self::of(attribute.slot(), before))
            .collect()
    }
}

/// Colour, normal, fog coordinate, one texture coordinate per unit.
const ATTRIBUTE_SLOTS: usize = 3 + MAX_TEXTURE_UNITS;

/// Which of a list's vertices take which current attribute from the context at the call.
/// GL's current attributes only change through the calls a list records, so for each
/// attribute the vertices before the list first sets it inherit it, and the rest do not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inheritance {
    /// Per attribute slot, the first list vertex issued after the list set it
    /// (`u32::MAX`: never set).
    owned_from: [u32; ATTRIBUTE_SLOTS],
    /// The current attributes at glNewList: what the inheriting vertices hold in the buffer.
    baked: Vertex,
}

impl Inheritance {
    pub(crate) fn new(baked: Vertex) -> Self {
        Self {
            owned_from: [u32::MAX; ATTRIBUTE_SLOTS],
            baked,
        }
    }

    /// The list sets `attribute` before its vertex number `next_vertex`.
    pub(crate) fn set(&mut self, attribute: CurrentAttribute, next_vertex: usize) {
        if let Some(slot) = self.owned_from.get_mut(attribute.slot()) {
            *slot = (*slot).min(next_vertex as u32);
        }
    }

    /// The slots in which some of vertices `first..end` inherit a value other than the
    /// baked one under `current`.
    fn differing(&self, first: u32, current: &Vertex) -> impl Iterator<Item = usize> + '_ {
        let current = *current;
        (0..ATTRIBUTE_SLOTS).filter(move |&slot| {
            self.owned_from[slot] > first
                && CurrentAttribute::of(slot, &self.baked) != CurrentAttribute::of(slot, &current)
        })
    }

    /// Whether some vertex of the list inherits a value other than the baked one.
    pub(crate) fn differs(&self, current: &Vertex) -> bool {
        self.differing(0, current).next().is_some()
    }

    /// Vertices `first..first + count` of `buffer` (the list's vertex bytes) with the values
    /// they inherit from `current`, or `None` when the buffer already holds those values.
    pub(crate) fn patched(
        &self,
        buffer: &[u8],
        first: u32,
        count: u32,
        current: &Vertex,
    ) -> Option<Vec<Vertex>> {
        let slots: Vec<usize> = self.differing(first, current).collect();
        if slots.is_empty() {
            return None;
        }
        let size = std::mem::size_of::<Vertex>();
        let start = first as usize * size;
        let bytes = buffer.get(start..start + count as usize * size)?;
        let mut vertices: Vec<Vertex> = bytemuck::pod_collect_to_vec(bytes);
        for (i, vertex) in (first..).zip(&mut vertices) {
            for &slot in &slots {
                if i < self.owned_from[slot] {
                    CurrentAttribute::of(slot, current).write(vertex);
                }
            }
        }
        Some(vertices)
    }
}

/// A list being recorded (between glNewList and glEndList).
#[derive(Clone, Debug)]
pub(crate) struct Recording {
    pub(crate) name: u32,
    pub(crate) mode: ListMode,
    pub(crate) ops: Vec<ListOp>,
    pub(crate) vertices: Vec<Vertex>,
    pub(crate) edge_flags: Vec<bool>,
    /// The context's current attributes when compiling began, restored at glEndList
    /// (GL_COMPILE executes none of the recorded glColor, glNormal, … calls).
    pub(crate) current_before: Vertex,
    /// Which vertices inherit which attributes at the call.
    pub(crate) inheritance: Inheritance,
}

/// A compiled list.
pub struct DisplayList {
    pub(crate) ops: Vec<ListOp>,
    pub(crate) vertices: Option<BufferObject>,
    /// Per vertex; `None` when every flag is true.
    pub(crate) edge_flags: Option<Vec<bool>>,
    /// Which vertices take which attributes from the context at the call.
    pub(crate) inheritance: Inheritance,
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

    /// Whether a list can be replayed from a secondary: only draws (and current attributes),
    /// no matrix, state, lighting or fog operations or nested calls, no edge flags.
    pub(crate) fn replayable(list: &DisplayList) -> bool {
        list.vertices.is_some()
            && list.edge_flags.is_none()
            && list
                .ops
                .iter()
                .all(|op| matches!(op, ListOp::Draw { .. } | ListOp::Current(_)))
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
                inheritance: recording.inheritance,
            },
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vertices before the list first sets an attribute take the call-time value; those
    /// after keep the list's; nothing is patched when the call-time value is the baked one.
    #[test]
    fn inherited_attributes_are_patched_only_where_and_when_they_differ() {
        let baked = Vertex::default();
        let mut inheritance = Inheritance::new(baked);
        // glNormal before vertex 2, glColor before vertex 0 (it never inherits).
        inheritance.set(CurrentAttribute::Normal([1.0, 0.0, 0.0]), 2);
        inheritance.set(CurrentAttribute::Color([1.0, 0.0, 0.0, 1.0]), 0);
        // A later set does not move the boundary.
        inheritance.set(CurrentAttribute::Normal([0.0, 1.0, 0.0]), 3);
        let list: Vec<Vertex> = (0..4)
            .map(|i| {
                let normal = if i < 2 { baked.normal } else { [1.0, 0.0, 0.0] };
                Vertex::new([i as f32, 0.0, 0.0], [1.0, 0.0, 0.0, 1.0]).with_normal(normal)
            })
            .collect();
        let bytes: &[u8] = bytemuck::cast_slice(&list);
        assert_eq!(inheritance.patched(bytes, 0, 4, &baked), None);
        assert!(!inheritance.differs(&baked));
        let call = Vertex::new([9.0; 3], [0.0, 0.0, 1.0, 1.0]).with_normal([0.0, 0.0, -1.0]);
        assert!(inheritance.differs(&call));
        let patched = inheritance
            .patched(bytes, 1, 3, &call)
            .expect("normals differ");
        let normals: Vec<[f32; 3]> = patched.iter().map(|v| v.normal).collect();
        assert_eq!(
            normals,
            [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
        );
        // Colour and position are the list's own.
        assert!(patched.iter().all(|v| v.color == [1.0, 0.0, 0.0, 1.0]));
        assert_eq!(patched[0].position, [1.0, 0.0, 0.0]);
        // Vertices 2.. inherit nothing.
        assert_eq!(inheritance.patched(bytes, 2, 2, &call), None);
    }
}
