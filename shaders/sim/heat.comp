#version 450
#extension GL_GOOGLE_include_directive : require
// Heat (docs/METHOD.md §5), after step_end has chosen dt. Per particle, lumped over
// its thickness: radiation, convection and conduction to the ground, from the
// column's temperature (lf_heat_step) or, with crust on, from its core through
// conductive boundary layers that grow with the particle's age (lf_crust_step); plus lateral conduction between particles as a
// conservative SPH Laplacian (Brookshaw form, with min(h_i, h_j) as the
// conducting thickness so thin margins stay bounded):
//   q_i = k_lava sum_j A_j min(h_i, h_j) (T_i - T_j) 2 W'(r_ij) / r_ij
// The new temperature goes to vel.w (advect applies it), so neighbours read
// the old one; its low part to T_lo (a compensated sum: a step's change is
// often below a float ulp of T, and would otherwise be rounded away). With solidify on, a particle below the solidus is flagged
// solid, its deposit footprint normalised on the terrain grid (aux.x =
// sum_t W(x_t - x_i) cell^2, so its deposit adds exactly V_i), and the step's
// deposit box grown to cover it.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    Particle pi = p_out[i];
    vec2 xi = vec2(pi.x, pi.y);
    float q = 0.0, lo = pi.T, hi = pi.T;
    FOR_NEIGHBOURS(xi, 0.5 * (pi.l + st.lv_cell[lv_]), j) {
        vec4 n = nbr[j]; // x, y, V, l
        float rr = length(xi - n.xy);
        float lij = 0.5 * (pi.l + n.w);
        if (j == i || rr >= lij)
            continue;
        float hj = p_out[j].h, Tj = p_out[j].T;
        q += (n.z / hj) * min(pi.h, hj) * (pi.T - Tj) * 2.0 * lf_wendland_dr_over_r(rr, lij);
        lo = min(lo, Tj);
        hi = max(hi, Tj);
    } END_NEIGHBOURS
    q *= prm.k_lava;
    lo = min(lo, min(prm.t_air, prm.t_ground));
    hi = max(hi, max(prm.t_air, prm.t_ground));
    float d;
    if (prm.crust != 0u) { // the crust's age over the step (step_end has advanced st.t to its end)
        float tau1 = st.t - pi.t_birth;
        d = lf_crust_step(pi.T, pi.h, st.dt, tau1 - st.dt, tau1, prm.rho_cp, prm.eps_sigma, prm.convection, prm.k_lava,
                          prm.k_ground, prm.t_air, prm.t_ground, q, lo, hi);
    } else {
        d = lf_heat_step(pi.T, pi.h, st.dt, prm.rho_cp, prm.eps_sigma, prm.convection, prm.k_ground, prm.t_air,
                         prm.t_ground, q, lo, hi);
    }
    d += pi.T_lo;
    precise float T = pi.T + d; // Fast2Sum (|d| << T); precise: no reassociation
    precise float T_lo = d - (T - pi.T);
    vel[i].w = T;
    p_out[i].T_lo = T_lo;

    if (prm.solidify == 0u || !(T < prm.solidus))
        return;
    float rd = lf_deposit_radius(pi.l, prm.tcell);
    ivec2 t0, t1;
    texel_range(xi, rd, t0, t1);
    float S = 0.0;
    for (int ty = t0.y; ty <= t1.y; ++ty)
        for (int tx = t0.x; tx <= t1.x; ++tx)
            S += lf_wendland(length((vec2(tx, ty) + 0.5) * prm.tcell - xi), rd);
    aux[i].x = S * prm.tcell * prm.tcell;
    p_out[i].meta = pi.meta | LF_META_SOLID;
    atomicAdd(st.n_solid, 1u);
    atomicMin(st.box[0], uint(t0.x));
    atomicMin(st.box[1], uint(t0.y));
    atomicMax(st.box[2], uint(t1.x));
    atomicMax(st.box[3], uint(t1.y));
}
