// The size distribution of the powder: inverse CDF, classes, sampled fractions, fines.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/scene/powder.h"
#include "engine/util/errors.h"

using namespace spreadlab;
using namespace spreadlab::powder;

TEST(PowderPsd, InverseCdfHitsTheKnots) {
  const Psd p = Psd::paper();
  EXPECT_DOUBLE_EQ(p.sample(0.0), 15e-6);
  EXPECT_DOUBLE_EQ(p.sample(0.10), 20e-6);
  EXPECT_DOUBLE_EQ(p.sample(0.50), 32e-6);
  EXPECT_DOUBLE_EQ(p.sample(0.90), 45e-6);
  EXPECT_DOUBLE_EQ(p.sample(1.0), 55e-6);
  EXPECT_NEAR(p.sample(0.30), 26e-6, 1e-18);  // halfway between (20, 0.1) and (32, 0.5)
  for (double u = 0; u <= 1.0; u += 0.01) EXPECT_NEAR(p.cdf(p.sample(u)), u, 1e-12);
}

TEST(PowderPsd, SizeClassBounds) {
  const Psd p = Psd::paper();
  EXPECT_EQ(p.size_class(15e-6), 0);
  EXPECT_EQ(p.size_class(24.9e-6), 0);
  EXPECT_EQ(p.size_class(25e-6), 1);
  EXPECT_EQ(p.size_class(35e-6), 2);
  EXPECT_EQ(p.size_class(45e-6), 3);
  EXPECT_EQ(p.size_class(55e-6), 3);
  EXPECT_EQ(p.size_class(14e-6), -1);
  EXPECT_EQ(p.size_class(56e-6), -1);
}

// physics.md gives 26.7, 32.4, 30.8, 10.0 %; the CDF itself gives 26.67, 32.56, 30.77, 10.00 %
// (the stated 32.4 % is a rounding slip: the four then sum to 99.9 %).
TEST(PowderPsd, ExpectedClassFractions) {
  const std::vector<double> f = Psd::paper().class_fractions();
  ASSERT_EQ(f.size(), 4u);
  EXPECT_NEAR(f[0], 0.267, 0.001);
  EXPECT_NEAR(f[1], 0.3256, 0.0001);
  EXPECT_NEAR(f[2], 0.308, 0.001);
  EXPECT_NEAR(f[3], 0.100, 0.001);
  EXPECT_NEAR(f[0] + f[1] + f[2] + f[3], 1.0, 1e-12);
}

TEST(PowderPsd, SampledClassFractionsWithinBinomialTolerance) {
  const Psd p = Psd::paper();
  const std::vector<double> f = p.class_fractions();
  std::mt19937_64 g(12345);
  constexpr int n = 20000;
  std::vector<int> count(4, 0);
  for (int i = 0; i < n; ++i) ++count.at(p.size_class(p.sample(uniform01(g))));
  for (int c = 0; c < 4; ++c) {
    const double sd = std::sqrt(f[c] * (1 - f[c]) / n);
    EXPECT_NEAR(static_cast<double>(count[c]) / n, f[c], 4 * sd) << "class " << c;
  }
}

TEST(PowderPsd, MeanCubeOfProjectedDiameterIs35_3um) {
  const Psd p = Psd::paper();
  double s = 0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double d = p.sample((i + 0.5) / n);
    s += d * d * d;
  }
  EXPECT_NEAR(std::cbrt(s / n), 35.3e-6, 0.05e-6);
}

TEST(PowderPsd, Uniform01IsPlatformIndependent) {
  // the standard fixes mt19937_64's 10000th output of the default seed
  std::mt19937_64 g;
  g.discard(9999);
  EXPECT_EQ(g(), 9981545732273789042ull);
  std::mt19937_64 h;
  h.discard(9999);
  EXPECT_EQ(uniform01(h), static_cast<double>(9981545732273789042ull >> 11) * 0x1.0p-53);
  for (int i = 0; i < 1000; ++i) {
    const double u = uniform01(h);
    EXPECT_TRUE(u >= 0 && u < 1);
  }
}

TEST(PowderPsd, ValidateNamesTheProblem) {
  Psd p = Psd::paper();
  p.F[2] = 0.05;
  try {
    p.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must not decrease"), std::string::npos) << e.what();
  }
  p = Psd::paper();
  p.fines_fraction = 0.1;
  p.fines_min = 20e-6;
  EXPECT_THROW(p.validate(), InputError);
}
