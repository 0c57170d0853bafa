// What the vertex-colour vertex stage hands on (declared once for every stage: the including
// stage defines VERTEX_STAGE, or reads them). The polygon-mode geometry shader passes the same
// locations through (shaders/polygon_modes.geom). Under FLAT the colours are the provoking
// vertex's.
#ifdef VERTEX_STAGE
#define VARYING out
#else
#define VARYING in
#endif
#ifdef FLAT
#define COLOR_VARYING flat VARYING
#else
#define COLOR_VARYING VARYING
#endif

// The colour: unlit, the front face's lit colour, or (lighting per fragment) the current
// colour that glColorMaterial reads.
layout(location = 0) COLOR_VARYING vec4 v_color;
// The back face's lit colour (two-sided lighting).
layout(location = 1) COLOR_VARYING vec4 v_back_color;
// GL_SEPARATE_SPECULAR_COLOR's secondary colours, front and back.
layout(location = 2) COLOR_VARYING vec4 v_secondary;
layout(location = 3) COLOR_VARYING vec4 v_back_secondary;
// Fog: the factor (per vertex) or the fog coordinate (per fragment).
layout(location = 4) VARYING float v_fog;
// Lighting or fog per fragment: eye-space position; lighting per fragment: the normal.
layout(location = 5) VARYING vec3 v_eye;
layout(location = 6) VARYING vec3 v_normal;
// The vertex's material slot (lighting per fragment: the primitive's material; GlContext
// refuses a material change inside a primitive drawn so).
layout(location = 13) flat VARYING uint v_material;
#ifdef CLIP_VARYING
// Signed distances to the six clip planes; linear in object space, so interpolating them
// perspective-correctly gives each fragment's exact distance.
layout(location = 7) VARYING vec4 v_clip0;
layout(location = 8) VARYING vec2 v_clip1;
#endif
#ifdef POLYGON_MODES
#ifdef VERTEX_STAGE
// The per-vertex polygon flags, for the geometry shader.
layout(location = 11) flat out uint v_flags;
#else
// MODE_FILL, MODE_LINE or MODE_POINT: what the polygon-mode shader emitted.
layout(location = 9) flat in uint v_kind;
// Position in a point's square, [0, 1]² (points only).
layout(location = 10) in vec2 v_point;
#endif
#endif
#ifdef LINE_STIPPLE
// The segment's stipple data (StippleVertex): window-space origin, counter at the origin,
// y-major flag.
layout(location = 12) flat VARYING vec4 v_stipple;
#endif
