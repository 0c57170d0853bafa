#version 450
// GL line stipple per fragment: the fragment's number s along its strip is the counter at the
// segment's first drawn point plus the pixels stepped along the major axis since; it is drawn
// when bit (s / factor) % 16 of the pattern is set. GL counts y upwards: for y-major segments
// the framebuffer's y (downwards) is negated, which steps the same pixel columns.
#include "common.glsl"

layout(location = 0) in vec4 v_color;
layout(location = 1) flat in vec4 v_stipple;

layout(location = 0) out vec4 out_color;

void main() {
    bool y_major = v_stipple.w > 0.5;
    float here = y_major ? -gl_FragCoord.y : gl_FragCoord.x;
    float origin = y_major ? -v_stipple.y : v_stipple.x;
    int steps = abs(int(floor(here)) - int(floor(origin)));
    uint s = uint(steps) + uint(v_stipple.z);
    uint factor = max((pc.line_stipple >> 16) & 0x1ffu, 1u);
    uint bit = (s / factor) % 16u;
    if (((pc.line_stipple >> bit) & 1u) == 0u) {
        discard;
    }
    out_color = v_color;
}
