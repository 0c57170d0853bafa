#version 450
// The line-stipple path's flat variant: the first vertex's colours (GL's provoking vertex,
// put first by the assembly where it matters).
#define FLAT
#define LINE_STIPPLE
#define CLIP_VARYING
#include "color.vert.glsl"
