#version 330 core
// Ray-cast sphere impostors. Two ways to cover a sphere's exact screen-space bounds:
//   u_mode 0: one point sprite per sphere (gl_VertexID = sphere): the cheapest on llvmpipe,
//             whose vertex pipeline runs once per instance when instanced;
//   u_mode 1: two triangles per sphere (gl_VertexID / 6 = sphere), for spheres larger than the
//             point-size limit or whose centre is off-screen (points are clipped by centre).
// The sprite or quad sits at the depth of the sphere's nearest point, so the conservative
// depth_greater layout of the fragment shader is valid. Sphere data: a buffer texture over the
// SphereInstance array (RG32F, 3 texels per sphere: centre.xy, centre.z + radius, value + clump).
uniform samplerBuffer u_spheres;
uniform int u_mode;
uniform float u_max_point;   // px: mode 0 culls larger sprites (drawn by mode 1)
uniform vec2 u_viewport;     // px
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

uint hash_u32(uint x) {
  x ^= x >> 16u; x *= 0x7feb352du; x ^= x >> 15u; x *= 0x846ca68bu; x ^= x >> 16u;
  return x;
}

vec3 lut_colour(float a_value, uint a_clump) {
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

const int kCorner[6] = int[6](0, 1, 2, 2, 1, 3);

void cull() { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); gl_PointSize = 1.0; }

void main() {
  int sphere = u_mode == 0 ? gl_VertexID : gl_VertexID / 6;
  int k = u_mode == 0 ? 0 : kCorner[gl_VertexID - 6 * sphere];
  vec2 corner = vec2(float(k & 1), float(k >> 1));
  vec2 t0 = texelFetch(u_spheres, 3 * sphere).xy;
  vec2 t1 = texelFetch(u_spheres, 3 * sphere + 1).xy;
  vec2 t2 = texelFetch(u_spheres, 3 * sphere + 2).xy;
  vec3 centre = vec3(t0, t1.x);
  float r = t1.y * u_radius_scale;
  vec3 c = (u_view * vec4(centre, 1.0)).xyz;
  v_centre = c;
  v_radius = r;
  v_colour = lut_colour(t2.x, floatBitsToUint(t2.y));
  if (centre.y > u_cut_y || r <= 0.0) { cull(); return; }
  float zf = c.z + r;  // nearest point of the sphere (the camera looks along -z)
  vec2 lo, hi;         // NDC bounds
  float zn;
  if (u_ortho != 0) {
    lo = (u_proj * vec4(c.xy - r, zf, 1.0)).xy;
    hi = (u_proj * vec4(c.xy + r, zf, 1.0)).xy;
    zn = u_proj[2][2] * zf + u_proj[3][2];
  } else {
    float near_z = -u_proj[3][2] / (u_proj[2][2] - 1.0);  // z of the near plane (< 0)
    if (zf > near_z) { cull(); return; }                   // crosses the near plane
    vec2 bx = axis_bounds(c.xz, r), by = axis_bounds(c.yz, r);
    lo = vec2(u_proj[0][0], u_proj[1][1]) * vec2(bx.x, by.x);
    hi = vec2(u_proj[0][0], u_proj[1][1]) * vec2(bx.y, by.y);
    zn = (u_proj[2][2] * zf + u_proj[3][2]) / -zf;
  }
  if (u_mode == 0) {
    vec2 size = (hi - lo) * 0.5 * u_viewport;
    float s = ceil(max(size.x, size.y)) + 1.0;
    if (s > u_max_point) { cull(); return; }
    gl_PointSize = s;
    gl_Position = vec4(0.5 * (lo + hi), zn, 1.0);
  } else {
    gl_Position = vec4(mix(lo, hi, corner), zn, 1.0);
  }
}
