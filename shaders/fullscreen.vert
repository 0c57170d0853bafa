#version 450
// One triangle covering the framebuffer (vertices 0, 1, 2 without a vertex buffer): the
// vertex stage of the full-screen composites.

void main() {
    vec2 corner = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
