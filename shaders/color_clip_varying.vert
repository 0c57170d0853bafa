#version 450
#define CLIP_VARYING
#include "color.vert.glsl"
