#version 450
#include "color_instanced.vert.glsl"
