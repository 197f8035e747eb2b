#version 450
#extension GL_GOOGLE_include_directive : require
/* The sky into the target (no glow): sky_body.glsl. */
#define SKY_EMIT 0
#include "sky_body.glsl"
