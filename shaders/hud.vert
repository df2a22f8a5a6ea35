#version 330 core
// The HUD: one textured rectangle in window pixels, made from gl_VertexID (no vertex buffer).
uniform vec4 u_rect;      // x, y of the bottom-left corner and width, height, in pixels
uniform vec2 u_viewport;  // window size in pixels
out vec2 v_uv;

void main() {
    // two triangles of 6 vertices (a rectangle llvmpipe puts on its fast path: present.vert)
    int index = gl_VertexID < 3 ? gl_VertexID : 6 - gl_VertexID;  // 0 1 2, 3 2 1
    vec2 corner = vec2(index & 1, index >> 1);
    v_uv = corner;
    vec2 pixel = u_rect.xy + corner * u_rect.zw;
    gl_Position = vec4(pixel / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
