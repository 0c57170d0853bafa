#version 450
#include "color.vert.glsl"
