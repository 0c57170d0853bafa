// GL's per-fragment raster states and tests Vulkan lacks: polygon stipple, smooth points and
// the alpha test. The pipeline specializes them (constant 1: polygon stipple on, 2: point
// smooth on, 3-34: the stipple rows indexed by framebuffer row mod 32, already flipped from
// GL's bottom-up rows; 44: the alpha function, 45: the largest stored alpha). The alpha test
// reads the draw block (common.glsl).

layout(constant_id = 1) const bool POLYGON_STIPPLE = false;
layout(constant_id = 2) const bool POINT_SMOOTH = false;
layout(constant_id = 3) const uint STIPPLE_0 = 0xffffffffu;
layout(constant_id = 4) const uint STIPPLE_1 = 0xffffffffu;
layout(constant_id = 5) const uint STIPPLE_2 = 0xffffffffu;
layout(constant_id = 6) const uint STIPPLE_3 = 0xffffffffu;
layout(constant_id = 7) const uint STIPPLE_4 = 0xffffffffu;
layout(constant_id = 8) const uint STIPPLE_5 = 0xffffffffu;
layout(constant_id = 9) const uint STIPPLE_6 = 0xffffffffu;
layout(constant_id = 10) const uint STIPPLE_7 = 0xffffffffu;
layout(constant_id = 11) const uint STIPPLE_8 = 0xffffffffu;
layout(constant_id = 12) const uint STIPPLE_9 = 0xffffffffu;
layout(constant_id = 13) const uint STIPPLE_10 = 0xffffffffu;
layout(constant_id = 14) const uint STIPPLE_11 = 0xffffffffu;
layout(constant_id = 15) const uint STIPPLE_12 = 0xffffffffu;
layout(constant_id = 16) const uint STIPPLE_13 = 0xffffffffu;
layout(constant_id = 17) const uint STIPPLE_14 = 0xffffffffu;
layout(constant_id = 18) const uint STIPPLE_15 = 0xffffffffu;
layout(constant_id = 19) const uint STIPPLE_16 = 0xffffffffu;
layout(constant_id = 20) const uint STIPPLE_17 = 0xffffffffu;
layout(constant_id = 21) const uint STIPPLE_18 = 0xffffffffu;
layout(constant_id = 22) const uint STIPPLE_19 = 0xffffffffu;
layout(constant_id = 23) const uint STIPPLE_20 = 0xffffffffu;
layout(constant_id = 24) const uint STIPPLE_21 = 0xffffffffu;
layout(constant_id = 25) const uint STIPPLE_22 = 0xffffffffu;
layout(constant_id = 26) const uint STIPPLE_23 = 0xffffffffu;
layout(constant_id = 27) const uint STIPPLE_24 = 0xffffffffu;
layout(constant_id = 28) const uint STIPPLE_25 = 0xffffffffu;
layout(constant_id = 29) const uint STIPPLE_26 = 0xffffffffu;
layout(constant_id = 30) const uint STIPPLE_27 = 0xffffffffu;
layout(constant_id = 31) const uint STIPPLE_28 = 0xffffffffu;
layout(constant_id = 32) const uint STIPPLE_29 = 0xffffffffu;
layout(constant_id = 33) const uint STIPPLE_30 = 0xffffffffu;
layout(constant_id = 34) const uint STIPPLE_31 = 0xffffffffu;

uint stipple_row(uint y) {
    const uint rows[32] = uint[32](
        STIPPLE_0, STIPPLE_1, STIPPLE_2, STIPPLE_3, STIPPLE_4, STIPPLE_5, STIPPLE_6, STIPPLE_7,
        STIPPLE_8, STIPPLE_9, STIPPLE_10, STIPPLE_11, STIPPLE_12, STIPPLE_13, STIPPLE_14,
        STIPPLE_15, STIPPLE_16, STIPPLE_17, STIPPLE_18, STIPPLE_19, STIPPLE_20, STIPPLE_21,
        STIPPLE_22, STIPPLE_23, STIPPLE_24, STIPPLE_25, STIPPLE_26, STIPPLE_27, STIPPLE_28,
        STIPPLE_29, STIPPLE_30, STIPPLE_31);
    return rows[y % 32u];
}

// GL_POLYGON_STIPPLE: bit 31 - x mod 32 of the fragment's row (window-aligned, so the
// pattern does not move with the polygon).
bool polygon_stipple_passes() {
    uvec2 p = uvec2(gl_FragCoord.xy);
    return ((stipple_row(p.y) >> (31u - p.x % 32u)) & 1u) == 1u;
}

// GL_POINT_SMOOTH: `coord` is the fragment's position in its point's square, [0, 1]². Returns
// the coverage in [0, 1] (0: outside the disc, discard), 1 inside, a ramp one pixel wide at
// the rim.
float point_coverage(vec2 coord, float size) {
    float d = length(coord - vec2(0.5)) * size;
    float r = 0.5 * size;
    if (d > r) {
        return 0.0;
    }
    return clamp(r - d + 0.5, 0.0, 1.0);
}

// Compare functions as gpu::conv::compare_code numbers them (VkCompareOp's values, GL's order).
const uint COMPARE_NEVER = 0u;
const uint COMPARE_LESS = 1u;
const uint COMPARE_EQUAL = 2u;
const uint COMPARE_LEQUAL = 3u;
const uint COMPARE_GREATER = 4u;
const uint COMPARE_NOTEQUAL = 5u;
const uint COMPARE_GEQUAL = 6u;
const uint COMPARE_ALWAYS = 7u;

// glAlphaFunc's function (COMPARE_ALWAYS: GL_ALPHA_TEST disabled, no test compiled in) and
// 2^m - 1 for the colour attachment's m-bit normalized alpha (0: a float or absent alpha).
layout(constant_id = 44) const uint ALPHA_FUNC = COMPARE_ALWAYS;
layout(constant_id = 45) const float ALPHA_MAX = 0.0;

// GL_ALPHA_TEST (GL 1.x §4.1.3): the fragment's alpha against glAlphaFunc's reference. GL
// converts the reference to the framebuffer's fixed point and rounds the fragment's alpha
// likewise, so both are compared as integers k / (2^m - 1) where the attachment stores them
// (ties to even, as Mesa's llvmpipe converts); float attachments compare the floats.
bool alpha_test_passes(float alpha) {
    float a = clamp(alpha, 0.0, 1.0);
    float reference = draw.alpha_params.x;
    if (ALPHA_MAX > 0.0) {
        a = roundEven(a * ALPHA_MAX);
        reference = roundEven(reference * ALPHA_MAX);
    }
    switch (ALPHA_FUNC) {
    case COMPARE_NEVER:
        return false;
    case COMPARE_LESS:
        return a < reference;
    case COMPARE_EQUAL:
        return a == reference;
    case COMPARE_LEQUAL:
        return a <= reference;
    case COMPARE_GREATER:
        return a > reference;
    case COMPARE_NOTEQUAL:
        return a != reference;
    case COMPARE_GEQUAL:
        return a >= reference;
    default:
        return true;
    }
}
