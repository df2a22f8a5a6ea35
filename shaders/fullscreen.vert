#version 330 core
// One triangle over the whole target (no vertex buffer): every fragment is one texel of the
// map being made, at gl_FragCoord.xy = texel + 1/2.
void main() {
    vec2 corner = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);  // (0,0) (2,0) (0,2)
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
