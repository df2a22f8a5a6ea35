#version 400 core
// The level of detail the hardware computes for unit 0, as a heat map: textureQueryLod's y,
// which is lambda with the LOD bias, before it is clamped to the levels the texture has.
// Six colours over lambda = -1 (magnified twice) .. 9, linear between them; keep in step
// with app.shading.lod.lod_colour. Drawn with fixed_function.vert, and with its
// variant's choices (u_affine: see fixed_function.frag).

const vec3 RAMP[6] = vec3[](vec3(0.10, 0.15, 0.60), vec3(0.05, 0.65, 0.85),
                            vec3(0.35, 0.85, 0.25), vec3(0.98, 0.85, 0.15),
                            vec3(0.90, 0.30, 0.10), vec3(0.55, 0.05, 0.35));
const float LOD_LOW = -1.0;
const float LOD_HIGH = 9.0;

uniform sampler2D u_texture0;

in vec4 v_color;
in vec2 v_coord[MAX_UNITS];
in float v_w;

out vec4 frag_color;

void main() {
    float unweight = u_affine ? 1.0 / v_w : 1.0;
    float lod = textureQueryLod(u_texture0, v_coord[0] * unweight).y;
    float position = clamp((lod - LOD_LOW) / (LOD_HIGH - LOD_LOW), 0.0, 1.0) * 5.0;
    int low = min(int(floor(position)), 4);
    frag_color = vec4(mix(RAMP[low], RAMP[low + 1], position - float(low)), 1.0);
}
