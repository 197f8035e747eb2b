#version 450
#extension GL_GOOGLE_include_directive : require
// Start of the implicit solve (one thread): this attempt's dt, the solve's
// counters, and the dispatch sizes of its passes. dt: fixed_dt, or the bound
// the last implicit step left (min(max_dt, cfl l / |u'|, twice its dt or
// twice the bound it was cut from to land on the target); halved after a
// refused attempt), or on the first step and after an explicit one the
// explicit velocity's advective bound (adv_bits, velocity.comp); the last
// two steps before the target split what remains evenly, as step_end does.
// auto (auto_ratio > 0): the step goes explicit, and no solve runs, when the
// explicit bound (dt_bits: advective and diffusive) is at least auto_ratio
// times that dt (with fixed_dt: when it allows fixed_dt), unless it redoes
// an implicit attempt that ran out of recorded iterations.
#include "sim_common.glsl"
layout(local_size_x = 1) in;

void main()
{
    float bound;
    if (prm.fixed_dt > 0.0 && st.imp_retry == 0u)
        bound = prm.fixed_dt;
    else if (st.imp_dt > 0.0)
        bound = st.imp_dt;
    else
        bound = uintBitsToFloat(st.adv_bits);
    float expl = uintBitsToFloat(st.dt_bits);
    bool explicit_step = prm.auto_ratio > 0.0 && st.imp_redo == 0u &&
                         (prm.fixed_dt > 0.0 ? prm.fixed_dt <= expl : expl >= prm.auto_ratio * bound);
    st.imp_redo = 0u;
    uint nwg = (st.count + LF_WG - 1u) / LF_WG;
    st.imp_nwg = nwg;
    st.imp_iter = 0u;
    st.imp_adv_bits = floatBitsToUint(prm.max_dt);
    st.imp_move_bits = 0x7f800000u; // +inf
    if (explicit_step) {
        st.imp_done = LF_IMP_SKIPPED; // step_end takes the explicit step
        nwg = 0u;
    } else {
        float rem = st.t_target - st.t;
        st.dt = prm.fixed_steps != 0u ? bound : rem <= bound * (1.0 + LF_LAND_SLACK) ? rem : (rem < 2.0 * bound ? 0.5 * rem : bound);
        st.imp_done = 0u;
    }
    for (uint s = LF_DISPATCH_IMPLICIT; s <= LF_DISPATCH_IMP_ITER; ++s) {
        dispatch_args[s * 3u + 0u] = nwg;
        dispatch_args[s * 3u + 1u] = 1u;
        dispatch_args[s * 3u + 2u] = 1u;
    }
    dispatch_args[LF_DISPATCH_IMP_ONE * 3u + 0u] = explicit_step ? 0u : 1u;
    dispatch_args[LF_DISPATCH_IMP_ONE * 3u + 1u] = 1u;
    dispatch_args[LF_DISPATCH_IMP_ONE * 3u + 2u] = 1u;
}
