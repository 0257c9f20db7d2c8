#include <gtest/gtest.h>

#include <string>

#include "engine/analysis/csv.h"
#include "engine/analysis/flow_csv.h"
#include "engine/analysis/layer_csv.h"
#include "engine/util/errors.h"

using namespace spreadlab::analysis;
using spreadlab::InputError;

namespace {
// The message of the InputError that f throws ("" when none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Csv, ReadsRequiredAndOptionalColumnsSkippingCommentsAndCrlf) {
  auto t = parse_csv("\xEF\xBB\xBF# a comment\r\nx, y ,label\r\n1,2,abc\r\n\r\n3.5,-4e-3,def\r\n", "f.csv",
                     CsvSpec{{"x", "y"}, {"z"}, false});
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.col("x")[1], 3.5);
  EXPECT_DOUBLE_EQ(t.col("y")[1], -4e-3);
  EXPECT_FALSE(t.has("z"));
  EXPECT_EQ(t.line[1], 5);
}

TEST(Csv, MissingColumnNamesFileLineAndColumn) {
  std::string m = error_of([] { parse_layer_csv("x,y,volume\n1,2,3\n", "layer.csv"); });
  EXPECT_NE(m.find("layer.csv:1:"), std::string::npos) << m;
  EXPECT_NE(m.find("missing column z"), std::string::npos) << m;
}

TEST(Csv, NonNumericCellNamesLineAndColumn) {
  std::string m = error_of([] { parse_layer_csv("x,y,z,volume\n1,2,3,4\n1,abc,3,4\n", "layer.csv"); });
  EXPECT_NE(m.find("layer.csv:3: column 2 (y)"), std::string::npos) << m;
  EXPECT_NE(m.find("not a number"), std::string::npos) << m;
}

TEST(Csv, NanAndInfAreErrors) {
  std::string m = error_of([] { parse_layer_csv("x,y,z,volume\n1,2,3,nan\n", "layer.csv"); });
  EXPECT_NE(m.find("layer.csv:2: column 4 (volume)"), std::string::npos) << m;
  EXPECT_NE(m.find("not finite"), std::string::npos) << m;
  EXPECT_NE(error_of([] { parse_layer_csv("x,y,z,volume\ninf,2,3,1\n", "l.csv"); }).find("l.csv:2"),
            std::string::npos);
}

TEST(Csv, EmptyFileAndWrongCellCount) {
  EXPECT_NE(error_of([] { parse_layer_csv("", "layer.csv"); }).find("layer.csv: empty file"), std::string::npos);
  EXPECT_NE(error_of([] { parse_layer_csv("\n# only comments\n", "layer.csv"); }).find("empty file"),
            std::string::npos);
  std::string m = error_of([] { parse_layer_csv("x,y,z,volume\n1,2,3\n", "layer.csv"); });
  EXPECT_NE(m.find("layer.csv:2: 3 cells"), std::string::npos) << m;
  EXPECT_NE(error_of([] { parse_flow_csv("t_start,t_end,mass\n", "flow.csv"); }).find("flow.csv:1: no data rows"),
            std::string::npos);
}

TEST(Csv, HeaderOnlyLayerIsAnEmptyLayer) {
  Layer l = parse_layer_csv("x,y,z,volume\n", "layer.csv");
  EXPECT_EQ(l.size(), 0u);
}

TEST(Csv, LayerValueChecks) {
  EXPECT_NE(error_of([] { parse_layer_csv("x,y,z,volume\n1,2,3,0\n", "layer.csv"); }).find("layer.csv:2"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_layer_csv("x,y,z,volume,class\n1,2,3,1,1.5\n", "layer.csv"); }).find("class"),
            std::string::npos);
  Layer l = parse_layer_csv("x,y,z,volume,class,d_v\n1,2,3,1,2,0.5\n", "layer.csv");
  ASSERT_TRUE(l.has_class());
  EXPECT_DOUBLE_EQ(l.cls[0], 2);
  EXPECT_DOUBLE_EQ(l.d_v[0], 0.5);
}

TEST(FlowCsv, WindowsOutOfOrderOverlappingOrWithHolesAreErrors) {
  const std::string h = "t_start,t_end,mass\n";
  std::string m = error_of([&] { parse_flow_csv(h + "0,1,0\n1,2,0\n1.5,2.5,0\n", "flow.csv"); });
  EXPECT_NE(m.find("flow.csv:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("overlaps"), std::string::npos) << m;
  m = error_of([&] { parse_flow_csv(h + "0,1,0\n1,2,0\n0,1,0\n", "flow.csv"); });
  EXPECT_NE(m.find("flow.csv:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("out of order"), std::string::npos) << m;
  m = error_of([&] { parse_flow_csv(h + "0,1,0\n1,2,0\n3,4,0\n", "flow.csv"); });
  EXPECT_NE(m.find("flow.csv:4: hole"), std::string::npos) << m;
  m = error_of([&] { parse_flow_csv(h + "0,1,0\n1,1,0\n", "flow.csv"); });
  EXPECT_NE(m.find("flow.csv:3: t_end"), std::string::npos) << m;
  m = error_of([&] { parse_flow_csv(h + "0,1,-1\n", "flow.csv"); });
  EXPECT_NE(m.find("flow.csv:2: column mass"), std::string::npos) << m;
  m = error_of([&] { parse_flow_csv("t_start,mass\n0,1\n", "flow.csv"); });
  EXPECT_NE(m.find("flow.csv:1: missing column t_end"), std::string::npos) << m;
}

TEST(FlowCsv, RestrictKeepsWholeWindowsInside) {
  FlowSeries f = parse_flow_csv("t_start,t_end,mass\n0,1,0\n1,2,1\n2,3,2\n3,4,3\n", "flow.csv");
  FlowSeries r = restrict_flow(f, 1.0, 3.0);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_DOUBLE_EQ(r.mass[0], 1);
  EXPECT_DOUBLE_EQ(r.mass[1], 2);
}
