// Vertex-colour fragment shader: lighting per fragment (the phong shade model), the face's
// colour (two-sided lighting), the colour sum, fog, GL's polygon stipple and smooth points,
// and the alpha test. Included by color.frag, color_flat.frag (FLAT), polygon_modes.frag (POLYGON_MODES:
// the geometry shader says which kind of primitive each fragment belongs to),
// color_stipple.frag (LINE_STIPPLE: GL's line stipple per fragment), color*_clip.frag
// (CLIP_VARYING: user clip planes tested per fragment) and color*_peel.frag (PEEL: one layer of
// depth peeling).
#include "common.glsl"
#include "shading.glsl"
#include "fragment_ops.glsl"
#include "color_varyings.glsl"

#ifdef PEEL
// The technique-input set (gpu::pipeline::TECHNIQUE_SET): window-space depth of the layer
// peeled before this one (0 before the first) and of the opaque surfaces.
layout(set = 0, binding = 0) uniform sampler2D previous_layer_depth;
layout(set = 0, binding = 1) uniform sampler2D opaque_depth;
// The first layer has no previous one (a cleared "previous depth" of 0 would discard
// fragments at depth exactly 0).
layout(constant_id = 35) const bool PEEL_FIRST_LAYER = false;
#endif

layout(location = 0) out vec4 out_color;

// The colour sum and fog: what GL's per-fragment stages hand on to the fragment tests.
// Texturing (GL 2.1 §3.8) belongs before the colour sum below: the alpha test in main() then
// sees the textured alpha, as cut-outs need.
vec4 shaded_color() {
    // Facing as the rasterizer decided it for culling (window space); points and lines are
    // front-facing, but the polygon-mode shader's edges and points of a polygon face as the
    // polygon does (it emits them wound as the polygon).
    bool back = !gl_FrontFacing && lighting.model.y != 0u;
    vec4 color = back ? v_back_color : v_color;
    vec4 secondary = back ? v_back_secondary : v_secondary;
    if (LIGHTING && PER_FRAGMENT_LIGHTING) {
        // The interpolated normal is made unit again: Phong shading's definition (and what
        // GL_NORMALIZE would have given at the vertices is lost by interpolation anyway).
        vec3 n = normalize(v_normal);
        Lit lit = light_point(v_eye, back ? -n : n, face_material(back ? 1 : 0, v_material, v_color));
        color = lit.primary;
        secondary = lit.secondary;
    }
    // GL clamps colours to [0, 1] (unlit ones too: GL 2.1 §2.14.8), then sums and clamps
    // the secondary colour.
    color = clamp(color, 0.0, 1.0);
    color.rgb = min(color.rgb + secondary.rgb, vec3(1.0));
    if (FOG_MODE != 0u) {
        float f = PER_FRAGMENT_FOG ? fog_factor(fog_distance(v_eye, v_fog)) : v_fog;
        color.rgb = mix(draw.fog_color.rgb, color.rgb, f);
    }
    return color;
}

#ifdef LINE_STIPPLE
// GL line stipple per fragment: the fragment's number s along its strip is the counter at the
// segment's first drawn point plus the pixels stepped along the major axis since; it is drawn
// when bit (s / factor) % 16 of the pattern is set. GL counts y upwards: for y-major segments
// the framebuffer's y (downwards) is negated, which steps the same pixel columns.
bool line_stipple_passes() {
    bool y_major = v_stipple.w > 0.5;
    float here = y_major ? -gl_FragCoord.y : gl_FragCoord.x;
    float origin = y_major ? -v_stipple.y : v_stipple.x;
    int steps = abs(int(floor(here)) - int(floor(origin)));
    uint s = uint(steps) + uint(v_stipple.z);
    uint factor = max((pc.line_stipple >> 16) & 0x1ffu, 1u);
    uint bit = (s / factor) % 16u;
    return ((pc.line_stipple >> bit) & 1u) != 0u;
}
#endif

void main() {
#ifdef CLIP_VARYING
    // GL keeps the points where the distance is >= 0.
    if (any(lessThan(v_clip0, vec4(0.0))) || any(lessThan(v_clip1, vec2(0.0)))) {
        discard;
    }
#endif
#ifdef PEEL
    // Keep only fragments behind the previous layer and in front of the opaque surfaces; the
    // pass's own depth test (LESS) then leaves the nearest of them: the next layer.
    ivec2 texel = ivec2(gl_FragCoord.xy);
    float z = gl_FragCoord.z;
    if (z >= texelFetch(opaque_depth, texel, 0).r) {
        discard;
    }
    if (!PEEL_FIRST_LAYER && z <= texelFetch(previous_layer_depth, texel, 0).r) {
        discard;
    }
#endif
#ifdef LINE_STIPPLE
    if (!line_stipple_passes()) {
        discard;
    }
#endif
    vec4 color = shaded_color();
#ifdef POLYGON_MODES
    bool fill = v_kind == MODE_FILL;
    bool point = v_kind == MODE_POINT;
    vec2 point_coord = v_point;
#else
    // The pipeline enables each test only for the primitives it applies to.
    bool fill = true;
    bool point = true;
    vec2 point_coord = gl_PointCoord;
#endif
    if (POLYGON_STIPPLE && fill && !polygon_stipple_passes()) {
        discard;
    }
    if (POINT_SMOOTH && point) {
        float coverage = point_coverage(point_coord, pc.point_size);
        if (coverage <= 0.0) {
            discard;
        }
        color.a *= coverage;
    }
    // GL's fragment order: texturing, colour sum, fog, antialiasing coverage (§3.12), then the
    // alpha test, before the stencil and depth tests. A discard leaves depth and stencil
    // untouched: this shader declares no early_fragment_tests, so the tests run after it
    // (with ALPHA_FUNC = ALWAYS the discard is specialized away and the driver may test early).
    if (ALPHA_FUNC != COMPARE_ALWAYS && !alpha_test_passes(color.a)) {
        discard;
    }
    out_color = color;
}
