//! Vertex blending (skinning) on the CPU (3.4): `u(t) = Σ w_i B_i(t) M_i⁻¹ p` (3.69).
//!
//! The data are laid out for a vertex shader that must give the same result per vertex:
//! per vertex an [`Influence`] (`[u32; 4]` bone indices, `[f32; 4]` weights, `#[repr(C)]`,
//! `bytemuck::Pod`, 32 bytes, unused slots as bone 0 with weight 0), and per pose one
//! column-major `Mat4` per bone from [`Skeleton::skinning_matrices`] (B_i · M_i⁻¹) and,
//! for normals, [`Skeleton::normal_matrices`]. The shader computes
//! `Σ_k w_k (K[b_k] · vec4(p, 1))` over the four slots, as [`Skeleton::blend_positions`] does.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

use super::affine::DEFAULT_TOLERANCE;
use super::error::{Error, Result};
use super::inverse::{try_inverse, try_normal_matrix};

/// Bone influences per vertex, as the GPU layout holds them: the n of (3.69), per vertex.
pub const MAX_INFLUENCES: usize = 4;

/// One vertex's bone influences: `bones[k]` with weight `weights[k]`. Weights are ≥ 0 and sum
/// to 1; unused slots have weight 0 (and bone 0, so a shader may read every slot).
///
/// Only [`SkinWeights`] hands these out, validated and normalised. Textbook (3.69): the
/// pairs (i, w_i) with w_i ≠ 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Influence {
    /// Bone indices into the skeleton.
    pub bones: [u32; 4],
    /// Weights, summing to 1.
    pub weights: [f32; 4],
}

/// Validated, normalised influences for every vertex of a mesh, for a skeleton of a given
/// number of bones.
///
/// Textbook (3.69): `Σ w_i = 1, w_i ≥ 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct SkinWeights {
    influences: Vec<Influence>,
    bone_count: usize,
}

impl SkinWeights {
    /// From per-vertex lists of (bone index, weight) pairs, at most [`MAX_INFLUENCES`] each.
    /// The weights are divided by their sum. A vertex is refused, with its index in the error,
    /// when it has more than four pairs, a NaN or infinite weight, a negative weight, no
    /// positive weight (all zero, or no pairs), or a bone index ≥ `bone_count`.
    ///
    /// Textbook (3.69): `Σ w_i = 1, w_i ≥ 0`.
    pub fn new<V: AsRef<[(u32, f32)]>>(bone_count: usize, per_vertex: &[V]) -> Result<Self> {
        let influences = per_vertex
            .iter()
            .enumerate()
            .map(|(vertex, pairs)| {
                let pairs = pairs.as_ref();
                if pairs.len() > MAX_INFLUENCES {
                    return Err(Error::TooManyInfluences {
                        vertex,
                        given: pairs.len(),
                    });
                }
                let mut raw = Influence::default();
                for (slot, &(bone, weight)) in pairs.iter().enumerate() {
                    raw.bones[slot] = bone;
                    raw.weights[slot] = weight;
                }
                normalised(vertex, raw, bone_count)
            })
            .collect::<Result<_>>()?;
        Ok(Self {
            influences,
            bone_count,
        })
    }

    /// From packed influences (as read from a vertex buffer or a file), with the same checks
    /// as [`SkinWeights::new`]. Slots of weight 0 are unused, but their bone index must still
    /// be in range because a shader reads every slot.
    ///
    /// Textbook (3.69).
    pub fn from_influences(bone_count: usize, packed: &[Influence]) -> Result<Self> {
        let influences = packed
            .iter()
            .enumerate()
            .map(|(vertex, &raw)| normalised(vertex, raw, bone_count))
            .collect::<Result<_>>()?;
        Ok(Self {
            influences,
            bone_count,
        })
    }

    /// The influences (3.69), one per vertex, ready for a vertex buffer
    /// (`bytemuck::cast_slice`).
    pub fn influences(&self) -> &[Influence] {
        &self.influences
    }

    /// The number of bones the indices were checked against.
    pub fn bone_count(&self) -> usize {
        self.bone_count
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.influences.len()
    }

    /// Whether there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.influences.is_empty()
    }
}

/// Checks one vertex's influences and divides the weights by their sum.
fn normalised(vertex: usize, mut raw: Influence, bone_count: usize) -> Result<Influence> {
    for slot in 0..MAX_INFLUENCES {
        let (bone, weight) = (raw.bones[slot], raw.weights[slot]);
        if !weight.is_finite() {
            return Err(Error::NonFiniteWeight {
                vertex,
                slot,
                weight,
            });
        }
        if weight < 0.0 {
            return Err(Error::NegativeWeight {
                vertex,
                slot,
                weight,
            });
        }
        if !usize::try_from(bone).is_ok_and(|b| b < bone_count) {
            return Err(Error::BoneOutOfRange {
                vertex,
                slot,
                bone,
                bone_count,
            });
        }
    }
    let sum: f32 = raw.weights.iter().sum();
    // `!(> 0)` also refuses an infinite sum of finite weights near f32::MAX.
    if !(sum > 0.0 && sum.is_finite()) {
        return Err(Error::WeightSum { vertex, sum });
    }
    for slot in 0..MAX_INFLUENCES {
        if raw.weights[slot] == 0.0 {
            // Also turns −0.0 into +0.0 and unused slots into (bone 0, weight 0).
            raw.bones[slot] = 0;
            raw.weights[slot] = 0.0;
        } else {
            raw.weights[slot] /= sum;
        }
    }
    Ok(raw)
}

/// A bone of (3.69): its bind matrix M_i and, optionally, its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bone {
    /// M_i: from the bone's own coordinate system to model space at bind time (3.69).
    pub bind: Mat4,
    /// The parent bone, which must have a lower index; `None` for a root.
    pub parent: Option<usize>,
}

/// Bones with bind matrices M_i, posed by per-bone local transforms into B_i(t).
///
/// A pose is one local matrix L_i per bone, the caller's animation evaluated at time t:
/// `B_i(t) = B_parent(t) · L_i` for a bone with a parent and `B_i(t) = L_i` for a root, so a
/// skeleton without parents takes the world matrices B_i(t) directly.
///
/// Textbook (3.69).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    bones: Vec<Bone>,
    inverse_binds: Vec<Mat4>,
}

impl Skeleton {
    /// A skeleton of `bones`. Parents must come before their children (which rules out
    /// cycles), and every bind matrix must be invertible; M_i⁻¹ is computed once here, by the
    /// rigid fast path (3.18) when M_i is rigid.
    ///
    /// Textbook (3.69).
    pub fn new(bones: Vec<Bone>) -> Result<Self> {
        let mut inverse_binds = Vec::with_capacity(bones.len());
        for (i, bone) in bones.iter().enumerate() {
            if let Some(parent) = bone.parent {
                if parent >= i {
                    return Err(Error::ParentOrder { bone: i, parent });
                }
            }
            let inverse =
                try_inverse(bone.bind, DEFAULT_TOLERANCE).map_err(|e| Error::BindMatrix {
                    bone: i,
                    source: Box::new(e),
                })?;
            inverse_binds.push(inverse.matrix);
        }
        Ok(Self {
            bones,
            inverse_binds,
        })
    }

    /// The bones.
    pub fn bones(&self) -> &[Bone] {
        &self.bones
    }

    /// Number of bones.
    pub fn bone_count(&self) -> usize {
        self.bones.len()
    }

    /// The inverse bind matrices M_i⁻¹ of (3.69).
    pub fn inverse_binds(&self) -> &[Mat4] {
        &self.inverse_binds
    }

    /// The local matrices of the bind pose (`L_i = M_parent⁻¹ M_i`, `L_i = M_i` for a root),
    /// for which B_i = M_i and blending leaves every vertex where it is: every B_i M_i⁻¹ of
    /// (3.69) is the identity.
    pub fn bind_pose(&self) -> Vec<Mat4> {
        self.bones
            .iter()
            .map(|bone| match bone.parent {
                Some(parent) => self.inverse_binds[parent] * bone.bind,
                None => bone.bind,
            })
            .collect()
    }

    fn check_pose(&self, pose: &[Mat4]) -> Result<()> {
        if pose.len() != self.bones.len() {
            return Err(Error::LengthMismatch {
                what: "pose (local matrices, one per bone)",
                given: pose.len(),
                expected: self.bones.len(),
            });
        }
        Ok(())
    }

    /// The world matrices B_i(t) of a pose (local matrices L_i, one per bone).
    ///
    /// Textbook (3.69).
    pub fn world_transforms(&self, pose: &[Mat4]) -> Result<Vec<Mat4>> {
        self.check_pose(pose)?;
        let mut world: Vec<Mat4> = Vec::with_capacity(pose.len());
        for (bone, &local) in self.bones.iter().zip(pose) {
            let b = match bone.parent {
                // Parents precede children (checked in `new`), so world[parent] exists.
                Some(parent) => world[parent] * local,
                None => local,
            };
            world.push(b);
        }
        Ok(world)
    }

    /// The skinning matrices `K_i = B_i(t) · M_i⁻¹`, one per bone: what a vertex shader needs
    /// (as an array of column-major mat4) to blend positions.
    ///
    /// Textbook (3.69): "B_i(t) and M_i⁻¹ are concatenated for each bone and frame".
    pub fn skinning_matrices(&self, pose: &[Mat4]) -> Result<Vec<Mat4>> {
        Ok(self
            .world_transforms(pose)?
            .into_iter()
            .zip(&self.inverse_binds)
            .map(|(b, &m_inv)| b * m_inv)
            .collect())
    }

    /// The normal matrices of the skinning matrices, `(K_i⁻¹)ᵀ` of their upper 3×3, stored in
    /// the upper 3×3 of a `Mat4` (no translation) so the array has the same layout as
    /// [`Skeleton::skinning_matrices`]. An error names a bone whose skinning matrix is
    /// singular.
    ///
    /// Textbook (3.69) with the normal transform of 3.1.5.
    pub fn normal_matrices(&self, pose: &[Mat4]) -> Result<Vec<Mat4>> {
        self.skinning_matrices(pose)?
            .into_iter()
            .enumerate()
            .map(|(bone, k)| {
                try_normal_matrix(k)
                    .map(Mat4::from_mat3)
                    .map_err(|e| Error::SkinningMatrix {
                        bone,
                        source: Box::new(e),
                    })
            })
            .collect()
    }

    fn check_mesh(&self, vertices: usize, weights: &SkinWeights) -> Result<()> {
        if weights.len() != vertices {
            return Err(Error::LengthMismatch {
                what: "skin weights (one per vertex)",
                given: weights.len(),
                expected: vertices,
            });
        }
        if weights.bone_count() > self.bones.len() {
            return Err(Error::LengthMismatch {
                what: "bones the skin weights were checked against",
                given: weights.bone_count(),
                expected: self.bones.len(),
            });
        }
        Ok(())
    }

    /// Blended positions `u = Σ_k w_k K_{b_k} p` for a pose, one per input position.
    ///
    /// Zero-weight slots are skipped (so a non-finite matrix of an unused bone cannot leak NaN
    /// in through 0·∞). The bones are expected to be affine, so the blended w is 1 and is not
    /// divided by.
    ///
    /// Textbook (3.69).
    pub fn blend_positions(
        &self,
        positions: &[Vec3],
        weights: &SkinWeights,
        pose: &[Mat4],
    ) -> Result<Vec<Vec3>> {
        self.check_mesh(positions.len(), weights)?;
        let k = self.skinning_matrices(pose)?;
        Ok(positions
            .iter()
            .zip(weights.influences())
            .map(|(&p, influence)| blend(influence, |bone| k[bone].transform_point3(p)))
            .collect())
    }

    /// Blended unit normals: `Σ_k w_k N_{b_k} n`, normalised, with N_i of
    /// [`Skeleton::normal_matrices`]; zero if the blend cancels out.
    ///
    /// Textbook (3.69) with the normal transform of 3.1.5.
    pub fn blend_normals(
        &self,
        normals: &[Vec3],
        weights: &SkinWeights,
        pose: &[Mat4],
    ) -> Result<Vec<Vec3>> {
        self.check_mesh(normals.len(), weights)?;
        let n: Vec<Mat3> = self
            .normal_matrices(pose)?
            .into_iter()
            .map(Mat3::from_mat4)
            .collect();
        Ok(normals
            .iter()
            .zip(weights.influences())
            .map(|(&v, influence)| blend(influence, |bone| n[bone] * v).normalize_or_zero())
            .collect())
    }
}

/// `Σ_k w_k f(b_k)` over the used slots of one vertex.
fn blend(influence: &Influence, f: impl Fn(usize) -> Vec3) -> Vec3 {
    influence
        .bones
        .iter()
        .zip(influence.weights)
        .filter(|&(_, w)| w != 0.0)
        // Indices were checked against the skeleton by `SkinWeights` and `check_mesh`.
        .map(|(&bone, w)| f(bone as usize) * w)
        .sum()
}
