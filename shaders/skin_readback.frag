#version 450
// Writes the blended position of skin_readback.vert into its pixel of the float target.
layout(location = 0) flat in vec4 v_position;
layout(location = 0) out vec4 out_position;

void main() {
    out_position = v_position;
}
