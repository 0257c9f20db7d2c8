#version 330 core
in vec3 v_normal;
flat in vec3 v_colour;
uniform vec3 u_light;
uniform float u_ambient;
out vec4 o_colour;
void main() {
  vec3 n = normalize(v_normal);
  float lambert = abs(dot(n, u_light));  // two-sided
  o_colour = vec4(v_colour * (u_ambient + (1.0 - u_ambient) * lambert), 1.0);
}
