#version 330 core
// The fixed-function fragment stage: each enabled unit samples its texture (or computes its
// procedural pattern) and combines it with the previous stage's colour through its texture
// environment; stage 0's previous colour is the interpolated primary colour.
#include "include/units.glsl"
#include "include/procedural.glsl"
#include "include/texenv.glsl"

const int SOURCE_IMAGE = 0;
const int SOURCE_PROCEDURAL = 1;

uniform bool u_affine;
uniform int u_unit_count;
uniform sampler2D u_texture0;
uniform sampler2D u_texture1;
uniform int u_source[MAX_UNITS];
uniform int u_pattern[MAX_UNITS];
uniform ivec2 u_wrap[MAX_UNITS];
uniform vec4 u_border[MAX_UNITS];
uniform int u_env_mode[MAX_UNITS];
uniform int u_base_format[MAX_UNITS];
uniform vec4 u_env_color[MAX_UNITS];
uniform float u_alpha_test;  // negative: no alpha test

in vec4 v_color;
in vec2 v_coord[MAX_UNITS];
in float v_w;

out vec4 frag_color;

vec4 unit_texel(int unit, vec2 st) {
    if (u_source[unit] == SOURCE_PROCEDURAL)
        return procedural(u_pattern[unit], st, u_wrap[unit], u_border[unit]);
    return unit == 0 ? texture(u_texture0, st) : texture(u_texture1, st);
}

void main() {
    // Affine: undo the vertex stage's multiplication by w (see fixed_function.vert). In
    // perspective mode nothing is divided: an interpolated constant 1 is not exactly 1.
    float unweight = u_affine ? 1.0 / v_w : 1.0;
    vec4 color = clamp(v_color * unweight, 0.0, 1.0);
    for (int unit = 0; unit < MAX_UNITS; ++unit) {
        if (unit >= u_unit_count) break;
        vec4 texel = unit_texel(unit, v_coord[unit] * unweight);
        color = texenv(u_env_mode[unit], u_base_format[unit], color, texel, u_env_color[unit]);
    }
    if (u_alpha_test >= 0.0 && color.a < u_alpha_test) discard;
    frag_color = clamp(color, 0.0, 1.0);
}
