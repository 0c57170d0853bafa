// One level of a mip chain from the previous one, a 2x2 (2x2x2 in 3D) box filter, for formats
// whose blits cannot filter linearly (see src/gpu/texture/mip_compute.rs). The including stage
// defines SOURCE (the sampler type of the previous level's view) and FETCH(p) (texelFetch at
// the ivec3 p). The level is written as tightly packed bytes into a storage buffer, one word
// per invocation, and then copied into the image: a buffer needs no storage-image support of
// the format, which sRGB formats rarely have.

layout(local_size_x = 64) in;

layout(set = 0, binding = 0) uniform SOURCE source;
layout(set = 0, binding = 1, std430) writeonly buffer Level {
    uint words[];
};

layout(push_constant) uniform Params {
    // Level being written: width, height, depth, bytes per texel.
    uvec4 dst_extent;
    // Previous level: width, height, depth, and 1 when colour channels are sRGB-encoded.
    uvec4 src_extent;
} params;

// GL's (and the sRGB standard's) linear -> sRGB encoding.
float encode_srgb(float linear) {
    return linear <= 0.0031308 ? linear * 12.92 : 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
}

// The average of the source texels under destination texel p: two per axis where the source
// has more than one, one where it has one (GL's level sizes are max(1, floor(size / 2)), so an
// odd size's last texel is not read). The fetch decodes sRGB, so the average is linear.
vec4 box(uvec3 p) {
    uvec3 step = uvec3(greaterThan(params.src_extent.xyz, uvec3(1))) + 1u;
    vec4 sum = vec4(0.0);
    for (uint z = 0u; z < step.z; ++z) {
        for (uint y = 0u; y < step.y; ++y) {
            for (uint x = 0u; x < step.x; ++x) {
                sum += FETCH(ivec3(p * step + uvec3(x, y, z)));
            }
        }
    }
    return sum / float(step.x * step.y * step.z);
}

// The bytes of word `word` of the level.
uint pack_word(uint word, uint total) {
    uvec3 extent = params.dst_extent.xyz;
    uint channels = params.dst_extent.w;
    uint packed = 0u;
    uint last_texel = 0xffffffffu;
    vec4 value = vec4(0.0);
    for (uint b = 0u; b < 4u; ++b) {
        uint index = word * 4u + b;
        if (index >= total) {
            break;
        }
        uint texel = index / channels;
        uint channel = index % channels;
        if (texel != last_texel) {
            uvec3 p = uvec3(texel % extent.x, (texel / extent.x) % extent.y,
                            texel / (extent.x * extent.y));
            value = box(p);
            last_texel = texel;
        }
        float v = clamp(value[channel], 0.0, 1.0);
        // Alpha (the fourth channel) is linear in every sRGB format; so is the second channel
        // of a two-channel format, which Ashlar never stores as sRGB.
        if (params.src_extent.w == 1u && channel < 3u) {
            v = encode_srgb(v);
        }
        packed |= uint(v * 255.0 + 0.5) << (8u * b);
    }
    return packed;
}

void main() {
    uvec3 extent = params.dst_extent.xyz;
    uint total = extent.x * extent.y * extent.z * params.dst_extent.w;
    // A grid-stride loop: the dispatch is capped at the guaranteed 65535 work groups.
    uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    for (uint word = gl_GlobalInvocationID.x; word * 4u < total; word += stride) {
        words[word] = pack_word(word, total);
    }
}
