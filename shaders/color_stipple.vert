#version 450
// Line-stipple path: color.vert plus the segment's stipple data (StippleVertex: window-space
// origin, counter at the origin, y-major flag); clip planes tested per fragment.
#define LINE_STIPPLE
#define CLIP_VARYING
#include "color.vert.glsl"
