#version 450
#define FLAT
#define PEEL
#include "color.frag.glsl"
