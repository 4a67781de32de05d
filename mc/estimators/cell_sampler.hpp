#pragma once
// Crude Monte Carlo of the cell as built (mmrel/core/cell/cell_model.hpp): each sample draws every input
// of the cell from the counter stream (a pure function of the seed, the sample and the dimension),
// evaluates the whole cell exactly (the touches, the estimators, the leader, each follower's IK and
// actual pose) and counts each follower's physical failure |m_i| > delta, each pair's, and the
// parallel figure's (every follower fails). The counts are integers reduced in block order, so any
// thread or process count gives the same bits.
#include <cstdint>
#include <vector>

#include "mmrel/core/cell/cell_model.hpp"
#include "mmrel/mc/engine/run_control.hpp"
#include "mmrel/mc/estimators/estimate.hpp"

namespace mmrel::mc {

/// The most followers the sampler counts (their pairs are counted too).
inline constexpr std::size_t kMaxCellFollowers = 4;
/// Samples per block: part of the reproducibility contract.
inline constexpr std::uint64_t kCellBlockSize = 1024;

struct CellSampleSummary {
  std::vector<Estimate> followers;  ///< in CellModel::followers() order
  /// The pairs (a, b), a < b, in row order: (0, 1), (0, 2), ..., (1, 2), ...
  std::vector<Estimate> pairs;
  Estimate parallel;  ///< every follower fails
  std::uint64_t samples = 0, seed = 0;
  std::uint64_t newton_steps = 0;  ///< the followers' IK, summed over the samples
  std::uint64_t closed_form = 0;   ///< follower solves the closed form decided
  double seconds = 0.0;
  int threads_used = 0;
};

/// `samples` samples of the cell at delta, with exact (Clopper-Pearson) intervals at `confidence`.
/// Throws InputError for more than kMaxCellFollowers followers, samples = 0 or confidence outside (0, 1).
CellSampleSummary sampleCell(const CellModel& model, double delta, std::uint64_t samples, double confidence,
                             const RunControl& run);

}  // namespace mmrel::mc
