#version 330 core
// Instanced unit meshes (box 0..1, cylinder along y 0..1 with radius 1): world = offset + scale * p.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_offset;
layout(location = 3) in vec3 a_scale;
layout(location = 4) in vec3 a_colour;

uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_normal;   // view space
flat out vec3 v_colour;

void main() {
  vec3 world = a_offset + a_scale * a_pos;
  vec3 n = normalize(a_normal / a_scale);
  v_normal = mat3(u_view) * n;
  v_colour = a_colour;
  gl_Position = u_proj * u_view * vec4(world, 1.0);
}
