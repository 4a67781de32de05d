#pragma once
// Elementary functions for the batched kernel, written so that GCC vectorizes the loops that call
// them (branch-free, always inlined) and so that every result is bit-identical on any instruction
// set: only IEEE basic operations and std::fma (correctly rounded), evaluated in a fixed order
// (the kernel's translation unit is compiled with -ffp-contract=off). Accuracy: about 1 ulp, like libm.
#include <bit>
#include <cmath>
#include <cstdint>

#define MMREL_ALWAYS_INLINE inline __attribute__((always_inline))

namespace mmrel::mc::detail {

// 1/k! for the Taylor series of sin and cos on [-pi/4, pi/4] (truncation below 1e-19 relative).
inline constexpr double kInvFact[19] = {1.0,
                                        1.0,
                                        1.0 / 2,
                                        1.0 / 6,
                                        1.0 / 24,
                                        1.0 / 120,
                                        1.0 / 720,
                                        1.0 / 5040,
                                        1.0 / 40320,
                                        1.0 / 362880,
                                        1.0 / 3628800,
                                        1.0 / 39916800,
                                        1.0 / 479001600,
                                        1.0 / 6227020800.0,
                                        1.0 / 87178291200.0,
                                        1.0 / 1307674368000.0,
                                        1.0 / 20922789888000.0,
                                        1.0 / 355687428096000.0,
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
  double ps = kInvFact[17];
  ps = std::fma(ps, -z, kInvFact[15]);
  ps = std::fma(ps, -z, kInvFact[13]);
  ps = std::fma(ps, -z, kInvFact[11]);
  ps = std::fma(ps, -z, kInvFact[9]);
  ps = std::fma(ps, -z, kInvFact[7]);
  ps = std::fma(ps, -z, kInvFact[5]);
  ps = std::fma(ps, -z, kInvFact[3]);
  const double sin_r = std::fma(-(r * z), ps, r);  // r - r^3/3! + ...
  double pc = kInvFact[18];
  pc = std::fma(pc, -z, kInvFact[16]);
  pc = std::fma(pc, -z, kInvFact[14]);
  pc = std::fma(pc, -z, kInvFact[12]);
  pc = std::fma(pc, -z, kInvFact[10]);
  pc = std::fma(pc, -z, kInvFact[8]);
  pc = std::fma(pc, -z, kInvFact[6]);
  pc = std::fma(pc, -z, kInvFact[4]);
  const double cos_r = std::fma(z * z, pc, std::fma(-0.5, z, 1.0));  // 1 - r^2/2 + r^4/4! - ...
  const bool swap = (quadrant & 1) != 0;
  const double s0 = swap ? cos_r : sin_r;
  const double c0 = swap ? sin_r : cos_r;
  s = (quadrant & 2) != 0 ? -s0 : s0;
  c = ((quadrant + 1) & 2) != 0 ? -c0 : c0;
}

inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 with 21 trailing zero bits
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;
inline constexpr double kSqrtHalf = 0.70710678118654752440;

/// Natural logarithm of a normal positive double (the kernel calls it on uniforms in (0, 1]):
/// x = m 2^e with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(f), f = (m - 1) / (m + 1), |f| < 0.1716.
MMREL_ALWAYS_INLINE double logPositive(double x) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  const std::int64_t exponent = static_cast<std::int64_t>(bits >> 52) - 1023;
  double m = std::bit_cast<double>((bits & 0x000FFFFFFFFFFFFFULL) | 0x3FF0000000000000ULL);  // [1, 2)
  const bool high = m > 2.0 * kSqrtHalf;
  m = high ? 0.5 * m : m;
  const double e = static_cast<double>(exponent + (high ? 1 : 0));
  const double f = (m - 1.0) / (m + 1.0);
  const double s = f * f;
  // atanh(f) / f = sum s^k / (2k + 1), k = 0..11 (truncation below 1e-18 relative).
  double p = 1.0 / 23;
  p = std::fma(p, s, 1.0 / 21);
  p = std::fma(p, s, 1.0 / 19);
  p = std::fma(p, s, 1.0 / 17);
  p = std::fma(p, s, 1.0 / 15);
  p = std::fma(p, s, 1.0 / 13);
  p = std::fma(p, s, 1.0 / 11);
  p = std::fma(p, s, 1.0 / 9);
  p = std::fma(p, s, 1.0 / 7);
  p = std::fma(p, s, 1.0 / 5);
  p = std::fma(p, s, 1.0 / 3);
  const double two_f = 2.0 * f;
  const double log_m = std::fma(two_f * s, p, two_f);
  return std::fma(e, kLn2Hi, std::fma(e, kLn2Lo, log_m));
}

inline constexpr double kTwoPi = 6.28318530717958647693;

/// Box-Muller: two independent standard normals from uniforms u1 in (0, 1] and u2 in (0, 1].
MMREL_ALWAYS_INLINE void boxMuller(double u1, double u2, double& z1, double& z2) {
  const double radius = std::sqrt(-2.0 * logPositive(u1));
  double s, c;
  sincos(kTwoPi * u2, s, c);
  z1 = radius * c;
  z2 = radius * s;
}

}  // namespace mmrel::mc::detail
