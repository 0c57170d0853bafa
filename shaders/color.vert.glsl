// Vertex-colour program: position through the modelview-projection; the colour straight
// through, or lit per vertex (GL_LIGHTING with smooth or flat shading); with the phong shade
// model the eye-space position and normal go to the fragment stage, which lights. Included by
// the color*.vert stages, which differ in FLAT (the provoking vertex's colour), CLIP_DISTANCE
// (user clip planes clipped by the rasterizer, shaderClipDistance) and CLIP_VARYING (the
// plane distances handed to the fragment shader, which discards), and by polygon_modes.vert
// (POLYGON_MODES: the polygon flags for the geometry shader) and color_stipple.vert
// (LINE_STIPPLE: the segment's stipple data).
#define VERTEX_STAGE
#include "common.glsl"
#include "shading.glsl"
#include "color_varyings.glsl"

// Aliased GL_POINTS: the pipeline draws points without GL_POINT_SMOOTH, whose centres move to
// GL's pixel grid (aliased_point_centre).
layout(constant_id = 0) const bool SNAP_POINT_CENTRES = false;
// One step of the device's sub-pixel grid (2^-subPixelPrecisionBits pixels).
layout(constant_id = 1) const float SUB_PIXEL_STEP = 0.00390625;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;
layout(location = 3) in vec3 in_normal;
layout(location = 4) in float in_fog_coord;
// The polygon flags (the polygon-mode path) and the material slot.
layout(location = 2) in uint in_flags;
#ifdef LINE_STIPPLE
layout(location = 12) in vec4 in_stipple;
#endif

#ifdef CLIP_DISTANCE
// GL's six user clip planes.
out gl_PerVertex {
    vec4 gl_Position;
    float gl_PointSize;
    float gl_ClipDistance[6];
};
#endif

void main() {
    vec4 position = vec4(in_position, 1.0);
    vec4 clip = pc.mvp * position;
    gl_Position = SNAP_POINT_CENTRES ? aliased_point_centre(clip, pc.point_size, SUB_PIXEL_STEP)
                                     : clip;
    gl_PointSize = pc.point_size;
    v_color = in_color;
    v_back_color = in_color;
    v_secondary = vec4(0.0);
    v_back_secondary = vec4(0.0);
    v_eye = vec3(0.0);
    v_normal = vec3(0.0);
    v_fog = 1.0;
    v_material = material_slot(in_flags);
    if (LIGHTING || FOG_MODE != 0u) {
        vec4 eye = draw.modelview * position;
        vec3 eye_point = eye.xyz / eye.w;
        if (LIGHTING) {
            vec3 n = eye_normal(in_normal);
            if (PER_FRAGMENT_LIGHTING) {
                v_eye = eye_point;
                v_normal = n;
            } else {
                Lit front = light_point(eye_point, n, face_material(0, v_material, in_color));
                v_color = front.primary;
                v_secondary = front.secondary;
                if (lighting.model.y != 0u) {
                    // Two-sided lighting: back faces take the back material and -n.
                    Lit back = light_point(eye_point, -n, face_material(1, v_material, in_color));
                    v_back_color = back.primary;
                    v_back_secondary = back.secondary;
                } else {
                    v_back_color = front.primary;
                    v_back_secondary = front.secondary;
                }
            }
        }
        if (FOG_MODE != 0u) {
            if (PER_FRAGMENT_FOG) {
                // The fragment stage measures the distance at its own eye-space point.
                v_eye = eye_point;
                v_fog = in_fog_coord;
            } else {
                v_fog = fog_factor(fog_distance(eye_point, in_fog_coord));
            }
        }
    }
#ifdef POLYGON_MODES
    v_flags = in_flags;
#endif
#ifdef LINE_STIPPLE
    v_stipple = in_stipple;
#endif
#ifdef CLIP_DISTANCE
    for (int i = 0; i < 6; i++) {
        gl_ClipDistance[i] = dot(draw.clip_planes[i], position);
    }
#endif
#ifdef CLIP_VARYING
    v_clip0 = vec4(dot(draw.clip_planes[0], position), dot(draw.clip_planes[1], position),
                   dot(draw.clip_planes[2], position), dot(draw.clip_planes[3], position));
    v_clip1 = vec2(dot(draw.clip_planes[4], position), dot(draw.clip_planes[5], position));
#endif
}
