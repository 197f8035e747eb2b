#version 450
#extension GL_GOOGLE_include_directive : require
/* The glow: the emission averaged over LF_BLOOM_DOWN x LF_BLOOM_DOWN pixels
 * (pass 0, hdr_emit -> bloom_a), then a separable Gaussian of sigma
 * BLUR_SIGMA bloom texels (pass 1: x, bloom_a -> bloom_b; pass 2: y,
 * bloom_b -> bloom_a), clamped at the borders. */
#include "post_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

#define BLUR_RADIUS 8
#define BLUR_SIGMA 3.5

void main()
{
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 bd = pp.dims.zw;
    if (p.x >= bd.x || p.y >= bd.y)
        return;
    int pass = int(pp.params.x);
    if (pass == 0) {
        vec3 s = vec3(0.0);
        int n = 0;
        for (int j = 0; j < LF_BLOOM_DOWN; j++)
            for (int i = 0; i < LF_BLOOM_DOWN; i++) {
                ivec2 q = p * LF_BLOOM_DOWN + ivec2(i, j);
                if (q.x < pp.dims.x && q.y < pp.dims.y) {
                    vec4 e = imageLoad(hdr_emit, q);
                    s += e.rgb;
                    n++;
                }
            }
        imageStore(bloom_a, p, vec4(s / float(max(n, 1)), 1.0));
        return;
    }
    ivec2 dir = pass == 1 ? ivec2(1, 0) : ivec2(0, 1);
    vec3 s = vec3(0.0);
    float wsum = 0.0;
    for (int k = -BLUR_RADIUS; k <= BLUR_RADIUS; k++) {
        float w = exp(-0.5 * float(k * k) / (BLUR_SIGMA * BLUR_SIGMA));
        ivec2 q = clamp(p + k * dir, ivec2(0), bd - 1);
        s += w * (pass == 1 ? imageLoad(bloom_a, q).rgb : imageLoad(bloom_b, q).rgb);
        wsum += w;
    }
    if (pass == 1)
        imageStore(bloom_b, p, vec4(s / wsum, 1.0));
    else
        imageStore(bloom_a, p, vec4(s / wsum, 1.0));
}
