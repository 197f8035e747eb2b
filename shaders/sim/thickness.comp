#version 450
#extension GL_GOOGLE_include_directive : require
// Thickness h_i = sum_j V_j W(r_ij, l_ij) - eps V_i W(0, l_i) with the
// Wendland C2 kernel, the self-term correction eps = prm.self_eps (0 with
// numerics.thickness_correction = off) and the variable smoothing length
// l_i = eta sqrt(V_i / h_i), solved by two
// fixed-point passes from last step's l (docs/METHOD.md §2):
//   arg 0: reads nbr.w (l), writes aux = (h, l); implicit steps keep the
//          particle's (l, l_want) in imp_undo, for an attempt that runs out;
//          an implicit output refresh puts the warm start's history back
//          into imp_rq in the order its sort left
//   arg 1: reads aux.y,   writes p_out.h/l (step) or grad.xy (output refresh)
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

float l_of(uint j) { return pc.arg == 0u ? nbr[j].w : aux[j].y; }

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    vec2 xi = vec2(p_out[i].x, p_out[i].y);
    float li = l_of(i);
    float h = 0.0;
    FOR_NEIGHBOURS(xi, 0.5 * (li + st.lv_cell[lv_]), j) {
        vec4 q = nbr[j]; // x, y, V, l: loaded before any branch
        vec2 d = xi - q.xy;
        float lij = 0.5 * (li + (pc.arg == 0u ? q.w : aux[j].y));
        float r2 = dot(d, d);
        if (r2 < lij * lij) // outside the support: skip the sqrt and the divide
            h += q.z * lf_wendland(sqrt(r2), lij);
    } END_NEIGHBOURS
    h -= prm.self_eps * p_out[i].V * lf_wendland(0.0, li); // the lattice bias of the own term
    // l grows at most to its level's cell this step; l_want lets the next
    // step's sort put the particle on the level it wants.
    float want = clamp(prm.eta * sqrt(p_out[i].V / h), prm.l_min, prm.l_cap);
    float lnew = min(want, st.lv_cell[particle_level(p_out[i].meta)]);
    if (pc.arg == 0u) {
        aux[i] = vec2(h, lnew);
        if (pc.mode != LF_MODE_REFRESH && prm.integrator == LF_INT_IMPLICIT)
            imp_undo[i].xy = vec2(p_out[i].l, p_out[i].l_want);
        // an output's sort reorders the particles without a step: the warm
        // start's history it gathered goes back to IMP_RQ in that order, where
        // the next step's sort looks for it (advect leaves it there after a step)
        if (pc.mode == LF_MODE_REFRESH && prm.integrator == LF_INT_IMPLICIT)
            imp_rq[i] = vec4(imp_undo[i].zw, uintBitsToFloat(p_out[i].id), 0.0);
    } else if (pc.mode == LF_MODE_REFRESH) {
        grad[i] = vec4(h, lnew, 0.0, 0.0);
    } else {
        p_out[i].h = h;
        p_out[i].l = lnew;
        nbr[i].w = lnew;
        p_out[i].l_want = want; // what the next sort places it by (lnew <= want)
        atomicMax(st.lmax_bits, floatBitsToUint(want));
        atomicAdd(st.lhist[lf_lhist_bin(want, prm.l_min)], 1u);
    }
}
