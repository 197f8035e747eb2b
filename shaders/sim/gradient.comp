#version 450
#extension GL_GOOGLE_include_directive : require
// Surface gradient grad S = grad B + grad h at each particle, and the Green's
// source b = beta h^3 rho g grad S / (3 mu) (docs/METHOD.md §2-§3).
//   grad h_i = L_i^-1 sum_j A_j (h_j - h_i) grad W_ij + h_i sum_j A_j grad W_ij
//   (spiky kernel, A_j = V_j / h_j): the difference form, exact on a linear
//   field by the kernel correction L_i = sum_j A_j (x_j - x_i) (x) grad W_ij
//   (Bonet & Lok 1999), plus the summation's self term h_i sum_j A_j grad W_ij,
//   which vanishes in a regular interior and pushes two close particles apart.
//   Without the correction the sum is 17 % short in a flow's interior, where
//   the particles are not a lattice, and the flow thickens to make up for it.
//   Without the self term particles pair on continuous effusion. Where
//   det L_i < LF_GRAD_DET_MIN the plain sum sum_j V_j grad W_ij stands.
//   grad B: corner-staggered terrain gradient, bilinear to the particle;
//   with prm.well_balanced, where the plain sum stands and the bed rises
//   towards the kernel's empty side (-sum_j A_j grad W_ij) as a bank above
//   the lava's surface, (s L_i + (1 - s) I) grad B, s = lf_shore_share: the
//   plain difference sum of a linear bed, the thickness sum's own edge
//   normalisation, so a pool at rest is level up to its shore.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    Particle pi = p_out[i];
    vec2 xi = vec2(pi.x, pi.y);
    vec2 gh = vec2(0.0), gA = vec2(0.0); // sum_j V_j grad W_ij, sum_j A_j grad W_ij
    mat2 L = mat2(0.0);
    FOR_NEIGHBOURS(xi, 0.5 * (pi.l + st.lv_cell[lv_]), j) {
        vec4 q = nbr[j]; // x, y, V, l
        vec2 d = xi - q.xy;
        float lij = 0.5 * (pi.l + q.w);
        float r2 = dot(d, d);
        if (j == i || r2 <= 0.0 || r2 >= lij * lij)
            continue;
        float rr = sqrt(r2);
        vec2 gw = lf_spiky_dr(rr, lij) * (d / rr);
        float Aj = q.z / p_out[j].h;
        gh += q.z * gw;
        gA += Aj * gw;
        L -= Aj * outerProduct(d, gw);
    } END_NEIGHBOURS
    float det = determinant(L);
    if (det >= LF_GRAD_DET_MIN)
        gh = inverse(L) * (gh - pi.h * gA) + pi.h * gA;
    vec2 gs = terrain_gradient(xi) + gh;
    if (det < LF_GRAD_DET_MIN && prm.well_balanced != 0u) {
        vec2 gb = terrain_gradient(xi);
        float ga = length(gA); // -gA / |gA|: towards the kernel's empty side
        float rise = ga > 0.0 ? -dot(gb, gA) / ga * pi.l : 0.0;
        gs = mix(gb, L * gb, lf_shore_share(det, rise, pi.h)) + gh;
    }
    float mu = viscosity_at(pi.T);
    vec2 b = lf_green_source_num(prm.beta, pi.h, prm.rho, prm.g) * gs / (3.0 * mu);
    grad[i] = vec4(gs, b);
}
