#version 450
// The 2D variant of shaders/mip_box.glsl.
#define SOURCE sampler2D
#define FETCH(p) texelFetch(source, (p).xy, 0)
#include "mip_box.glsl"
