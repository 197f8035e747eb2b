#version 450
#extension GL_GOOGLE_include_directive : require
#define TERRAIN_EMIT 1
#include "terrain_body.glsl"
