//! Fixed-function state as values, in GL's vocabulary. `conv` maps them to Vulkan; the scene
//! format parses straight into them (their serde names are GL's, lower case).

use serde::{Deserialize, Serialize};

/// Native primitive topologies (the ones Vulkan has). GL's other primitives are converted to
/// these by `geometry::primitive`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Topology {
    /// GL_POINTS.
    PointList,
    /// GL_LINES.
    LineList,
    /// GL_LINE_STRIP.
    LineStrip,
    /// GL_TRIANGLES.
    TriangleList,
    /// GL_TRIANGLE_STRIP.
    TriangleStrip,
    /// GL_TRIANGLE_FAN.
    TriangleFan,
}

impl Topology {
    /// Whether the topology produces polygons (so culling and polygon mode apply).
    pub fn is_triangles(self) -> bool {
        matches!(
            self,
            Self::TriangleList | Self::TriangleStrip | Self::TriangleFan
        )
    }
}

/// Comparison functions of table 4.1 (GL: glDepthFunc, glStencilFunc, glAlphaFunc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompareFunc {
    /// GL_NEVER: always false.
    Never,
    /// GL_LESS: incoming < stored. GL's default depth function.
    #[default]
    Less,
    /// GL_EQUAL.
    Equal,
    /// GL_LEQUAL.
    Lequal,
    /// GL_GREATER.
    Greater,
    /// GL_NOTEQUAL.
    Notequal,
    /// GL_GEQUAL.
    Gequal,
    /// GL_ALWAYS.
    Always,
}

impl CompareFunc {
    /// All eight, in table 4.1's order.
    pub const ALL: [Self; 8] = [
        Self::Never,
        Self::Less,
        Self::Equal,
        Self::Lequal,
        Self::Greater,
        Self::Notequal,
        Self::Gequal,
        Self::Always,
    ];

    /// Evaluates `incoming FUNC stored`, as the GPU does (for CPU oracles and the docs).
    pub fn passes<T: PartialOrd>(self, incoming: T, stored: T) -> bool {
        match self {
            Self::Never => false,
            Self::Less => incoming < stored,
            Self::Equal => incoming == stored,
            Self::Lequal => incoming <= stored,
            Self::Greater => incoming > stored,
            Self::Notequal => incoming != stored,
            Self::Gequal => incoming >= stored,
            Self::Always => true,
        }
    }
}

/// Which faces are culled (GL: glEnable(GL_CULL_FACE) + glCullFace).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CullFace {
    /// GL_CULL_FACE disabled.
    #[default]
    None,
    /// GL_FRONT.
    Front,
    /// GL_BACK.
    Back,
    /// GL_FRONT_AND_BACK: no polygon is drawn (points and lines still are).
    FrontAndBack,
}

impl CullFace {
    /// Whether front faces survive.
    pub fn keeps_front(self) -> bool {
        matches!(self, Self::None | Self::Back)
    }

    /// Whether back faces survive.
    pub fn keeps_back(self) -> bool {
        matches!(self, Self::None | Self::Front)
    }
}

/// Winding of front faces in window coordinates (GL: glFrontFace).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrontFace {
    /// GL_CCW, the default.
    #[default]
    Ccw,
    /// GL_CW.
    Cw,
}

/// How a polygon face is rasterized (GL: glPolygonMode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolygonMode {
    /// GL_FILL.
    #[default]
    Fill,
    /// GL_LINE: boundary edges as lines.
    Line,
    /// GL_POINT: boundary vertices as points.
    Point,
}

/// Colour interpolation (GL: glShadeModel).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadeModel {
    /// GL_SMOOTH: interpolated.
    #[default]
    Smooth,
    /// GL_FLAT: the provoking vertex's colour (the last vertex; the first for GL_POLYGON).
    /// Lit draws light every vertex and take the provoking vertex's lit colour.
    Flat,
    /// Ashlar's per-fragment (Phong) shading: lit draws evaluate the lighting equation per
    /// fragment with interpolated normals and eye positions; unlit colours interpolate as
    /// with GL_SMOOTH.
    Phong,
}

/// Blend factors (GL: glBlendFunc / glBlendFuncSeparate).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum BlendFactor {
    Zero,
    One,
    SrcColor,
    OneMinusSrcColor,
    DstColor,
    OneMinusDstColor,
    SrcAlpha,
    OneMinusSrcAlpha,
    DstAlpha,
    OneMinusDstAlpha,
    ConstantColor,
    OneMinusConstantColor,
    ConstantAlpha,
    OneMinusConstantAlpha,
    SrcAlphaSaturate,
}

/// Blend equations (GL: glBlendEquation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlendEquation {
    /// GL_FUNC_ADD, the default.
    #[default]
    Add,
    /// GL_FUNC_SUBTRACT: src - dst.
    Subtract,
    /// GL_FUNC_REVERSE_SUBTRACT: dst - src.
    ReverseSubtract,
    /// GL_MIN.
    Min,
    /// GL_MAX.
    Max,
}

/// Blending, when enabled (GL: glEnable(GL_BLEND)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BlendState {
    /// Source factor for RGB.
    pub src_color: BlendFactor,
    /// Destination factor for RGB.
    pub dst_color: BlendFactor,
    /// Source factor for alpha.
    pub src_alpha: BlendFactor,
    /// Destination factor for alpha.
    pub dst_alpha: BlendFactor,
    /// RGB equation.
    pub equation_color: BlendEquation,
    /// Alpha equation.
    pub equation_alpha: BlendEquation,
    /// GL_BLEND_COLOR as f32 bits, for the constant factors.
    pub constant_bits: [u32; 4],
}

impl BlendState {
    /// glBlendFunc(src, dst) with GL_FUNC_ADD.
    pub fn func(src: BlendFactor, dst: BlendFactor) -> Self {
        Self {
            src_color: src,
            dst_color: dst,
            src_alpha: src,
            dst_alpha: dst,
            equation_color: BlendEquation::Add,
            equation_alpha: BlendEquation::Add,
            constant_bits: [0; 4],
        }
    }

    /// The "over" operator of equation 5.18: src_alpha, one_minus_src_alpha.
    pub fn over() -> Self {
        Self::func(BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha)
    }

    /// The over operator on colour, with destination alpha kept as coverage
    /// (glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ONE_MINUS_SRC_ALPHA)):
    /// A = a + (1 − a) A, so an opaque background stays opaque under any number of
    /// transparent layers, in any order. What the multi-pass techniques blend with.
    pub fn over_coverage() -> Self {
        Self {
            src_alpha: BlendFactor::One,
            ..Self::over()
        }
    }

    /// This blending with GL_BLEND_COLOR `color` (glBlendColor), for the constant factors.
    pub fn with_constant(self, color: [f32; 4]) -> Self {
        Self {
            constant_bits: color.map(f32::to_bits),
            ..self
        }
    }

    /// The blend constant colour.
    pub fn constant(&self) -> [f32; 4] {
        self.constant_bits.map(f32::from_bits)
    }
}

/// Stencil operations (GL: glStencilOp).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StencilOp {
    /// GL_KEEP.
    #[default]
    Keep,
    /// GL_ZERO.
    Zero,
    /// GL_REPLACE: the reference value.
    Replace,
    /// GL_INCR: increment, clamped at the maximum.
    Incr,
    /// GL_DECR: decrement, clamped at 0.
    Decr,
    /// GL_INVERT: bitwise inversion.
    Invert,
    /// GL_INCR_WRAP.
    IncrWrap,
    /// GL_DECR_WRAP.
    DecrWrap,
}

impl StencilOp {
    /// Applies the operation to an 8-bit stencil value (for CPU oracles), honouring the write
    /// mask as GL does.
    pub fn apply(self, stored: u8, reference: u8, write_mask: u8) -> u8 {
        let new = match self {
            Self::Keep => stored,
            Self::Zero => 0,
            Self::Replace => reference,
            Self::Incr => stored.saturating_add(1),
            Self::Decr => stored.saturating_sub(1),
            Self::Invert => !stored,
            Self::IncrWrap => stored.wrapping_add(1),
            Self::DecrWrap => stored.wrapping_sub(1),
        };
        (stored & !write_mask) | (new & write_mask)
    }
}

/// Stencil state of one face (GL: glStencilFuncSeparate + glStencilOpSeparate +
/// glStencilMaskSeparate).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StencilFace {
    /// Comparison of `reference & value_mask` with `stored & value_mask`.
    pub func: CompareFunc,
    /// Reference value.
    pub reference: u32,
    /// Mask applied to both sides of the comparison.
    pub value_mask: u32,
    /// Bits the operations may change (GL: glStencilMask).
    pub write_mask: u32,
    /// Op when the stencil test fails.
    pub fail: StencilOp,
    /// Op when the stencil test passes and the depth test fails.
    pub depth_fail: StencilOp,
    /// Op when both pass.
    pub pass: StencilOp,
}

impl Default for StencilFace {
    /// GL's defaults: GL_ALWAYS, ref 0, all-ones masks, GL_KEEP everywhere.
    fn default() -> Self {
        Self {
            func: CompareFunc::Always,
            reference: 0,
            value_mask: u32::MAX,
            write_mask: u32::MAX,
            fail: StencilOp::Keep,
            depth_fail: StencilOp::Keep,
            pass: StencilOp::Keep,
        }
    }
}

/// Stencil test (GL: glEnable(GL_STENCIL_TEST)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct StencilState {
    /// Whether the test (and its operations) run.
    pub enabled: bool,
    /// Front-facing polygons, points and lines.
    pub front: StencilFace,
    /// Back-facing polygons.
    pub back: StencilFace,
}

impl StencilState {
    /// The same state for both faces, enabled.
    pub fn both(face: StencilFace) -> Self {
        Self {
            enabled: true,
            front: face,
            back: face,
        }
    }
}

/// Which colour channels are written (GL: glColorMask).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ColorMask(pub [bool; 4]);

impl Default for ColorMask {
    fn default() -> Self {
        Self([true; 4])
    }
}

/// An `f32` that hashes and compares by its bits, for cache keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct F32Bits(u32);

impl F32Bits {
    /// Wraps a value. `-0.0` is stored as `0.0` so equal values share a key.
    pub fn new(value: f32) -> Self {
        Self(if value == 0.0 { 0 } else { value.to_bits() })
    }

    /// The value.
    pub fn get(self) -> f32 {
        f32::from_bits(self.0)
    }
}

impl From<f32> for F32Bits {
    fn from(value: f32) -> Self {
        Self::new(value)
    }
}

/// GL: glEnable(GL_LINE_STIPPLE) + glLineStipple(factor, pattern). Fragment number `s` of a
/// line (counted from the start of each independent line, or of the whole strip or loop) is
/// drawn when bit `(s / factor) % 16` of `pattern` is set (bit 0 first).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct LineStipple {
    /// Repeat count of each pattern bit, 1..=256.
    pub factor: u32,
    /// 16-bit pattern, least significant bit first.
    pub pattern: u16,
}

impl LineStipple {
    /// GL's range of `factor`.
    pub const FACTORS: std::ops::RangeInclusive<u32> = 1..=256;

    /// Pattern and factor in one word, as the stipple shader reads them: bits 0–15 the
    /// pattern, bits 16–24 the factor.
    pub fn packed(self) -> u32 {
        u32::from(self.pattern) | (self.factor << 16)
    }
}

/// GL: glEnable(GL_POLYGON_STIPPLE) + glPolygonStipple. `rows[0]` is the bottom row of each
/// 32×32 window-aligned tile (GL window y mod 32 = 0) and bit 31 of a row is its leftmost
/// pixel (x mod 32 = 0): the layout of glPolygonStipple's 128 bytes read as big-endian words,
/// which is how GL unpacks them by default (GL_UNPACK_LSB_FIRST false). A filled polygon's
/// fragment at window (x, y) is drawn when bit `31 − x mod 32` of `rows[y mod 32]` is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PolygonStipple {
    /// The rows, bottom first.
    pub rows: [u32; 32],
}

impl PolygonStipple {
    /// The pattern as glPolygonStipple's 128 bytes (GL's default unpacking).
    pub fn from_gl_bytes(bytes: &[u8; 128]) -> Self {
        let mut rows = [0; 32];
        for (row, chunk) in rows.iter_mut().zip(bytes.chunks_exact(4)) {
            *row = u32::from_be_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]);
        }
        Self { rows }
    }

    /// Whether the fragment at GL window coordinates (x, y) passes.
    pub fn passes(&self, x: u32, y: u32) -> bool {
        self.rows[(y % 32) as usize] >> (31 - x % 32) & 1 == 1
    }

    /// The rows indexed by Vulkan framebuffer row (y down) mod 32 for a framebuffer
    /// `height` pixels high: GL row `height − 1 − y`. What the fragment shader reads.
    pub fn framebuffer_rows(&self, height: u32) -> [u32; 32] {
        let mut out = [0; 32];
        for (k, row) in out.iter_mut().enumerate() {
            let gl_row = (i64::from(height) - 1 - k as i64).rem_euclid(32) as usize;
            *row = self.rows[gl_row];
        }
        out
    }
}
