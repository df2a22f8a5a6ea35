#version 330 core
// The fixed-function fragment stage: every enabled unit samples its texture (or computes its
// procedural pattern) first, since a COMBINE stage may read any unit; then each stage combines
// its texel with the previous stage's colour through its texture environment. Stage 0's
// previous colour is the interpolated primary colour.
//
// The state's choices (u_unit_count, u_affine, u_alpha_tested and per unit u_uv_set,
// u_source, u_pattern, u_wrap, u_env_mode, u_base_format, u_combine_rgb, u_combine_alpha,
// u_rgb_sources, u_rgb_operands, u_alpha_sources, u_alpha_operands) and the enumerations
// they take are declared by the prelude app/gpu/variants.py writes (the choices and
// constants are app/shading/texture_environment.py's): constants in a variant
// specialised to one state, so every branch below folds away but that state's, or uniforms
// in the generic variant.
#include "include/procedural.glsl"
#include "include/texenv.glsl"

uniform sampler2D u_texture0;
uniform sampler2D u_texture1;
uniform vec4 u_border[MAX_UNITS];
uniform vec4 u_env_color[MAX_UNITS];
uniform vec2 u_combine_scale[MAX_UNITS];
uniform float u_alpha_test;  // the GL_ALPHA_TEST reference, when u_alpha_tested

in vec4 v_color;
in vec2 v_coord[MAX_UNITS];
in float v_w;

out vec4 frag_color;

vec4 unit_texel(int unit, vec2 st) {
    if (u_source[unit] == SOURCE_PROCEDURAL)
        return procedural(u_pattern[unit], st, u_wrap[unit], u_border[unit]);
    return unit == 0 ? texture(u_texture0, st) : texture(u_texture1, st);
}

Stage unit_stage(int unit) {
    return Stage(u_env_mode[unit], u_env_color[unit], u_combine_rgb[unit], u_combine_alpha[unit],
                 u_rgb_sources[unit], u_rgb_operands[unit], u_alpha_sources[unit],
                 u_alpha_operands[unit], u_combine_scale[unit]);
}

// Where the tables leave a result undefined: magenta stripes, squares of UNDEFINED_CELL
// pixels in window coordinates (the prelude's, from app/shading/texture_environment.py,
// whose undefined_pattern draws the same for the reference).
vec4 undefined_pattern() {
    ivec2 cell = ivec2(gl_FragCoord.xy) / UNDEFINED_CELL;
    return (cell.x + cell.y) % 2 == 0 ? UNDEFINED_LIGHT : UNDEFINED_DARK;
}

void main() {
    // Affine: undo the vertex stage's multiplication by w (see fixed_function.vert). In
    // perspective mode nothing is divided: an interpolated constant 1 is not exactly 1.
    float unweight = u_affine ? 1.0 / v_w : 1.0;
    vec4 primary = clamp(v_color * unweight, 0.0, 1.0);
    vec4 texels[MAX_UNITS];
    for (int unit = 0; unit < MAX_UNITS; ++unit)
        texels[unit] = unit < u_unit_count ? unit_texel(unit, v_coord[unit] * unweight)
                                           : vec4(0.0);
    vec4 color = primary;
    bool undefined = false;
    for (int unit = 0; unit < MAX_UNITS; ++unit) {
        if (unit >= u_unit_count) break;
        bool stage_undefined;
        color = texenv(unit_stage(unit), unit, color, primary, texels, u_base_format,
                       stage_undefined);
        undefined = undefined || stage_undefined;
    }
    if (undefined) color = undefined_pattern();
    if (u_alpha_tested && color.a < u_alpha_test) discard;
    frag_color = clamp(color, 0.0, 1.0);
}
