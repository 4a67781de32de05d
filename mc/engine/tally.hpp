#pragma once
// The reduced state of a crude run: the failure counts and the sums of every sampled quantity over a
// range of samples. Blocks' tallies are added in block order, so the floating-point sums are
// reproducible; a checkpoint holds one (checkpoint.hpp), and processes exchange them as bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mmrel::mc {

/// Counts and sums of one range of samples. Integer counts are exact; the kernel accumulates the
/// floating-point sums in a fixed order (fixed lanes, folded in order), so they are reproducible.
struct Tally {
  std::uint64_t samples = 0;
  std::vector<std::uint64_t> component_failures;
  std::vector<std::uint64_t> pair_failures;
  std::vector<std::uint64_t> system_failures;  ///< per VerificationSystem::systems entry
  /// Sums of g = delta - eps per component, of g^2, and of g_a g_b per pair (for sample correlations).
  std::vector<double> sum_g, sum_g2, sum_gg;
  /// With scores: per figure and active input of its arms, the sums over the figure's failing samples
  /// of the input's score s_k and of s_k^2 (SampledSensitivity).
  std::vector<double> score_sum, score_sum2;

  void reset(std::size_t components, std::size_t pairs, std::size_t systems, std::size_t scores = 0);
  /// Adds another tally (the caller adds blocks in block order).
  void add(const Tally& other);
};

/// A block's tally as bytes, for the exchange between processes: the counts and sums as their bit
/// patterns, so that a tally read back is the one written, to the last bit.
void appendBlockBytes(const Tally& tally, std::vector<std::byte>& out);
std::span<const std::byte> readBlockBytes(std::span<const std::byte> in, Tally& tally);

}  // namespace mmrel::mc
