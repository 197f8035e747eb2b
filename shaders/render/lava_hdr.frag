#version 450
#extension GL_GOOGLE_include_directive : require
/* The lava into the glow path's two targets, colour and emission: lava_body.glsl. */
#define LAVA_EMIT 1
#include "lava_body.glsl"
