/* The glow path's images and push constants (src/render/render.c): the
 * scene's colour (display-encoded, as the target would hold it) and its
 * emission (linear sRGB, HDR) at the target's size; two bloom images at
 * 1 / LF_BLOOM_DOWN of it. The fragment pass only reads them (POST_ACCESS
 * readonly). */
#ifndef POST_ACCESS
#define POST_ACCESS
#endif
layout(set = 0, binding = 0, rgba16f) POST_ACCESS uniform image2D hdr_colour;
layout(set = 0, binding = 1, rgba16f) POST_ACCESS uniform image2D hdr_emit;
layout(set = 0, binding = 2, rgba16f) POST_ACCESS uniform image2D bloom_a;
layout(set = 0, binding = 3, rgba16f) POST_ACCESS uniform image2D bloom_b;

layout(push_constant) uniform PostPC {
    ivec4 dims;  /* target width, height; bloom width, height */
    vec4 params; /* pass (bloom.comp: 0 down, 1 blur x, 2 blur y), glow strength, -, - */
} pp;

#include "lf_shared.h" /* LF_BLOOM_DOWN */
