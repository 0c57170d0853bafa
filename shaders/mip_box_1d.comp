#version 450
// The 1D variant of shaders/mip_box.glsl.
#define SOURCE sampler1D
#define FETCH(p) texelFetch(source, (p).x, 0)
#include "mip_box.glsl"
