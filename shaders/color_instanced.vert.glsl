// Vertex-colour program whose modelview-projection comes from a per-instance attribute
// (binding 1) instead of the push constants: the draws of pre-recorded secondary command
// buffers (display lists), whose matrices change per call while the commands do not.
// Included by color_instanced.vert and color_instanced_flat.vert.
#define VERTEX_STAGE
#include "common.glsl"
#include "color_varyings.glsl"

// Aliased GL_POINTS: the pipeline draws points without GL_POINT_SMOOTH, whose centres move to
// GL's pixel grid (aliased_point_centre).
layout(constant_id = 0) const bool SNAP_POINT_CENTRES = false;
// One step of the device's sub-pixel grid (2^-subPixelPrecisionBits pixels).
layout(constant_id = 1) const float SUB_PIXEL_STEP = 0.00390625;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;
layout(location = 8) in vec4 in_mvp0;
layout(location = 9) in vec4 in_mvp1;
layout(location = 10) in vec4 in_mvp2;
layout(location = 11) in vec4 in_mvp3;

void main() {
    mat4 mvp = mat4(in_mvp0, in_mvp1, in_mvp2, in_mvp3);
    vec4 clip = mvp * vec4(in_position, 1.0);
    gl_Position = SNAP_POINT_CENTRES ? aliased_point_centre(clip, pc.point_size, SUB_PIXEL_STEP) : clip;
    gl_PointSize = pc.point_size;
    // Unlit and unfogged (lists that light or fog are replayed into the primary).
    v_color = in_color;
    v_back_color = in_color;
    v_secondary = vec4(0.0);
    v_back_secondary = vec4(0.0);
    v_fog = 1.0;
    v_eye = vec3(0.0);
    v_normal = vec3(0.0);
    v_material = 0u;
}
