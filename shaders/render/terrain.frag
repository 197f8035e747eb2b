#version 450
#extension GL_GOOGLE_include_directive : require
#define TERRAIN_EMIT 0
#include "terrain_body.glsl"
