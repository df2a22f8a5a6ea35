#version 330 core
// The window's picture, texel for texel: the frame drawn offscreen at the window's size,
// sampled NEAREST at texel centres (present.vert), so every texel lands unchanged.
uniform sampler2D u_frame;
in vec2 v_uv;
out vec4 frag_color;

void main() {
    frag_color = texture(u_frame, v_uv);
}
