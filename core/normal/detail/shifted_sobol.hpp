#pragma once
// Randomized quasi-Monte Carlo points for the deterministic integrators of the first-order model: a
// Sobol sequence under a random digital shift, mapped to standard normal coordinates. The shift is a
// pure function of (salt, replicate, stream, dimension), so every estimate is the same on every run,
// and independent replicates give an unbiased estimate and its standard error.
#include <cstdint>

#include <boost/random/sobol.hpp>

#include "mmrel/core/normal/normal.hpp"

namespace mmrel::detail {

inline std::uint64_t splitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class ShiftedSobolNormals {
 public:
  /// Replicate `replicate` of stream `stream` (one per mixture component, say) in `dimension` dimensions.
  ShiftedSobolNormals(int dimension, std::uint64_t salt, std::uint64_t replicate, std::uint64_t stream)
      : dimension_(dimension),
        sequence_(static_cast<unsigned>(dimension)),
        seed_(salt ^ (replicate << 32) ^ (stream << 16)) {}

  /// The next point's coordinates z_d = Phi^-1(u_d), u_d the shifted Sobol coordinate in (0, 1).
  template <class Vector>
  void next(Vector& z) {
    for (int d = 0; d < dimension_; ++d) {
      const std::uint64_t shift = splitMix(seed_ ^ static_cast<std::uint64_t>(d));
      const std::uint64_t bits = static_cast<std::uint64_t>(sequence_()) ^ shift;
      z[d] = -normalSfQuantile((static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53);
    }
  }

 private:
  int dimension_;
  boost::random::sobol sequence_;
  std::uint64_t seed_;
};

/// The mean of replicate estimates and its standard error.
template <class Range>
std::pair<double, double> replicateMean(const Range& values) {
  double sum = 0.0, sum2 = 0.0, n = 0.0;
  for (double v : values) {
    sum += v;
    sum2 += v * v;
    n += 1.0;
  }
  const double mean = sum / n;
  const double var = std::max(0.0, sum2 / n - mean * mean) * n / (n - 1.0);
  return {mean, std::sqrt(var / n)};
}

}  // namespace mmrel::detail
