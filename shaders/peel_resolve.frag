#version 450
// Depth peeling: the accumulated layers (premultiplied) blended OVER the opaque image with
// src = 1, dst = 1 - src alpha.

layout(set = 0, binding = 0) uniform sampler2D accumulated;

layout(location = 0) out vec4 out_color;

void main() {
    out_color = texelFetch(accumulated, ivec2(gl_FragCoord.xy), 0);
}
