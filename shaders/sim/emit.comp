#version 450
#extension GL_GOOGLE_include_directive : require
// Spawn this step's particles after the live ones, at deterministic positions:
// a Vogel spiral for t = 0 releases (a uniform cylinder), the R2
// low-discrepancy sequence in the vent disc for effusion, or for a fissure
// along its polyline (the first coordinate the length along it, so the rate
// spreads in proportion to length; the second the offset across, within
// width / 2). Fixed-point arithmetic keeps the sequence exact for any
// particle count.
// An effusion particle takes the first of its LF_EMIT_CANDIDATES candidates
// (candidate(): about its own point of the sequence) that lies at least
// LF_EMIT_GAP l_ref from every particle, else the candidate farthest from
// them: the live particles where this step moved them, and the vent's
// earlier new ones of this step. A new particle dropped
// onto another separates only as fast as the thickness gradient between them
// pushes; at an implicit step's dt several new particles otherwise crowd into
// one gap, and the motion that pulls them apart, not the flow, then sets the
// step. So a vent's first LF_EMIT_SEEN new particles of a step are placed one
// after another by the vent's own workgroup (workgroups [0, n_vents)); the
// rest, and releases, one per invocation of the workgroups after them, each
// clear of the live particles only.
// No invocation loops much: lavapipe ends an invocation's loops after 65535
// iterations in all.
#include "sim_common.glsl"
#include "bbox.glsl"
layout(local_size_x = LF_WG) in;

shared float live_d[LF_EMIT_SEEN * LF_EMIT_CANDIDATES]; // candidate (k, c)'s distance^2 to the live ones
shared float cand_d[LF_EMIT_CANDIDATES];
shared vec2 new_x[LF_EMIT_SEEN];

// Point seq of the R2 sequence in a disc of the given radius about 0.
vec2 r2_disc(float radius, uint seq)
{
    // R2: alpha = (1/g, 1/g^2), g the plastic number, in 0.32 fixed point
    float u1 = float(seq * 3242174889u + 2147483648u) * (1.0 / 4294967296.0);
    float u2 = float(seq * 2447445413u + 2147483648u) * (1.0 / 4294967296.0);
    return radius * sqrt(u1) * vec2(cos(6.28318530718 * u2), sin(6.28318530718 * u2));
}

// Point seq of the vent's R2 sequence, as an offset from its centre.
vec2 r2_point(LfVent vt, uint seq)
{
    if (vt.n_line < 2u)
        return r2_disc(vt.radius, seq);
    float u1 = float(seq * 3242174889u + 2147483648u) * (1.0 / 4294967296.0);
    float u2 = float(seq * 2447445413u + 2147483648u) * (1.0 / 4294967296.0);
    float s = u1 * vt.line_cum[vt.n_line - 1u];
    uint k = 0u;
    while (k + 2u < vt.n_line && s >= vt.line_cum[k + 1u])
        ++k;
    vec2 a = vec2(vt.line[2u * k], vt.line[2u * k + 1u]), b = vec2(vt.line[2u * k + 2u], vt.line[2u * k + 3u]);
    float len = vt.line_cum[k + 1u] - vt.line_cum[k];
    vec2 d = (b - a) / len;
    return a + d * (s - vt.line_cum[k]) + vec2(-d.y, d.x) * ((u2 - 0.5) * vt.width);
}

// A position on the terrain, as the particle will have it.
vec2 on_terrain(vec2 x)
{
    return clamp(x, vec2(0.0), vec2(prm.width, prm.height) * 0.99999);
}

// Candidate c of the vent's sequence index seq, where it lands: a candidate
// off the terrain is clamped onto its edge, and compared with the other
// particles there (else candidates beyond an edge vent, far from every live
// particle, would all win and pile up on the edge).
// Candidate c of sequence point seq: a disc vent's first is the point itself,
// the others lie within min(LF_EMIT_JITTER l_ref, radius) of it (the R2
// sequence at seq + c * stride in that disc), mirrored back into the vent
// across its rim, so that the gap they look for is local and the births stay
// uniform over the vent (a choice among points spread over the whole disc
// drifts them to where the lava is thin: upslope of a vent on a slope); a
// fissure's are independent points of its sequence.
vec2 candidate(LfVent vt, uint seq, uint c)
{
    vec2 d;
    if (vt.n_line >= 2u) {
        d = r2_point(vt, seq + c * uint(LF_EMIT_STRIDE));
    } else {
        d = r2_disc(vt.radius, seq);
        if (c > 0u) {
            d += r2_disc(min(float(LF_EMIT_JITTER) * prm.l_ref, vt.radius), seq + c * uint(LF_EMIT_STRIDE));
            float r = length(d);
            if (r > vt.radius)
                d *= (2.0 * vt.radius - r) / r;
        }
    }
    return on_terrain(vec2(vt.x, vt.y) + d);
}

// Squared distance from x to the nearest live particle where this step left
// it (p_out: a particle moves less than its kernel radius, at most its level's
// cell, a step), capped at gap^2.
float live_nearest2(vec2 x, float gap)
{
    float best = gap * gap;
    if (st.count > 0u) {
        FOR_NEIGHBOURS(x, gap + st.lv_cell[lv_], j) {
            vec2 d = x - vec2(p_out[j].x, p_out[j].y);
            best = min(best, dot(d, d));
        } END_NEIGHBOURS
    }
    return best;
}

// Writes vent v's new particle number k of this step at x (on the terrain).
void put(uint v, uint k, vec2 x)
{
    LfVent vt = prm.vents[v];
    Particle p;
    p.x = x.x;
    p.y = x.y;
    p.V = vt.v0;
    p.T = vt.temperature;
    p.h = 0.0;
    p.l = prm.l_ref;
    p.id = st.next_id - st.n_new + st.emit_off[v] + k;
    p.meta = v;
    p.ux = 0.0;
    p.uy = 0.0;
    p.T_lo = 0.0;
    p.l_want = prm.l_ref;
    p.t_birth = st.t; // step_end has advanced the clock: emitted at the step's end
    p_out[st.count + st.emit_off[v] + k] = p;
}

void main()
{
    uint g = gl_WorkGroupID.x, lid = gl_LocalInvocationID.x;
    float gap = float(LF_EMIT_GAP) * prm.l_ref;
    vec2 lo = vec2(3.0e38), hi = vec2(0.0);
    if (g < prm.n_vents) {
        // vent g's first new particles, one after another
        LfVent vt = prm.vents[g];
        uint n = vt.release_n > 0u ? 0u : min(st.emit_n[g], uint(LF_EMIT_SEEN));
        uint seq0 = st.emitted[g] - st.emit_n[g]; // this step's first index in the vent's sequence
        for (uint a = lid; a < n * uint(LF_EMIT_CANDIDATES); a += LF_WG) {
            uint k = a / uint(LF_EMIT_CANDIDATES), c = a % uint(LF_EMIT_CANDIDATES);
            live_d[a] = live_nearest2(candidate(vt, seq0 + k, c), gap);
        }
        memoryBarrierShared();
        barrier();
        for (uint k = 0u; k < n; ++k) {
            if (lid < uint(LF_EMIT_CANDIDATES)) {
                vec2 x = candidate(vt, seq0 + k, lid);
                float best = live_d[k * uint(LF_EMIT_CANDIDATES) + lid];
                for (uint m = 0u; m < k; ++m) {
                    vec2 d = x - new_x[m];
                    best = min(best, dot(d, d));
                }
                cand_d[lid] = best;
            }
            memoryBarrierShared();
            barrier();
            if (lid == 0u) {
                uint pick = 0u;
                for (uint c = 1u; c < uint(LF_EMIT_CANDIDATES); ++c)
                    pick = cand_d[c] > cand_d[pick] ? c : pick;
                vec2 x = candidate(vt, seq0 + k, pick);
                put(g, k, x);
                new_x[k] = x;
                lo = min(lo, x);
                hi = max(hi, x);
            }
            memoryBarrierShared();
            barrier();
        }
    } else {
        // one new particle per invocation: releases, and effusion past a vent's first LF_EMIT_SEEN
        uint k = (g - prm.n_vents) * LF_WG + lid;
        if (k < st.n_new) {
            uint v = 0u;
            while (v + 1u < prm.n_vents && k >= st.emit_off[v] + st.emit_n[v])
                ++v;
            LfVent vt = prm.vents[v];
            uint local = k - st.emit_off[v];
            uint seq = st.emitted[v] - st.emit_n[v] + local;
            bool put_here = true;
            vec2 x;
            if (vt.release_n > 0u) {
                float r = vt.radius * sqrt((float(seq) + 0.5) / float(vt.release_n));
                float a = float(seq) * 2.39996322972865332; // golden angle
                x = on_terrain(vec2(vt.x, vt.y) + r * vec2(cos(a), sin(a)));
            } else if (local >= uint(LF_EMIT_SEEN)) {
                float best = -1.0;
                for (uint c = 0u; c < uint(LF_EMIT_CANDIDATES); ++c) {
                    vec2 xc = candidate(vt, seq, c);
                    float d2 = live_nearest2(xc, gap);
                    if (d2 > best) {
                        best = d2;
                        x = xc;
                    }
                }
            } else {
                put_here = false; // the vent's workgroup places it
            }
            if (put_here) {
                put(v, local, x);
                lo = x;
                hi = x;
            }
        }
    }
    bbox_grow_box(lo.x <= hi.x, lo, hi);
}
