#version 450
#extension GL_GOOGLE_include_directive : require
// Start of a recorded frame (lf_sim_record_frame, one thread): the target
// time is the GPU's own clock plus the frame's advance (float bits in
// pc.arg), so the host never reads the clock back to drive the simulation.
// With fixed_steps the target accumulates the frames' advances instead
// (Kahan), and the clock follows it in whole steps: what a frame leaves
// short of a step carries to the next, so the steps do not depend on the
// frame rate.
#include "sim_common.glsl"
layout(local_size_x = 1) in;

void main()
{
    float adv = uintBitsToFloat(pc.arg);
    if (prm.fixed_steps == 0u) {
        st.t_target = st.t + adv;
        return;
    }
    precise float y = adv - st.t_target_comp;
    precise float tt = st.t_target + y;
    st.t_target_comp = (tt - st.t_target) - y;
    st.t_target = tt;
}
