#version 450
#define LINE_STIPPLE
#define CLIP_VARYING
#include "color.frag.glsl"
