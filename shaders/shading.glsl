// GL's lighting (the textbook's equation 5.17 with GL's clamping) and fog (5.6), shared by the
// vertex stage (GL's per-vertex lighting: smooth and flat shading; per-vertex fog) and the
// fragment stage (per-fragment lighting: the phong shade model; per-fragment fog), so the
// three shading frequencies evaluate one equation. Needs common.glsl (the draw block).
//
// The pipeline specializes it (gpu::pipeline::ShadingKey): constant 40 GL_LIGHTING, 41
// lighting per fragment, 42 the fog mode (0 off, 1 linear, 2 exp, 3 exp2), 43 fog per fragment.

layout(constant_id = 40) const bool LIGHTING = false;
layout(constant_id = 41) const bool PER_FRAGMENT_LIGHTING = false;
layout(constant_id = 42) const uint FOG_MODE = 0u;
layout(constant_id = 43) const bool PER_FRAGMENT_FOG = false;

const uint FOG_LINEAR = 1u;
const uint FOG_EXP = 2u;
const uint FOG_EXP2 = 3u;
const uint FOG_COORD_DEPTH = 0u;
const uint FOG_COORD_RADIAL = 1u;
const uint FOG_COORD_ATTRIBUTE = 2u;

// gpu::shader::MATERIAL_SLOTS; the slot is bits 2-3 of the vertex flags
// (gpu::vertex::MATERIAL_SLOT_SHIFT).
const int MATERIAL_SLOTS = 4;
const uint MATERIAL_SLOT_SHIFT = 2u;

// The material slot of a vertex with `flags`.
uint material_slot(uint flags) {
    return (flags >> MATERIAL_SLOT_SHIFT) & uint(MATERIAL_SLOTS - 1);
}

const uint SPECULAR_BLINN = 0u;
const uint SPECULAR_PHONG = 1u;
const uint SPECULAR_SCHLICK = 2u;

const uint COLOR_MATERIAL_AMBIENT = 1u;
const uint COLOR_MATERIAL_DIFFUSE = 2u;
const uint COLOR_MATERIAL_SPECULAR = 3u;
const uint COLOR_MATERIAL_EMISSION = 4u;
const uint COLOR_MATERIAL_AMBIENT_AND_DIFFUSE = 5u;

struct Light {
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    // Eye coordinates; w = 0: directional, towards the light.
    vec4 position;
    // xyz: normalized eye-space spot direction, w: spot exponent.
    vec4 spot;
    // Constant, linear, quadratic attenuation, cos(spot cutoff) (-2: no spot).
    vec4 attenuation;
};

struct Material {
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 emission;
    // x: shininess, y: specular model (SPECULAR_*).
    vec4 params;
};

// gpu::shader::LightingBlock (set 2, a dynamic uniform buffer).
layout(set = 2, binding = 0, std140) uniform LightingBlock {
    // The enabled lights, packed first in GL's order (model.x of them).
    Light lights[8];
    // Front and back of each material slot: slot 0 the draw's material, the others set by
    // glMaterial between glBegin and glEnd; materials[2 * slot + face].
    Material materials[2 * MATERIAL_SLOTS];
    vec4 global_ambient;
    // x: enabled-light count, y: two-sided, z: local viewer, w: separate specular colour.
    uvec4 model;
    // x: colour-material mode (COLOR_MATERIAL_*, 0 off), y: its faces (bit 0 front, bit 1 back).
    uvec4 color_material;
} lighting;

// The lit colour of one face: the primary colour (clamped, alpha the diffuse material's) and
// the secondary (specular) colour, non-zero only with GL_SEPARATE_SPECULAR_COLOR.
struct Lit {
    vec4 primary;
    vec4 secondary;
};

// The material of `face` (0 front, 1 back) in material slot `slot`, with glColorMaterial
// applied: the current colour replaces the selected colour.
Material face_material(int face, uint slot, vec4 color) {
    Material m = lighting.materials[2 * int(slot) + face];
    uint mode = lighting.color_material.x;
    if (mode != 0u && (lighting.color_material.y & (1u << uint(face))) != 0u) {
        if (mode == COLOR_MATERIAL_AMBIENT || mode == COLOR_MATERIAL_AMBIENT_AND_DIFFUSE) {
            m.ambient = color;
        }
        if (mode == COLOR_MATERIAL_DIFFUSE || mode == COLOR_MATERIAL_AMBIENT_AND_DIFFUSE) {
            m.diffuse = color;
        }
        if (mode == COLOR_MATERIAL_SPECULAR) {
            m.specular = color;
        }
        if (mode == COLOR_MATERIAL_EMISSION) {
            m.emission = color;
        }
    }
    return m;
}

// t^s with GL's 0^0 = 1.
float power(float t, float s) {
    return s == 0.0 ? 1.0 : pow(t, s);
}

// The specular factor (L2): Blinn's (n.h)^s (5.5-5.6, GL's own), Phong's (r.v)^s with r the
// reflection of l (5.3-5.4), or Schlick's t / (s - s t + t) with t = r.v (5.9).
float specular_factor(uint model, vec3 n, vec3 l, vec3 v, float s) {
    if (model == SPECULAR_BLINN) {
        return power(max(dot(n, normalize(l + v)), 0.0), s);
    }
    float t = max(dot(2.0 * dot(n, l) * n - l, v), 0.0);
    if (model == SPECULAR_PHONG) {
        return power(t, s);
    }
    float d = s - s * t + t;
    return d > 0.0 ? t / d : 1.0;
}

// Equation 5.17 as GL evaluates it at an eye-space point `eye` with unit normal `n`:
// emission + global ambient x material ambient + for each enabled light
// attenuation x spot x (ambient + diffuse + specular), clamped to [0, 1]. GL attenuates the
// light's ambient term too (the textbook's 5.13 attenuates only diffuse and specular); a
// directional light is not attenuated.
Lit light_point(vec3 eye, vec3 n, Material m) {
    vec3 v = lighting.model.z != 0u ? normalize(-eye) : vec3(0.0, 0.0, 1.0);
    vec3 sum = m.emission.rgb + m.ambient.rgb * lighting.global_ambient.rgb;
    vec3 specular_sum = vec3(0.0);
    // The enabled lights, packed first in GL's order.
    int count = int(min(lighting.model.x, 8u));
    for (int i = 0; i < count; i++) {
        Light light = lighting.lights[i];
        vec3 l;
        float factor = 1.0;
        if (light.position.w == 0.0) {
            l = normalize(light.position.xyz);
        } else {
            vec3 to_light = light.position.xyz / light.position.w - eye;
            float d = length(to_light);
            l = to_light / d;
            vec3 k = light.attenuation.xyz;
            factor = 1.0 / (k.x + k.y * d + k.z * d * d);
        }
        // The spot cone (5.14) applies to directional lights too, as in GL (and Mesa).
        float cos_cutoff = light.attenuation.w;
        if (cos_cutoff >= -1.0) {
            float cos_angle = dot(-l, light.spot.xyz);
            factor *= cos_angle >= cos_cutoff ? power(max(cos_angle, 0.0), light.spot.w) : 0.0;
        }
        float n_dot_l = dot(n, l);
        vec3 term = m.ambient.rgb * light.ambient.rgb
            + max(n_dot_l, 0.0) * m.diffuse.rgb * light.diffuse.rgb;
        vec3 specular = vec3(0.0);
        if (n_dot_l > 0.0) {
            specular = specular_factor(uint(m.params.y), n, l, v, m.params.x)
                * m.specular.rgb * light.specular.rgb;
        }
        sum += factor * term;
        specular_sum += factor * specular;
    }
    Lit lit;
    if (lighting.model.w != 0u) {
        lit.primary = vec4(clamp(sum, 0.0, 1.0), m.diffuse.a);
        lit.secondary = vec4(clamp(specular_sum, 0.0, 1.0), 0.0);
    } else {
        lit.primary = vec4(clamp(sum + specular_sum, 0.0, 1.0), m.diffuse.a);
        lit.secondary = vec4(0.0);
    }
    lit.primary.a = clamp(lit.primary.a, 0.0, 1.0);
    return lit;
}

// The eye-space normal of object-space `normal`: the inverse transpose of the modelview,
// then GL_RESCALE_NORMAL's factor, then GL_NORMALIZE. Without either GL uses the normal as
// transformed; the lighting equation here still needs unit vectors for its dot products only
// where GL_NORMALIZE would give them, so an unnormalized normal scales the terms as in GL.
vec3 eye_normal(vec3 normal) {
    vec3 n = draw.normal_matrix * normal * draw.normal_params.x;
    return draw.normal_params.y != 0.0 ? normalize(n) : n;
}

// The distance fog uses at eye-space point `eye` (fog coordinate `coord`). Per fragment
// `eye` is the interpolated eye position, exact at the fragment (it is linear in object
// space), so the radial distance is exact too, not an interpolation of vertex distances.
float fog_distance(vec3 eye, float coord) {
    uint source = draw.codes.x;
    if (source == FOG_COORD_RADIAL) {
        return length(eye);
    }
    if (source == FOG_COORD_ATTRIBUTE) {
        return coord;
    }
    return abs(eye.z);
}

// GL's fog factor at distance c, clamped to [0, 1] (1: no fog).
float fog_factor(float c) {
    float f;
    if (FOG_MODE == FOG_LINEAR) {
        f = (draw.fog_params.y - c) * draw.fog_params.w;
    } else if (FOG_MODE == FOG_EXP) {
        f = exp(-draw.fog_params.z * c);
    } else {
        float dc = draw.fog_params.z * c;
        f = exp(-dc * dc);
    }
    return clamp(f, 0.0, 1.0);
}
