#version 450
#extension GL_GOOGLE_include_directive : require
// Per-run hazard fields, after `field` in an output refresh, over the active
// tiles: hazard = (largest thickness sampled, arrival time). Both start at -1
// (never reached). The first sample whose thickness exceeds
// prm.hazard_threshold sets the arrival to the sample's time. A tile that is
// no longer listed keeps what it holds: nothing here is ever cleared.
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

void main()
{
    uvec2 t = tile_texel();
    if (t.x >= prm.tnx || t.y >= prm.tny)
        return;
    uint k = t.y * prm.tnx + t.x;
    float h = field[k].x;
    vec2 z = hazard[k];
    z.x = max(z.x, h);
    if (z.y < 0.0 && h > prm.hazard_threshold)
        z.y = st.t;
    hazard[k] = z;
}
