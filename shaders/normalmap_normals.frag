#version 400 core
// The normal map: per band, the lecture's differences bU = S(x-s) - S(x+s),
// bV = S(y-s) - S(y+s) of the band's box sums S, s texels apart and divided by s (a ramp has
// the same slope in every band), weighted and summed; then n = normalize(bU, bV, 1),
// encoded n * 0.5 + 0.5 into a normalised-integer target (the GL rounds to nearest).
#include "include/texel_grid.glsl"
// GLSL 4.00: the band loop indexes the sampler array with a dynamically uniform index.
const int BANDS = 6;  // app.tools.normalmap.BANDS; GpuNormalMapper checks the two agree
uniform isampler2D u_band[BANDS];  // box sums of the heights at each band's radius
uniform float u_scale[BANDS];      // intensity * weight / (box area * 65535 * s); 0: unused
uniform int u_step[BANDS];
uniform bool u_directx;            // green points down the picture
out vec4 colour;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    vec2 slope = vec2(0.0);
    for (int band = 0; band < BANDS; ++band) {
        if (u_scale[band] == 0.0)
            continue;
        ivec2 du = ivec2(u_step[band], 0), dv = ivec2(0, u_step[band]);
        int bu = texel_at(u_band[band], texel - du) - texel_at(u_band[band], texel + du);
        int bv = texel_at(u_band[band], texel - dv) - texel_at(u_band[band], texel + dv);
        slope += vec2(bu, bv) * u_scale[band];
    }
    vec3 n = vec3(slope, 1.0) * inversesqrt(dot(slope, slope) + 1.0);
    vec3 encoded = n * 0.5 + 0.5;
    if (u_directx)
        encoded.g = 1.0 - encoded.g;
    colour = vec4(encoded, 1.0);
}
