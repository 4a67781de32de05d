#pragma once
// The standard normal distribution, accurate in relative terms far into both tails.
//
// normalCdf and normalSf are erfc(-x / sqrt 2) / 2 with the rounding error of -x / sqrt 2 compensated,
// and the asymptotic series below x = -37, so Phi(-37) = 5.7e-300 carries full double precision (a few
// ulp) and Phi(-38) = 2.9e-316 is the nearest subnormal double, not 0. The quantiles use Boost.Math's
// erf_inv / erfc_inv on an argument that is exact in double, so they are accurate for p down to 2.2e-308
// (the smallest normal double) and for 1 - p tiny. Every function throws InputError naming the argument for
// NaN or an out-of-range value.

namespace mmrel {

/// phi(x) = exp(-x^2 / 2) / sqrt(2 pi). phi(+-inf) = 0.
double normalPdf(double x);

/// Phi(x) = P(X <= x), relatively accurate in the lower tail. Phi(-inf) = 0, Phi(+inf) = 1.
double normalCdf(double x);

/// 1 - Phi(x) = Phi(-x), relatively accurate in the upper tail. Sf(-inf) = 1, Sf(+inf) = 0.
double normalSf(double x);

/// Phi^{-1}(p) for p in (0, 1).
double normalQuantile(double p);

/// The x with 1 - Phi(x) = q, for q in (0, 1): -Phi^{-1}(q), accurate for tiny q.
double normalSfQuantile(double q);

}  // namespace mmrel
