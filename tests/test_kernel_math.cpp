// The kernel's elementary functions against libm, and its uniforms and normals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../mc/src/kernel_math.hpp"
#include "mmrel/mc/stream.hpp"

namespace mmrel::mc {
namespace {

TEST(KernelMath, SinCosWithinTwoUlpOfLibm) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> wide(-200.0, 200.0), small(-1e-3, 1e-3);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 ? wide(rng) : small(rng);
    double s, c;
    detail::sincos(x, s, c);
    // Compare in absolute terms scaled by 1 (sin and cos are bounded): 2 ulp of 1 plus relative 2 ulp.
    EXPECT_NEAR(s, std::sin(x), 4e-16 + 4.5e-16 * std::abs(std::sin(x))) << x;
    EXPECT_NEAR(c, std::cos(x), 4e-16 + 4.5e-16 * std::abs(std::cos(x))) << x;
    worst = std::max(worst, std::abs(s - std::sin(x)));
  }
  double s0, c0;
  detail::sincos(0.0, s0, c0);
  EXPECT_EQ(s0, 0.0);
  EXPECT_EQ(c0, 1.0);
  EXPECT_LT(worst, 5e-16);
}

TEST(KernelMath, LogWithinTwoUlpOfLibm) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200000; ++i) {
    const double u = CounterStream::openClosedUniform(rng());
    EXPECT_NEAR(detail::logPositive(u), std::log(u), 4.5e-16 * std::abs(std::log(u)) + 1e-300) << u;
  }
  EXPECT_EQ(detail::logPositive(1.0), 0.0);
  EXPECT_NEAR(detail::logPositive(0x1.0p-52), -52 * std::log(2.0), 1e-13);
}

TEST(KernelMath, BoxMullerMomentsAndTails) {
  CounterStream stream(7, 2);
  const int n = 1'000'000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond3 = 0;
  for (int i = 0; i < n; ++i) {
    const double u1 =
        2.0 - std::bit_cast<double>((stream.bits(stream.counter(i, 0)) >> 12) | 0x3FF0000000000000ULL);
    const double u2 =
        2.0 - std::bit_cast<double>((stream.bits(stream.counter(i, 1)) >> 12) | 0x3FF0000000000000ULL);
    double z1, z2;
    detail::boxMuller(u1, u2, z1, z2);
    for (double z : {z1, z2}) {
      sum += z;
      sum2 += z * z;
      sum4 += z * z * z * z;
      beyond3 += std::abs(z) > 3.0;
    }
  }
  const double m = 2.0 * n;
  EXPECT_NEAR(sum / m, 0.0, 4 / std::sqrt(m));          // sd of the mean 1/sqrt(m)
  EXPECT_NEAR(sum2 / m, 1.0, 4 * std::sqrt(2.0 / m));   // var of z^2 is 2
  EXPECT_NEAR(sum4 / m, 3.0, 4 * std::sqrt(96.0 / m));  // var of z^4 is 105 - 9
  const double p3 = std::erfc(3 / std::sqrt(2.0));
  EXPECT_NEAR(beyond3 / m, p3, 4 * std::sqrt(p3 * (1 - p3) / m));
}

TEST(CounterStream, PureFunctionOfSeedSampleAndDimension) {
  const CounterStream a(5, 10), b(5, 10), c(6, 10);
  EXPECT_EQ(a.bits(a.counter(123456789, 3)), b.bits(b.counter(123456789, 3)));
  EXPECT_NE(a.bits(a.counter(123456789, 3)), c.bits(c.counter(123456789, 3)));
  EXPECT_NE(a.bits(a.counter(1, 3)), a.bits(a.counter(1, 4)));
}

}  // namespace
}  // namespace mmrel::mc
