#version 330 core
// The viewport as a quad (a 4-vertex strip; no vertex buffer: corners from gl_VertexID), for
// stretching the scaled scene over the window (render/scaled_target.cpp).
out vec2 v_uv;
void main() {
  vec2 p = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));  // (0,0) (1,0) (0,1) (1,1)
  v_uv = p;
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
