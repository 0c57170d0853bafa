#version 450
#define CLIP_VARYING
#define PEEL
#include "color.frag.glsl"
