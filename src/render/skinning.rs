//! Vertex blending on the GPU (textbook 3.69, SPEC M7): the vertex shader blends up to four
//! skinning matrices B_i(t)·M_i⁻¹ per vertex. [`skin_positions`] reads the blended positions
//! back, one pixel of a float target per vertex, so they can be compared with the CPU's.

use std::sync::Arc;

use ash::vk;
use glam::{Mat4, Vec3};

use super::renderer::{Clear, Renderer};
use super::target::TargetDesc;
use crate::gpu::descriptor::{Binding, DescriptorPool, DescriptorSetLayout};
use crate::gpu::shader::spirv;
use crate::gpu::{transfer, Buffer, BufferDesc, CustomPipeline, CustomPipelineDesc, Error};
use crate::gpu::{Load, Result};
use crate::math::{Skeleton, SkinWeights};

/// A vertex of the skinning shader: position, four bone indices, four weights.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SkinVertex {
    /// Bind-pose position.
    pub position: [f32; 3],
    /// Indices into the skinning matrices.
    pub joints: [u32; 4],
    /// Weights (unused slots 0), summing to 1.
    pub weights: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<SkinVertex>() == 44);

/// The GPU counterpart of [`Skeleton::blend_positions`]: the same skeleton, weights and
/// pose, blended in the vertex shader.
pub fn skin_skeleton(
    renderer: &mut Renderer,
    skeleton: &Skeleton,
    positions: &[Vec3],
    weights: &SkinWeights,
    pose: &[Mat4],
) -> crate::Result<Vec<Vec3>> {
    if positions.len() != weights.len() {
        return Err(Error::Usage(format!(
            "{} positions but {} weighted vertices",
            positions.len(),
            weights.len()
        ))
        .into());
    }
    let skinning = skeleton.skinning_matrices(pose)?;
    let vertices: Vec<SkinVertex> = positions
        .iter()
        .zip(weights.influences())
        .map(|(p, influence)| SkinVertex {
            position: p.to_array(),
            joints: influence.bones,
            weights: influence.weights,
        })
        .collect();
    Ok(skin_positions(renderer, &vertices, &skinning)?)
}

/// Widest readback row; more vertices wrap onto further rows.
const READBACK_WIDTH: usize = 1024;

/// Blends `vertices` with `skinning` (B_i·M_i⁻¹ per bone) in the vertex shader and returns
/// the blended positions in vertex order.
pub fn skin_positions(
    renderer: &mut Renderer,
    vertices: &[SkinVertex],
    skinning: &[Mat4],
) -> Result<Vec<Vec3>> {
    if vertices.is_empty() {
        return Ok(Vec::new());
    }
    if skinning.is_empty() {
        return Err(Error::Usage(
            "vertex blending needs at least one bone".into(),
        ));
    }
    // The shader blends all four slots, so even an unused bone's matrix must be finite.
    if let Some(bone) = skinning.iter().position(|m| !m.is_finite()) {
        return Err(Error::OutOfRange {
            what: format!("skinning matrix of bone {bone}"),
            value: format!("{:?}", skinning[bone]),
            expected: "finite entries".into(),
        });
    }
    for (i, v) in vertices.iter().enumerate() {
        if let Some(&j) = v.joints.iter().find(|&&j| j as usize >= skinning.len()) {
            return Err(Error::OutOfRange {
                what: format!("bone index of vertex {i}"),
                value: j.to_string(),
                expected: format!("below the bone count {}", skinning.len()),
            });
        }
        if !v.position.iter().chain(&v.weights).all(|x| x.is_finite()) {
            return Err(Error::OutOfRange {
                what: format!("vertex {i}"),
                value: format!("{v:?}"),
                expected: "finite position and weights".into(),
            });
        }
    }
    let width = vertices.len().min(READBACK_WIDTH);
    let height = vertices.len().div_ceil(width);
    let limit = renderer.device().info().limits.max_image_dimension_2d as usize;
    if height > limit {
        return Err(Error::OutOfRange {
            what: "vertices to blend".into(),
            value: vertices.len().to_string(),
            expected: format!("at most {}", READBACK_WIDTH * limit),
        });
    }
    let device = Arc::clone(renderer.device());
    let target = renderer.create_target_with(TargetDesc {
        width: width as u32,
        height: height as u32,
        color_format: vk::Format::R32G32B32A32_SFLOAT,
        depth_stencil: None,
        sampled: false,
    })?;

    let vertex_bytes: &[u8] = bytemuck::cast_slice(vertices);
    let vertex_buffer = Arc::new(Buffer::new(
        &device,
        BufferDesc::device_local(
            "skinned vertices",
            vertex_bytes.len() as u64,
            vk::BufferUsageFlags::VERTEX_BUFFER,
        ),
    )?);
    transfer::upload_to_buffer(&mut renderer.commands, &vertex_buffer, 0, vertex_bytes)?;
    let matrices: Vec<[f32; 16]> = skinning.iter().map(|m| m.to_cols_array()).collect();
    let matrix_bytes: &[u8] = bytemuck::cast_slice(&matrices);
    let matrix_buffer = Arc::new(Buffer::new(
        &device,
        BufferDesc::device_local(
            "skinning matrices",
            matrix_bytes.len() as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
        ),
    )?);
    transfer::upload_to_buffer(&mut renderer.commands, &matrix_buffer, 0, matrix_bytes)?;

    let set_layout = Arc::new(DescriptorSetLayout::new(
        &device,
        "skinning matrices",
        &[Binding {
            binding: 0,
            kind: vk::DescriptorType::STORAGE_BUFFER,
            stages: vk::ShaderStageFlags::VERTEX,
        }],
    )?);
    let pool = Arc::new(DescriptorPool::for_layout(&device, &set_layout, 1)?);
    let set = pool.allocate(&set_layout)?;
    pool.write_buffer(set, 0, vk::DescriptorType::STORAGE_BUFFER, &matrix_buffer);

    let render_pass = target.render_pass(&device, Load::Clear, Load::Keep, Load::Keep)?;
    let bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<SkinVertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(SkinVertex, position) as u32,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32A32_UINT,
            offset: std::mem::offset_of!(SkinVertex, joints) as u32,
        },
        vk::VertexInputAttributeDescription {
            location: 2,
            binding: 0,
            format: vk::Format::R32G32B32A32_SFLOAT,
            offset: std::mem::offset_of!(SkinVertex, weights) as u32,
        },
    ];
    let pipeline = Arc::new(CustomPipeline::new(
        &device,
        &CustomPipelineDesc {
            name: "vertex blending readback",
            vertex: ("skin_readback.vert", spirv::SKIN_READBACK_VERT),
            fragment: ("skin_readback.frag", spirv::SKIN_READBACK_FRAG),
            bindings: &bindings,
            attributes: &attributes,
            topology: vk::PrimitiveTopology::POINT_LIST,
            set_layouts: &[Arc::clone(&set_layout)],
            push_constant_bytes: 8,
            render_pass: render_pass.raw(),
            blend: None,
        },
    )?);

    {
        let mut pass = renderer.begin_pass(
            &target,
            &Clear {
                color: Some([f32::NAN; 4]),
                depth: None,
                stencil: None,
            },
        )?;
        let push = [width as u32, height as u32];
        let count = vertices.len() as u32;
        let (raw_vertices, layout) = (vertex_buffer.raw(), pipeline.layout());
        // The set matches set 0 of the pipeline's layout and its buffer is kept alive below.
        pass.record_custom(&pipeline, &[set], |vkd, cmd| {
            // SAFETY: 8 bytes for the layout's vertex+fragment push-constant range.
            unsafe {
                vkd.cmd_push_constants(
                    cmd,
                    layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytemuck::cast_slice(&push),
                )
            };
            // SAFETY: the buffer holds `count` SkinVertex records; kept alive below.
            unsafe { vkd.cmd_bind_vertex_buffers(cmd, 0, &[raw_vertices], &[0]) };
            // SAFETY: every bone index was checked against the matrix count.
            unsafe { vkd.cmd_draw(cmd, count, 1, 0, 0) };
        })?;
        pass.keep_alive(vertex_buffer)?;
        pass.keep_alive(matrix_buffer)?;
        pass.keep_alive(pool)?;
        pass.keep_alive(pipeline)?;
        pass.keep_alive(render_pass)?;
        pass.end()?;
    }
    let bytes = renderer.read_color_bytes(&target)?;
    let texels: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
    Ok(texels[..vertices.len()]
        .iter()
        .map(|t| Vec3::new(t[0], t[1], t[2]))
        .collect())
}
