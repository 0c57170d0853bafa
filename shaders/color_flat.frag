#version 450
#define FLAT
#include "color.frag.glsl"
