#version 450
// Vertex stage of the polygon-mode path: color.vert (lighting, fog, clip distances for the
// fragment stage), plus the per-vertex polygon flags.
#define POLYGON_MODES
#define CLIP_VARYING
#include "color.vert.glsl"
