#version 450
#define POLYGON_MODES
#define CLIP_VARYING
#include "color.frag.glsl"
