#version 450
#extension GL_GOOGLE_include_directive : require
/* HUD text over a translucent box: one character code per cell in a buffer
 * the renderer fills with vkCmdUpdateBuffer. Codes 128..159 are not glyphs
 * but solid cells of the map overlay's ramp at (code - 128) / 31: a row of
 * them is the map's legend. */
#include "render_common.glsl"
#include "hud_common.glsl"
#include "font.glsl"

layout(std430, set = 0, binding = 2) readonly buffer Hud { uint text[]; };

layout(location = 0) in vec2 v_px;
layout(location = 0) out vec4 o_colour;

void main()
{
    vec2 p = floor(v_px / hud_scale()) - HUD_PAD;
    vec4 box = vec4(0.0, 0.0, 0.0, 0.6);
    if (p.x < 0.0 || p.y < 0.0) {
        o_colour = box;
        return;
    }
    uint col = uint(p.x) / 6u, row = uint(p.y) / 10u;
    uint gx = uint(p.x) % 6u, gy = uint(p.y) % 10u;
    uint cols = uint(pc.hud.z), rows = uint(pc.hud.w);
    o_colour = box;
    if (col < cols && row < rows) {
        uint ch = text[row * cols + col];
        if (ch >= 128u && ch < 160u) {
            o_colour = vec4(overlay_ramp(float(ch - 128u) / 31.0), 1.0); /* the whole cell: a continuous bar */
        } else if (ch >= 32u && ch <= 126u && gx < 5u && gy >= 1u && gy < 9u) {
            uint y = gy - 1u;
            uint word = lf_font5x8[(ch - 32u) * 2u + y / 4u];
            uint bits = (word >> (8u * (y % 4u))) & 0xffu;
            if ((bits & (1u << gx)) != 0u)
                o_colour = vec4(1.0, 1.0, 0.95, 1.0);
        }
    }
}
