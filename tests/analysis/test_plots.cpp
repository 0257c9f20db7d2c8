#include <gtest/gtest.h>

#include <cmath>

#include "engine/analysis/figures.h"
#include "engine/analysis/patch_map.h"
#include "engine/analysis/plots.h"
#include "engine/util/png.h"

using namespace spreadlab::analysis;

namespace {
// Variance of all channel values: 0 for a blank (single-colour) image.
double pixel_variance(const spreadlab::Image& img) {
  double s = 0, s2 = 0;
  for (unsigned char c : img.pixels) s += c, s2 += double(c) * c;
  const double n = static_cast<double>(img.pixels.size());
  return s2 / n - (s / n) * (s / n);
}
}  // namespace

TEST(Png, EncodeDecodeRoundTrip) {
  spreadlab::Image img;
  img.width = 3;
  img.height = 2;
  img.channels = 3;
  for (int i = 0; i < 18; ++i) img.pixels.push_back(static_cast<unsigned char>(i * 13));
  spreadlab::Image back = spreadlab::decode_png(spreadlab::encode_png(img));
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.pixels, img.pixels);
}

TEST(Plots, GnuplotDrawsANonBlankPng) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  PlotSpec s;
  s.title = "test";
  s.xlabel = "x / D";
  s.ylabel = "u_x / U";
  s.series.push_back({"data", {0, 1, 2, 3}, {0, 1, 4, 9}});
  s.functions.push_back({"fit", "x**2"});
  std::string err;
  auto png = render_plot(s, &err);
  ASSERT_TRUE(png.has_value()) << err;
  spreadlab::Image img = spreadlab::decode_png(*png);
  EXPECT_EQ(img.width, 900);
  EXPECT_EQ(img.height, 600);
  EXPECT_GT(pixel_variance(img), 100.0);
}

TEST(Plots, PaperFiguresDrawWithLogScaleAndNoData) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  JamCurve c{1.5, {0.025, 0.075, 0.125}, {100, 20, 0}, {90, 10, 1}, ExpFit{150, 0.03, 2}};
  auto png = render_plot(fig16_jams({c}, true));
  ASSERT_TRUE(png.has_value());
  EXPECT_GT(pixel_variance(spreadlab::decode_png(*png)), 100.0);
  DepositFit f{2.0, 1.0, 0.99, 3};
  png = render_plot(fig12_deposit({1.5, 2.0, 3.0}, {1.0, 2.0, 4.0}, f));
  ASSERT_TRUE(png.has_value());
  EXPECT_GT(pixel_variance(spreadlab::decode_png(*png)), 100.0);
  png = render_plot(fig14_patch_frequency({{3.0, {}}}));  // no patches at all: still a figure
  ASSERT_TRUE(png.has_value());
  EXPECT_GT(pixel_variance(spreadlab::decode_png(*png)), 10.0);
}

TEST(PatchMap, EmptyBinsAreRed) {
  Layer l;
  for (int i = 0; i < 80; ++i)
    for (int m = 0; m < 32; ++m) {
      const double x = 0.25 + 0.5 * i, y = 0.15625 + 0.3125 * m;
      if (x >= 10 && x < 20) continue;
      l.x.push_back(x), l.y.push_back(y), l.z.push_back(0), l.volume.push_back(0.1);
    }
  PatchParams p;
  p.D = 1.0;
  p.gap_over_D = 1.5;
  p.x_from_over_D = 0;
  p.x_to_over_D = 40;
  PatchResult r = analyse_patches(l, p);
  spreadlab::Image img = draw_patch_map(l, r);
  EXPECT_GT(pixel_variance(img), 100.0);
  auto reddish = [&](int x, int y) {
    const unsigned char* px = &img.pixels[(static_cast<size_t>(y) * img.width + x) * 3];
    return px[0] > 180 && px[1] < 160 && px[2] < 160;
  };
  // The layer strip starts 70 px from the left, 44 px from the top; 40 D over 1800 px -> 40 px/D.
  const int ymid = 44 + (img.height - 44 - 64 - 18) / 2;
  EXPECT_TRUE(reddish(70 + 15 * 40, ymid));
  EXPECT_FALSE(reddish(70 + 30 * 40, ymid));
  spreadlab::Image back = spreadlab::decode_png(patch_map_png(l, r));
  EXPECT_EQ(back.width, img.width);
}
