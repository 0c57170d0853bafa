#version 450
// The 3D variant of shaders/mip_box.glsl.
#define SOURCE sampler3D
#define FETCH(p) texelFetch(source, (p), 0)
#include "mip_box.glsl"
