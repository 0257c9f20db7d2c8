#version 330 core
// 2-D overlay (text, legend, markers) in pixels, y down from the top-left.
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec4 a_colour;
uniform vec2 u_viewport;
out vec4 v_colour;
void main() {
  v_colour = a_colour;
  gl_Position = vec4(a_pos.x / u_viewport.x * 2.0 - 1.0, 1.0 - a_pos.y / u_viewport.y * 2.0, 0.0, 1.0);
}
