// Push constants shared by every stage of the vertex-colour programs.
// Mirrors `gpu::shader::PushConstants` byte for byte: 128 bytes, the minimum every device
// offers.
layout(push_constant) uniform PushConstants {
    // GL modelview-projection followed by the GL → Vulkan clip-space conversion.
    mat4 mvp;
    // Viewport origin and size in framebuffer pixels (y down), for window-space work in the
    // geometry shader.
    vec4 viewport;
    float point_size;
    float line_width;
    // Bits 0-1: front-face mode, 2-3: back-face mode (see MODE_*); bit 4: CCW is front.
    uint face_modes;
    // Line stipple of the stipple shader path: bits 0-15 the pattern, 16-24 the factor.
    uint line_stipple;
} pc;

// Per-draw data beyond the push constants (gpu::shader::DrawBlock, set 1, a dynamic uniform
// buffer): eye-space transforms for lighting and fog, GL's six user clip planes, fog
// parameters, the alpha test's reference.
layout(set = 1, binding = 0, std140) uniform DrawBlock {
    mat4 modelview;
    // Inverse transpose of the modelview's upper 3x3.
    mat3 normal_matrix;
    // User clip planes (GL: glClipPlane) in object coordinates: a vertex is kept where
    // dot(plane, position) >= 0. A disabled plane is (0, 0, 0, 1).
    vec4 clip_planes[6];
    vec4 fog_color;
    // start, end, density, 1 / (end - start)
    vec4 fog_params;
    // x: GL_RESCALE_NORMAL's factor (1 when off), y: 1 with GL_NORMALIZE.
    vec4 normal_params;
    // x: fog distance source (FOG_COORD_*).
    uvec4 codes;
    // x: glAlphaFunc's reference, in [0, 1].
    vec4 alpha_params;
} draw;

const uint MODE_FILL = 0u;
const uint MODE_LINE = 1u;
const uint MODE_POINT = 2u;
const uint MODE_CULLED = 3u;

// Per-vertex flags of the polygon-mode path.
// The edge from this vertex to the next vertex of its triangle is a polygon boundary edge.
const uint FLAG_EDGE = 1u;
// In point mode this triangle draws this vertex (each polygon vertex is drawn once).
const uint FLAG_POINT = 2u;

// Framebuffer position (y down) of a clip-space position through the viewport.
vec2 to_window(vec4 clip) {
    vec2 ndc = clip.xy / clip.w;
    return pc.viewport.xy + (ndc * 0.5 + 0.5) * pc.viewport.zw;
}

// A window-space offset in pixels, as a clip-space offset at the depth of `clip`.
vec4 offset_clip(vec4 clip, vec2 pixels) {
    return clip + vec4(pixels * 2.0 / pc.viewport.zw * clip.w, 0.0, 0.0);
}

// GL's aliased points (GL 2.1 §3.4) put the square of an odd (integer) size on the centre of
// the pixel holding the point, (floor(x_w) + 1/2, floor(y_w) + 1/2), and of an even size on
// the nearest pixel corner, (floor(x_w + 1/2), floor(y_w + 1/2)), in GL window coordinates;
// Vulkan centres it on the exact position, which differs where x_w or y_w is a tie (an integer
// for odd sizes, a half-integer for even ones). Framebuffer y runs down, y_fb = H - y_w with an
// integer H, so GL's floor(y_w) + 1/2 is ceil(y_fb) - 1/2 and floor(y_w + 1/2) is
// ceil(y_fb - 1/2): ties go GL's way. The window position is first rounded to the sub-pixel
// grid (steps of `step` pixels), as the rasterizer rounds it, so that a position that is a tie
// up to float rounding counts as one. Returns the clip-space position of the moved centre. A
// point outside the clip volume is left where it is, for the clipper to discard as GL does
// (moving it could bring it inside).
vec4 aliased_point_centre(vec4 clip, float size, float step) {
    if (any(greaterThan(abs(clip.xy), vec2(clip.w)))) {
        return clip;
    }
    vec2 exact = to_window(clip);
    vec2 window = round(exact / step) * step;
    vec2 centre = mod(size, 2.0) == 1.0
        ? vec2(floor(window.x) + 0.5, ceil(window.y) - 0.5)
        : vec2(floor(window.x + 0.5), ceil(window.y - 0.5));
    return offset_clip(clip, centre - exact);
}
