/* HUD geometry: 6 x 10 pixel character cells (5 x 8 glyphs), scaled up on big targets. */
#define HUD_MARGIN 8.0
#define HUD_PAD 4.0

float hud_scale()
{
    return pc.hud.y >= 1000.0 ? 2.0 : 1.0;
}

vec2 hud_box_size()
{
    return (vec2(6.0, 10.0) * pc.hud.zw + 2.0 * HUD_PAD) * hud_scale();
}
