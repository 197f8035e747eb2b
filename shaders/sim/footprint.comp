#version 450
#extension GL_GOOGLE_include_directive : require
// The gridded thickness, step 2 of 5 (output refresh, per particle): the
// particle's footprint on the grid, normalised so that it carries V_i
// (docs/METHOD.md §8). Its share of texel t is W(x_t - x_i, l_i) / c_t over
// the texels that carry lava (c_t >= 1/2, field_cover), and
//   S_i = cell^2 sum_t W(x_t - x_i, l_i) / c_t   -> grad.z,
// so the field pass's h_t = (1 / c_t) sum_i V_i W / S_i integrates to
// sum_i V_i exactly, up to rounding: a footprint cut by the map's edge or by
// the lava's own is renormalised onto the texels it keeps. A particle that
// reaches no such texel (alone, with l under a texel) spreads V_i over its
// plain kernel footprint of radius lf_deposit_radius(l, cell) instead, as a
// solid particle's deposit does; grad.z = -S_i, S_i = cell^2 sum_t W.
// Reads (h, l) from grad.xy as written by the output refresh.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    vec2 xi = vec2(p_out[i].x, p_out[i].y);
    float l = grad[i].y, c2 = prm.tcell * prm.tcell;
    ivec2 t0, t1;
    texel_range(xi, l, t0, t1);
    float S = 0.0;
    for (int ty = t0.y; ty <= t1.y; ++ty)
        for (int tx = t0.x; tx <= t1.x; ++tx) {
            float c = field[uint(ty) * prm.tnx + uint(tx)].y;
            if (c >= 0.5)
                S += lf_wendland(length((vec2(tx, ty) + 0.5) * prm.tcell - xi), l) / c;
        }
    if (S > 0.0) {
        grad[i].z = S * c2;
        return;
    }
    float rd = lf_deposit_radius(l, prm.tcell);
    texel_range(xi, rd, t0, t1);
    for (int ty = t0.y; ty <= t1.y; ++ty)
        for (int tx = t0.x; tx <= t1.x; ++tx)
            S += lf_wendland(length((vec2(tx, ty) + 0.5) * prm.tcell - xi), rd);
    grad[i].z = -S * c2;
}
