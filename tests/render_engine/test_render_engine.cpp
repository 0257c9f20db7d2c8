// test_render_engine: the engine's state as a SceneView, drawn headless (EGL, DISPLAY unset).
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "render/engine_view/snapshot_view.h"

using namespace spreadlab;
using namespace spreadlab::render;

namespace {

// Four clumps of two spheres in a row along x, width 10 D: clumps 0-1 and 1-2 touch (two and
// one sphere pairs), clump 3 sits across the periodic y boundary from clump 0 and touches it.
record::Snapshot tiny_snapshot() {
  record::Snapshot s;
  s.D = 1e-4;
  s.U = 0.1;
  s.t0 = s.D / s.U;
  s.time = 2.5 * s.t0;
  s.gap = 2 * s.D;
  s.width = 10 * s.D;
  s.length = 20 * s.D;
  s.cylinder_d = s.D;
  s.blade_x_front = 10 * s.D;
  s.blade_z_edge = 2 * s.D;
  s.blade_speed = s.U;
  s.blade_thickness = 4 * s.D;
  s.blade_height = 10 * s.D;
  const double D = s.D;
  const double cx[4] = {12 * D, 13 * D, 14 * D, 12 * D};
  const double cy[4] = {0.3 * D, 0.3 * D, 0.3 * D, 9.6 * D};
  for (int c = 0; c < 4; ++c) {
    record::Snapshot::Clump k{};
    k.pos[0] = cx[c];
    k.pos[1] = cy[c];
    k.pos[2] = 0.5 * D;
    k.quat[0] = 1;
    k.vel[0] = 0.05 * c;
    k.size_class = c % 2;
    k.d_v = float(D);
    k.first_sphere = uint32_t(2 * c);
    k.n_spheres = 2;
    s.clumps.push_back(k);
    for (int j = 0; j < 2; ++j)
      s.spheres.push_back({{float(cx[c]), float(cy[c] + (j - 0.5) * 0.2 * D), float(0.5 * D)}, float(0.5 * D),
                           uint32_t(c)});
  }
  s.contacts = {{0, 2, 1e-6f}, {1, 3, 2e-6f}, {2, 4, 4e-6f}, {0, 1, 9e-6f} /* same clump: ignored */,
                {0, 6, 5e-6f} /* across the y boundary: skipped */};
  return s;
}

}  // namespace

TEST(SnapshotView, CountsSpheresChainsBoxesAndBase) {
  const record::Snapshot s = tiny_snapshot();
  const SceneView v = scene_view_from_snapshot(s);
  EXPECT_EQ(v.spheres.size(), 8u);
  ASSERT_EQ(v.chains.size(), 2u);  // clumps 0-1 (two pairs summed) and 1-2
  EXPECT_FLOAT_EQ(v.chains[0].force, 3e-6f);
  EXPECT_FLOAT_EQ(v.chains[1].force, 4e-6f);
  EXPECT_FLOAT_EQ(v.chains[0].a[0], float(12 * s.D));
  EXPECT_FLOAT_EQ(v.chains[0].b[0], float(13 * s.D));
  ASSERT_EQ(v.boxes.size(), 2u);  // blade + domain outline
  EXPECT_FALSE(v.boxes[0].wireframe);
  EXPECT_TRUE(v.boxes[1].wireframe);
  EXPECT_FLOAT_EQ(v.boxes[0].hi[0], float(s.blade_x_front));
  EXPECT_FLOAT_EQ(v.boxes[0].lo[2], float(s.blade_z_edge));
  ASSERT_EQ(v.bases.size(), 1u);
  EXPECT_FLOAT_EQ(v.bases[0].z_axis, float(-0.5 * s.D));
  EXPECT_FLOAT_EQ(v.blade_front_x, float(s.blade_x_front));
  ASSERT_GE(v.overlay.size(), 2u);
  EXPECT_NE(v.overlay[0].find("t/t0 = 2.50"), std::string::npos);
  EXPECT_NE(v.overlay[1].find("gap = 2.00 D"), std::string::npos);
  // Chains only between touching clumps.
  std::set<std::pair<float, float>> ends;
  for (const auto& c : v.chains) ends.insert({c.a[0], c.b[0]});
  EXPECT_EQ(ends.size(), 2u);
}

TEST(SnapshotView, ColourModesAndJamMarker) {
  const record::Snapshot s = tiny_snapshot();
  ViewOptions o;
  o.colour = ColourMode::UxOverU;
  SceneView v = scene_view_from_snapshot(s, o);
  EXPECT_FLOAT_EQ(v.spheres[6].value, 1.5f);  // clump 3: u_x = 0.15, U = 0.1
  o.colour = ColourMode::Speed;
  v = scene_view_from_snapshot(s, o);
  EXPECT_NEAR(v.spheres[2].value, 0.05f, 1e-7);
  o.colour = ColourMode::SizeClass;
  v = scene_view_from_snapshot(s, o);
  EXPECT_EQ(v.spheres[2].value, 1.f);
  o.colour = ColourMode::InJam;
  o.clump_in_jam = {0, 1, 0, 0};
  o.jam_active = true;
  o.jam_duration_s = 0.3 * s.t0;
  o.chains = false;
  v = scene_view_from_snapshot(s, o);
  EXPECT_EQ(v.spheres[0].value, 0.f);
  EXPECT_EQ(v.spheres[2].value, 1.f);
  EXPECT_TRUE(v.chains.empty());
  EXPECT_TRUE(v.jam_marker);
  ASSERT_GE(v.overlay.size(), 3u);
  EXPECT_NE(v.overlay[2].find("JAM"), std::string::npos);
  EXPECT_NE(v.overlay[2].find("0.30"), std::string::npos);
}
