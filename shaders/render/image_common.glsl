/* The bilinear mix, with weights w, of image img's texels t, t + (1, 0),
 * t + (0, 1) and t + (1, 1), each clamped to [ivec2(0), hi] and swizzled by
 * SW: every per-pixel fetch of an image at a point between texel centres
 * (surface, flow, light, lava edge, bloom and colour images). */
#ifndef LF_IMAGE_COMMON_GLSL
#define LF_IMAGE_COMMON_GLSL
#define LF_IMAGE_BILINEAR(img, t, w, hi, SW) mix(mix(imageLoad(img, clamp(t, ivec2(0), hi)).SW, imageLoad(img, clamp((t) + ivec2(1, 0), ivec2(0), hi)).SW, (w).x), mix(imageLoad(img, clamp((t) + ivec2(0, 1), ivec2(0), hi)).SW, imageLoad(img, clamp((t) + ivec2(1, 1), ivec2(0), hi)).SW, (w).x), (w).y)
#endif
