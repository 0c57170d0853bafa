#ifdef FLAT
layout(location = 0) flat in vec4 v_color;
#else
layout(location = 0) in vec4 v_color;
#endif

layout(location = 0) out vec4 out_color;

void main() {
    out_color = v_color;
}
