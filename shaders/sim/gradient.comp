#version 450
#extension GL_GOOGLE_include_directive : require
// Surface gradient grad S = grad B + grad h at each particle, and the Green's
// source b = beta h^3 rho g grad S / (3 mu) (docs/METHOD.md §2-§3).
//   grad h_i = sum_j V_j grad W_ij (spiky kernel): the gradient of the
//   summation that defines h. The difference form
//   sum_j A_j (h_j - h_i) grad W_ij has no repulsion between two close
//   particles of equal h; on continuous effusion new particles then pair
//   with old ones, leave voids, and drive dt down to 1e-7 s (measured:
//   Huppert constant flux, 8984 steps vs 4476, min dt 1.3e-7 s vs 8e-3 s).
//   grad B: corner-staggered terrain gradient, bilinear to the particle.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    Particle pi = p_out[i];
    vec2 xi = vec2(pi.x, pi.y);
    vec2 gh = vec2(0.0);
    FOR_NEIGHBOURS(xi, 0.5 * (pi.l + st.lv_cell[lv_]), j) {
        vec4 q = nbr[j]; // x, y, V, l
        vec2 d = xi - q.xy;
        float lij = 0.5 * (pi.l + q.w);
        float r2 = dot(d, d);
        if (j == i || r2 <= 0.0 || r2 >= lij * lij)
            continue;
        float rr = sqrt(r2);
        gh += q.z * lf_spiky_dr(rr, lij) * (d / rr);
    } END_NEIGHBOURS
    vec2 gs = terrain_gradient(xi) + gh;
    float mu = viscosity_at(pi.T);
    vec2 b = prm.beta * pi.h * pi.h * pi.h * prm.rho * prm.g * gs / (3.0 * mu);
    grad[i] = vec4(gs, b);
}
