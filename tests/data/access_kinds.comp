#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_memory_scope_semantics : require
// A test-only pass for tests/test_passes.c: one buffer per kind of access the
// reflector (tests/spirv_access.c) tells apart, so that its classification has
// an expectation written here:
//   block_sums  its length only (OpArrayLength): no access
//   keys        atomicLoad: read only
//   tile_flag   atomicStore: write only
//   cell_count  atomicAdd: read and write
//   sorted_idx  an inout argument, which the caller copies in and out: read and write
//   st          read through a nested access chain
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void bump(inout uint x) { x += 1u; }

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (k >= st.lv_gnx[0])
        return;
    uint n = uint(block_sums.length());
    uint key = atomicLoad(keys[k], gl_ScopeDevice, gl_StorageSemanticsBuffer, gl_SemanticsRelaxed);
    atomicStore(tile_flag[k], key, gl_ScopeDevice, gl_StorageSemanticsBuffer, gl_SemanticsRelaxed);
    atomicAdd(cell_count[key], n);
    bump(sorted_idx[k]);
}
