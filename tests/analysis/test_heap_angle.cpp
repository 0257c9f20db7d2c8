// A10 (engine/analysis/heap_angle.cpp): heap_angle.csv is read, restricted to the analysed
// window and averaged; a value that is not an angle is an error naming the file and line.
#include <gtest/gtest.h>

#include "engine/analysis/heap_angle.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;

TEST(HeapAngle, MeanAndSpreadOverTheSamplesInTheWindow) {
  const std::string csv =
      "t,angle_deg,crest_over_D,toe_over_D,bins\n"
      "0.1,50,9,20,8\n"
      "0.2,30,10,22,9\n"
      "0.3,34,12,24,10\n"
      "0.4,32,11,23,9\n"
      "0.5,70,3,4,3\n";
  const HeapAngleSeries all = parse_heap_angle_csv(csv, "heap_angle.csv");
  ASSERT_EQ(all.size(), 5u);
  const HeapAngleResult r = analyse_heap_angle(restrict_heap_angle(all, 0.15, 0.45));
  EXPECT_EQ(r.samples, 3u);
  EXPECT_NEAR(r.mean_deg, 32.0, 1e-12);
  EXPECT_NEAR(r.sd_deg, 2.0, 1e-12);
  EXPECT_NEAR(r.crest_over_D, 11.0, 1e-12);
  EXPECT_NEAR(r.toe_over_D, 23.0, 1e-12);
  EXPECT_EQ(heap_angle_json(r)["samples"], 3);
  EXPECT_EQ(analyse_heap_angle(restrict_heap_angle(all, 1, 2)).samples, 0u);
}

TEST(HeapAngle, NotAnAngleIsAnErrorWithFileAndLine) {
  try {
    parse_heap_angle_csv("t,angle_deg,crest_over_D,toe_over_D\n0.1,30,9,20\n0.2,95,9,20\n", "h.csv");
    FAIL() << "no error";
  } catch (const spreadlab::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("h.csv:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("angle_deg"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_heap_angle_csv("t,angle_deg,crest_over_D\n0.1,30,9\n", "h.csv"), spreadlab::InputError);
}
