#version 450
#extension GL_GOOGLE_include_directive : require
/* The lava as a light source, on the terrain's grid: the radiance the lava
 * emits per texel (its coverage times the black body at its temperature,
 * less what the crust's plates hide: lf_crust_fraction's share of a mean
 * crust cover), averaged over blocks of D x D texels (pass 0, surface ->
 * lava_a), then blurred by a separable Gaussian of sigma BLUR_SIGMA blocks
 * out to BLUR_RADIUS (pass 1: x, lava_a -> lava_b; pass 2: y, lava_b ->
 * lava_a), nothing beyond the borders. The terrain shader lights the ground
 * with it (light_common.glsl, lf_lava_light): a point beside a wide pool
 * sees about half a sky of lava, a point far from any none. */
#include "lf_shared.h"
#define LF_BB_UBO_BINDING 6 /* the black-body table (src/render/render.c) */
#include "lf_colour.h"
#include "lf_light.h" /* LF_LAVA_LIGHT_* */

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D surf;
layout(set = 0, binding = 4, rgba16f) uniform image2D lava_a;
layout(set = 0, binding = 5, rgba16f) uniform image2D lava_b;

layout(push_constant) uniform LightPC {
    uvec4 dims; /* texels nx, ny; D (texels per block); pass */
    vec4 temps; /* solidus (K), lava draw threshold (m), the crust's mean cover, - */
} lp;

#define BLUR_RADIUS LF_LAVA_LIGHT_RADIUS
#define BLUR_SIGMA LF_LAVA_LIGHT_SIGMA

void main()
{
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 bd = imageSize(lava_a);
    if (p.x >= bd.x || p.y >= bd.y)
        return;
    uint pass = lp.dims.w;
    if (pass == 0u) {
        int D = int(lp.dims.z);
        vec3 s = vec3(0.0);
        int n = 0;
        for (int j = 0; j < D; j++)
            for (int i = 0; i < D; i++) {
                ivec2 q = p * D + ivec2(i, j);
                if (q.x >= int(lp.dims.x) || q.y >= int(lp.dims.y))
                    continue;
                vec4 t = imageLoad(surf, q);
                float cover = clamp((t.g - lp.temps.y) / (LF_LAVA_FULL_M - lp.temps.y), 0.0, 1.0);
                if (cover > 0.0)
                    s += cover * (1.0 - lp.temps.z * lf_crust_fraction(t.b, lp.temps.x)) * lf_blackbody(t.b);
                n++;
            }
        imageStore(lava_a, p, vec4(s / float(max(n, 1)), 1.0));
        return;
    }
    ivec2 dir = pass == 1u ? ivec2(1, 0) : ivec2(0, 1);
    vec3 s = vec3(0.0);
    float wsum = 0.0;
    for (int k = -BLUR_RADIUS; k <= BLUR_RADIUS; k++) {
        float w = exp(-0.5 * float(k * k) / (BLUR_SIGMA * BLUR_SIGMA));
        ivec2 q = p + k * dir;
        wsum += w;
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, bd)))
            continue;
        s += w * (pass == 1u ? imageLoad(lava_a, q).rgb : imageLoad(lava_b, q).rgb);
    }
    if (pass == 1u)
        imageStore(lava_b, p, vec4(s / wsum, 1.0));
    else
        imageStore(lava_a, p, vec4(s / wsum, 1.0));
}
