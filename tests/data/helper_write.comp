#version 450
#extension GL_GOOGLE_include_directive : require
// A test-only pass for tests/test_passes.c: it writes the thickness iterate
// (aux) only inside a helper function, two calls deep, and the image of set 1
// only through a function parameter; main itself names neither. Its
// reflected access must be exactly: reads state; writes aux and the image.
// The should_fail test passes_helper_write checks it against a row that
// leaves aux out of the writes.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;
layout(set = 1, binding = 0, rgba32f) uniform writeonly image2D test_img;

void put_aux(uint k, vec2 v) { aux[k] = v; }

void relax(uint k) { put_aux(k, vec2(0.5, 1.0)); }

void paint(writeonly image2D img, ivec2 t, vec4 v) { imageStore(img, t, v); }

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (k >= st.count)
        return;
    relax(k);
    paint(test_img, ivec2(k, 0), vec4(1.0));
}
