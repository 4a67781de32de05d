#include "mmrel/core/normal/normal.hpp"

#include <cmath>
#include <string>

#include <boost/math/policies/policy.hpp>
#include <boost/math/special_functions/erf.hpp>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

// erfc in double arithmetic (Boost's default promotes to long double, 8x slower for no gain here).
using DoublePolicy = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

// sqrt(1/2) = kSqrtHalf + kSqrtHalfLow to ~1e-33.
constexpr double kSqrtHalf = 0.70710678118654752440084436210484903928;
constexpr double kSqrtHalfLow = -4.8336466567264530277e-17;
constexpr double kTwoOverSqrtPi = 1.128379167095512573896159;
constexpr double kInvSqrtTwoPi = 0.398942280401432677939946059934381868;
constexpr double kSqrtTwoPi = 2.506628274631000502415765;
constexpr double kExpMinus704 = 1.8058627513522667305e-306;
constexpr long double kSqrtTwo = 1.41421356237309504880168872420969808L;

// Below this the lower tail comes from the asymptotic series; below kZeroBelow Phi rounds to 0
// (Phi(-38.5) = 2.5e-324 is half the smallest subnormal).
constexpr double kSeriesBelow = -37.0;
constexpr double kZeroBelow = -38.5;

void requireNotNan(double x, const char* function, const char* argument) {
  if (std::isnan(x)) {
    throw InputError(std::string(function) + ": " + argument + " must not be NaN, got " + formatValue(x));
  }
}

void requireProbability(double p, const char* function, const char* argument) {
  if (!(p > 0.0 && p < 1.0)) {
    throw InputError(std::string(function) + ": " + argument + " must be in (0, 1), got " + formatValue(p));
  }
}

// Phi(x) for x < -37: phi(x) / |x| (1 + sum_n (-1)^n (2n-1)!! / x^(2n)) (the 11th term is below 1e-22).
// exp(-x^2 / 2) is taken as exp(704 - x^2 / 2) exp(-704) with x^2 = hi + lo exactly (704 - hi / 2 is
// exact), so the only rounding below the normal range is the last multiplication.
double farLowerTail(double x) {
  const double t = -x;
  const double hi = t * t;
  const double lo = std::fma(t, t, -hi);
  const double u = 1.0 / hi;
  double term = 1.0, series = 1.0;
  for (int n = 1; n <= 10; ++n) {
    term *= -(2.0 * n - 1.0) * u;
    series += term;
  }
  return std::exp(704.0 - 0.5 * hi) * (1.0 - 0.5 * lo) * series / (t * kSqrtTwoPi) * kExpMinus704;
}

// Phi(x) = erfc(-x / sqrt 2) / 2, x not NaN. Rounding -x / sqrt 2 to z would perturb the result by up to
// 2 z ulp(z) relative (2e-13 at x = -37); the rounding error r is recovered exactly and applied to first
// order, erfc(z + r) = erfc(z) - 2 / sqrt(pi) exp(-z^2) r.
double lowerTail(double x) {
  if (x < kSeriesBelow) return x < kZeroBelow ? 0.0 : farLowerTail(x);
  if (x == INFINITY) return 1.0;
  const double z = -x * kSqrtHalf;
  const double r = std::fma(-x, kSqrtHalf, -z) - x * kSqrtHalfLow;
  return 0.5 * (boost::math::erfc(z, DoublePolicy()) - kTwoOverSqrtPi * std::exp(-z * z) * r);
}

// Phi^{-1}(p) for p in (0, 1), every argument of erf_inv / erfc_inv exact in double.
double quantile(double p) {
  if (p < 0.25) return static_cast<double>(-kSqrtTwo * boost::math::erfc_inv(2.0L * p));
  if (p > 0.75)
    return static_cast<double>(kSqrtTwo * boost::math::erfc_inv(2.0L * (1.0 - p)));  // 1 - p exact
  return static_cast<double>(kSqrtTwo * boost::math::erf_inv(static_cast<long double>(2.0 * p - 1.0)));
}

}  // namespace

double normalPdf(double x) {
  requireNotNan(x, "normalPdf", "x");
  if (std::fabs(x) > 40.0) return 0.0;  // exp(-800) underflows; also keeps x * x finite
  // x^2 = hi + lo exactly; exp(-hi / 2) exp(-lo / 2) keeps the relative error at a few ulp for large |x|.
  const double hi = x * x;
  const double lo = std::fma(x, x, -hi);
  return kInvSqrtTwoPi * std::exp(-0.5 * hi) * (1.0 - 0.5 * lo);
}

double normalCdf(double x) {
  requireNotNan(x, "normalCdf", "x");
  return lowerTail(x);
}

double normalSf(double x) {
  requireNotNan(x, "normalSf", "x");
  return lowerTail(-x);
}

double normalQuantile(double p) {
  requireProbability(p, "normalQuantile", "p");
  return quantile(p);
}

double normalSfQuantile(double q) {
  requireProbability(q, "normalSfQuantile", "q");
  return 0.0 - quantile(q);  // 0.0 - keeps the median at +0
}

}  // namespace mmrel
