// The kernel's elementary functions against libm, and its uniforms and normals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "mmrel/mc/engine/detail/kernel_math.hpp"
#include "mmrel/mc/engine/detail/stream.hpp"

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

// The error of a double result against a long double reference, in units in the last place of the
// reference rounded to double (long double carries 11 more bits, so the reference's own error is
// below 0.001 ulp).
double ulpError(double value, long double reference) {
  const double rounded = static_cast<double>(reference);
  if (rounded == 0.0) return value == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  const double ulp = std::nextafter(std::abs(rounded), INFINITY) - std::abs(rounded);
  return static_cast<double>(std::abs(static_cast<long double>(value) - reference) / ulp);
}

// Every uniform the kernel can draw is k 2^-52, k = 1..2^52: random ones, and the edges of the
// reductions (multiples of 1/8, 1/4 and 1, powers of two down to 2^-52).
std::vector<double> kernelUniforms(int random_count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> u;
  for (int i = 0; i < random_count; ++i)
    u.push_back(2.0 - std::bit_cast<double>((rng() >> 12) | 0x3FF0000000000000ULL));
  for (int k = 0; k <= 8; ++k) {
    double x = k / 8.0;
    for (int step = 0; step < 64; ++step) {
      if (x > 0.0 && x <= 1.0) u.push_back(x);
      x = std::nextafter(x, k < 4 ? 0.0 : 1.0);
    }
    x = k / 8.0;
    for (int step = 0; step < 64; ++step) {
      x = std::nextafter(x, k < 4 ? 1.0 : 0.0);
      if (x > 0.0 && x <= 1.0) u.push_back(std::round(x * 0x1.0p52) * 0x1.0p-52);
    }
  }
  for (int e = 0; e <= 52; ++e) u.push_back(std::ldexp(1.0, -e));
  for (int k = 1; k <= 4096; ++k) u.push_back(k * 0x1.0p-52);
  return u;
}

// sin and cos of 2 pi u, reduced exactly in long double: u = k/4 + r, then a quarter turn per k.
void referenceSinCosTwoPi(double u, long double& s, long double& c) {
  const long double two_pi = 6.283185307179586476925286766559L;
  const long double k = std::nearbyint(4.0L * u);
  const long double r = u - k / 4.0L;  // exact
  const long double sr = std::sin(two_pi * r), cr = std::cos(two_pi * r);
  switch (static_cast<int>(k) % 4) {
    case 0:
      s = sr, c = cr;
      break;
    case 1:
      s = cr, c = -sr;
      break;
    case 2:
      s = -sr, c = -cr;
      break;
    default:
      s = -cr, c = sr;
      break;
  }
}

// The Box-Muller angle over the uniforms of (0, 1]: measured largest error 1.004 ulp (sin) and 1.013 ulp
// (cos); the bound 1.05 is the final rounding (0.5) plus the polynomial's and the rounded r^2's share.
// (The previous kernel's sincos(2 pi u) had errors up to 6.3 x 2^-53 absolute, 6e5 ulp near sin = 0.)
TEST(KernelMath, SinCosTwoPiWithinOnePointZeroFiveUlpOverTheUniformsDomain) {
  double worst_sin = 0.0, worst_cos = 0.0;
  for (double u : kernelUniforms(2'000'000, 3)) {
    double s, c;
    detail::sincosTwoPi(u, s, c);
    long double rs, rc;
    referenceSinCosTwoPi(u, rs, rc);
    worst_sin = std::max(worst_sin, ulpError(s, rs));
    worst_cos = std::max(worst_cos, ulpError(c, rc));
  }
  EXPECT_LT(worst_sin, 1.05);
  EXPECT_LT(worst_cos, 1.05);
  double s, c;
  detail::sincosTwoPi(1.0, s, c);  // a full turn, exactly
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  detail::sincosTwoPi(0.25, s, c);
  EXPECT_EQ(s, 1.0);
  EXPECT_EQ(c, 0.0);
  std::printf("sincosTwoPi: largest error %.3f ulp (sin), %.3f ulp (cos)\n", worst_sin, worst_cos);
}

// The kernel's uniforms and, beyond them, positive normal doubles of every binade: measured largest
// error 1.02 ulp on the uniforms and 1.25 ulp over every binade (the previous kernel's: 1.43 ulp on
// the uniforms).
TEST(KernelMath, LogWithinOnePointThreeUlpOverItsDomain) {
  std::vector<double> x = kernelUniforms(2'000'000, 4);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> exponent(-1021, 1023);
  for (int i = 0; i < 500'000; ++i)
    x.push_back(std::ldexp(1.0 + static_cast<double>(rng() >> 12) * 0x1.0p-52, exponent(rng)));
  for (double b : {std::sqrt(0.5), std::sqrt(2.0), 1.0, 2.0, 0.5})
    for (int step = -32; step <= 32; ++step) x.push_back(b + step * 0x1.0p-53);
  double worst = 0.0;
  for (double v : x)
    worst = std::max(worst, ulpError(detail::logPositive(v), std::log(static_cast<long double>(v))));
  EXPECT_LT(worst, 1.3);
  EXPECT_EQ(detail::logPositive(1.0), 0.0);
  std::printf("logPositive: largest error %.3f ulp\n", worst);
}

// A joint's angle theta0 + zeta, |zeta| <= 1/8, from the nominal angle's sin and cos (themselves from
// detail::sincos): absolute error measured in units of 2^-53, beside that of the full sincos of the
// rounded sum theta0 + zeta, which the kernel computed before: measured 1.98 against 8.16.
TEST(KernelMath, ShiftedSinCosAsAccurateAsTheFullOne) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> angle(-12.0, 12.0), small(-detail::kSmallAngle, detail::kSmallAngle);
  double worst = 0.0, worst_full = 0.0;
  for (int i = 0; i < 1'000'000; ++i) {
    const double theta0 = angle(rng);
    const double zeta = i % 3 == 0 ? small(rng) * 1e-6 : (i % 3 == 1 ? small(rng) : detail::kSmallAngle);
    double s0, c0, s, c, sf, cf;
    detail::sincos(theta0, s0, c0);
    detail::sincosShifted(s0, c0, zeta, s, c);
    detail::sincos(theta0 + zeta, sf, cf);
    const long double exact = static_cast<long double>(theta0) + zeta;
    const long double rs = std::sin(exact), rc = std::cos(exact);
    auto error = [](double v, long double r) { return static_cast<double>(std::abs(v - r) * 0x1.0p53L); };
    worst = std::max({worst, error(s, rs), error(c, rc)});
    worst_full = std::max({worst_full, error(sf, rs), error(cf, rc)});
  }
  EXPECT_LT(worst, 2.0);
  EXPECT_LE(worst, worst_full);
  double s, c;
  detail::sincosShifted(0.6, 0.8, 0.0, s, c);  // zero zeta returns the nominal values exactly
  EXPECT_EQ(s, 0.6);
  EXPECT_EQ(c, 0.8);
  std::printf("sincosShifted: largest error %.3f x 2^-53 (the full sincos of the rounded sum: %.3f)\n", worst,
              worst_full);
}

// The tails: u1 = k 2^-52 for k up to 4096 gives |z| from 8.49 down to 7.4. Each normal against the
// long double Box-Muller of the same uniforms. The bound is the sum of its parts: the radius within
// 1 ulp (half of the log's 1 ulp, and sqrt's rounding), sin or cos within 1 ulp, the product's rounding.
// Measured: 2.03 ulp.
TEST(KernelMath, BoxMullerTailsWithinTwoAndAHalfUlp) {
  std::mt19937_64 rng(7);
  double worst = 0.0, deepest = 0.0;
  for (int k = 1; k <= 4096; ++k) {
    const double u1 = k * 0x1.0p-52;
    for (int j = 0; j < 16; ++j) {
      const double u2 = 2.0 - std::bit_cast<double>((rng() >> 12) | 0x3FF0000000000000ULL);
      double z1, z2;
      detail::boxMuller(u1, u2, z1, z2);
      long double rs, rc;
      referenceSinCosTwoPi(u2, rs, rc);
      const long double radius = std::sqrt(-2.0L * std::log(static_cast<long double>(u1)));
      worst = std::max({worst, ulpError(z1, radius * rc), ulpError(z2, radius * rs)});
      deepest = std::max({deepest, std::abs(z1), std::abs(z2)});
    }
  }
  EXPECT_LT(worst, 2.5);
  EXPECT_GT(deepest, 8.0);
  std::printf("boxMuller tails: largest error %.3f ulp, deepest |z| %.3f\n", worst, deepest);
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
