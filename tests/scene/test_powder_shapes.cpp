// The shape templates: the stored file, its regeneration, the statistics physics.md asks for,
// scaling, sampling of a population, load errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <string>

#include "engine/scene/powder.h"
#include "engine/util/errors.h"

using namespace spreadlab;
using namespace spreadlab::powder;

namespace {

const std::string kShapesFile = std::string(SPREADLAB_SOURCE_DIR) + "/assets/shapes/shapes.json";

const ShapeSet& stored() {
  static const ShapeSet s = load_shapes(kShapesFile);
  return s;
}

const ShapeSet& regenerated() {
  static const ShapeSet s = generate_shapes(stored().seed);
  return s;
}

double cube_mean_root(const std::vector<double>& d) {
  double s = 0;
  for (double x : d) s += x * x * x;
  return std::cbrt(s / d.size());
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

void expect_load_error(const std::string& path, const std::string& what) {
  try {
    load_shapes(path);
    FAIL() << "no error for " << what;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

}  // namespace

TEST(PowderShapes, StoredFileEqualsRegeneration) {
  const ShapeSet& a = stored();
  const ShapeSet& b = regenerated();
  EXPECT_EQ(a.generated_by, b.generated_by);
  EXPECT_NE(a.generated_by.find("spreadlab shapes generate --seed " + std::to_string(a.seed)), std::string::npos);
  ASSERT_EQ(a.classes.size(), b.classes.size());
  for (size_t c = 0; c < a.classes.size(); ++c) {
    ASSERT_EQ(a.classes[c].size(), b.classes[c].size());
    for (size_t i = 0; i < a.classes[c].size(); ++i) {
      const ShapeTemplate &x = a.classes[c][i], &y = b.classes[c][i];
      EXPECT_EQ(x.kind, y.kind);
      ASSERT_EQ(x.spheres.size(), y.spheres.size()) << c << " " << i;
      for (size_t k = 0; k < x.spheres.size(); ++k) {
        EXPECT_NEAR(x.spheres[k].centre.x, y.spheres[k].centre.x, 1e-9);
        EXPECT_NEAR(x.spheres[k].centre.y, y.spheres[k].centre.y, 1e-9);
        EXPECT_NEAR(x.spheres[k].centre.z, y.spheres[k].centre.z, 1e-9);
        EXPECT_NEAR(x.spheres[k].radius, y.spheres[k].radius, 1e-9);
      }
      EXPECT_NEAR(x.dv_over_da, y.dv_over_da, 1e-8);
      EXPECT_NEAR(x.aspect_ratio, y.aspect_ratio, 1e-8);
    }
  }
  // and the text written is what load_shapes reads back
  const ShapeSet c = load_shapes(write_temp("regen.json", shapes_json(b)));
  EXPECT_EQ(shapes_json(c), shapes_json(b));
}

TEST(PowderShapes, CountsAndSphereNumbers) {
  const ShapeSet& s = stored();
  ASSERT_EQ(s.classes.size(), 4u);
  const size_t want[4] = {6, 8, 5, 5};
  std::set<std::string> kinds;
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(s.classes[c].size(), want[c]);
    for (const auto& t : s.classes[c]) {
      EXPECT_GE(t.spheres.size(), 1u);
      EXPECT_LE(t.spheres.size(), 6u);
      kinds.insert(t.kind);
    }
  }
  for (const char* k : {"satellites", "doublet", "elongated"}) EXPECT_TRUE(kinds.count(k)) << k;
}

TEST(PowderShapes, EachTemplateHasUnitDaAtRest) {
  for (const auto& cls : stored().classes)
    for (const auto& t : cls) {
      EXPECT_NEAR(projected_area_diameter(t.spheres), 1.0, 0.01) << t.cls << " " << t.index;
      EXPECT_NEAR(std::sqrt(4 * projected_area(t.spheres) / std::numbers::pi), 1.0, 1e-4);  // stored at rest
    }
}

TEST(PowderShapes, NoSphereUnder5umAtTheSmallestSizeOfItsClass) {
  const ShapeSet& s = stored();
  for (const auto& cls : s.classes)
    for (const auto& t : cls)
      for (const auto& sp : scaled_spheres(s, t.cls, t.index, s.class_edges[t.cls]))
        EXPECT_GE(sp.radius, 5e-6 * (1 - 1e-9)) << t.cls << " " << t.index;
}

TEST(PowderShapes, AspectRatioGrowsWithClassAndSmallerIsRounder) {
  double ar[4] = {}, q[4] = {};
  for (const auto& cls : stored().classes)
    for (const auto& t : cls) {
      ar[t.cls] += t.aspect_ratio / cls.size();
      q[t.cls] += t.dv_over_da / cls.size();
      EXPECT_NEAR(t.aspect_ratio, aspect_ratio(t.spheres), 1e-9);
    }
  for (int c = 1; c < 4; ++c) {
    EXPECT_GT(ar[c], ar[c - 1]) << c;
    EXPECT_LT(q[c], q[c - 1]) << c;
  }
  EXPECT_NEAR(ar[0], 1.05, 0.04);
  EXPECT_NEAR(ar[3], 1.3, 0.08);
}

TEST(PowderShapes, VolumeEquivalentMeanDiameterIs33_4um) {
  const ShapeSet& s = stored();
  const auto clumps = sample_powder(20000, Psd::paper(), s, 99);
  const auto spheres = sample_powder(20000, Psd::paper(), s, 99, ShapeMode::Spheres);
  std::vector<double> dv, dv_sph, da;
  for (size_t i = 0; i < clumps.size(); ++i) {
    const auto& p = clumps[i];
    dv.push_back(s.classes[p.cls][p.shape].dv_over_da * p.d_a);
    ASSERT_EQ(spheres[i].spheres.size(), 1u);
    dv_sph.push_back(2 * spheres[i].spheres[0].radius);
    da.push_back(p.d_a);
  }
  EXPECT_NEAR(cube_mean_root(dv) / 33.4e-6, 1.0, 0.03);
  EXPECT_NEAR(cube_mean_root(dv_sph) / cube_mean_root(dv), 1.0, 1e-12);
  EXPECT_NEAR(cube_mean_root(da), 35.3e-6, 0.5e-6);
}

TEST(PowderShapes, ScalingKeepsSizeAndVolume) {
  const ShapeSet& s = stored();
  for (const auto& cls : s.classes)
    for (const auto& t : cls) {
      const double d = 40e-6;
      const auto sp = scaled_spheres(s, t.cls, t.index, d);
      EXPECT_NEAR(projected_area_diameter(sp) / d, 1.0, 0.01);
      const ClumpTemplate T = make_clump_template(sp);
      const double r = volume_equivalent_sphere(s, t.cls, t.index, d)[0].radius;
      EXPECT_NEAR(4.0 / 3.0 * std::numbers::pi * r * r * r / T.volume, 1.0, 1e-4);
      const ClumpTemplate U = scale_template(make_clump_template(t.spheres), d);
      EXPECT_NEAR(U.volume / T.volume, 1.0, 1e-9);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(U.inertia_per_density[k] / T.inertia_per_density[k], 1.0, 1e-9);
    }
  EXPECT_THROW(scaled_spheres(s, 4, 0, 1e-5), InputError);
  EXPECT_THROW(scaled_spheres(s, 0, 6, 1e-5), InputError);
}

TEST(PowderShapes, SamplePowderIsDeterministicAndFollowsThePsd) {
  const ShapeSet& s = stored();
  const Psd p = Psd::paper();
  const auto a = sample_powder(500, p, s, 5), b = sample_powder(500, p, s, 5), c = sample_powder(500, p, s, 6);
  int differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].d_a, b[i].d_a);
    EXPECT_EQ(a[i].shape, b[i].shape);
    ASSERT_EQ(a[i].spheres.size(), b[i].spheres.size());
    EXPECT_EQ(a[i].spheres[0].radius, b[i].spheres[0].radius);
    differ += a[i].d_a != c[i].d_a;
    EXPECT_EQ(a[i].cls, p.size_class(a[i].d_a));
    EXPECT_GE(a[i].shape, 0);
    EXPECT_LT(a[i].shape, static_cast<int>(s.classes[a[i].cls].size()));
  }
  EXPECT_GT(differ, 490);
}

TEST(PowderShapes, Fines) {
  const ShapeSet& s = stored();
  Psd p = Psd::paper();
  p.fines_fraction = 0.2;
  const int n = 20000;
  const auto pop = sample_powder(n, p, s, 8);
  int fines = 0;
  for (const auto& c : pop)
    if (c.cls == -1) {
      ++fines;
      EXPECT_EQ(c.shape, -1);
      EXPECT_GE(c.d_a, 10e-6);
      EXPECT_LE(c.d_a, 15e-6);
      ASSERT_EQ(c.spheres.size(), 1u);
      EXPECT_DOUBLE_EQ(c.spheres[0].radius, 0.5 * c.d_a);
    }
  EXPECT_NEAR(static_cast<double>(fines) / n, 0.2, 4 * std::sqrt(0.2 * 0.8 / n));
}

TEST(PowderShapes, LoadErrorsNameTheFile) {
  expect_load_error(::testing::TempDir() + "/no_such_shapes.json", "cannot open");
  expect_load_error(write_temp("bad.json", "{ not json"), "not valid JSON");
  std::string text = shapes_json(stored());
  expect_load_error(write_temp("nofmt.json", "{\"seed\": 1}"), "missing key 'format'");
  // a hand edit of a derived value, of one radius
  std::string dv = text;
  const size_t dat = dv.find("\"dv_over_da\":");
  ASSERT_NE(dat, std::string::npos);
  dv.replace(dat + 13, dv.find(",", dat) - dat - 13, "0.5");
  expect_load_error(write_temp("dv.json", dv), "do not match");
  std::string edited = text;
  const size_t at = edited.find("\"spheres\":[[");
  ASSERT_NE(at, std::string::npos);
  const size_t end = edited.find("]", at);
  const size_t comma = edited.rfind(",", end);
  edited.replace(comma + 1, end - comma - 1, "0.3");
  expect_load_error(write_temp("edited.json", edited), "not a unit template at rest");
  std::string neg = text;
  neg.replace(comma + 1, end - comma - 1, "-0.3");
  expect_load_error(write_temp("neg.json", neg), "radius must be > 0");
  std::string cls = text;
  const size_t cat = cls.find("\"class\":0");
  cls.replace(cat, 9, "\"class\":7");
  expect_load_error(write_temp("cls.json", cls), "is not in 0..3");
}

TEST(PowderShapes, EachTemplateIsOneConnectedBody) {
  for (const auto& cls : stored().classes)
    for (const auto& t : cls) {
      const size_t n = t.spheres.size();
      std::vector<int> reached(n, 0);
      std::vector<size_t> todo = {0};
      reached[0] = 1;
      while (!todo.empty()) {
        const size_t i = todo.back();
        todo.pop_back();
        for (size_t j = 0; j < n; ++j)
          if (!reached[j] && norm(t.spheres[i].centre - t.spheres[j].centre) <
                                 0.98 * (t.spheres[i].radius + t.spheres[j].radius)) {
            reached[j] = 1;
            todo.push_back(j);
          }
      }
      for (size_t j = 0; j < n; ++j) EXPECT_TRUE(reached[j]) << t.cls << " " << t.index << " sphere " << j;
    }
}

// Another seed meets the same targets: the generator, not one lucky draw, sets the statistics.
TEST(PowderShapes, AnotherSeedMeetsTheTargets) {
  const ShapeSet s = generate_shapes(7);
  double ar[4] = {};
  for (const auto& cls : s.classes)
    for (const auto& t : cls) {
      ar[t.cls] += t.aspect_ratio / cls.size();
      EXPECT_GE(t.min_radius * s.class_edges[t.cls], 5e-6 * (1 - 1e-9));
    }
  for (int c = 1; c < 4; ++c) EXPECT_GT(ar[c], ar[c - 1]);
  std::vector<double> dv;
  for (const auto& p : sample_powder(20000, Psd::paper(), s, 3)) dv.push_back(s.classes[p.cls][p.shape].dv_over_da * p.d_a);
  EXPECT_NEAR(cube_mean_root(dv) / 33.4e-6, 1.0, 0.03);
}
