#version 330 core
#extension GL_ARB_conservative_depth : enable
// Ray-sphere intersection per fragment (the ray from gl_FragCoord, so points and quads share
// it); writes the true depth so spheres intersect correctly.
flat in vec3 v_centre;
flat in float v_radius;
flat in vec3 v_colour;

uniform int u_ortho;
uniform vec4 u_unproject;  // view-space ray from NDC: x/-z = ndc.x * x + z (perspective), x = ... (ortho)
uniform vec2 u_inv_viewport;  // 2 / viewport px
uniform vec4 u_depth;    // clip z = x * z + y, clip w = z * z + w (from the projection)
uniform vec3 u_light;    // view space, unit
uniform float u_ambient;
uniform float u_outline; // 0..1, how dark the silhouette rim gets

#ifdef GL_ARB_conservative_depth
layout(depth_greater) out float gl_FragDepth;
#endif
out vec4 o_colour;

void main() {
  vec2 ndc = gl_FragCoord.xy * u_inv_viewport - 1.0;
  vec2 q = ndc * u_unproject.xy + u_unproject.zw;
  vec3 o, d;
  if (u_ortho != 0) { o = vec3(q, 0.0); d = vec3(0.0, 0.0, -1.0); }
  else { o = vec3(0.0); d = normalize(vec3(q, -1.0)); }
  vec3 co = v_centre - o;
  float b = dot(co, d);
  vec3 h = co - b * d;          // centre to the ray's closest point, without cancellation
  float r2 = v_radius * v_radius;
  float disc = r2 - dot(h, h);
  if (disc < 0.0) discard;
  float t = b - sqrt(disc);
  vec3 p = o + t * d;
  vec3 n = (p - v_centre) / v_radius;
  gl_FragDepth = 0.5 * (u_depth.x * p.z + u_depth.y) / (u_depth.z * p.z + u_depth.w) + 0.5;
  float lambert = max(dot(n, u_light), 0.0);
  float facing = max(-dot(n, d), 0.0);
  float rim = mix(1.0 - u_outline, 1.0, smoothstep(0.0, 0.45, facing));
  o_colour = vec4(v_colour * (u_ambient + (1.0 - u_ambient) * lambert) * rim, 1.0);
}
