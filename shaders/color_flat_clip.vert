#version 450
#define FLAT
#define CLIP_DISTANCE
#include "color.vert.glsl"
