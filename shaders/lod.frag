#version 400 core
// The level of detail the hardware computes for unit 0, as a heat map: textureQueryLod's y,
// which is lambda with the LOD bias, before it is clamped to the levels the texture has.
// LOD_RAMP_SIZE colours over lambda = LOD_LOW .. LOD_HIGH, linear between them: the prelude
// defines them from app/shading/lod.py (LOD_RANGE, LOD_RAMP), whose lod_colour is the
// reference's own formula. Drawn with fixed_function.vert, and with its variant's choices
// (u_affine: see fixed_function.frag).

uniform sampler2D u_texture0;

in vec4 v_color;
in vec2 v_coord[MAX_UNITS];
in float v_w;

out vec4 frag_color;

void main() {
    float unweight = u_affine ? 1.0 / v_w : 1.0;
    float lod = textureQueryLod(u_texture0, v_coord[0] * unweight).y;
    float position = clamp((lod - LOD_LOW) / (LOD_HIGH - LOD_LOW), 0.0, 1.0)
                   * float(LOD_RAMP_SIZE - 1);
    int low = min(int(floor(position)), LOD_RAMP_SIZE - 2);
    frag_color = vec4(mix(LOD_RAMP[low], LOD_RAMP[low + 1], position - float(low)), 1.0);
}
