#version 450
#extension GL_GOOGLE_include_directive : require
/* The sky into the glow path's two targets, colour and emission (none): sky_body.glsl. */
#define SKY_EMIT 1
#include "sky_body.glsl"
