//! Pure mappings from Ashlar's (GL's) state values and from image layouts to Vulkan. No device
//! needed, so all of it is unit-tested.

use ash::vk;

use super::state::{
    BlendEquation, BlendFactor, BlendState, CompareFunc, CullFace, FrontFace, PolygonMode,
    StencilFace, StencilOp, Topology,
};

/// GL topology → Vulkan topology.
pub fn map_topology(topology: Topology) -> vk::PrimitiveTopology {
    match topology {
        Topology::PointList => vk::PrimitiveTopology::POINT_LIST,
        Topology::LineList => vk::PrimitiveTopology::LINE_LIST,
        Topology::LineStrip => vk::PrimitiveTopology::LINE_STRIP,
        Topology::TriangleList => vk::PrimitiveTopology::TRIANGLE_LIST,
        Topology::TriangleStrip => vk::PrimitiveTopology::TRIANGLE_STRIP,
        Topology::TriangleFan => vk::PrimitiveTopology::TRIANGLE_FAN,
    }
}

/// glDepthFunc/glStencilFunc → VkCompareOp.
pub fn map_compare(func: CompareFunc) -> vk::CompareOp {
    match func {
        CompareFunc::Never => vk::CompareOp::NEVER,
        CompareFunc::Less => vk::CompareOp::LESS,
        CompareFunc::Equal => vk::CompareOp::EQUAL,
        CompareFunc::Lequal => vk::CompareOp::LESS_OR_EQUAL,
        CompareFunc::Greater => vk::CompareOp::GREATER,
        CompareFunc::Notequal => vk::CompareOp::NOT_EQUAL,
        CompareFunc::Gequal => vk::CompareOp::GREATER_OR_EQUAL,
        CompareFunc::Always => vk::CompareOp::ALWAYS,
    }
}

/// The code of a compare function in the shaders (`COMPARE_*` of `shaders/fragment_ops.glsl`):
/// VkCompareOp's value, which is GL's order (GL_NEVER + i) too.
pub fn compare_code(func: CompareFunc) -> u32 {
    map_compare(func).as_raw() as u32
}

/// 2^m − 1 for a colour format whose alpha is an m-bit unsigned normalized integer (what GL
/// rounds the alpha test's operands to: GL 1.x §4.1.3); `None` for formats without alpha or
/// with a floating-point one, where the test compares floats.
pub fn alpha_unorm_max(format: vk::Format) -> Option<u32> {
    Some(match format {
        vk::Format::R8G8B8A8_UNORM
        | vk::Format::R8G8B8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB
        | vk::Format::A8B8G8R8_UNORM_PACK32
        | vk::Format::A8B8G8R8_SRGB_PACK32 => 255,
        vk::Format::R16G16B16A16_UNORM => 65535,
        vk::Format::A2B10G10R10_UNORM_PACK32 | vk::Format::A2R10G10B10_UNORM_PACK32 => 3,
        vk::Format::R4G4B4A4_UNORM_PACK16 | vk::Format::B4G4R4A4_UNORM_PACK16 => 15,
        vk::Format::R5G5B5A1_UNORM_PACK16
        | vk::Format::B5G5R5A1_UNORM_PACK16
        | vk::Format::A1R5G5B5_UNORM_PACK16 => 1,
        _ => return None,
    })
}

/// glCullFace → VkCullModeFlags.
pub fn map_cull(cull: CullFace) -> vk::CullModeFlags {
    match cull {
        CullFace::None => vk::CullModeFlags::NONE,
        CullFace::Front => vk::CullModeFlags::FRONT,
        CullFace::Back => vk::CullModeFlags::BACK,
        CullFace::FrontAndBack => vk::CullModeFlags::FRONT_AND_BACK,
    }
}

/// glFrontFace → VkFrontFace. The projection's y flip (see `math::projection`) keeps the
/// picture upright, so GL's window-space winding is Vulkan's framebuffer-space winding.
pub fn map_front_face(front: FrontFace) -> vk::FrontFace {
    match front {
        FrontFace::Ccw => vk::FrontFace::COUNTER_CLOCKWISE,
        FrontFace::Cw => vk::FrontFace::CLOCKWISE,
    }
}

/// glPolygonMode → VkPolygonMode.
pub fn map_polygon_mode(mode: PolygonMode) -> vk::PolygonMode {
    match mode {
        PolygonMode::Fill => vk::PolygonMode::FILL,
        PolygonMode::Line => vk::PolygonMode::LINE,
        PolygonMode::Point => vk::PolygonMode::POINT,
    }
}

/// glBlendFunc factor → VkBlendFactor.
pub fn map_blend_factor(factor: BlendFactor) -> vk::BlendFactor {
    match factor {
        BlendFactor::Zero => vk::BlendFactor::ZERO,
        BlendFactor::One => vk::BlendFactor::ONE,
        BlendFactor::SrcColor => vk::BlendFactor::SRC_COLOR,
        BlendFactor::OneMinusSrcColor => vk::BlendFactor::ONE_MINUS_SRC_COLOR,
        BlendFactor::DstColor => vk::BlendFactor::DST_COLOR,
        BlendFactor::OneMinusDstColor => vk::BlendFactor::ONE_MINUS_DST_COLOR,
        BlendFactor::SrcAlpha => vk::BlendFactor::SRC_ALPHA,
        BlendFactor::OneMinusSrcAlpha => vk::BlendFactor::ONE_MINUS_SRC_ALPHA,
        BlendFactor::DstAlpha => vk::BlendFactor::DST_ALPHA,
        BlendFactor::OneMinusDstAlpha => vk::BlendFactor::ONE_MINUS_DST_ALPHA,
        BlendFactor::ConstantColor => vk::BlendFactor::CONSTANT_COLOR,
        BlendFactor::OneMinusConstantColor => vk::BlendFactor::ONE_MINUS_CONSTANT_COLOR,
        BlendFactor::ConstantAlpha => vk::BlendFactor::CONSTANT_ALPHA,
        BlendFactor::OneMinusConstantAlpha => vk::BlendFactor::ONE_MINUS_CONSTANT_ALPHA,
        BlendFactor::SrcAlphaSaturate => vk::BlendFactor::SRC_ALPHA_SATURATE,
    }
}

/// glBlendEquation → VkBlendOp.
pub fn map_blend_equation(equation: BlendEquation) -> vk::BlendOp {
    match equation {
        BlendEquation::Add => vk::BlendOp::ADD,
        BlendEquation::Subtract => vk::BlendOp::SUBTRACT,
        BlendEquation::ReverseSubtract => vk::BlendOp::REVERSE_SUBTRACT,
        BlendEquation::Min => vk::BlendOp::MIN,
        BlendEquation::Max => vk::BlendOp::MAX,
    }
}

/// glStencilOp → VkStencilOp. GL_INCR/GL_DECR clamp, as Vulkan's *_AND_CLAMP.
pub fn map_stencil_op(op: StencilOp) -> vk::StencilOp {
    match op {
        StencilOp::Keep => vk::StencilOp::KEEP,
        StencilOp::Zero => vk::StencilOp::ZERO,
        StencilOp::Replace => vk::StencilOp::REPLACE,
        StencilOp::Incr => vk::StencilOp::INCREMENT_AND_CLAMP,
        StencilOp::Decr => vk::StencilOp::DECREMENT_AND_CLAMP,
        StencilOp::Invert => vk::StencilOp::INVERT,
        StencilOp::IncrWrap => vk::StencilOp::INCREMENT_AND_WRAP,
        StencilOp::DecrWrap => vk::StencilOp::DECREMENT_AND_WRAP,
    }
}

/// Bits of stencil in every depth/stencil format Ashlar renders with (`*_S8_UINT`).
pub const STENCIL_BITS: u32 = 8;

/// One face of glStencilFunc/glStencilOp/glStencilMask → VkStencilOpState.
///
/// GL clamps the reference to [0, 2^s − 1]; Vulkan would use its low s bits instead (0x1c3
/// would compare and GL_REPLACE as 0xc3, not GL's 0xff), so the clamp is done here.
pub fn map_stencil_face(face: &StencilFace) -> vk::StencilOpState {
    vk::StencilOpState {
        fail_op: map_stencil_op(face.fail),
        pass_op: map_stencil_op(face.pass),
        depth_fail_op: map_stencil_op(face.depth_fail),
        compare_op: map_compare(face.func),
        compare_mask: face.value_mask,
        write_mask: face.write_mask,
        reference: face.reference.min((1 << STENCIL_BITS) - 1),
    }
}

/// glColorMask → VkColorComponentFlags.
pub fn map_color_mask(mask: [bool; 4]) -> vk::ColorComponentFlags {
    let bits = [
        vk::ColorComponentFlags::R,
        vk::ColorComponentFlags::G,
        vk::ColorComponentFlags::B,
        vk::ColorComponentFlags::A,
    ];
    mask.iter()
        .zip(bits)
        .filter(|(on, _)| **on)
        .fold(vk::ColorComponentFlags::empty(), |acc, (_, bit)| acc | bit)
}

/// The colour attachment's blend state: glColorMask and, when GL_BLEND is on, glBlendFunc
/// and glBlendEquation (separate for colour and alpha).
pub fn map_blend_attachment(
    blend: Option<BlendState>,
    mask: [bool; 4],
) -> vk::PipelineColorBlendAttachmentState {
    let attachment =
        vk::PipelineColorBlendAttachmentState::default().color_write_mask(map_color_mask(mask));
    match blend {
        None => attachment,
        Some(blend) => attachment
            .blend_enable(true)
            .src_color_blend_factor(map_blend_factor(blend.src_color))
            .dst_color_blend_factor(map_blend_factor(blend.dst_color))
            .color_blend_op(map_blend_equation(blend.equation_color))
            .src_alpha_blend_factor(map_blend_factor(blend.src_alpha))
            .dst_alpha_blend_factor(map_blend_factor(blend.dst_alpha))
            .alpha_blend_op(map_blend_equation(blend.equation_alpha)),
    }
}

/// The aspects a format has.
pub fn format_aspect(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::X8_D24_UNORM_PACK32 => {
            vk::ImageAspectFlags::DEPTH
        }
        vk::Format::S8_UINT => vk::ImageAspectFlags::STENCIL,
        vk::Format::D16_UNORM_S8_UINT
        | vk::Format::D24_UNORM_S8_UINT
        | vk::Format::D32_SFLOAT_S8_UINT => {
            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
        }
        _ => vk::ImageAspectFlags::COLOR,
    }
}

/// Bytes per texel of one aspect of `format` as vkCmdCopyImageToBuffer writes it.
pub fn copy_texel_size(format: vk::Format, aspect: vk::ImageAspectFlags) -> Option<u32> {
    if aspect == vk::ImageAspectFlags::STENCIL {
        return Some(1);
    }
    Some(match format {
        vk::Format::R8G8B8A8_UNORM
        | vk::Format::R8G8B8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB
        | vk::Format::R32_SFLOAT => 4,
        vk::Format::R8_UNORM => 1,
        vk::Format::R8G8_UNORM | vk::Format::R16_SFLOAT | vk::Format::R16_UNORM => 2,
        vk::Format::R16G16_SFLOAT
        | vk::Format::R16G16_UNORM
        | vk::Format::A2B10G10R10_UNORM_PACK32
        | vk::Format::B10G11R11_UFLOAT_PACK32 => 4,
        vk::Format::R16G16B16A16_SFLOAT
        | vk::Format::R16G16B16A16_UNORM
        | vk::Format::R32G32_SFLOAT => 8,
        vk::Format::R32G32B32A32_SFLOAT => 16,
        vk::Format::D16_UNORM | vk::Format::D16_UNORM_S8_UINT => 2,
        vk::Format::D24_UNORM_S8_UINT | vk::Format::X8_D24_UNORM_PACK32 => 4,
        vk::Format::D32_SFLOAT | vk::Format::D32_SFLOAT_S8_UINT => 4,
        _ => return None,
    })
}

/// The single mip level and layer of an image, every aspect given.
pub fn full_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// The stages and accesses an image in `layout` is used with, as the source or destination
/// scope of a barrier.
pub fn layout_sync(layout: vk::ImageLayout) -> (vk::PipelineStageFlags, vk::AccessFlags) {
    match layout {
        vk::ImageLayout::UNDEFINED => (
            vk::PipelineStageFlags::TOP_OF_PIPE,
            vk::AccessFlags::empty(),
        ),
        vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL => (
            vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
        ),
        vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL => (
            vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
                | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS,
            vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ
                | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
        ),
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL => (
            vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_READ,
        ),
        vk::ImageLayout::TRANSFER_DST_OPTIMAL => (
            vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_WRITE,
        ),
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL => (
            vk::PipelineStageFlags::VERTEX_SHADER | vk::PipelineStageFlags::FRAGMENT_SHADER,
            vk::AccessFlags::SHADER_READ,
        ),
        _ => (
            vk::PipelineStageFlags::ALL_COMMANDS,
            vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk::BlendFactor as VkFactor;

    #[test]
    fn every_compare_func_maps_to_a_distinct_op() {
        let ops: std::collections::HashSet<_> =
            CompareFunc::ALL.iter().map(|&f| map_compare(f)).collect();
        assert_eq!(ops.len(), 8);
        assert_eq!(
            map_compare(CompareFunc::Lequal),
            vk::CompareOp::LESS_OR_EQUAL
        );
        assert_eq!(map_compare(CompareFunc::Notequal), vk::CompareOp::NOT_EQUAL);
    }

    #[test]
    fn compare_codes_are_gls_order() {
        // GL_NEVER 0x0200 … GL_ALWAYS 0x0207, written out.
        let gl = [
            0x0200, 0x0201, 0x0202, 0x0203, 0x0204, 0x0205, 0x0206, 0x0207,
        ];
        for (func, gl) in CompareFunc::ALL.into_iter().zip(gl) {
            assert_eq!(compare_code(func), gl - 0x0200, "{func:?}");
        }
    }

    #[test]
    fn alpha_is_rounded_to_the_bits_the_attachment_stores() {
        assert_eq!(alpha_unorm_max(vk::Format::R8G8B8A8_UNORM), Some(255));
        assert_eq!(alpha_unorm_max(vk::Format::B8G8R8A8_SRGB), Some(255));
        assert_eq!(
            alpha_unorm_max(vk::Format::A2B10G10R10_UNORM_PACK32),
            Some(3)
        );
        assert_eq!(alpha_unorm_max(vk::Format::R16G16B16A16_UNORM), Some(65535));
        assert_eq!(alpha_unorm_max(vk::Format::R16G16B16A16_SFLOAT), None);
        assert_eq!(alpha_unorm_max(vk::Format::R8G8B8_UNORM), None);
    }

    #[test]
    fn gl_incr_and_decr_clamp() {
        assert_eq!(
            map_stencil_op(StencilOp::Incr),
            vk::StencilOp::INCREMENT_AND_CLAMP
        );
        assert_eq!(
            map_stencil_op(StencilOp::DecrWrap),
            vk::StencilOp::DECREMENT_AND_WRAP
        );
        assert_eq!(StencilOp::Incr.apply(255, 0, 0xff), 255);
        assert_eq!(StencilOp::IncrWrap.apply(255, 0, 0xff), 0);
        assert_eq!(StencilOp::Invert.apply(0b1010_0000, 0, 0x0f), 0b1010_1111);
    }

    #[test]
    fn stencil_reference_is_clamped_like_gl() {
        let face = |reference| {
            map_stencil_face(&StencilFace {
                reference,
                ..StencilFace::default()
            })
        };
        assert_eq!(face(0x5a).reference, 0x5a);
        assert_eq!(face(0x1c3).reference, 0xff);
        assert_eq!(face(u32::MAX).reference, 0xff);
    }

    #[test]
    fn color_mask_bits() {
        assert_eq!(
            map_color_mask([true, false, true, false]),
            vk::ColorComponentFlags::R | vk::ColorComponentFlags::B
        );
        assert_eq!(map_color_mask([false; 4]), vk::ColorComponentFlags::empty());
    }

    /// GL's glBlendFunc factors and glBlendEquation modes, each with the Vulkan enum its
    /// name says, written out here rather than derived from the mapping under test.
    const GL_BLEND_FACTORS: [(BlendFactor, VkFactor); 15] = [
        (BlendFactor::Zero, VkFactor::ZERO),
        (BlendFactor::One, VkFactor::ONE),
        (BlendFactor::SrcColor, VkFactor::SRC_COLOR),
        (BlendFactor::OneMinusSrcColor, VkFactor::ONE_MINUS_SRC_COLOR),
        (BlendFactor::DstColor, VkFactor::DST_COLOR),
        (BlendFactor::OneMinusDstColor, VkFactor::ONE_MINUS_DST_COLOR),
        (BlendFactor::SrcAlpha, VkFactor::SRC_ALPHA),
        (BlendFactor::OneMinusSrcAlpha, VkFactor::ONE_MINUS_SRC_ALPHA),
        (BlendFactor::DstAlpha, VkFactor::DST_ALPHA),
        (BlendFactor::OneMinusDstAlpha, VkFactor::ONE_MINUS_DST_ALPHA),
        (BlendFactor::ConstantColor, VkFactor::CONSTANT_COLOR),
        (
            BlendFactor::OneMinusConstantColor,
            VkFactor::ONE_MINUS_CONSTANT_COLOR,
        ),
        (BlendFactor::ConstantAlpha, VkFactor::CONSTANT_ALPHA),
        (
            BlendFactor::OneMinusConstantAlpha,
            VkFactor::ONE_MINUS_CONSTANT_ALPHA,
        ),
        (BlendFactor::SrcAlphaSaturate, VkFactor::SRC_ALPHA_SATURATE),
    ];

    const GL_BLEND_EQUATIONS: [(BlendEquation, vk::BlendOp); 5] = [
        (BlendEquation::Add, vk::BlendOp::ADD),
        (BlendEquation::Subtract, vk::BlendOp::SUBTRACT),
        (
            BlendEquation::ReverseSubtract,
            vk::BlendOp::REVERSE_SUBTRACT,
        ),
        (BlendEquation::Min, vk::BlendOp::MIN),
        (BlendEquation::Max, vk::BlendOp::MAX),
    ];

    #[test]
    fn every_blend_factor_maps_to_the_vulkan_factor_of_its_gl_name() {
        for (gl, vulkan) in GL_BLEND_FACTORS {
            assert_eq!(map_blend_factor(gl), vulkan, "{gl:?}");
        }
        // The table names 15 different Vulkan factors, so no two GL factors share one.
        let distinct: std::collections::HashSet<_> =
            GL_BLEND_FACTORS.iter().map(|(_, vulkan)| *vulkan).collect();
        assert_eq!(distinct.len(), 15);
    }

    #[test]
    fn every_blend_equation_maps_to_the_vulkan_op_of_its_gl_name() {
        for (gl, vulkan) in GL_BLEND_EQUATIONS {
            assert_eq!(map_blend_equation(gl), vulkan, "{gl:?}");
        }
    }

    /// glBlendFuncSeparate + glBlendEquationSeparate: each of the six values lands in its own
    /// field of the attachment, with the colour mask beside them; no blend (GL_BLEND off)
    /// leaves blending disabled but keeps the mask.
    #[test]
    fn blend_attachment_carries_separate_factors_equations_and_mask() {
        let blend = BlendState {
            src_color: BlendFactor::SrcAlphaSaturate,
            dst_color: BlendFactor::OneMinusConstantColor,
            src_alpha: BlendFactor::DstColor,
            dst_alpha: BlendFactor::ConstantAlpha,
            equation_color: BlendEquation::ReverseSubtract,
            equation_alpha: BlendEquation::Max,
            constant_bits: [0.25f32, 0.5, 0.75, 1.0].map(f32::to_bits),
        };
        let mask = [true, false, false, true];
        let a = map_blend_attachment(Some(blend), mask);
        assert_eq!(a.blend_enable, vk::TRUE);
        assert_eq!(
            a.src_color_blend_factor,
            vk::BlendFactor::SRC_ALPHA_SATURATE
        );
        assert_eq!(
            a.dst_color_blend_factor,
            vk::BlendFactor::ONE_MINUS_CONSTANT_COLOR
        );
        assert_eq!(a.color_blend_op, vk::BlendOp::REVERSE_SUBTRACT);
        assert_eq!(a.src_alpha_blend_factor, vk::BlendFactor::DST_COLOR);
        assert_eq!(a.dst_alpha_blend_factor, vk::BlendFactor::CONSTANT_ALPHA);
        assert_eq!(a.alpha_blend_op, vk::BlendOp::MAX);
        assert_eq!(
            a.color_write_mask,
            vk::ColorComponentFlags::R | vk::ColorComponentFlags::A
        );

        let off = map_blend_attachment(None, [false, true, true, false]);
        assert_eq!(off.blend_enable, vk::FALSE);
        assert_eq!(
            off.color_write_mask,
            vk::ColorComponentFlags::G | vk::ColorComponentFlags::B
        );
    }

    #[test]
    fn aspects_of_depth_stencil_formats() {
        assert_eq!(
            format_aspect(vk::Format::D24_UNORM_S8_UINT),
            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
        );
        assert_eq!(
            format_aspect(vk::Format::R8G8B8A8_UNORM),
            vk::ImageAspectFlags::COLOR
        );
        assert_eq!(
            copy_texel_size(
                vk::Format::D32_SFLOAT_S8_UINT,
                vk::ImageAspectFlags::STENCIL
            ),
            Some(1)
        );
    }

    #[test]
    fn attachment_layouts_sync_with_their_stages() {
        let (stage, access) = layout_sync(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
        assert_eq!(stage, vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT);
        assert!(access.contains(vk::AccessFlags::COLOR_ATTACHMENT_WRITE));
        let (stage, access) = layout_sync(vk::ImageLayout::UNDEFINED);
        assert_eq!(stage, vk::PipelineStageFlags::TOP_OF_PIPE);
        assert!(access.is_empty());
    }
}
