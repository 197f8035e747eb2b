#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 5: gather particle data into sorted order; the live count is the
// first slot of the dead bin. Dispatched over LF_DISPATCH_COPY.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

// The velocity the particle at unsorted index s moved by the step before
// last, which advect left in imp_rq (tagged with its id); a particle without
// one (emitted since) has its last velocity: no extrapolation.
vec2 imp_history(uint s, Particle p)
{
    vec4 a = imp_rq[s];
    return floatBitsToUint(a.z) == p.id ? a.xy : vec2(p.ux, p.uy);
}

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (st.is_active == 0u) {
        // Idle step: copy in place of the sort, so the P_IN/P_OUT swap the
        // CPU recorded still holds without it knowing which steps were idle.
        if (k < st.count_all) {
            p_out[k] = p_in[k];
            if (prm.integrator == LF_INT_IMPLICIT)
                imp_undo[k].zw = imp_history(k, p_in[k]);
        }
        return;
    }
    uint count = cell_start[st.ncells];
    if (k == 0u) { // later passes of the step use the exact count
        st.count = count;
        st.count_all = count;
    }
    if (k < count) {
        Particle p = p_in[sorted_idx[k]];
        p_out[k] = p;
        nbr[k] = vec4(p.x, p.y, p.V, p.l); // one 16-byte load per neighbour candidate
        if (prm.integrator == LF_INT_IMPLICIT)
            imp_undo[k].zw = imp_history(sorted_idx[k], p);
    }
}
