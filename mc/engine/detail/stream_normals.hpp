#pragma once
// Standard normals of one sample of a counter stream for the scalar estimators (importance sampling,
// subset simulation): Box-Muller on the uniforms of dimensions (first + 2j, first + 2j + 1). A pure
// function of (seed, sample, dimension), like every random number in mmrel. It uses libm's log and
// sincos: the kernel's branch-free versions (kernel_math.hpp) are slower here, where nothing
// vectorizes and std::fma is a library call of the baseline build (a pair 66 ns against 35 ns), so
// these estimators' bits are tied to the machine's libm (the same on one machine for any thread count
// and process, which the tests check).
#include <cmath>
#include <cstdint>
#include <span>

#include "mmrel/mc/engine/detail/stream.hpp"

namespace mmrel::mc {

inline void fillStreamNormals(const CounterStream& stream, std::uint64_t sample,
                              std::uint64_t first_dimension, std::span<double> out) {
  constexpr double kTwoPi = 6.28318530717958647693;
  const std::size_t n = out.size();
  for (std::size_t d = 0; d < n; d += 2) {
    const double u1 =
        CounterStream::openClosedUniform(stream.bits(stream.counter(sample, first_dimension + d)));
    const double u2 =
        CounterStream::openClosedUniform(stream.bits(stream.counter(sample, first_dimension + d + 1)));
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = kTwoPi * u2;
    out[d] = radius * std::cos(angle);
    if (d + 1 < n) out[d + 1] = radius * std::sin(angle);
  }
}

}  // namespace mmrel::mc
