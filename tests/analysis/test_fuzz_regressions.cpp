// CSV reader regressions found by the fuzzers (tests/fuzz/fuzz_layer_csv.cpp, fuzz_flow_csv.cpp)
// and the cli battery (tests/cli/bad_inputs.sh): one-line messages that show the bad value.
#include <gtest/gtest.h>

#include <string>

#include "engine/analysis/flow_csv.h"
#include "engine/analysis/layer_csv.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;
using spreadlab::InputError;

namespace {

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// std::to_string printed a negative clump volume of -9e-14 m^3 as "-0.000000".
TEST(CsvRegressions, NegativeVolumeShowsTheValue) {
  const std::string m = error_of([] { parse_layer_csv("x,y,z,volume\n1e-3,1e-5,1e-5,-9e-14\n", "l.csv"); });
  EXPECT_EQ(m, "l.csv:2: column volume: must be > 0 (m^3), got -9e-14");
}

// A cell or header with control characters (binary files) made a multi-line message.
TEST(CsvRegressions, MessagesStayOneLine) {
  const std::string cell = error_of([] { parse_layer_csv("x,y,z,volume\n1,2\x1b[2J,3,4\n", "l.csv"); });
  EXPECT_EQ(cell, "l.csv:2: column 2 (y): '2\\x1B[2J' is not a number");
  const std::string header = error_of([] { parse_flow_csv(std::string("t_start,\x01\x02,mass\n0,1,2\n"), "f.csv"); });
  EXPECT_EQ(header.find('\x01'), std::string::npos) << header;
  EXPECT_NE(header.find("f.csv:1: missing column t_end"), std::string::npos) << header;
}

TEST(CsvRegressions, HugeHeaderIsCutInTheMessage) {
  const std::string text = "x,y,z," + std::string(100000, 'a') + "\n1,2,3,4\n";
  const std::string m = error_of([&] { parse_layer_csv(text, "l.csv"); });
  EXPECT_NE(m.find("missing column volume"), std::string::npos);
  EXPECT_LT(m.size(), 300u);
}

TEST(CsvRegressions, WindowsOutOfOrderOrOverlappingNameTheLine) {
  EXPECT_NE(error_of([] { parse_flow_csv("t_start,t_end,mass\n1,2,0\n0,1,0\n", "f.csv"); })
                .find("f.csv:3: window out of order"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_flow_csv("t_start,t_end,mass\n0,1,0\n0.5,1.5,0\n", "f.csv"); })
                .find("f.csv:3: window overlaps"),
            std::string::npos);
  // Finite times whose difference overflows to inf: an error or a series, never a crash.
  error_of([] { parse_flow_csv("t_start,t_end,mass\n-1e308,1e308,0\n1e308,1.7e308,0\n", "f.csv"); });
}
