#version 330 core
// `texlab fingerprint`'s probes. Texel coordinates are a function of the pixel centre p
// (gl_FragCoord.xy - u_origin) chosen by the probe: t = u_map * p + u_bend * p.x * p.y * (1, 0)
// + u_offset, in texels of level 0. u_bend makes du/dx change from one row to the next, which
// tells per-pixel from per-quad derivatives. With scales that are powers of two every t is
// exact in float32. u_lod >= 0 samples at that explicit level of detail plus u_lod_step per
// probe index (p.x + VIEW p.y, VIEW from app/fingerprint.py), negative: with the implicit one. u_mode 1: white (coverage).
uniform sampler2D u_texture;
uniform vec2 u_origin;
uniform mat2 u_map;
uniform float u_bend;
uniform vec2 u_offset;
uniform float u_lod;
uniform float u_lod_step;
uniform int u_mode;

out vec4 frag_color;

void main() {
    if (u_mode == 1) {
        frag_color = vec4(1.0);
        return;
    }
    vec2 p = gl_FragCoord.xy - u_origin;
    vec2 t = u_map * p + vec2(u_bend * p.x * p.y, 0.0) + u_offset;
    vec2 uv = t / vec2(textureSize(u_texture, 0));
    if (u_lod >= 0.0) {
        vec2 index = floor(gl_FragCoord.xy);
        frag_color = textureLod(u_texture, uv, u_lod + (index.x + float(VIEW) * index.y) * u_lod_step);
    } else {
        frag_color = texture(u_texture, uv);
    }
}
