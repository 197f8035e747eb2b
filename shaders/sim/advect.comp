#version 450
#extension GL_GOOGLE_include_directive : require
// Move particles by u dt (explicit model: symplectic Euler on du/dt), apply
// the step's temperature, and retire particles that left the terrain
// (outflow) or solidified into it (the deposit pass already added their
// volume to the heightmap), both counted per vent for the volume ledger;
// grow the box of the live ones for the next step's neighbour grid.
#include "sim_common.glsl"
#include "bbox.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    bool live = false;
    vec2 x = vec2(0.0);
    if (i < st.count) {
        Particle p = p_out[i];
        float T_step = p.T; // this step's viscosity is at the temperature before the heat update
        p.T = vel[i].w;
        if ((p.meta & LF_META_SOLID) != 0u) {
            p.meta |= LF_META_DEAD;
            atomicAdd(st.solidified[p.meta & LF_META_VENT_MASK], 1u);
        } else {
            float dt = st.dt;
            vec2 u = vel[i].xy;
            if (prm.velocity_model == LF_VM_EXPLICIT) { // basal drag implicit: stable at any dt
                float nu = viscosity_at(T_step) / prm.rho;
                u = (vec2(p.ux, p.uy) + dt * u) / (1.0 + 3.0 * nu * dt / (p.h * p.h));
            }
            x = vec2(p.x, p.y) + dt * u;
            p.x = x.x;
            p.y = x.y;
            if (prm.integrator == LF_INT_IMPLICIT) // the warm start's history (grid_reorder): kept unless the step is taken
                imp_rq[i] = vec4(dt > 0.0 ? vec2(p.ux, p.uy) : imp_undo[i].zw, uintBitsToFloat(p.id), 0.0);
            if (!(prm.integrator == LF_INT_IMPLICIT && st.imp_short != 0u)) { // the redo warm-starts as the first try did
                p.ux = u.x;
                p.uy = u.y;
            }
            live = x.x >= 0.0 && x.y >= 0.0 && x.x < prm.width && x.y < prm.height;
            if (!live) {
                p.meta |= LF_META_DEAD;
                atomicAdd(st.outflow[p.meta & LF_META_VENT_MASK], 1u);
            }
        }
        if (prm.integrator == LF_INT_IMPLICIT && st.imp_short != 0u) {
            // the attempt ran out of recorded iterations: the kernel radius
            // it started from (thickness kept it), so the redone attempt is
            // the one a batch with more iterations takes
            p.l = imp_undo[i].x;
            p.l_want = imp_undo[i].y;
        }
        p_out[i] = p;
    }
    bbox_grow(live, x); // the next step's neighbour grid
}
