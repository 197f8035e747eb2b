#version 450
#extension GL_GOOGLE_include_directive : require
// Start of a recorded frame (lf_sim_record_frame, one thread): the target
// time is the GPU's own clock plus the frame's advance (float bits in
// pc.arg), so the host never reads the clock back to drive the simulation.
#include "sim_common.glsl"
layout(local_size_x = 1) in;

void main()
{
    st.t_target = st.t + uintBitsToFloat(pc.arg);
}
