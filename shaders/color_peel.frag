#version 450
#define PEEL
#include "color.frag.glsl"
