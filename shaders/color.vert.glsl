// Vertex-colour program: position and colour straight through the modelview-projection.
// Included by color.vert and color_flat.vert, which differ only in FLAT.
#include "common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;

#ifdef FLAT
layout(location = 0) flat out vec4 v_color;
#else
layout(location = 0) out vec4 v_color;
#endif

void main() {
    gl_Position = pc.mvp * vec4(in_position, 1.0);
    gl_PointSize = pc.point_size;
    v_color = in_color;
}
