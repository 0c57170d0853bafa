// Vertex-colour fragment shader, with GL's polygon stipple and smooth points. Included by
// color.frag, color_flat.frag (FLAT) and polygon_modes.frag (POLYGON_MODES: the geometry
// shader says which kind of primitive each fragment belongs to).
#include "common.glsl"
#include "fragment_ops.glsl"

#ifdef FLAT
layout(location = 0) flat in vec4 v_color;
#else
layout(location = 0) in vec4 v_color;
#endif
#ifdef POLYGON_MODES
// MODE_FILL, MODE_LINE or MODE_POINT: what the polygon-mode shader emitted.
layout(location = 1) flat in uint v_kind;
// Position in a point's square, [0, 1]² (points only).
layout(location = 2) in vec2 v_point;
#endif

layout(location = 0) out vec4 out_color;

void main() {
    vec4 color = v_color;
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
    out_color = color;
}
