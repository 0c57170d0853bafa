#version 450
#define FLAT
#define CLIP_VARYING
#define PEEL
#include "color.frag.glsl"
