// bed_waves: runs that share an uncached bed never start together (one pours, the rest load it).
#include <gtest/gtest.h>

#include "engine/gap/bed_waves.h"

using spreadlab::gap::bed_waves;

TEST(BedWaves, FirstRunOfEachUncachedBedGoesFirstTheOthersAfter) {
  // seeds a, b at three gaps each (the self-test's truth batch), a run without a shared bed,
  // and a run whose bed is cached already
  const std::vector<std::string> keys{"a", "a", "a", "b", "b", "b", "", "c"};
  const std::vector<bool> cached{false, false, false, false, false, false, false, true};
  const auto w = bed_waves(keys, cached);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0], (std::vector<size_t>{0, 3, 6, 7}));
  EXPECT_EQ(w[1], (std::vector<size_t>{1, 2, 4, 5}));
}

TEST(BedWaves, NoSharedBedIsOneWave) {
  const auto w = bed_waves({"a", "b", ""}, {false, false, false});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].size(), 3u);
  EXPECT_TRUE(bed_waves({}, {}).empty());
  // every bed cached: all at once
  EXPECT_EQ(bed_waves({"a", "a"}, {true, true}).size(), 1u);
}
