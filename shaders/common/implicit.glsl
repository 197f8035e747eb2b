// The implicit integrator's velocity solve (docs/METHOD.md §8), included
// after sim_common.glsl. With h, mu and the kernel radii frozen at the start
// of the step, the gradient pass evaluated at the moved positions x + dt u',
// linearised in u' through its sum sum_j V_j grad W_ij (L_i and A_j frozen;
// where h is uniform that is the corrected gradient's whole motion), gives
//   A u' = u_explicit,  (A u)_i = u_i + dt c_i (K u)_i
//   (K u)_i = sum_j V_j W''(r_ij, l_ij) (r^ r^) . (u_i - u_j)   (spiky kernel)
//   c_i = f_i m_i, f_i the Bingham flux's tangent factor 1 - xi^3 and m_i
//   the mobility:
//     local  rho g h_i^2 / (3 mu_i)
//     green  sum_j w_ij beta h_j^3 rho g / (3 mu_j) / (beta h_i sum_j w_ij),
//            velocity.comp's Shepard-normalised K0 weights w_ij (self
//            included): the kernel's average of the neighbours' mobility,
//            applied to particle i's own K u. (The Green's sum of the
//            neighbours' K u, the exact linearisation, kept missing the
//            tolerance where the viscosity varies, a hot pool beside its
//            cold crust, and dt fell to 0.007 s; docs/METHOD.md §8.)
// The velocity pass sums m_i (imp_start); imp_setup stores c_i in imp_m.w.
// V K is a graph Laplacian with the
// symmetric weights V_i V_j W'' r^ r^, so A is self-adjoint and positive
// definite in the inner product (x, y)_D = sum_i D_i x_i . y_i,
// D_i = V_i / c_i (imp_weight), and so is its block diagonal
// M_i = I + dt c_i sum_j V_j W'' r^ r^ (imp_setup). A row with c_i = 0 (held
// by its yield strength) is u_i = b_i: the start takes it exactly
// (imp_start), its residual and direction stay 0, and D_i = 0. Solved by
// pipelined CG in that inner product, preconditioned by M (imp_iter), to a
// preconditioned residual |M^-1 (A u' - u_explicit)| / |M^-1 u_explicit|
// within the tolerance: the stiff (short-wavelength) components count as
// the error they cause rather than that error times dt D / l^2; then
// h'_i = h_i + dt sum_j V_j gradW_ij . (u'_i - u'_j) (Wendland), the
// thickness the particles have after moving by dt u'.
// Vector passes reduce their dot products per workgroup into imp_part with a
// fixed tree, and one-thread passes add those up in order: no float atomics,
// the same sums on every run.

shared vec4 imp_red[LF_WG];

// Every invocation of the workgroup must call it (it has barriers): thread 0
// writes the workgroup's sum of v into imp_part.
void imp_reduce(vec4 v)
{
    uint l = gl_LocalInvocationID.x;
    imp_red[l] = v;
    barrier();
    for (uint s = 1u; s < uint(LF_WG); s <<= 1u) {
        if ((l & (2u * s - 1u)) == 0u && l + s < uint(LF_WG))
            imp_red[l] += imp_red[l + s];
        barrier();
    }
    if (l == 0u)
        imp_part[gl_WorkGroupID.x] = imp_red[0];
}

// The partial sums of the last vector pass, in workgroup order.
vec4 imp_sum_partials()
{
    vec4 s = vec4(0.0);
    for (uint k = 0u; k < st.imp_nwg; ++k)
        s += imp_part[k];
    return s;
}

// Zero dispatch for the iterations left once the solve has stopped (their
// vector and one-thread passes alike).
void imp_stop(uint why)
{
    st.imp_done = why;
    dispatch_args[LF_DISPATCH_IMP_ITER * 3u + 0u] = 0u;
    dispatch_args[LF_DISPATCH_IMP_ONE * 3u + 0u] = 0u;
}

// The Bingham factor of the operator's coefficient: the flux's tangent
// 1 - xi^3 at the step's start (lf_kernels.h), not velocity.comp's plug-flow
// factor f, which u_explicit already carries. The operator stands for how the
// velocity answers the gradient's change over the step; with f a long step
// carried a slumping pile on past its yield slope (docs/METHOD.md §4).
float imp_yield_factor(float h, vec2 gs)
{
    return lf_yield_tangent(prm.yield, prm.rho, prm.g, h, length(gs));
}

// c_i, as imp_setup left it.
float imp_coef(uint i)
{
    return imp_m[i].w;
}

// V W''(r, l) of the spiky kernel, W'' = 60 (l - r) / (pi l^5): a pair's
// weight in K.
float imp_w2(float V, float r, float l)
{
    float l2 = l * l;
    return V * 60.0 / float(LF_PI) * (l - r) / (l2 * l2 * l);
}

// M_i (the inverse of imp_m's M_i^-1) times v.
vec2 imp_unprecond(uint i, vec2 v)
{
    vec4 m = imp_m[i];
    float det = m.x * m.z - m.y * m.y;
    return vec2(m.z * v.x - m.y * v.y, m.x * v.y - m.y * v.x) / det;
}

// CG's weight D_i = V_i / c_i (0 where c_i = 0).
float imp_weight(uint i)
{
    float c = imp_m[i].w;
    return c > 0.0 ? nbr[i].z / c : 0.0;
}

// The start of particle j, as the velocity pass left it in imp_pv: the warm
// start u0 (.xy: the velocity it last moved by, or u_explicit where its
// yield strength holds it: c_j = 0, its row is u_j = b_j) and m_j (.z), the
// coefficient before the yield factor.
vec4 imp_start(uint j)
{
    return imp_pv[j];
}

// The pipelined CG's m = M^-1 w, the one vector a neighbour reads
// (imp_iter): set 0 in imp_st.xy, set 1 in imp_st.zw; iteration k reads set
// k % 2 and writes the other.
vec2 imp_cg_m(uint j, uint set)
{
    return set == 0u ? imp_st[j].xy : imp_st[j].zw;
}

void imp_cg_store_m(uint i, uint set, vec2 m)
{
    if (set == 0u)
        imp_st[i].xy = m;
    else
        imp_st[i].zw = m;
}

// M_i^-1 (imp_setup) times v.
vec2 imp_precond(uint i, vec2 v)
{
    vec4 m = imp_m[i];
    return vec2(m.x * v.x + m.y * v.y, m.y * v.x + m.z * v.y);
}

// The pairs (i, j) of the operator, j != i, 0 < r_ij < l_ij, in the order
// the neighbour walk meets them: imp_setup lists them once per step (the
// positions and radii are frozen for the solve), so imp_iter's two operator
// applications per iteration and imp_final visit only those instead of
// every candidate of the (2R + 1)^2 cells around i. The list of particle i
// is LF_IMP_PAIRS uints after the partial sums' slots in imp_part (one per
// workgroup of max_particles): its count, then the neighbours; a count of LF_IMP_PAIRS or more means "too
// many, walk the grid" (the same pairs, in the same order).
uint imp_pairs_at(uint i)
{
    return prm.max_particles / uint(LF_WG) + 1u + i * uint(LF_IMP_PAIRS / 4);
}

// IMP_PAIRS(I_, BODY_, ARG_): BODY_(j, q, d, rr, lij, ARG_) for every pair
// (I_, j), q = nbr[j], d = x_i - x_j, rr = |d|, lij = (l_i + l_j) / 2.
#define IMP_PAIR_(K_, J_, BODY_, ARG_)                                                       \
    if ((K_) <= cnt_) {                                                                      \
        uint j_ = (J_);                                                                      \
        vec4 q_ = nbr[j_];                                                                   \
        vec2 d_ = qi_.xy - q_.xy;                                                            \
        BODY_(j_, q_, d_, sqrt(dot(d_, d_)), 0.5 * (qi_.w + q_.w), ARG_)                     \
    }
#define IMP_PAIRS(I_, BODY_, ARG_)                                                           \
    {                                                                                        \
        vec4 qi_ = nbr[I_];                                                                  \
        uint b_ = imp_pairs_at(I_);                                                          \
        uvec4 c_ = floatBitsToUint(imp_part[b_]);                                            \
        uint cnt_ = c_.x;                                                                    \
        if (cnt_ < uint(LF_IMP_PAIRS)) {                                                     \
            IMP_PAIR_(1u, c_.y, BODY_, ARG_)                                                 \
            IMP_PAIR_(2u, c_.z, BODY_, ARG_)                                                 \
            IMP_PAIR_(3u, c_.w, BODY_, ARG_)                                                 \
            for (uint k_ = 4u; k_ <= cnt_; k_ += 4u) {                                       \
                c_ = floatBitsToUint(imp_part[b_ + k_ / 4u]);                                \
                IMP_PAIR_(k_, c_.x, BODY_, ARG_)                                             \
                IMP_PAIR_(k_ + 1u, c_.y, BODY_, ARG_)                                        \
                IMP_PAIR_(k_ + 2u, c_.z, BODY_, ARG_)                                        \
                IMP_PAIR_(k_ + 3u, c_.w, BODY_, ARG_)                                        \
            }                                                                                \
        } else {                                                                             \
            FOR_NEIGHBOURS(qi_.xy, 0.5 * (qi_.w + st.lv_cell[lv_]), j_) {                    \
                vec4 q_ = nbr[j_];                                                           \
                vec2 d_ = qi_.xy - q_.xy;                                                    \
                float lij_ = 0.5 * (qi_.w + q_.w), r2_ = dot(d_, d_);                        \
                if (j_ == (I_) || r2_ <= 0.0 || r2_ >= lij_ * lij_)                          \
                    continue;                                                                \
                BODY_(j_, q_, d_, sqrt(r2_), lij_, ARG_)                                     \
            } END_NEIGHBOURS                                                                 \
        }                                                                                    \
    }

// OUT_ = (K x)_i for particle I_, with x_i = XI_ and x_j the expression X_ of
// the neighbour index j_.
#define IMP_K_PAIR_(J_, Q_, D_, RR_, LIJ_, X_)                                               \
    {                                                                                        \
        float rr_ = (RR_);                                                                   \
        vec2 n_ = (D_) / rr_;                                                                \
        k_out_ += imp_w2((Q_).z, rr_, (LIJ_)) * dot(n_, xi_ - (X_)) * n_;                    \
    }
#define IMP_K(I_, XI_, X_, OUT_)                                                             \
    {                                                                                        \
        vec2 xi_ = (XI_), k_out_ = vec2(0.0);                                                \
        IMP_PAIRS(I_, IMP_K_PAIR_, X_)                                                       \
        OUT_ = k_out_;                                                                       \
    }
