#version 450
#extension GL_GOOGLE_include_directive : require
// Start of a step (one thread): decides whether the step is active, sizes the
// neighbour grid from last step's largest kernel radius, resets the GPU
// reductions and writes the indirect dispatch sizes of every later pass.
// Idle steps (t already at the target) dispatch nothing, so the CPU can record
// a batch of steps without reading the clock back between them.
#include "sim_common.glsl"
layout(local_size_x = 1) in;

void set_dispatch(uint slot, uint x, uint y)
{
    dispatch_args[slot * 3u + 0u] = x;
    dispatch_args[slot * 3u + 1u] = y;
    dispatch_args[slot * 3u + 2u] = 1u;
}

void main()
{
    bool refresh = pc.mode == 1u;
    float rem = st.t_target - st.t;
    bool on = refresh || (rem > 1e-6 * max(st.t_target, 1.0));
    st.is_active = on ? 1u : 0u;

    // Grid cell = the largest kernel radius in use (METHOD.md 7), at least
    // l_ref so the allocated grid always suffices.
    float lmax = st.lmax_bits == 0u ? prm.l_ref : uintBitsToFloat(st.lmax_bits);
    float cell = clamp(lmax, prm.l_ref, prm.l_cap);
    cell = max(cell, max(prm.width / float(prm.gnx_max), prm.height / float(prm.gny_max)));
    st.cell = cell;
    st.gnx = min(uint(ceil(prm.width / cell)), prm.gnx_max);
    st.gny = min(uint(ceil(prm.height / cell)), prm.gny_max);
    // Reset the reductions only for a step that will refill them: an idle
    // step runs no thickness pass, and a reset there would size the next
    // active step's grid for l_ref instead of the largest kernel radius.
    if (!refresh && on) {
        st.lmax_bits = 0u;
        st.dt_bits = floatBitsToUint(prm.max_dt);
    }
    // empty deposit box: heat.comp grows it, solidify_plan.comp sizes its passes
    st.n_solid = 0u;
    st.box[0] = 0xffffffffu;
    st.box[1] = 0xffffffffu;
    st.box[2] = 0u;
    st.box[3] = 0u;

    uint a = on ? 1u : 0u;
    set_dispatch(LF_DISPATCH_PARTICLES, a * ((st.count_all + LF_WG - 1u) / LF_WG), 1u);
    set_dispatch(LF_DISPATCH_CELLS, a * ((prm.ncells_max + 1u + LF_WG - 1u) / LF_WG), 1u);
    set_dispatch(LF_DISPATCH_SCAN, a * prm.nblocks_max, 1u);
    set_dispatch(LF_DISPATCH_ONE, a, 1u);
    set_dispatch(LF_DISPATCH_EMIT, 0u, 1u);
    set_dispatch(LF_DISPATCH_COPY, (st.count_all + LF_WG - 1u) / LF_WG, 1u);
    set_dispatch(LF_DISPATCH_DEPOSIT, 0u, 0u);
    set_dispatch(LF_DISPATCH_CORNERS, 0u, 0u);
    set_dispatch(LF_DISPATCH_TEXELS, (prm.tnx + LF_TEX_WG - 1u) / LF_TEX_WG, (prm.tny + LF_TEX_WG - 1u) / LF_TEX_WG);
}
