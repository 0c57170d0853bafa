#version 450
// Depth peeling, front to back: one peeled layer (straight alpha, cleared to 0 where nothing
// was peeled) is premultiplied here and blended UNDER the accumulated layers with
// src = 1 - dst alpha, dst = 1: C += (1 - A) a c, A += (1 - A) a.

layout(set = 0, binding = 0) uniform sampler2D layer_color;

layout(location = 0) out vec4 out_color;

void main() {
    vec4 layer = texelFetch(layer_color, ivec2(gl_FragCoord.xy), 0);
    out_color = vec4(layer.rgb * layer.a, layer.a);
}
