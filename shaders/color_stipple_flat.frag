#version 450
#define FLAT
#define LINE_STIPPLE
#define CLIP_VARYING
#include "color.frag.glsl"
