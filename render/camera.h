// Orbit camera around a target point, in the engine's world frame (x spreading, y across,
// z up), with the teaching presets computed from a SceneView's domain and blade fields.
#pragma once
#include <array>
#include <string>

#include "render/scene_view.h"

namespace spreadlab::render {

using Mat4f = std::array<float, 16>;  // column-major, as OpenGL expects

enum class CameraPreset { GapCloseUp, Side, Top, FollowBlade, Oblique };
CameraPreset camera_preset_from_name(const std::string& name);  // "gap", "side", "top", "follow", "oblique"; throws
const char* camera_preset_name(CameraPreset p);

struct Camera {
  Vec3f target{0, 0, 0};  // m, the point orbited around
  float yaw = 0.f;        // rad; 0 = looking along +y (x to the right, z up)
  float pitch = 0.f;      // rad; +pi/2 = looking straight down (top view, x right, y up)
  float distance = 1.f;   // m, eye to target
  float fov_y = 0.6f;     // rad, vertical field of view (perspective)
  bool orthographic = false;
  float ortho_height = 1.f;  // m, visible height when orthographic

  Vec3f eye() const;
  Vec3f forward() const;  // unit, eye -> target
  Vec3f up() const;       // unit, screen up
  Vec3f right() const;    // unit, screen right

  void orbit(float dyaw, float dpitch);  // pitch clamped to [-89.9, 89.9] degrees... +-pi/2
  void pan(float dx, float dy);          // in fractions of the visible height
  void zoom(float factor);               // factor > 1 moves closer
  // Keeps the view but moves the target's x to the blade (the "follow the blade" mode).
  void follow_blade(const SceneView& v) { target[0] = v.blade_front_x; }

  // Visible height of the view at the target, m.
  float view_height() const;
  // Near/far planes: from the distance, wide enough for spreading domains.
  float near_plane() const;
  float far_plane() const;

  Mat4f view_matrix() const;
  Mat4f projection_matrix(float aspect) const;
  bool operator==(const Camera&) const = default;
  // Projects a world point to pixel coordinates (x right, y DOWN from the top-left), for tests
  // and overlays. Returns false when behind the eye.
  bool project(const Vec3f& p, int width, int height, float& px, float& py) const;
};

// A preset framed for the scene (domain bounds, blade front x, blade edge z) at this aspect.
Camera camera_preset(CameraPreset p, const SceneView& v, float aspect);

}  // namespace spreadlab::render
