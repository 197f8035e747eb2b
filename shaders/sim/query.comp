#version 450
#extension GL_GOOGLE_include_directive : require
// Point queries (lf_sim_record_query): each point of the slot samples the
// grids of the output refresh recorded just before, bilinearly between the
// four cell centres around it: thickness, terrain and deposit as they are;
// temperature and velocity averaged over the corners that hold lava
// (weights renormalised), NAN temperature where none does. At a cell centre
// a result is that cell's value, as lf_sim_read_field gives it. One
// workgroup loops over the points (at most LF_MAX_QUERY_POINTS).
// arg: slot | (points << 4).
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint slot = pc.arg & 15u, n = pc.arg >> 4;
    uint base = slot * uint(LF_QUERY_SLOT_FLOATS);
    int nx = int(prm.tnx), ny = int(prm.tny);
    for (uint q = gl_LocalInvocationID.x; q < n; q += LF_WG) {
        vec2 x = vec2(query[base + 2u * q], query[base + 2u * q + 1u]);
        uint o = base + LF_QUERY_RESULTS_AT + LF_QUERY_RESULT_FLOATS * q;
        bool inside = x.x >= 0.0 && x.y >= 0.0 && x.x <= prm.width && x.y <= prm.height;
        float fx = lf_grid_coord(x.x, prm.tcell, float(nx)), fy = lf_grid_coord(x.y, prm.tcell, float(ny));
        int i0 = lf_grid_lower(fx, nx), j0 = lf_grid_lower(fy, ny);
        float wx = fx - float(i0), wy = fy - float(j0);
        float h = 0.0, b = 0.0, d = 0.0, wl = 0.0, tsum = 0.0;
        vec2 u = vec2(0.0);
        for (int c = 0; c < 4; ++c) {
            int di = c & 1, dj = c >> 1;
            float w = (di == 1 ? wx : 1.0 - wx) * (dj == 1 ? wy : 1.0 - wy);
            uint k = uint(j0 + dj) * prm.tnx + uint(i0 + di);
            vec2 f = field[k];
            h += w * f.x;
            b += w * terrain[k];
            if (prm.solidify != 0u)
                d += w * deposit[k];
            if (f.x > 0.0 && w > 0.0) {
                wl += w;
                tsum += w * f.y;
                u += w * flow[k];
            }
        }
        float nan = uintBitsToFloat(0x7fc00000u);
        if (!inside) {
            for (uint k = 0u; k < uint(LF_QUERY_RESULT_FLOATS); ++k)
                query[o + k] = 0.0;
            query[o + 2u] = nan;
            continue;
        }
        query[o + 0u] = h;
        query[o + 1u] = b + h;
        query[o + 2u] = wl > 0.0 ? tsum / wl : nan;
        query[o + 3u] = wl > 0.0 ? u.x / wl : 0.0;
        query[o + 4u] = wl > 0.0 ? u.y / wl : 0.0;
        query[o + 5u] = d;
        query[o + 6u] = b;
        query[o + 7u] = 1.0;
    }
}
