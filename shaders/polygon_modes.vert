#version 450
// Vertex stage of the polygon-mode path: like color.vert, plus the per-vertex polygon flags.
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;
layout(location = 2) in uint in_flags;

layout(location = 0) out vec4 v_color;
layout(location = 1) flat out uint v_flags;

void main() {
    gl_Position = pc.mvp * vec4(in_position, 1.0);
    v_color = in_color;
    v_flags = in_flags;
}
