// Grows SimState.bbox by this invocation's box [lo, hi] when `live`: a
// shared-memory reduction over the workgroup, then one atomic per bound, so
// the four global atomics do not serialise every particle. Call from
// uniform control flow (every invocation of the workgroup, no early return).
// Positions are >= 0 (terrain-local), so their float bits order as uints.
shared uvec4 bbox_sh[LF_WG];

void bbox_grow_box(bool live, vec2 lo, vec2 hi)
{
    uint l = gl_LocalInvocationID.x;
    uvec2 a = floatBitsToUint(max(lo, vec2(0.0))), b = floatBitsToUint(max(hi, vec2(0.0)));
    bbox_sh[l] = live ? uvec4(a, b) : uvec4(LF_BOX_NONE, LF_BOX_NONE, 0u, 0u);
    barrier();
    for (uint off = LF_WG / 2u; off > 0u; off >>= 1u) {
        if (l < off) {
            uvec4 p = bbox_sh[l], q = bbox_sh[l + off];
            bbox_sh[l] = uvec4(min(p.xy, q.xy), max(p.zw, q.zw));
        }
        barrier();
    }
    if (l == 0u && bbox_sh[0].x <= bbox_sh[0].z) {
        uvec4 r = bbox_sh[0];
        atomicMin(st.bbox[0], r.x);
        atomicMin(st.bbox[1], r.y);
        atomicMax(st.bbox[2], r.z);
        atomicMax(st.bbox[3], r.w);
    }
}

// The same for this invocation's position x.
void bbox_grow(bool live, vec2 x)
{
    bbox_grow_box(live, x, x);
}
