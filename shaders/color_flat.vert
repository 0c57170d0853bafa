#version 450
#define FLAT
#include "color.vert.glsl"
