#version 330 core
// The heights as a grey picture, or the cavity map: how far a texel lies below the mean of
// its box (deep in a crevice: dark), 1 - gain * max(mean - h, 0).
uniform isampler2D u_heights;
uniform isampler2D u_sums;  // box sums around each texel, u_area texels each
uniform int u_area;
uniform float u_gain;       // 0: the heights themselves
out vec4 colour;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    float h = float(texelFetch(u_heights, texel, 0).r);
    float value = h / 65535.0;
    if (u_gain != 0.0) {
        float depth = float(texelFetch(u_sums, texel, 0).r) / float(u_area) - h;
        value = clamp(1.0 - u_gain * max(depth, 0.0) / 65535.0, 0.0, 1.0);
    }
    colour = vec4(vec3(value), 1.0);
}
