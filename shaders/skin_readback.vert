#version 450
// Vertex blending (textbook 3.69): u = sum_i w_i (B_i M_i^-1) p with up to four bones per
// vertex, the skinning matrices B_i M_i^-1 read from a storage buffer. For readback each
// vertex becomes a one-pixel point at pixel (index mod width, index / width) of a float
// target, carrying its blended position to the fragment shader.

layout(location = 0) in vec3 in_position;
layout(location = 1) in uvec4 in_joints;
layout(location = 2) in vec4 in_weights;

layout(set = 0, binding = 0, std430) readonly buffer Skinning {
    mat4 skinning[];
};

layout(push_constant) uniform Readback {
    uint width;
    uint height;
} pc;

layout(location = 0) flat out vec4 v_position;

void main() {
    mat4 m = in_weights.x * skinning[in_joints.x] + in_weights.y * skinning[in_joints.y]
        + in_weights.z * skinning[in_joints.z] + in_weights.w * skinning[in_joints.w];
    v_position = m * vec4(in_position, 1.0);
    uint i = uint(gl_VertexIndex);
    vec2 pixel = vec2(float(i % pc.width), float(i / pc.width)) + 0.5;
    gl_Position = vec4(pixel / vec2(float(pc.width), float(pc.height)) * 2.0 - 1.0, 0.0, 1.0);
    gl_PointSize = 1.0;
}
