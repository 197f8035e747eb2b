/* The pass table (src/sim/passes.def). The SPIR-V arrays are generated at
 * build time by glslangValidator --vn from shaders/sim/<name>.comp;
 * lf_sim_spv.h, generated from the same table, includes them all. */
#include "sim/passes.h"

#include "lf_sim_spv.h"

const lf_pass_info lf_pass_table[LF_PASS_COUNT] = {
#define LF_PASS(ID, name_, dispatch_, enable_, seq_, calls_, reads_, writes_)                                       \
    [LF_PASS_##ID] = { .name = #name_, .spv = lf_spv_##name_, .spv_size = sizeof(lf_spv_##name_),                      \
                       .dispatch = LF_DISPATCH_##dispatch_, .enable = LF_ON_##enable_, .seq = (seq_), .calls = (calls_), \
                       .reads = (reads_), .writes = (writes_) },
#include "sim/passes.def"
#undef LF_PASS
};

bool lf_pass_enabled(lf_pass_id id, const SimParams *p, bool drawn)
{
    switch (lf_pass_table[id].enable) {
    case LF_ON_ALWAYS:
        return true;
    case LF_ON_THERMAL:
        return p->thermal != 0;
    case LF_ON_SOLIDIFY:
        return p->solidify != 0;
    case LF_ON_EFFUSION:
        /* a scene of t = 0 releases only (emitted at creation) has no emit
         * pass, unless vents may be added */
        if (p->vents_added)
            return true;
        for (uint32_t v = 0; v < p->n_vents; v++)
            if (p->vents[v].release_n == 0 && !p->vents[v].placed)
                return true;
        return false;
    case LF_ON_DRAWN:
        return drawn;
    case LF_ON_IMPLICIT:
        return p->integrator == LF_INT_IMPLICIT;
    case LF_ON_HAZARD:
        return p->hazard != 0;
    }
    return false;
}
