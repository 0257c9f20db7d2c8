#version 330 core
// Ray-cast sphere impostors: one screen-aligned quad per sphere (instanced, 4 vertices as a
// triangle strip), sized to the exact screen-space bounds of the projected sphere and placed at
// the depth of the sphere's nearest point (so the conservative depth_greater test stays valid).
layout(location = 0) in vec3 a_centre;
layout(location = 1) in float a_radius;
layout(location = 2) in float a_value;
layout(location = 3) in uint a_clump;

uniform mat4 u_view;
uniform mat4 u_proj;
uniform int u_ortho;
uniform float u_radius_scale;
uniform float u_cut_y;       // spheres with centre y > u_cut_y are hidden (cut-away)
uniform vec3 u_lut[32];
uniform int u_lut_count;
uniform int u_lut_kind;      // 0 categorical by value, 1 continuous, 2 clump hash, 3 binary
uniform vec2 u_range;        // value_min, value_max

flat out vec3 v_centre;      // view space
flat out float v_radius;
flat out vec3 v_colour;
out vec3 v_ray;              // perspective: ray direction (view space); ortho: ray origin xy

uint hash_u32(uint x) {
  x ^= x >> 16u; x *= 0x7feb352du; x ^= x >> 15u; x *= 0x846ca68bu; x ^= x >> 16u;
  return x;
}

vec3 lut_colour() {
  if (u_lut_kind == 0) return u_lut[int(max(floor(a_value + 0.5), 0.0)) % u_lut_count];
  if (u_lut_kind == 2) return u_lut[int(hash_u32(a_clump) % uint(u_lut_count))];
  if (u_lut_kind == 3) return u_lut[a_value > 0.5 ? 1 : 0];
  float span = u_range.y - u_range.x;
  float t = span != 0.0 ? (a_value - u_range.x) / span : 0.0;
  t = clamp(t, 0.0, 1.0) * float(u_lut_count - 1);
  int i = min(int(t), u_lut_count - 2);
  return mix(u_lut[i], u_lut[i + 1], t - float(i));
}

// Bounds of x/(-z) of a sphere (centre c = (a, z) in the a-z plane, radius r) seen from the
// origin: the two tangent directions, rotated by +-theta from the centre direction.
vec2 axis_bounds(vec2 c, float r) {
  float l2 = dot(c, c);
  float t = sqrt(l2 - r * r);
  float inv = 1.0 / l2;
  float cs = t * t * inv, sn = t * r * inv;  // cos(theta)^2 and sin*cos: v = cos(theta) * R(theta) c
  vec2 v1 = vec2(cs * c.x - sn * c.y, sn * c.x + cs * c.y);
  vec2 v2 = vec2(cs * c.x + sn * c.y, -sn * c.x + cs * c.y);
  float b1 = v1.x / -v1.y, b2 = v2.x / -v2.y;
  return vec2(min(b1, b2), max(b1, b2));
}

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  vec3 c = (u_view * vec4(a_centre, 1.0)).xyz;
  float r = a_radius * u_radius_scale;
  v_centre = c;
  v_radius = r;
  v_colour = lut_colour();
  float zf = c.z + r;  // nearest point of the sphere (the camera looks along -z)
  float near_z = -u_proj[3][2] / (u_proj[2][2] - 1.0);  // perspective: z of the near plane (< 0)
  if (a_centre.y > u_cut_y || r <= 0.0) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); v_ray = vec3(0.0); return; }
  if (u_ortho != 0) {
    vec2 vs = c.xy + (corner * 2.0 - 1.0) * r;
    v_ray = vec3(vs, 0.0);
    vec4 p = u_proj * vec4(vs, zf, 1.0);
    gl_Position = vec4(p.xyz, 1.0);
    return;
  }
  if (zf > near_z) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); v_ray = vec3(0.0); return; }  // crosses the near plane
  vec2 bx = axis_bounds(c.xz, r), by = axis_bounds(c.yz, r);
  vec2 tan_xy = vec2(mix(bx.x, bx.y, corner.x), mix(by.x, by.y, corner.y));  // x/-z, y/-z
  v_ray = vec3(tan_xy, -1.0);
  vec2 ndc = vec2(u_proj[0][0], u_proj[1][1]) * tan_xy;
  float zn = (u_proj[2][2] * zf + u_proj[3][2]) / -zf;
  gl_Position = vec4(ndc, zn, 1.0);
}
