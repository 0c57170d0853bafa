#version 450
#define POLYGON_MODES
#include "color.frag.glsl"
