#version 450
#extension GL_GOOGLE_include_directive : require
/* The lava into the target (no glow): lava_body.glsl. */
#define LAVA_EMIT 0
#include "lava_body.glsl"
