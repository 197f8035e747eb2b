#version 450
#extension GL_GOOGLE_include_directive : require
// End of a step's physics (one thread): picks dt from the reduced bound,
// plans this step's emission (fractional remainders carried, the particle cap
// enforced and counted) and advances the clock. LF_MODE_RELEASE plans the t = 0 release
// of volume vents instead.
// Implicit integrator: imp_begin chose dt; the step is taken if the solve's
// true residual |A u' - b| / |b| (imp_final's partial sums) is within the
// tolerance and no particle moves more than LF_IMP_MAX_MOVE kernel radii
// (without fixed_dt);
// else it is refused: dt 0 (nothing moves, nothing is emitted, the clock
// stands), counted in imp_retries, and the next attempt takes half the dt
// (or less: the advective bound of the refused u'); but a solve that only ran
// out of the iterations the host recorded (imp_budget) is redone at the same
// dt once the host has recorded more, from the kernel radii it started from.
// auto: a step imp_begin chose explicit (LF_IMP_SKIPPED) is the explicit
// integrator's, and the next implicit attempt starts afresh from the
// explicit velocity's advective bound.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = 1) in;

// Integral of a vent's effusion rate over [a, b] (piecewise linear, exact).
float rate_integral(uint v, float a, float b)
{
    LfVent vt = prm.vents[v];
    a = max(a, vt.start);
    b = min(b, vt.stop);
    if (b <= a)
        return 0.0;
    if (vt.n_points == 0u)
        return vt.rate * (b - a);
    float sum = 0.0;
    // before the first and after the last point the rate is held constant
    float t0 = vt.table_t[0], tn = vt.table_t[vt.n_points - 1u];
    if (a < t0)
        sum += vt.table_q[0] * (min(b, t0) - a);
    if (b > tn)
        sum += vt.table_q[vt.n_points - 1u] * (b - max(a, tn));
    for (uint s = 0u; s + 1u < vt.n_points; ++s) {
        float s0 = vt.table_t[s], s1 = vt.table_t[s + 1u];
        float lo = max(a, s0), hi = min(b, s1);
        if (hi <= lo)
            continue;
        float q0 = vt.table_q[s], dq = (vt.table_q[s + 1u] - q0) / (s1 - s0);
        sum += (q0 + dq * (0.5 * (lo + hi) - s0)) * (hi - lo);
    }
    return sum;
}

// Whether vent v emits nothing from time t on: a release (out at t = 0), past
// its stop, a constant rate of 0, or past the last point of a table that
// ends at 0 (the rate is held at the last point's).
bool vent_done(uint v, float t)
{
    LfVent vt = prm.vents[v];
    if (vt.release_n > 0u || t >= vt.stop)
        return true;
    if (vt.n_points == 0u)
        return vt.rate <= 0.0;
    return t >= vt.table_t[vt.n_points - 1u] && vt.table_q[vt.n_points - 1u] <= 0.0;
}

void main()
{
    bool release = pc.mode == LF_MODE_RELEASE;
    float dt = 0.0;
    bool refused = false;
    bool solved = prm.integrator == LF_INT_IMPLICIT && st.imp_done != LF_IMP_SKIPPED;
    if (!release && solved) {
        float rel = sqrt(imp_sum_partials().x) / st.imp_bnorm;
        st.imp_rel = rel;
        float tried = st.dt, adv = uintBitsToFloat(st.imp_adv_bits);
        // fixed_dt (stability studies) ignores the motion limit, as it does the bounds
        bool moved = prm.fixed_dt <= 0.0 && tried > float(LF_IMP_MAX_MOVE) * uintBitsToFloat(st.imp_move_bits);
        refused = !(rel <= prm.imp_tol) || moved;
        // still iterating when the recorded iterations ended, short of
        // implicit_max_iterations: the same dt again once the host has
        // recorded more (imp_short idles the batch)
        bool ran_out = !(rel <= prm.imp_tol) && st.imp_done == 0u && st.imp_budget < prm.imp_max_iter;
        st.imp_iters += st.imp_iter;
        st.imp_last = st.imp_iter;
        st.imp_peak = max(st.imp_peak, st.imp_iter);
        if (refused && ran_out) {
            // leave no trace: the kernel radii (advect puts the particles'
            // back) and their reductions as the last step left them, so the
            // redone attempt is the one a batch with more iterations takes
            st.imp_short = 1u;
            st.imp_redo = 1u;
            st.imp_dt = tried;
            st.dt = 0.0;
            st.lmax_bits = st.lmax_prev;
            for (uint b = 0u; b < LF_LHIST_BINS; ++b)
                st.lhist[b] = st.lhist_prev[b];
        } else if (refused) {
            st.imp_retries += 1u;
            st.imp_retry = 1u;
            // moved too far: also at most half the dt at which the refused u' would have
            // stayed within the limit (u' grows as dt falls, towards the explicit velocity)
            float fit = 0.5 * float(LF_IMP_MAX_MOVE) * uintBitsToFloat(st.imp_move_bits);
            st.imp_dt = moved ? min(0.5 * tried, min(adv, fit)) : 0.5 * tried;
            st.dt = 0.0;
        } else {
            st.imp_retry = 0u;
            // a step shortened to land on the target grows from the bound it was cut from
            st.imp_dt = min(prm.max_dt, min(adv, 2.0 * max(tried, st.imp_dt)));
            st.imp_steps += 1u;
            dt = tried;
        }
    } else if (!release) {
        float bound = prm.fixed_dt > 0.0 ? prm.fixed_dt : uintBitsToFloat(st.dt_bits);
        float rem = st.t_target - st.t;
        // Avoid a sliver of a last step: split the last two bounds evenly.
        dt = prm.fixed_steps != 0u ? bound : rem <= bound * (1.0 + LF_LAND_SLACK) ? rem : (rem < 2.0 * bound ? 0.5 * rem : bound);
        st.dt = dt;
        if (prm.integrator == LF_INT_IMPLICIT) { // auto's explicit step
            st.imp_dt = 0.0;
            st.imp_retry = 0u;
        }
    }
    if (!release && dt > 0.0)
        st.imp_dt_last = dt; // the warm start's extrapolation (velocity.comp)

    uint total = 0u;
    for (uint v = 0u; v < prm.n_vents; ++v) {
        LfVent vt = prm.vents[v];
        uint n = 0u;
        if (release) {
            n = vt.release_n;
        } else if (vt.release_n == 0u) {
            float want = st.emit_frac[v] + rate_integral(v, st.t, st.t + dt) / vt.v0;
            n = uint(floor(want));
            st.emit_frac[v] = want - float(n);
        }
        uint room = prm.max_particles - min(prm.max_particles, st.count + total);
        uint ok = min(n, room);
        st.capped[v] += n - ok;
        st.emit_off[v] = total;
        st.emit_n[v] = ok;
        st.emitted[v] += ok;
        total += ok;
    }
    st.n_new = total;
    st.count_all = st.count + total; // new particles follow the live ones
    st.next_id += total;
    dispatch_args[LF_DISPATCH_EMIT * 3u + 0u] = total > 0u ? prm.n_vents + (total + LF_WG - 1u) / LF_WG : 0u;

    // [run] stop_when_still: once lava has been emitted and no vent emits any
    // more, the time the largest speed has stayed below still_speed; at
    // still_time the run has stopped (step_begin idles every later step)
    if (!release && !refused && prm.still_time > 0.0 && dt > 0.0) {
        bool over = st.next_id > 0u;
        for (uint v = 0u; v < prm.n_vents; ++v)
            over = over && vent_done(v, st.t + dt);
        st.still_t = over && uintBitsToFloat(st.umax_bits) < prm.still_speed ? st.still_t + dt : 0.0;
        if (st.still_t >= prm.still_time)
            st.stopped = 1u;
    }

    if (!release && !refused) {
        // Kahan: t stays exact to float over long runs (precise: no reassociation)
        precise float y = dt - st.t_comp;
        precise float tt = st.t + y;
        precise float c = (tt - st.t) - y;
        st.t_comp = c;
        st.t = tt;
        st.steps += 1u;
        st.min_dt = min(st.min_dt, dt);
    }
}
