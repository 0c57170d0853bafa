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
    // User clip planes (GL: glClipPlane) in object coordinates: a vertex is kept where
    // dot(plane, position) >= 0. A disabled plane is (0, 0, 0, 1).
    vec4 clip_planes[2];
} pc;

const uint MODE_FILL = 0u;
const uint MODE_LINE = 1u;
const uint MODE_POINT = 2u;
const uint MODE_CULLED = 3u;

// Per-vertex flags of the polygon-mode path.
// The edge from this vertex to the next vertex of its triangle is a polygon boundary edge.
const uint FLAG_EDGE = 1u;
// In point mode this triangle draws this vertex (each polygon vertex is drawn once).
const uint FLAG_POINT = 2u;
