#version 450
// GL polygon rasterization modes (glPolygonMode) done the way GL defines them, one triangle of
// a polygon at a time: facing from the window-space area after clipping at the near and far
// planes, then per face fill, boundary edges as lines, or boundary vertices as points, in
// primitive order.
// Lines are emitted as rectangles of the line width and points as squares of the point size,
// which is how Vulkan rasterizes rectangular lines and points, so no wideLines, largePoints or
// fillModeNonSolid is needed. Input triangles are GL's split of each polygon; with FLAT the
// GL provoking vertex comes last.
#include "common.glsl"

layout(triangles) in;
// At most five vertices after two clip planes: fill emits 5, lines and points 4 per vertex.
layout(triangle_strip, max_vertices = 20) out;

layout(constant_id = 0) const bool FLAT = false;
// GL_POINT_SMOOTH (the fragment stage's constant 2): round points keep their exact centre.
layout(constant_id = 2) const bool POINT_SMOOTH = false;
// One step of the device's sub-pixel grid (2^-subPixelPrecisionBits pixels): where aliased
// points snap, and how far edges move to break ties as GL's lines do.
layout(constant_id = 3) const float SUB_PIXEL_STEP = 0.00390625;

// What the vertex stage hands on (shaders/color_varyings.glsl, as polygon_modes.vert writes
// it), passed through to the fragment stage at the same locations, clipped and interpolated
// like the position.
layout(location = 0) in vec4 g_color[];
layout(location = 1) in vec4 g_back_color[];
layout(location = 2) in vec4 g_secondary[];
layout(location = 3) in vec4 g_back_secondary[];
layout(location = 4) in float g_fog[];
layout(location = 5) in vec3 g_eye[];
layout(location = 6) in vec3 g_normal[];
layout(location = 7) in vec4 g_clip0[];
layout(location = 8) in vec2 g_clip1[];
layout(location = 11) flat in uint v_flags[];
layout(location = 13) flat in uint g_material[];

layout(location = 0) out vec4 f_color;
layout(location = 1) out vec4 f_back_color;
layout(location = 2) out vec4 f_secondary;
layout(location = 3) out vec4 f_back_secondary;
layout(location = 4) out float f_fog;
layout(location = 5) out vec3 f_eye;
layout(location = 6) out vec3 f_normal;
layout(location = 7) out vec4 f_clip0;
layout(location = 8) out vec2 f_clip1;
// What this primitive draws (MODE_FILL/LINE/POINT), for the fragment shader's polygon
// stipple (fill only) and smooth points (points only).
layout(location = 9) flat out uint f_kind;
// Position in a point's square, [0, 1]²; (0, 0) elsewhere.
layout(location = 10) out vec2 f_point;
// The material slot (lighting per fragment, whose primitives have one material): the first
// vertex's.
layout(location = 13) flat out uint f_material;

// One vertex's attributes besides its position.
struct Attributes {
    vec4 color;
    vec4 back_color;
    vec4 secondary;
    vec4 back_secondary;
    float fog;
    vec3 eye;
    vec3 normal;
    vec4 clip0;
    vec2 clip1;
};

Attributes input_attributes(int i) {
    return Attributes(g_color[i], g_back_color[i], g_secondary[i], g_back_secondary[i],
                      g_fog[i], g_eye[i], g_normal[i], g_clip0[i], g_clip1[i]);
}

Attributes mix_attributes(Attributes a, Attributes b, float t) {
    return Attributes(mix(a.color, b.color, t), mix(a.back_color, b.back_color, t),
                      mix(a.secondary, b.secondary, t),
                      mix(a.back_secondary, b.back_secondary, t), mix(a.fog, b.fog, t),
                      mix(a.eye, b.eye, t), mix(a.normal, b.normal, t),
                      mix(a.clip0, b.clip0, t), mix(a.clip1, b.clip1, t));
}

uint emitting = MODE_FILL;

// A triangle clipped against two planes has at most five vertices.
const int MAX_POLY = 5;
vec4 poly_clip[MAX_POLY];
Attributes poly_color[MAX_POLY];
uint poly_flags[MAX_POLY];
int poly_count = 0;

void push_vertex(vec4 clip, Attributes color, uint flags) {
    // Exact arithmetic cuts a convex polygon at most twice per plane; a nearly flat one can
    // change sign more often by rounding, so never write past the arrays (the extra vertex of
    // such a sliver is dropped).
    if (poly_count >= MAX_POLY) {
        return;
    }
    poly_clip[poly_count] = clip;
    poly_color[poly_count] = color;
    poly_flags[poly_count] = flags;
    poly_count += 1;
}

// Sutherland–Hodgman of the polygon against the half-space dot(plane, clip) >= 0 of Vulkan
// clip space. A vertex made by the clip starts the remainder of the cut edge (it keeps that
// edge's flag) or the new edge along the plane (never drawn); it is never drawn as a point.
// So the view volume's planes add no edges or points of their own, deliberately (GL 2.1 read
// literally would draw the new edges and vertices; see tests/render/clipping.rs).
void clip_against(vec4 plane) {
    vec4 in_clip[MAX_POLY] = poly_clip;
    Attributes in_color[MAX_POLY] = poly_color;
    uint in_flags[MAX_POLY] = poly_flags;
    int n = poly_count;
    poly_count = 0;
    for (int i = 0; i < n; ++i) {
        int j = (i + 1) % n;
        float da = dot(plane, in_clip[i]);
        float db = dot(plane, in_clip[j]);
        bool a_in = da >= 0.0;
        if (a_in) {
            push_vertex(in_clip[i], in_color[i], in_flags[i]);
        }
        if (a_in != (db >= 0.0)) {
            float t = da / (da - db);
            // Entering: the new vertex starts the inside part of edge i; leaving: it starts
            // the edge along the clip plane.
            uint flags = a_in ? 0u : (in_flags[i] & FLAG_EDGE);
            push_vertex(mix(in_clip[i], in_clip[j], t),
                        mix_attributes(in_color[i], in_color[j], t), flags);
        }
    }
}

// The triangle clipped at the near (z >= 0) and the far (z <= w) plane. Both are needed
// before any window-space work: together they leave only w > 0 (a point with w < 0 behind
// the eye can pass either one alone, e.g. the near plane of a glFrustum with near > far).
void clip_depth() {
    for (int i = 0; i < 3; ++i) {
        push_vertex(gl_in[i].gl_Position, input_attributes(i), v_flags[i]);
    }
    clip_against(vec4(0.0, 0.0, 1.0, 0.0));
    clip_against(vec4(0.0, 0.0, -1.0, 1.0));
}

void emit(vec4 clip, Attributes a, vec2 point) {
    gl_Position = clip;
    f_color = a.color;
    f_back_color = a.back_color;
    f_secondary = a.secondary;
    f_back_secondary = a.back_secondary;
    f_fog = a.fog;
    f_eye = a.eye;
    f_normal = a.normal;
    f_clip0 = a.clip0;
    f_clip1 = a.clip1;
    f_kind = emitting;
    f_point = point;
    f_material = g_material[0];
    EmitVertex();
}

// Window-space orientation by Vulkan's rule: true when counter-clockwise.
bool is_ccw(vec4 a, vec4 b, vec4 c) {
    vec2 p = to_window(a);
    vec2 q = to_window(b);
    vec2 r = to_window(c);
    float twice = (p.x * q.y - q.x * p.y) + (q.x * r.y - r.x * q.y) + (r.x * p.y - p.x * r.y);
    return -twice > 0.0;
}

// A quadrilateral as a four-vertex strip (a0, a1, b0, b1), flipped (a0, b0, a1, b1) when its
// orientation is not the wanted one.
void emit_quad(vec4 a0, vec4 a1, vec4 b0, vec4 b1, Attributes ca0, Attributes ca1,
               Attributes cb0, Attributes cb1, bool want_ccw) {
    if (is_ccw(a0, a1, b0) == want_ccw) {
        emit(a0, ca0, vec2(0.0, 0.0));
        emit(a1, ca1, vec2(1.0, 0.0));
        emit(b0, cb0, vec2(0.0, 1.0));
        emit(b1, cb1, vec2(1.0, 1.0));
    } else {
        emit(a0, ca0, vec2(0.0, 0.0));
        emit(b0, cb0, vec2(0.0, 1.0));
        emit(a1, ca1, vec2(1.0, 0.0));
        emit(b1, cb1, vec2(1.0, 1.0));
    }
    EndPrimitive();
}

void main() {
    clip_depth();
    if (poly_count < 3) {
        return;
    }
    vec2 win[MAX_POLY];
    float twice_area = 0.0;
    for (int i = 0; i < poly_count; ++i) {
        win[i] = to_window(poly_clip[i]);
    }
    for (int i = 0; i < poly_count; ++i) {
        vec2 p = win[i];
        vec2 q = win[(i + 1) % poly_count];
        twice_area += p.x * q.y - q.x * p.y;
    }
    // Vulkan's facing rule: a = -1/2 Σ (x_i y_{i+1} - x_{i+1} y_i) in framebuffer coordinates;
    // a > 0 is counter-clockwise.
    bool ccw = -twice_area > 0.0;
    bool front_is_ccw = (pc.face_modes & 16u) != 0u;
    bool front = ccw == front_is_ccw;
    uint mode = front ? (pc.face_modes & 3u) : ((pc.face_modes >> 2) & 3u);
    if (mode == MODE_CULLED) {
        return;
    }
    if (FLAT) {
        // The provoking vertex's colours (lit there); the rest stays interpolated.
        Attributes provoking = input_attributes(2);
        for (int i = 0; i < poly_count; ++i) {
            poly_color[i].color = provoking.color;
            poly_color[i].back_color = provoking.back_color;
            poly_color[i].secondary = provoking.secondary;
            poly_color[i].back_secondary = provoking.back_secondary;
        }
    }

    // Every emitted primitive is counter-clockwise (Vulkan's front with the pipeline's CCW
    // front face) exactly when the GL polygon is front-facing, so the stencil face and
    // gl_FrontFacing of its fill, edges and points follow the polygon as in GL.
    bool want_ccw = front;
    emitting = mode;
    if (mode == MODE_FILL) {
        // The convex polygon as a strip zigzagging from vertex 0: 0, 1, n-1, 2, n-2, … keeps
        // its winding (each strip triangle is a sub-triangle of the polygon in its order);
        // reading the polygon backwards, 0, n-1, 1, n-2, …, reverses it.
        bool reverse = ccw != want_ccw;
        for (int k = 0; k < poly_count; ++k) {
            int zigzag = (k % 2 == 1) ? (k + 1) / 2 : (poly_count - k / 2) % poly_count;
            int i = reverse ? (poly_count - zigzag) % poly_count : zigzag;
            emit(poly_clip[i], poly_color[i], vec2(0.0));
        }
        EndPrimitive();
    } else if (mode == MODE_LINE) {
        for (int i = 0; i < poly_count; ++i) {
            if ((poly_flags[i] & FLAG_EDGE) == 0u) {
                continue;
            }
            int j = (i + 1) % poly_count;
            vec2 d = win[j] - win[i];
            float len = length(d);
            if (len < 1e-6) {
                continue;
            }
            vec2 n = vec2(-d.y, d.x) / len * (pc.line_width * 0.5);
            // GL's diamond-exit rule breaks the tie of a line on a pixel boundary as if it
            // were moved by (−ε, −ε²) in GL window coordinates: x = 10 takes column 9, y = 10
            // row 9. The top-left rule gives the rectangle the left column too, but the upper
            // row (framebuffer y points down), and at an end on a pixel centre the wrong one
            // of the two rows. One sub-pixel step down (the grid positions snap to, so no
            // sample off a horizontal edge crosses it) breaks those ties GL's way.
            vec2 below = vec2(0.0, SUB_PIXEL_STEP);
            emit_quad(offset_clip(poly_clip[i], below - n), offset_clip(poly_clip[i], below + n),
                      offset_clip(poly_clip[j], below - n), offset_clip(poly_clip[j], below + n),
                      poly_color[i], poly_color[i], poly_color[j], poly_color[j], want_ccw);
        }
    } else {
        float h = pc.point_size * 0.5;
        for (int i = 0; i < poly_count; ++i) {
            vec4 c = poly_clip[i];
            // GL discards a point whose centre is outside the clip volume (the clip above
            // kept only vertices between the near and far planes).
            bool inside = all(lessThanEqual(abs(c.xy), vec2(c.w)));
            if ((poly_flags[i] & FLAG_POINT) == 0u || !inside) {
                continue;
            }
            if (!POINT_SMOOTH) {
                c = aliased_point_centre(c, pc.point_size, SUB_PIXEL_STEP);
            }
            Attributes col = poly_color[i];
            emit_quad(offset_clip(c, vec2(-h, -h)), offset_clip(c, vec2(h, -h)),
                      offset_clip(c, vec2(-h, h)), offset_clip(c, vec2(h, h)),
                      col, col, col, col, want_ccw);
        }
    }
}
