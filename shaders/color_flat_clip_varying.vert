#version 450
#define FLAT
#define CLIP_VARYING
#include "color.vert.glsl"
