#version 450
#define CLIP_DISTANCE
#include "color.vert.glsl"
