// The fast tier's case is sized so that the blade has a heap to push: the clumps poured into
// the pour region stand taller than every gap the self-test uses (at the scene's own 10 D x
// 12 D region the 150 clumps made a bed under 1 D thick, below every gap, and the blade
// skimmed it). And the self-test's default design: two calibration gaps, the third withheld.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/gap/selftest.h"
#include "engine/gap/simulator.h"
#include "engine/scene/spreading_case.h"
#include "tests/gap/fast_scene.h"

using namespace spreadlab;


TEST(Fidelity, FastTierPoursAHeapTallerThanEverySelftestGap) {
  const scene::Scene s = fast_ci_scene();
  const Model m = scene::build_model(s, scene::sample_case_powder(s));
  double v = 0;
  for (const auto& t : m.types) v += t.shape.volume;
  const double D = s.num("powder.D");
  const double area = s.num("bed.heap_length_over_D") * s.num("domain.width_over_D") * D * D;
  // the column the solid volume fills in the pour region at a loose random packing of 0.55
  const double h_over_D = v / (0.55 * area) / D;
  const gap::SelftestOptions o;
  for (double g : o.gaps) EXPECT_GT(h_over_D, g) << "column " << h_over_D << " D";
  // and the region at the scene's own size would not have been (the regression this guards)
  const double area_scene = 12.0 * 10.0 * D * D;
  EXPECT_LT(v / (0.55 * area_scene) / D, 1.5);
}

TEST(Fidelity, SelftestDefaultCalibratesOnTwoGapsAndWithholdsTheThird) {
  const gap::SelftestOptions o;
  ASSERT_EQ(o.gaps.size(), 3u);
  const double held = o.gaps.back();
  int below = 0, above = 0;
  for (size_t i = 0; i + 1 < o.gaps.size(); ++i) (o.gaps[i] < held ? below : above)++;
  // the withheld gap lies between the calibration gaps: a prediction inside the fitted range
  EXPECT_EQ(below, 1);
  EXPECT_EQ(above, 1);
}
