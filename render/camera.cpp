#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace spreadlab::render {
namespace {
constexpr float kPi = 3.14159265358979f;
glm::vec3 g(const Vec3f& v) { return {v[0], v[1], v[2]}; }
Vec3f a(const glm::vec3& v) { return {v.x, v.y, v.z}; }
Mat4f to_array(const glm::mat4& m) {
  Mat4f out;
  const float* p = glm::value_ptr(m);
  std::copy(p, p + 16, out.begin());
  return out;
}
}  // namespace

CameraPreset camera_preset_from_name(const std::string& n) {
  if (n == "gap") return CameraPreset::GapCloseUp;
  if (n == "side") return CameraPreset::Side;
  if (n == "top") return CameraPreset::Top;
  if (n == "follow") return CameraPreset::FollowBlade;
  if (n == "oblique") return CameraPreset::Oblique;
  throw std::invalid_argument("unknown camera preset \"" + n + "\" (expected gap, side, top, follow, oblique)");
}

const char* camera_preset_name(CameraPreset p) {
  switch (p) {
    case CameraPreset::GapCloseUp: return "gap";
    case CameraPreset::Side: return "side";
    case CameraPreset::Top: return "top";
    case CameraPreset::FollowBlade: return "follow";
    case CameraPreset::Oblique: return "oblique";
  }
  return "?";
}

Vec3f Camera::eye() const {
  const Vec3f f = forward();
  return {target[0] - distance * f[0], target[1] - distance * f[1], target[2] - distance * f[2]};
}
Vec3f Camera::forward() const {
  // Offset eye - target = distance * (sin(yaw)cos(pitch), -cos(yaw)cos(pitch), sin(pitch)).
  return {-std::sin(yaw) * std::cos(pitch), std::cos(yaw) * std::cos(pitch), -std::sin(pitch)};
}
Vec3f Camera::up() const {
  return {-std::sin(yaw) * std::sin(pitch), std::cos(yaw) * std::sin(pitch), std::cos(pitch)};
}
Vec3f Camera::right() const { return a(glm::cross(g(forward()), g(up()))); }

void Camera::orbit(float dyaw, float dpitch) {
  yaw += dyaw;
  pitch = std::clamp(pitch + dpitch, -0.5f * kPi, 0.5f * kPi);
}
void Camera::pan(float dx, float dy) {
  const float h = view_height();
  const glm::vec3 t = g(target) + g(right()) * (dx * h) + g(up()) * (dy * h);
  target = a(t);
}
void Camera::zoom(float factor) {
  if (!(factor > 0.f)) return;
  distance /= factor;
  ortho_height /= factor;
}
float Camera::view_height() const {
  return orthographic ? ortho_height : 2.f * distance * std::tan(0.5f * fov_y);
}
float Camera::near_plane() const { return distance * 0.02f; }
float Camera::far_plane() const { return distance * 1000.f; }

Mat4f Camera::view_matrix() const { return to_array(glm::lookAt(g(eye()), g(target), g(up()))); }

Mat4f Camera::projection_matrix(float aspect) const {
  if (orthographic) {
    const float h = 0.5f * ortho_height, w = h * aspect;
    return to_array(glm::ortho(-w, w, -h, h, near_plane(), far_plane()));
  }
  return to_array(glm::perspective(fov_y, aspect, near_plane(), far_plane()));
}

bool Camera::project(const Vec3f& p, int width, int height, float& px, float& py) const {
  const Mat4f v = view_matrix(), pr = projection_matrix(float(width) / float(height));
  const glm::vec4 c = glm::make_mat4(pr.data()) * glm::make_mat4(v.data()) * glm::vec4(g(p), 1.f);
  if (c.w <= 0.f) return false;
  px = (c.x / c.w * 0.5f + 0.5f) * float(width);
  py = (1.f - (c.y / c.w * 0.5f + 0.5f)) * float(height);
  return true;
}

Camera camera_preset(CameraPreset p, const SceneView& v, float aspect) {
  const glm::vec3 lo = g(v.domain_lo), hi = g(v.domain_hi);
  glm::vec3 ext = glm::max(hi - lo, glm::vec3(1e-9f));
  if (!(hi.x > lo.x)) ext = glm::vec3(1e-3f);  // no domain given: a 1 mm box
  const glm::vec3 mid = 0.5f * (lo + hi);
  const float ymid = mid.y;
  const float gap = std::max(v.blade_edge_z, 1e-6f);
  Camera c;
  auto fit = [&](float w, float h) {  // distance so that a w x h region fills the view
    const float need_h = std::max(h, w / aspect) * 1.08f;
    c.distance = 0.5f * need_h / std::tan(0.5f * c.fov_y);
    c.ortho_height = need_h;
  };
  switch (p) {
    case CameraPreset::Side:
      c.target = {mid.x, ymid, mid.z};
      c.yaw = 0.f;
      c.pitch = 0.f;
      fit(ext.x, ext.z);
      c.distance += 0.5f * ext.y;  // the near face of the domain is half a width nearer
      break;
    case CameraPreset::Top:
      c.target = {mid.x, ymid, lo.z};
      c.yaw = 0.f;
      c.pitch = 0.5f * kPi;
      fit(ext.x, ext.y);
      c.distance += ext.z;
      break;
    case CameraPreset::GapCloseUp: {
      // The gap under the blade's front edge, seen slightly from the side and above.
      const float h = std::max(12.f * gap, 1.2f * ext.y);
      c.target = {v.blade_front_x, ymid, 0.5f * gap + 0.15f * h};
      c.yaw = -0.35f;
      c.pitch = 0.25f;
      fit(h * aspect, h);
      c.distance += 0.5f * ext.y;
      break;
    }
    case CameraPreset::FollowBlade: {
      const float w = std::min(ext.x, std::max(60.f * gap, 0.3f * ext.x));
      const float h = std::min(ext.z, w / aspect);
      c.target = {v.blade_front_x + 0.25f * w, ymid, lo.z + 0.5f * std::max(h, ext.z * 0.5f)};
      c.yaw = 0.f;
      c.pitch = 0.08f;
      fit(w, h);
      c.distance += 0.5f * ext.y;
      break;
    }
    case CameraPreset::Oblique:
      c.target = {mid.x, ymid, lo.z + 0.3f * ext.z};
      c.yaw = -0.6f;
      c.pitch = 0.45f;
      fit(ext.x * 0.85f, ext.z);
      c.distance += 0.5f * ext.y;
      break;
  }
  return c;
}

}  // namespace spreadlab::render
