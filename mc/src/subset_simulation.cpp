#include "mmrel/mc/subset_simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <span>

#include "mmrel/core/error.hpp"
#include "mmrel/mc/block_runner.hpp"
#include "mmrel/mc/stream.hpp"
#include "stream_normals.hpp"

namespace mmrel::mc {

namespace {

constexpr const char* kConditionalNormal = "conditional-normal";
constexpr const char* kModifiedMetropolis = "modified-metropolis";

/// The chain count p0 N if it is an integer (to 1e-9 relative), else 0.
std::uint64_t chainCount(const SubsetOptions& options) {
  const double chains = static_cast<double>(options.samples_per_level) * options.level_probability;
  if (!std::isfinite(chains) || chains < 0.5) return 0;
  const double rounded = std::round(chains);
  if (std::abs(chains - rounded) > 1e-9 * rounded) return 0;
  return static_cast<std::uint64_t>(rounded);
}

/// The per-worker scratch space: the limit state's workspace and the candidate point, allocated once
/// per worker so the chain loops do not allocate.
// Level 0 samples per block, and blocks per wave (chains are one per block).
constexpr std::uint64_t kLevelZeroBlock = 256;
constexpr std::uint64_t kBlocksPerWave = 64;

// The acceptance counts of a block of chains.
struct ChainTally {
  std::uint64_t accepted = 0, evaluations = 0;
};

struct WorkerScratch {
  std::unique_ptr<LimitStateWorkspace> workspace;
  std::vector<double> candidate;
  std::vector<double> step;
};

/// The random-number layout of one sample (a level-0 sample or one chain step): counters
/// [0, normal_slots) feed Box-Muller pairs, [normal_slots, normal_slots + n) the component-wise
/// acceptance uniforms of the modified Metropolis move.
struct RandomLayout {
  std::uint64_t normal_slots = 0;
  std::uint64_t slots = 0;
};

/// Standard normals for dimensions [0, out.size()) of one sample.
void fillNormals(const CounterStream& stream, std::uint64_t sample, std::span<double> out) {
  fillStreamNormals(stream, sample, 0, out);
}

double checkedValue(const LimitState& g, std::span<const double> u, LimitStateWorkspace& workspace) {
  const double value = g.value(u, workspace);
  if (std::isnan(value)) throw InputError("g: the limit state returned NaN");
  return value;
}

/// gamma of Au & Beck Eq. 29 for chains stored contiguously (chain c holds samples [c L, (c + 1) L))
/// and the level's indicator I (1: the sample is in F_{i+1}): gamma = 2 sum_{k=1}^{L-1} (1 - k / L)
/// rho(k), rho(k) = R(k) / R(0), with R(k) = 1 / (N - k Nc) sum_c sum_{l=1}^{L-k} I_{c,l} I_{c,l+k} - p^2
/// (Eq. 28) and R(0) = p (1 - p).
double chainCorrelationFactor(const std::vector<unsigned char>& indicator, std::uint64_t chains,
                              std::uint64_t length, double p) {
  const double r0 = p * (1.0 - p);
  if (!(r0 > 0.0)) return 0.0;  // all or no samples in F_{i+1}: no variance to correlate
  double gamma = 0.0;
  for (std::uint64_t lag = 1; lag < length; ++lag) {
    std::uint64_t joint = 0;
    for (std::uint64_t c = 0; c < chains; ++c) {
      const unsigned char* chain = indicator.data() + c * length;
      for (std::uint64_t l = 0; l + lag < length; ++l) joint += chain[l] & chain[l + lag];
    }
    const double pairs = static_cast<double>(chains * (length - lag));
    const double r_lag = static_cast<double>(joint) / pairs - p * p;
    gamma += 2.0 * (1.0 - static_cast<double>(lag) / static_cast<double>(length)) * (r_lag / r0);
  }
  return gamma;
}

}  // namespace

std::string SubsetOptions::validationError() const {
  if (!std::isfinite(level_probability) || !(level_probability > 0.0) || !(level_probability <= 0.5)) {
    return "level_probability: must lie in (0, 0.5] (chains of length 1 / level_probability >= 2), got " +
           formatValue(level_probability);
  }
  const std::uint64_t chains = chainCount(*this);
  if (chains == 0) {
    return "samples_per_level x level_probability: must be an integer >= 1 (the chain count), got " +
           std::to_string(samples_per_level) + " x " + formatValue(level_probability) + " = " +
           formatValue(static_cast<double>(samples_per_level) * level_probability);
  }
  if (samples_per_level % chains != 0) {
    return "samples_per_level: must be a multiple of samples_per_level x level_probability (equal chain "
           "lengths), got " +
           std::to_string(samples_per_level) + " with " + std::to_string(chains) + " chains";
  }
  if (max_levels < 1) return "max_levels: must be >= 1, got " + std::to_string(max_levels);
  if (threads < 0) return "threads: must be >= 0 (0: all cores), got " + std::to_string(threads);
  if (proposal != kConditionalNormal && proposal != kModifiedMetropolis) {
    return "proposal: must be \"conditional-normal\" or \"modified-metropolis\", got \"" + proposal + "\"";
  }
  if (!std::isfinite(proposal_correlation) || !(proposal_correlation >= 0.0) ||
      !(proposal_correlation < 1.0)) {
    return "proposal_correlation: must lie in [0, 1), got " + formatValue(proposal_correlation);
  }
  if (!std::isfinite(proposal_spread) || !(proposal_spread > 0.0)) {
    return "proposal_spread: must be finite and > 0, got " + formatValue(proposal_spread);
  }
  return "";
}

SubsetSummary runSubsetSimulation(const LimitState& g, const SubsetOptions& options) {
  const std::string error = options.validationError();
  if (!error.empty()) throw InputError(error);
  const int dimension = g.dimension();
  if (dimension < 1) throw InputError("g.dimension(): must be >= 1, got " + std::to_string(dimension));

  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = static_cast<std::size_t>(dimension);
  const std::uint64_t samples = options.samples_per_level;
  const std::uint64_t chains = chainCount(options);
  const std::uint64_t chain_length = samples / chains;
  const bool modified_metropolis = options.proposal == kModifiedMetropolis;
  const double r = options.proposal_correlation;
  const double innovation_scale = std::sqrt(1.0 - r * r);

  RandomLayout layout;
  layout.normal_slots = (n + 1) / 2 * 2;
  layout.slots = layout.normal_slots + (modified_metropolis ? n : 0);
  // Sample index (level, chain, step) -> level N + chain L + step: level 0 sample i is index i, and
  // every (level, chain, step) owns its own counters.
  const CounterStream stream(options.seed, layout.slots);

  const std::function<WorkerScratch()> makeScratch = [&] {
    return WorkerScratch{g.makeWorkspace(), std::vector<double>(n), std::vector<double>(n)};
  };
  const BlockPlan level_zero{samples, kLevelZeroBlock, kBlocksPerWave, options.threads};
  const BlockPlan chain_plan{chains, 1, kBlocksPerWave, options.threads};

  SubsetSummary summary;
  summary.options = options;
  summary.threads_given = options.threads;
  summary.chains_per_level = chains;

  // The current level's samples (row i: u_i) and g values, and the next level's, swapped per level.
  std::vector<double> u(samples * n), next_u(samples * n);
  std::vector<double> g_values(samples), next_g_values(samples);
  std::vector<std::uint64_t> order(samples);
  std::vector<unsigned char> indicator(samples);

  // Level 0: direct Monte Carlo; every sample writes its own row.
  runBlocks<ChainTally, WorkerScratch>(
      level_zero, makeScratch,
      [&](std::uint64_t first, std::uint64_t count, WorkerScratch& local, ChainTally&) {
        for (std::uint64_t i = first; i < first + count; ++i) {
          const std::span<double> row(u.data() + i * n, n);
          fillNormals(stream, i, row);
          g_values[i] = checkedValue(g, row, *local.workspace);
        }
      },
      [](const ChainTally&) { return false; });
  summary.evaluations = samples;
  double acceptance_rate = 1.0;

  double sum_delta_squared = 0.0, sum_delta = 0.0, pf = 1.0;
  for (int level = 0;; ++level) {
    SubsetLevel record;
    record.acceptance_rate = acceptance_rate;
    const auto failed = static_cast<std::uint64_t>(
        std::count_if(g_values.begin(), g_values.end(), [](double value) { return value <= 0.0; }));
    const bool failure_level = failed >= chains;
    const bool last = failure_level || level + 1 == options.max_levels;
    if (last) {
      record.threshold = 0.0;
      record.failures = failed;
      for (std::uint64_t i = 0; i < samples; ++i) indicator[i] = g_values[i] <= 0.0 ? 1 : 0;
    } else {
      // The (p0 N) smallest g values, ties broken by sample index so the selection is deterministic.
      std::iota(order.begin(), order.end(), std::uint64_t{0});
      std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(chains + 1), order.end(),
                        [&](std::uint64_t a, std::uint64_t b) {
                          return g_values[a] < g_values[b] || (g_values[a] == g_values[b] && a < b);
                        });
      // Au & Beck: b_{i+1} between the (p0 N)-th and (p0 N + 1)-th smallest values; both exceed 0
      // here (fewer than p0 N samples failed), so the difference cannot overflow.
      const double below = g_values[order[chains - 1]];
      const double above = g_values[order[chains]];
      record.threshold = std::isfinite(above) ? below + 0.5 * (above - below) : below;
      // P(F_{i+1} | F_i) = p0 exactly, with F_{i+1} the p0 N selected samples, even when copies of the
      // (p0 N)-th value (a chain that rejected its moves repeats its state) lie beyond position p0 N:
      // counting every copy, #{g <= b} / N, biased pf upwards (+15% +- 4% over 200 runs of
      // g = beta - |u_1|, n = 20, Pf = 2e-9, N = 2000, where acceptance falls to 5%), since the
      // threshold lands preferentially on heavily repeated values.
      record.failures = chains;
      std::fill(indicator.begin(), indicator.end(), 0);
      for (std::uint64_t c = 0; c < chains; ++c) indicator[order[c]] = 1;
    }
    const double p = static_cast<double>(record.failures) / static_cast<double>(samples);
    record.conditional_probability = p;
    record.gamma = level == 0 ? 0.0 : chainCorrelationFactor(indicator, chains, chain_length, p);
    // Au & Beck Eq. 25 (level 0, independent samples) and Eq. 29 (chains).
    const double delta_squared =
        p > 0.0 ? std::max(0.0, (1.0 - p) / (p * static_cast<double>(samples)) * (1.0 + record.gamma))
                : std::numeric_limits<double>::infinity();
    record.cov = std::sqrt(delta_squared);
    sum_delta_squared += delta_squared;
    sum_delta += record.cov;
    pf *= p;
    summary.levels.push_back(record);
    if (last) {
      summary.stop_reason = failure_level ? "failure level reached" : "max_levels";
      break;
    }

    // Seeds: chain c starts at the c-th smallest sample; its step 0 is the seed itself.
    for (std::uint64_t c = 0; c < chains; ++c) {
      const std::uint64_t seed_row = order[c];
      std::copy_n(u.begin() + static_cast<std::ptrdiff_t>(seed_row * n), n,
                  next_u.begin() + static_cast<std::ptrdiff_t>(c * chain_length * n));
      next_g_values[c * chain_length] = g_values[seed_row];
    }
    const double threshold = record.threshold;
    const std::uint64_t chain_level = static_cast<std::uint64_t>(level) + 1;
    // Every chain writes its own rows; the acceptance counts are reduced in chain order.
    std::uint64_t accepted_total = 0;
    runBlocks<ChainTally, WorkerScratch>(
        chain_plan, makeScratch,
        [&](std::uint64_t first, std::uint64_t count, WorkerScratch& local, ChainTally& tally) {
          const std::span<double> candidate(local.candidate);
          const std::span<double> step(local.step);
          tally = ChainTally{};
          for (std::uint64_t c = first; c < first + count; ++c) {
            std::uint64_t& accepted = tally.accepted;
            std::uint64_t& evaluations = tally.evaluations;
            for (std::uint64_t s = 1; s < chain_length; ++s) {
              const std::uint64_t row = c * chain_length + s;
              const double* current = next_u.data() + (row - 1) * n;
              double* next = next_u.data() + row * n;
              const std::uint64_t sample = chain_level * samples + row;
              fillNormals(stream, sample, step);
              bool moved = true;
              if (modified_metropolis) {
                // Au & Beck Sect. 4: component k moves to xi_k = u_k + s z_k with probability
                // min(1, phi(xi_k) / phi(u_k)); the candidate is the current point if none moves.
                moved = false;
                for (std::size_t d = 0; d < n; ++d) {
                  const double proposed = current[d] + options.proposal_spread * step[d];
                  const double ratio = std::exp(0.5 * (current[d] * current[d] - proposed * proposed));
                  const double uniform = CounterStream::openClosedUniform(
                      stream.bits(stream.counter(sample, layout.normal_slots + d)));
                  const bool take = uniform <= ratio;
                  candidate[d] = take ? proposed : current[d];
                  moved = moved || take;
                }
              } else {
                // Papaioannou et al. 2015: u' ~ N(r u, (1 - r^2) I) is reversible w.r.t. N(0, I).
                for (std::size_t d = 0; d < n; ++d)
                  candidate[d] = r * current[d] + innovation_scale * step[d];
              }
              if (moved) {
                const double value = checkedValue(g, candidate, *local.workspace);
                ++evaluations;
                if (value <= threshold) {
                  std::copy_n(candidate.data(), n, next);
                  next_g_values[row] = value;
                  ++accepted;
                  continue;
                }
              }
              std::copy_n(current, n, next);
              next_g_values[row] = next_g_values[row - 1];
            }
          }
        },
        [&](const ChainTally& tally) {
          accepted_total += tally.accepted;
          summary.evaluations += tally.evaluations;
          return false;
        });
    acceptance_rate = static_cast<double>(accepted_total) / static_cast<double>(chains * (chain_length - 1));
    u.swap(next_u);
    g_values.swap(next_g_values);
  }

  summary.pf = pf;
  summary.cov = std::sqrt(sum_delta_squared);
  summary.cov_upper = sum_delta;
  summary.threads_used = level_zero.workers();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace mmrel::mc
