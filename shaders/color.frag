#version 450
#include "color.frag.glsl"
