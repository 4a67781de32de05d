#pragma once
// Counter-based random numbers: every number is a pure function of (seed, block, sample, dimension),
// so results do not depend on the thread that computes them, on the thread count, or on the process
// (the sampler can be split over MPI ranks unchanged). No global or per-thread generator state.
//
// The stream is SplitMix64 indexed by position: the 64-bit output at counter c is
// mix(offset(seed) + c * gamma), c = (block * block_size + sample) * dimensions + dimension, with
// gamma the golden-ratio increment and mix SplitMix64's finalizer; offset(seed) = mix(seed). This is
// exactly the SplitMix64 sequence started at a seed-dependent position (it passes BigCrush); two
// seeds' streams overlap only if their offsets lie within 2^64 / gamma-steps of the samples drawn,
// a chance of about (samples x dimensions) / 2^64.
#include <cstdint>

namespace mmrel::mc {

inline constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;

/// SplitMix64's output function.
constexpr std::uint64_t splitMix64Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The random stream of one seed.
class CounterStream {
 public:
  constexpr CounterStream(std::uint64_t seed, std::uint64_t dimensions)
      : offset_(splitMix64Mix(seed + kGoldenGamma)), dimensions_(dimensions) {}

  constexpr std::uint64_t dimensions() const { return dimensions_; }
  /// The counter of (global sample index, dimension).
  constexpr std::uint64_t counter(std::uint64_t sample, std::uint64_t dimension) const {
    return sample * dimensions_ + dimension;
  }
  /// 64 random bits at a counter.
  constexpr std::uint64_t bits(std::uint64_t counter) const {
    return splitMix64Mix(offset_ + counter * kGoldenGamma);
  }
  constexpr std::uint64_t offset() const { return offset_; }

  /// A uniform double in (0, 1]: (top 53 bits + 1) * 2^-53.
  static constexpr double openClosedUniform(std::uint64_t bits) {
    return static_cast<double>(static_cast<std::int64_t>(bits >> 11) + 1) * 0x1.0p-53;
  }

 private:
  std::uint64_t offset_;
  std::uint64_t dimensions_;
};

}  // namespace mmrel::mc
