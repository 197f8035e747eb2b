#version 450
#extension GL_GOOGLE_include_directive : require
// Spawn this step's particles after the live ones, at deterministic positions:
// a Vogel spiral for t = 0 releases (a uniform cylinder), the R2
// low-discrepancy sequence in the vent disc for effusion. Fixed-point
// arithmetic keeps the sequence exact for any particle count.
// Effusion into lava already over the vent (a pool, a lake) takes the first
// of LF_EMIT_CANDIDATES points of the sequence that lies at least
// LF_EMIT_GAP l_ref from every live particle (their positions at this
// step's sort, nbr), else the sequence's own point: a new particle dropped
// onto an old one separates only as fast as the thickness gradient between
// them pushes, which at an implicit step's dt leaves pairs behind. (Not the
// farthest candidate: the new particles of one step do not see each other,
// and several would crowd into the same gap.)
#include "sim_common.glsl"
#include "bbox.glsl"
layout(local_size_x = LF_WG) in;

vec2 emitted_at;

vec2 r2_point(uint seq, float radius)
{
    // R2: alpha = (1/g, 1/g^2), g the plastic number, in 0.32 fixed point
    float u1 = float(seq * 3242174889u + 2147483648u) * (1.0 / 4294967296.0);
    float u2 = float(seq * 2447445413u + 2147483648u) * (1.0 / 4294967296.0);
    return radius * sqrt(u1) * vec2(cos(6.28318530718 * u2), sin(6.28318530718 * u2));
}

// Squared distance from x to the nearest live particle, capped at gap^2.
float nearest2(vec2 x, float gap)
{
    float best = gap * gap;
    FOR_NEIGHBOURS(x, gap, j) {
        vec2 d = x - nbr[j].xy;
        best = min(best, dot(d, d));
    } END_NEIGHBOURS
    return best;
}

void emit(uint k)
{
    uint v = 0u;
    while (v + 1u < prm.n_vents && k >= st.emit_off[v] + st.emit_n[v])
        ++v;
    LfVent vt = prm.vents[v];
    uint local = k - st.emit_off[v];
    uint seq = st.emitted[v] - st.emit_n[v] + local; // index in this vent's sequence
    vec2 d;
    if (vt.release_n > 0u) {
        float r = vt.radius * sqrt((float(seq) + 0.5) / float(vt.release_n));
        float a = float(seq) * 2.39996322972865332; // golden angle
        d = r * vec2(cos(a), sin(a));
    } else {
        // candidate c is the sequence's point seq + c * LF_EMIT_STRIDE
        float gap = float(LF_EMIT_GAP) * prm.l_ref;
        d = r2_point(seq, vt.radius);
        for (uint c = 0u; c < uint(LF_EMIT_CANDIDATES) && st.count > 0u; ++c) {
            vec2 dc = c == 0u ? d : r2_point(seq + c * uint(LF_EMIT_STRIDE), vt.radius);
            if (nearest2(vec2(vt.x, vt.y) + dc, gap) >= gap * gap) {
                d = dc;
                break;
            }
        }
    }
    Particle p;
    p.x = clamp(vt.x + d.x, 0.0, prm.width * 0.99999);
    p.y = clamp(vt.y + d.y, 0.0, prm.height * 0.99999);
    p.V = vt.v0;
    p.T = vt.temperature;
    p.h = 0.0;
    p.l = prm.l_ref;
    p.id = st.next_id - st.n_new + k;
    p.meta = v;
    p.ux = 0.0;
    p.uy = 0.0;
    p.T_lo = 0.0;
    p.l_want = prm.l_ref;
    p_out[st.count + k] = p;
    emitted_at = vec2(p.x, p.y);
}

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (k < st.n_new)
        emit(k);
    bbox_grow(k < st.n_new, emitted_at);
}
