#version 450
#define FLAT
#include "color_instanced.vert.glsl"
