#version 330 core
// Denoise: the box mean of the heights, rounded. Sharpen: the unsharp mask
// h + amount (h - mean of the 3 x 3 box), rounded and clamped to the 16-bit range.
uniform isampler2D u_heights;
uniform isampler2D u_sums;  // box sums around each texel, u_area texels each
uniform int u_area;
uniform float u_sharpen;    // 0: denoise
out int height;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    int sum = texelFetch(u_sums, texel, 0).r;
    if (u_sharpen == 0.0) {
        height = (2 * sum + u_area) / (2 * u_area);
        return;
    }
    float h = float(texelFetch(u_heights, texel, 0).r);
    float sharpened = h + u_sharpen * (h - float(sum) / float(u_area));
    height = int(clamp(floor(sharpened + 0.5), 0.0, 65535.0));
}
