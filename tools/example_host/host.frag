#version 450
// The example host samples lavaflow's surface image in its own shader: one
// pixel per terrain texel, north at the top. Lava (G > 0) is red-orange by
// temperature; terrain is a green-grey by height, so red > green marks lava.
layout(set = 0, binding = 0) uniform sampler2D surface;
layout(push_constant) uniform Push { float z0, z1, height_px, pad; } pc;
layout(location = 0) out vec4 color;

void main()
{
    ivec2 px = ivec2(gl_FragCoord.xy);
    ivec2 t = ivec2(px.x, int(pc.height_px) - 1 - px.y); // texel row 0 is south
    vec4 s = texelFetch(surface, t, 0);                  // terrain, thickness, temperature, deposit
    if (s.g > 0.0) {
        float k = clamp((s.b - 1000.0) / 420.0, 0.0, 1.0);
        color = vec4(1.0, 0.15 + 0.6 * k, 0.05 * k, 1.0);
    } else {
        float g = clamp((s.r - pc.z0) / max(pc.z1 - pc.z0, 1e-6), 0.0, 1.0);
        color = vec4(vec3(0.25 + 0.6 * g) * vec3(0.9, 1.0, 0.9), 1.0);
    }
}
