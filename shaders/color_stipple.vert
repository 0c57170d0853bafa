#version 450
// Line-stipple path: position and colour as color.vert, plus the segment's stipple data
// (StippleVertex: window-space origin, counter at the origin, y-major flag).
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;
layout(location = 12) in vec4 in_stipple;

layout(location = 0) out vec4 v_color;
layout(location = 1) flat out vec4 v_stipple;

void main() {
    gl_Position = pc.mvp * vec4(in_position, 1.0);
    gl_PointSize = pc.point_size;
    v_color = in_color;
    v_stipple = in_stipple;
}
