#version 450
#extension GL_GOOGLE_include_directive : require
// Depth-averaged velocity (docs/METHOD.md §3) and each particle's step bound
// (docs/METHOD.md §7; with the implicit passes also its advective part alone,
// adv_bits), reduced to a minimum with an integer atomic on the float bits
// (positive floats order like their bits; min is order-independent, so the
// result is deterministic).
//   local:        u = -(rho g h^2 / 3 mu) grad S
//   green(_series): Shepard-normalised K0 kernel, windowed by Wendland C2
//                 u_i = -(1 / (beta h_i)) sum_j A_j w_ij b_j / sum_j A_j w_ij
//                 w_ij = K0(k_i r_ij) W(r_ij, l_ij), k_i = sqrt(beta) / h_i,
//                 self term: the mean of K0 over the particle's own disc.
//   explicit:     vel.xy = -g grad S + nu lap u; advect adds the basal drag
//                 -3 nu u / h^2 implicitly (it is stiff: 2 h^2 / 3 nu is
//                 microseconds on thin or cold lava)
//                 (advect integrates it; the baseline the Green's model beats)
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    Particle pi = p_out[i];
    vec2 xi = vec2(pi.x, pi.y);
    vec2 gs = grad[i].xy;
    float h = pi.h;
    float mu = viscosity_at(pi.T);
    float D = lf_diffusivity(prm.rho, prm.g, h, mu); // lubrication diffusivity
    float f = lf_yield_factor(prm.yield, prm.rho, prm.g, h, length(gs)); // Bingham
    vec2 u;
    float dt_diff;
    uint model = prm.velocity_model;
    float c_imp = lf_mobility(prm.rho, prm.g, h, mu); // the implicit solve's c_i (local: the mobility)
    // held in the implicit operator: its tangent factor 1 - xi^3 is 0 (f, which
    // cancels near xi = 1, can round to 0 a little before it)
    bool imp_held = lf_yield_tangent(prm.yield, prm.rho, prm.g, h, length(gs)) == 0.0;

    if (model == LF_VM_LOCAL) {
        u = -lf_mobility(prm.rho, prm.g, h, mu) * gs * f;
        dt_diff = pi.l * pi.l / D;
    } else if (model == LF_VM_EXPLICIT) {
        float nu = mu / prm.rho;
        vec2 ui = vec2(pi.ux, pi.uy);
        vec2 lap = vec2(0.0);
        bool coupled = false; // any neighbour inside the support
        FOR_NEIGHBOURS(xi, 0.5 * (pi.l + st.lv_cell[lv_]), j) {
            if (j == i)
                continue; // no self term in the Laplacian
            vec4 q = nbr[j]; // x, y, V, l
            float lij = 0.5 * (pi.l + q.w);
            float w = 2.0 * (q.z / p_out[j].h) * lf_wendland_dr_over_r(length(xi - q.xy), lij);
            lap += w * (ui - vec2(p_out[j].ux, p_out[j].uy));
            coupled = coupled || w != 0.0;
        } END_NEIGHBOURS
        u = -prm.g * gs * f + nu * lap;
        // Explicit Euler on this SPH Laplacian is stable below ~0.036 l^2 / nu
        // (Gershgorin, regular neighbourhood); with cfl = 0.25, 0.15 gives 0.0375.
        // A particle without neighbours has no viscous stiffness.
        // Gravity waves: l / sqrt(g h).
        dt_diff = pi.l / sqrt(prm.g * h);
        if (coupled)
            dt_diff = min(dt_diff, 0.15 * pi.l * pi.l / nu);
        float sp = length(ui);
        if (sp > 0.0)
            dt_diff = min(dt_diff, pi.l / sp);
    } else {
        float k = sqrt(prm.beta) / h;
        float Ai = pi.V / h;
        float X = k * sqrt(Ai / LF_PI);
        bool series = model == LF_VM_GREEN_SERIES;
        float w_self = Ai * (series ? lf_k0_series_disc_mean(X) : lf_k0_disc_mean(X)) * lf_wendland(0.0, pi.l);
        vec2 num = w_self * grad[i].zw;
        float den = w_self;
        // the implicit solve's coefficient (implicit.glsl): the same weights' average of
        // the neighbours' source factor beta h^3 rho g / (3 mu)
        bool imp_green = prm.integrator == LF_INT_IMPLICIT && model == LF_VM_GREEN;
        float num_m = imp_green ? w_self * lf_green_source(prm.beta, h, prm.rho, prm.g, mu) : 0.0;
        // A particle held by its yield strength (f = 0) is at rest whatever
        // its neighbours do: it skips the neighbour sum, unless the implicit
        // operator still moves it.
        if (f > 0.0 || (imp_green && !imp_held)) {
            FOR_NEIGHBOURS(xi, 0.5 * (pi.l + st.lv_cell[lv_]), j) {
                if (j == i)
                    continue;
                vec4 q = nbr[j]; // x, y, V, l
                vec2 d = xi - q.xy;
                float lij = 0.5 * (pi.l + q.w);
                float r2 = dot(d, d);
                if (r2 >= lij * lij)
                    continue;
                float rr = sqrt(r2);
                float kr = max(k * rr, 1e-6);
                float w = (q.z / p_out[j].h) * (series ? lf_k0_series(kr) : lf_k0(kr)) * lf_wendland(rr, lij);
                num += w * grad[j].zw;
                den += w;
                if (imp_green)
                    num_m += w * lf_green_source(prm.beta, p_out[j].h, prm.rho, prm.g, viscosity_at(p_out[j].T));
            } END_NEIGHBOURS
        }
        u = -(num / den) / (prm.beta * h) * f;
        if (imp_green)
            c_imp = num_m / (prm.beta * h * den);
        // Thick flows (k l < 1) relax at D k^2; thin ones inherit l^2 / D.
        dt_diff = max(pi.l * pi.l, h * h / prm.beta) / D;
    }

    // Lateral conduction (heat.comp) is explicit: keep it well inside its bound.
    float dt_cond = prm.thermal != 0u && prm.k_lava > 0.0 ? 0.1 * pi.l * pi.l * prm.rho_cp / prm.k_lava : 3.0e38;
    dt_diff = min(dt_diff, dt_cond);

    float dt = dt_diff;
    if (model != LF_VM_EXPLICIT) {
        float sp = length(u);
        if (sp > 0.0) {
            dt = min(dt, pi.l / sp);
            dt_cond = min(dt_cond, pi.l / sp);
        }
    }
    dt = max(prm.cfl * dt, 1e-9);
    vel[i] = vec4(u, dt, pi.T); // w: the temperature advect applies (heat.comp overwrites it)
    atomicMin(st.dt_bits, floatBitsToUint(dt));
    // The implicit step is not bounded by l^2 / D: its first attempt, and
    // auto's comparison, take the advective (and conduction) bound alone.
    if (prm.integrator == LF_INT_IMPLICIT)
        atomicMin(st.adv_bits, floatBitsToUint(max(prm.cfl * dt_cond, 1e-9)));
    // The implicit solve's start (imp_setup): the warm start, in a vec4 its
    // neighbours gather instead of the particles' fields (the velocity the
    // particle last moved by, or u where its yield strength holds it,
    // implicit.glsl), and the coefficient c_i before the yield factor (local:
    // the mobility; green: the mobility the Green's weights average, summed
    // here beside u; unused where the yield strength holds the particle).
    if (prm.integrator == LF_INT_IMPLICIT) {
        vec2 un = vec2(pi.ux, pi.uy), u0 = un;
        if (st.imp_dt > 0.0 && st.imp_dt_last > 0.0)
            u0 += float(LF_IMP_EXTRAP) * min(st.imp_dt / st.imp_dt_last, 2.0) * (un - imp_undo[i].zw);
        imp_pv[i] = vec4(imp_held ? u : u0, c_imp, 0.0);
    }
    // the largest speed, for [run] stop_when_still (explicit: the particle's
    // own velocity, which advect integrates; else the velocity model's)
    if (prm.still_time > 0.0)
        atomicMax(st.umax_bits, floatBitsToUint(model == LF_VM_EXPLICIT ? length(vec2(pi.ux, pi.uy)) : length(u)));
}
