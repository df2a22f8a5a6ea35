#version 330 core
// Texel for texel: the HUD texture is exactly the size of its rectangle.
uniform sampler2D u_text;
in vec2 v_uv;
out vec4 frag_color;

void main() {
    frag_color = texture(u_text, v_uv);
}
