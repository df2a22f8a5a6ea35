#version 330 core
// The HUD: one textured rectangle in window pixels, made from gl_VertexID (no vertex buffer).
uniform vec4 u_rect;      // x, y of the bottom-left corner and width, height, in pixels
uniform vec2 u_viewport;  // window size in pixels
out vec2 v_uv;

void main() {
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1);  // a triangle strip of 4
    v_uv = corner;
    vec2 pixel = u_rect.xy + corner * u_rect.zw;
    gl_Position = vec4(pixel / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
