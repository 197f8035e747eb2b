#version 450
#extension GL_GOOGLE_include_directive : require
// Start of a step (one thread): decides whether the step is active, lays out
// the neighbour grid's levels over the lava's box, resets the GPU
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
    bool refresh = pc.mode == LF_MODE_REFRESH;
    float rem = st.t_target - st.t;
    // a solve that ran out of recorded iterations idles the rest of the batch
    // fixed_steps: only a whole step that ends by the target
    bool room = prm.fixed_steps != 0u ? rem >= (1.0 - LF_FIXED_SLACK) * prm.fixed_dt : rem > 1e-6 * max(st.t_target, 1.0);
    // a run the lava's stillness ended ([run] stop_when_still) steps no more
    bool on = refresh || (room && st.imp_short == 0u && st.stopped == 0u);
    st.is_active = on ? 1u : 0u;

    // The neighbour grid's levels (sim_common.glsl), each laid over the box of the live particles (grown by
    // advect and emit) snapped to whole cells, so the sort's cell passes cost
    // what the lava covers, not the terrain.
    vec2 lo = vec2(0.0), hi = vec2(prm.width, prm.height);
    bool has_box = st.bbox[0] <= st.bbox[2] && st.bbox[1] <= st.bbox[3];
    if (has_box) {
        lo = uintBitsToFloat(uvec2(st.bbox[0], st.bbox[1]));
        hi = uintBitsToFloat(uvec2(st.bbox[2], st.bbox[3]));
    }
    // Two levels when a few kernels are much larger than most (thin edges):
    // level 0's cell holds LF_LEVEL0_SHARE of last step's kernels (from their
    // histogram), level 1's the largest; else one level of the largest. New
    // particles start at l_ref, so no cell is below it.
    float lmax = max(uintBitsToFloat(st.lmax_bits), prm.l_ref);
    float c0 = lmax;
    uint total = 0u;
    for (uint b = 0u; b < LF_LHIST_BINS; ++b)
        total += st.lhist[b];
    uint need = uint(ceil(LF_LEVEL0_SHARE * float(total))), acc = 0u;
    for (uint b = 0u; b < LF_LHIST_BINS && total > 0u; ++b) {
        acc += st.lhist[b];
        if (acc >= need) {
            c0 = clamp(lf_lhist_edge(b, prm.l_min), prm.l_ref, lmax);
            break;
        }
    }
    st.nlevels = c0 * LF_LEVEL_SPLIT < lmax ? 2u : 1u;
    uint base = 0u;
    for (uint k = 0u; k < st.nlevels; ++k) {
        float c = k + 1u == st.nlevels ? lmax : c0;
        vec2 g0 = floor(lo / c) * c;
        uvec2 n = min(uvec2(floor((hi - g0) / c)) + 1u, uvec2(ceil(vec2(prm.width, prm.height) / c)) + 1u);
        st.lv_cell[k] = c;
        st.lv_x0[k] = g0.x;
        st.lv_y0[k] = g0.y;
        st.lv_gnx[k] = n.x;
        st.lv_gny[k] = n.y;
        st.lv_base[k] = base;
        base += n.x * n.y;
    }
    st.ncells = base;
    st.nblocks = (st.ncells + 1u + LF_SCAN_BLOCK - 1u) / LF_SCAN_BLOCK;
    // Reset the reductions only for a step that will refill them: an idle
    // step runs no thickness pass, and a reset there would size the next
    // active step's grid for l_ref instead of the largest kernel radius.
    // The last step's are kept: an implicit attempt that runs out of its
    // recorded iterations puts them back (step_end).
    if (!refresh && on) {
        st.dt_bits = floatBitsToUint(prm.max_dt);
        st.adv_bits = st.dt_bits;
        st.umax_bits = 0u;
        st.lmax_prev = st.lmax_bits;
        st.lmax_bits = 0u;
        for (uint b = 0u; b < LF_LHIST_BINS; ++b) {
            st.lhist_prev[b] = st.lhist[b];
            st.lhist[b] = 0u;
        }
        st.bbox = uint[4](LF_BOX_NONE, LF_BOX_NONE, 0u, 0u);
    }
    // Output refresh: the tiles to scan for the active-tile list, from the
    // lava box grown by the largest kernel radius (tile_mark), the last
    // refresh's region (to clear what the lava left) and the write-back's.
    if (refresh) {
        uvec4 now = uvec4(LF_BOX_NONE, LF_BOX_NONE, 0u, 0u);
        if (has_box) {
            ivec2 a0, a1, b0, b1;
            float reach = lf_deposit_radius(st.lv_cell[st.nlevels - 1u], prm.tcell); // every field footprint (tile_mark)
            texel_range(lo, reach, a0, a1);
            texel_range(hi, reach, b0, b1);
            now = uvec4(uvec2(a0) / LF_TILE, uvec2(b1) / LF_TILE);
        }
        uvec4 prev = uvec4(st.tile_region[0], st.tile_region[1], st.tile_region[2], st.tile_region[3]);
        uvec4 dirty = uvec4(st.dirty[0], st.dirty[1], st.dirty[2], st.dirty[3]);
        uvec4 scan = uvec4(min(min(now.xy, prev.xy), dirty.xy), max(max(now.zw, prev.zw), dirty.zw));
        st.tile_scan = uint[4](scan.x, scan.y, scan.z, scan.w);
        st.tile_region = uint[4](now.x, now.y, now.z, now.w);
        st.dirty = uint[4](LF_BOX_NONE, LF_BOX_NONE, 0u, 0u);
        uint area = scan.x <= scan.z && scan.y <= scan.w ? (scan.z - scan.x + 1u) * (scan.w - scan.y + 1u) : 0u;
        set_dispatch(LF_DISPATCH_TILE_SCAN, max((area + LF_WG - 1u) / LF_WG, 1u), 1u);
        set_dispatch(LF_DISPATCH_TILES, 0u, 1u);
    }
    // empty deposit box: heat.comp grows it, solidify_plan.comp sizes its passes
    st.n_solid = 0u;
    st.box[0] = LF_BOX_NONE;
    st.box[1] = LF_BOX_NONE;
    st.box[2] = 0u;
    st.box[3] = 0u;

    uint a = on ? 1u : 0u;
    set_dispatch(LF_DISPATCH_PARTICLES, a * ((st.count_all + LF_WG - 1u) / LF_WG), 1u);
    set_dispatch(LF_DISPATCH_CELLS, a * ((st.ncells + 1u + LF_WG - 1u) / LF_WG), 1u);
    set_dispatch(LF_DISPATCH_SCAN, a * st.nblocks, 1u);
    set_dispatch(LF_DISPATCH_ONE, a, 1u);
    set_dispatch(LF_DISPATCH_EMIT, 0u, 1u);
    set_dispatch(LF_DISPATCH_COPY, (st.count_all + LF_WG - 1u) / LF_WG, 1u);
    set_dispatch(LF_DISPATCH_DEPOSIT, 0u, 0u);
    set_dispatch(LF_DISPATCH_CORNERS, 0u, 0u);
    set_dispatch(LF_DISPATCH_IMPLICIT, 0u, 1u); // imp_begin sizes them in an active step
    set_dispatch(LF_DISPATCH_IMP_ITER, 0u, 1u);
    set_dispatch(LF_DISPATCH_IMP_ONE, 0u, 1u);
}
