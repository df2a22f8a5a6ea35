#version 330 core
// The window's picture: one rectangle over the whole window as two triangles (no vertex
// buffer), its texture coordinate running 0..1 with it, so that every fragment's centre
// falls on one texel's centre. A rectangle that samples a texture with no arithmetic is
// what llvmpipe copies on its fast integer path (a full-window triangle is not).
out vec2 v_uv;

void main() {
    int corner = gl_VertexID < 3 ? gl_VertexID : 6 - gl_VertexID;  // 0 1 2, 3 2 1
    v_uv = vec2(corner & 1, corner >> 1);  // (0,0) (1,0) (0,1) / (1,1) (0,1) (1,0)
    gl_Position = vec4(v_uv * 2.0 - 1.0, 0.0, 1.0);
}
