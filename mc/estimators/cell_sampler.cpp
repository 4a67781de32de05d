#include "mmrel/mc/estimators/cell_sampler.hpp"

#include <array>
#include <chrono>
#include <string>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/detail/stream_normals.hpp"

namespace mmrel::mc {

namespace {

// One block's counts: [followers][pairs][parallel], then the IK's steps and fallbacks.
struct CellCounts {
  static constexpr std::size_t kCounters =
      kMaxCellFollowers + kMaxCellFollowers * (kMaxCellFollowers - 1) / 2 + 1;
  std::array<std::uint64_t, kCounters> failures{};
  std::uint64_t samples = 0, newton_steps = 0, closed_form = 0;
  void add(const CellCounts& other) {
    for (std::size_t k = 0; k < kCounters; ++k) failures[k] += other.failures[k];
    samples += other.samples;
    newton_steps += other.newton_steps;
    closed_form += other.closed_form;
  }
};

struct CellScratch {
  explicit CellScratch(const CellModel& model) : workspace(model), z(model.inputs().size()) {}
  CellWorkspace workspace;
  CellOutcome outcome;
  std::vector<double> z;
};

// Counts one sample's failures: each follower, each pair (row order) and the parallel figure.
void countSample(const CellOutcome& o, double delta, CellCounts& counts) {
  const std::size_t k = o.mismatch.size();
  std::array<bool, kMaxCellFollowers> failed{};
  bool all = true;
  for (std::size_t i = 0; i < k; ++i) {
    failed[i] = o.mismatch[i].squaredNorm() > delta * delta;
    counts.failures[i] += failed[i] ? 1 : 0;
    all = all && failed[i];
  }
  std::size_t pair = kMaxCellFollowers;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = a + 1; b < k; ++b) counts.failures[pair++] += failed[a] && failed[b] ? 1 : 0;
  counts.failures[CellCounts::kCounters - 1] += all ? 1 : 0;
  counts.samples += 1;
  counts.newton_steps += static_cast<std::uint64_t>(o.newton_iterations);
  counts.closed_form += static_cast<std::uint64_t>(o.closed_form);
}

void checkCellSampling(const CellModel& model, std::uint64_t samples, double confidence) {
  if (model.followers().size() > kMaxCellFollowers)
    throw InputError("cell: the sampler counts at most " + std::to_string(kMaxCellFollowers) +
                     " followers, got " + std::to_string(model.followers().size()));
  if (samples == 0) throw InputError("samples: must be >= 1, got 0");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw InputError("confidence: must lie in (0, 1), got " + formatValue(confidence));
}

}  // namespace

CellSampleSummary sampleCell(const CellModel& model, double delta, std::uint64_t samples, double confidence,
                             const RunControl& run) {
  checkCellSampling(model, samples, confidence);
  const auto started = std::chrono::steady_clock::now();
  const CounterStream stream(run.seed, model.inputs().size() + (model.inputs().size() % 2));
  BlockPlan plan{samples, kCellBlockSize, 64, run.threads};
  plan.processes = run.processes.get();
  CellCounts total;
  runBlocks<CellCounts, CellScratch>(
      plan, [&] { return CellScratch(model); },
      [&](std::uint64_t first, std::uint64_t count, CellScratch& s, CellCounts& counts) {
        counts = CellCounts{};
        for (std::uint64_t sample = first; sample < first + count; ++sample) {
          fillStreamNormals(stream, sample, 0, s.z);
          evaluateCell(model, s.z, s.workspace, s.outcome);
          countSample(s.outcome, delta, counts);
        }
      },
      [&](const CellCounts& block) {
        total.add(block);
        return false;
      },
      {}, run.interrupted);
  CellSampleSummary out;
  const std::size_t k = model.followers().size();
  for (std::size_t i = 0; i < k; ++i)
    out.followers.push_back(crudeEstimate(total.failures[i], total.samples, confidence));
  std::size_t pair = kMaxCellFollowers;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = a + 1; b < k; ++b)
      out.pairs.push_back(crudeEstimate(total.failures[pair++], total.samples, confidence));
  out.parallel = crudeEstimate(total.failures[CellCounts::kCounters - 1], total.samples, confidence);
  out.samples = total.samples;
  out.seed = run.seed;
  out.newton_steps = total.newton_steps;
  out.closed_form = total.closed_form;
  out.threads_used = plan.workers();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace mmrel::mc
