#pragma once
// Elementary functions for the batched kernel, written so that GCC vectorizes the loops that call
// them (branch-free, always inlined) and so that every result is bit-identical on any instruction
// set: only IEEE basic operations and std::fma (correctly rounded), evaluated in a fixed order
// (the kernel's translation unit is compiled with -ffp-contract=off). Accuracy: about 1 ulp, like libm;
// tests/mc/engine/test_kernel_math.cpp measures each function's largest error against long double
// over its domain. The polynomials' coefficients come from kernel_math_fit.py (mpmath Chebyshev fits).
#include <bit>
#include <cmath>
#include <cstdint>

#define MMREL_ALWAYS_INLINE inline __attribute__((always_inline))

namespace mmrel::mc::detail {

/// c[0] + c[1] t + ... + c[N-1] t^(N-1) by Horner's rule, unrolled so that the loops that call it
/// vectorize.
template <int N>
MMREL_ALWAYS_INLINE double polynomial(double t, const double (&c)[N]) {
  double p = c[N - 1];
#pragma GCC unroll 16
  for (int i = N - 2; i >= 0; --i) p = std::fma(p, t, c[i]);
  return p;
}

/// sin x and cos x from sin r and cos r, x = r + k pi/2 with k mod 4 in the low bits of `quadrant`.
MMREL_ALWAYS_INLINE void turnByQuadrants(std::uint64_t quadrant, double sin_r, double cos_r, double& s,
                                         double& c) {
  const bool swap = (quadrant & 1) != 0;
  const double s0 = swap ? cos_r : sin_r;
  const double c0 = swap ? sin_r : cos_r;
  s = (quadrant & 2) != 0 ? -s0 : s0;
  c = ((quadrant + 1) & 2) != 0 ? -c0 : c0;
}

// Taylor coefficients of sin and cos on [-pi/4, pi/4] (truncation below 1e-19 relative), as
// polynomials in -r^2: 1/3!, 1/5!, ..., 1/17! and 1/4!, 1/6!, ..., 1/18!.
inline constexpr double kSinTaylor[8] = {1.0 / 6,
                                         1.0 / 120,
                                         1.0 / 5040,
                                         1.0 / 362880,
                                         1.0 / 39916800,
                                         1.0 / 6227020800.0,
                                         1.0 / 1307674368000.0,
                                         1.0 / 355687428096000.0};
inline constexpr double kCosTaylor[8] = {1.0 / 24,
                                         1.0 / 720,
                                         1.0 / 40320,
                                         1.0 / 3628800,
                                         1.0 / 479001600,
                                         1.0 / 87178291200.0,
                                         1.0 / 20922789888000.0,
                                         1.0 / 6402373705728000.0};

// pi/2 in three parts, the first two with trailing zero bits so that k * part is exact for |k| < 2^20.
inline constexpr double kPio2Hi = 1.57079632673412561417e+00;   // 33 bits
inline constexpr double kPio2Mid = 6.07710050630396597660e-11;  // next 33 bits
inline constexpr double kPio2Lo = 2.02226624879595063154e-21;
inline constexpr double kTwoOverPi = 6.36619772367581382433e-01;
inline constexpr double kRoundMagic = 6755399441055744.0;  // 1.5 * 2^52: x + magic - magic rounds to nearest

/// sin and cos of x for |x| < 2^20 (Cody-Waite reduction by pi/2, Taylor polynomials on [-pi/4, pi/4]).
MMREL_ALWAYS_INLINE void sincos(double x, double& s, double& c) {
  const double shifted = std::fma(x, kTwoOverPi, kRoundMagic);
  const double k = shifted - kRoundMagic;
  const std::uint64_t quadrant = std::bit_cast<std::uint64_t>(shifted);  // low bits hold k mod 2^51
  double r = std::fma(-k, kPio2Hi, x);
  r = std::fma(-k, kPio2Mid, r);
  r = std::fma(-k, kPio2Lo, r);
  const double z = r * r;
  const double sin_r = std::fma(-(r * z), polynomial(-z, kSinTaylor), r);  // r - r^3/3! + ...
  const double cos_r =
      std::fma(z * z, polynomial(-z, kCosTaylor), std::fma(-0.5, z, 1.0));  // 1 - r^2/2 + ...
  turnByQuadrants(quadrant, sin_r, cos_r, s, c);
}

inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 with 21 trailing zero bits
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;
inline constexpr std::uint64_t kSqrtHalfBits = 0x3FE6A09E667F3BCDULL;  // sqrt(1/2)
// atanh(s) / s = 1 + z Q(z), z = s^2 in [0, 0.02944]: fit error 4.6e-18 relative to log m.
inline constexpr double kLogAtanh[7] = {0x1.5555555555558p-2, 0x1.99999999952e2p-3, 0x1.2492492df148dp-3,
                                        0x1.c71c62e5800a1p-4, 0x1.7462b4ab2ef6bp-4, 0x1.39fe606542ddep-4,
                                        0x1.2b584aae78a57p-4};

/// Natural logarithm of a normal positive double (the kernel calls it on uniforms in (0, 1]):
/// x = m 2^e with m in [sqrt(1/2), sqrt(2)), found in integer arithmetic (no compare, no int64 to
/// double conversion, so that AVX2 vectorizes it too). With f = m - 1 (exact) and s = f / (2 + f),
/// log m = 2 atanh(s) = f - s (f - 2 s^2 Q(s^2)), Q(z) = (atanh(s) / s - 1) / z, because 2s = f - s f:
/// the rounded division enters only the correction, and e ln 2 + f is formed before it.
MMREL_ALWAYS_INLINE double logPositive(double x) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  const std::uint64_t shifted = bits - kSqrtHalfBits;  // the exponent e in the top 12 bits, two's complement
  const std::uint64_t exponent_bits = shifted & 0xFFF0000000000000ULL;
  const double m = std::bit_cast<double>(bits - exponent_bits);
  // e + 1024 >= 0 for every positive double: its bits OR-ed into 2^52 give the double 2^52 + e + 1024.
  const std::uint64_t biased = (shifted + (std::uint64_t{1024} << 52)) >> 52;
  const double e = std::bit_cast<double>(biased | 0x4330000000000000ULL) - (0x1.0p52 + 1024.0);
  const double f = m - 1.0;
  const double s = f / (m + 1.0);
  const double z = s * s;
  const double inner = std::fma(-(z + z), polynomial(z, kLogAtanh), f);  // f - 2 z Q(z)
  const double high = std::fma(e, kLn2Hi, f);                            // e ln2_hi is exact
  const double low = std::fma(s, inner, -(e * kLn2Lo));
  return high - low;
}

inline constexpr double kTwoPiHi = 0x1.921fb54442d18p+2;  // 2 pi = kTwoPiHi + kTwoPiLo
inline constexpr double kTwoPiLo = 0x1.1a62633145c07p-52;
// sin(2 pi r) = r (2 pi + t T(t)) and cos(2 pi r) = 1 + t C(t), t = r^2 <= 1/64: fit errors 1.3e-17 and
// 1.7e-19 relative to the result.
inline constexpr double kSin2PiTail[6] = {-0x1.4abbce625be52p+5, 0x1.466bc6775a476p+6,  -0x1.32d2cce500387p+6,
                                          0x1.50783208843ebp+5,  -0x1.e3027dea82bd7p+3, 0x1.e4a9d9166f052p+1};
inline constexpr double kCos2Pi[7] = {-0x1.3bd3cc9be45dep+4, 0x1.03c1f081b5ac0p+6,  -0x1.55d3c7e3cb241p+6,
                                      0x1.e1f5068688d5bp+5,  -0x1.a6d1eef479be1p+4, 0x1.f9ce245cada0bp+2,
                                      -0x1.b2f3eb054afcdp+0};

/// sin and cos of 2 pi u for u in [0, 1] (the Box-Muller angle). The reduction happens in u's own
/// domain and is exact: k = round(4u), r = u - k/4 with |r| <= 1/8, so no digit of 2 pi is lost.
MMREL_ALWAYS_INLINE void sincosTwoPi(double u, double& s, double& c) {
  const double shifted = std::fma(u, 4.0, kRoundMagic);  // 4u is exact; the low bits hold round(4u)
  const double k = shifted - kRoundMagic;
  const std::uint64_t quadrant = std::bit_cast<std::uint64_t>(shifted);
  const double r = std::fma(k, -0.25, u);  // exact (Sterbenz)
  const double t = r * r;
  const double sin_r = std::fma(r, kTwoPiHi, r * std::fma(t, polynomial(t, kSin2PiTail), kTwoPiLo));
  const double cos_r = std::fma(t, polynomial(t, kCos2Pi), 1.0);
  turnByQuadrants(quadrant, sin_r, cos_r, s, c);
}

/// Box-Muller: two independent standard normals from uniforms u1 in (0, 1] and u2 in (0, 1].
MMREL_ALWAYS_INLINE void boxMuller(double u1, double u2, double& z1, double& z2) {
  const double radius = std::sqrt(-2.0 * logPositive(u1));
  double s, c;
  sincosTwoPi(u2, s, c);
  z1 = radius * c;
  z2 = radius * s;
}

inline constexpr double kSmallAngle = 0.125;  ///< the largest |zeta| of sincosShifted (7.2 degrees)
// sin z = z + z^3 P(z^2) and cos z - 1 = z^2 (-1/2 + z^2 Q(z^2)) for |z| <= 1/8: fit errors 1.8e-19
// relative and 4e-18 absolute.
inline constexpr double kSinSmall[4] = {-0x1.5555555555555p-3, 0x1.111111110db47p-7, -0x1.a01a009327b59p-13,
                                        0x1.71c35502c809cp-19};
inline constexpr double kCosSmallTail[3] = {0x1.55555555542d8p-5, -0x1.6c16c0c5ad3cdp-10,
                                            0x1.9ffe451a99d21p-16};

/// sin and cos of theta0 + zeta from s0 = sin theta0 and c0 = cos theta0, for |zeta| <= kSmallAngle
/// (a joint's clearance about its nominal angle): the angle addition formulas with short polynomials
/// in zeta, and zeta is never rounded into theta0. Zero zeta gives s0 and c0 exactly.
MMREL_ALWAYS_INLINE void sincosShifted(double s0, double c0, double zeta, double& s, double& c) {
  const double t = zeta * zeta;
  const double sin_z = std::fma(zeta * t, polynomial(t, kSinSmall), zeta);
  const double cos_z_minus_1 = t * std::fma(t, polynomial(t, kCosSmallTail), -0.5);
  s = s0 + std::fma(s0, cos_z_minus_1, c0 * sin_z);
  c = c0 + std::fma(c0, cos_z_minus_1, -(s0 * sin_z));
}

}  // namespace mmrel::mc::detail
