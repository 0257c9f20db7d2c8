#version 330 core
// Screen-space wide lines (force chains, wireframes): one quad per segment, instanced.
layout(location = 0) in vec3 a_a;
layout(location = 1) in vec3 a_b;
layout(location = 2) in vec4 a_colour;
layout(location = 3) in float a_width;  // pixels

uniform mat4 u_viewproj;
uniform vec2 u_viewport;  // pixels

out vec4 v_colour;

void main() {
  vec4 ca = u_viewproj * vec4(a_a, 1.0), cb = u_viewproj * vec4(a_b, 1.0);
  v_colour = a_colour;
  if (ca.w <= 0.0 || cb.w <= 0.0) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); return; }
  vec2 half_vp = 0.5 * u_viewport;
  vec2 sa = ca.xy / ca.w * half_vp, sb = cb.xy / cb.w * half_vp;
  vec2 dir = sb - sa;
  float len = length(dir);
  dir = len > 1e-6 ? dir / len : vec2(1.0, 0.0);
  vec2 nrm = vec2(-dir.y, dir.x);
  float along = float(gl_VertexID & 1);
  float side = float((gl_VertexID >> 1) & 1) * 2.0 - 1.0;
  vec4 c = along > 0.5 ? cb : ca;
  vec2 off = (nrm * side + dir * (along * 2.0 - 1.0)) * (0.5 * a_width);
  c.xy += off / half_vp * c.w;
  gl_Position = c;
}
