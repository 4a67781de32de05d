#include "mmrel/mc/estimators/subset_simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <span>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/detail/stream.hpp"
#include "mmrel/mc/engine/detail/stream_normals.hpp"

namespace mmrel::mc {

namespace {

/// The chain count p0 N if it is an integer (to 1e-9 relative), else 0.
std::uint64_t chainCount(const SubsetOptions& options) {
  const double chains = static_cast<double>(options.samples_per_level) * options.level_probability;
  if (!std::isfinite(chains) || chains < 0.5) return 0;
  const double rounded = std::round(chains);
  if (std::abs(chains - rounded) > 1e-9 * rounded) return 0;
  return static_cast<std::uint64_t>(rounded);
}

// Level 0 samples per block, and blocks per wave (chains are one per block).
constexpr std::uint64_t kLevelZeroBlock = 256;
constexpr std::uint64_t kBlocksPerWave = 64;

// The acceptance counts of a block of chains.
struct ChainTally {
  std::uint64_t accepted = 0, evaluations = 0;
};

// A block's whole outcome (level 0: samples [first, first + count); a level's chains: their rows
// from `first`): its rows of u and their g values, which the reduction writes into the level's
// arrays in block order, on every process of a spread run.
struct LevelBlock {
  ChainTally tally;
  std::uint64_t first_row = 0;
  std::vector<double> u, g;
};

// (mc:: names block_runner.hpp's encodings of the parts, which these overloads hide.)
void appendBlockBytes(const LevelBlock& block, std::vector<std::byte>& out) {
  mc::appendBlockBytes(block.tally, out);
  mc::appendBlockBytes(block.first_row, out);
  mc::appendBlockBytes(block.u, out);
  mc::appendBlockBytes(block.g, out);
}

std::span<const std::byte> readBlockBytes(std::span<const std::byte> in, LevelBlock& block) {
  in = mc::readBlockBytes(in, block.tally);
  in = mc::readBlockBytes(in, block.first_row);
  in = mc::readBlockBytes(in, block.u);
  return mc::readBlockBytes(in, block.g);
}

/// The per-worker scratch space: the limit state's workspace and the candidate point, allocated once
/// per worker so the chain loops do not allocate.
struct WorkerScratch {
  std::unique_ptr<LimitStateWorkspace> workspace;
  std::vector<double> candidate;
  std::vector<double> step;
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

Validation SubsetOptions::validationError() const {
  if (!std::isfinite(level_probability) || !(level_probability > 0.0) || !(level_probability <= 0.5)) {
    return ValidationError{"level_probability",
                           "must lie in (0, 0.5] (chains of length 1 / level_probability >= 2)",
                           formatValue(level_probability)};
  }
  const std::uint64_t chains = chainCount(*this);
  if (chains == 0) {
    return ValidationError{
        "samples_per_level x level_probability", "must be an integer >= 1 (the chain count)",
        std::to_string(samples_per_level) + " x " + formatValue(level_probability) + " = " +
            formatValue(static_cast<double>(samples_per_level) * level_probability)};
  }
  if (samples_per_level % chains != 0) {
    return ValidationError{
        "samples_per_level",
        "must be a multiple of samples_per_level x level_probability (equal chain lengths)",
        std::to_string(samples_per_level) + " with " + std::to_string(chains) + " chains"};
  }
  if (max_levels < 1) return ValidationError{"max_levels", "must be >= 1", std::to_string(max_levels)};
  if (!std::isfinite(proposal_correlation) || !(proposal_correlation >= 0.0) ||
      !(proposal_correlation < 1.0)) {
    return ValidationError{"proposal_correlation", "must lie in [0, 1)", formatValue(proposal_correlation)};
  }
  if (!std::isfinite(proposal_spread) || !(proposal_spread > 0.0)) {
    return ValidationError{"proposal_spread", "must be finite and > 0", formatValue(proposal_spread)};
  }
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0))
    return ValidationError{"confidence", "must lie in (0, 1)", formatValue(confidence)};
  return std::nullopt;
}

namespace {

// One subset simulation run: the levels' samples and the chains between them. Sample index (level,
// chain, step) -> level N + chain L + step: level 0 sample i is index i, and every (level, chain,
// step) owns its own counters.
class SubsetRun {
 public:
  SubsetRun(const LimitState& g, const SubsetOptions& options, const RunControl& run)
      : g_(g),
        options_(options),
        run_(run),
        n_(static_cast<std::size_t>(g.dimension())),
        samples_(options.samples_per_level),
        chains_(chainCount(options)),
        chain_length_(samples_ / chains_),
        modified_metropolis_(options.proposal == SubsetProposal::kModifiedMetropolis),
        normal_slots_((n_ + 1) / 2 * 2),
        stream_(run.seed, normal_slots_ + (modified_metropolis_ ? n_ : 0)),
        u_(samples_ * n_),
        next_u_(samples_ * n_),
        g_values_(samples_),
        next_g_values_(samples_),
        order_(samples_),
        indicator_(samples_) {}

  std::uint64_t chains() const { return chains_; }
  int workers() const { return std::max(levelZeroPlan().workers(), chainPlan().workers()); }

  // Level 0: direct Monte Carlo. Its blocks carry g alone: a row is a pure function of (seed, sample),
  // so the chains' seeds are drawn again from the stream (runChains), and a spread run exchanges 8 bytes
  // per sample rather than 8 (n + 1), which past a few hundred ranks of a large system exceeded MPI's
  // int counts.
  void levelZero() {
    runBlocks<LevelBlock, WorkerScratch>(
        levelZeroPlan(), scratchFactory(),
        [&](std::uint64_t first, std::uint64_t count, WorkerScratch& local, LevelBlock& block) {
          block.first_row = first;
          block.u.clear();
          block.g.resize(count);
          const std::span<double> row(local.candidate);
          for (std::uint64_t i = 0; i < count; ++i) {
            fillNormals(stream_, first + i, row);
            block.g[i] = checkedValue(g_, row, *local.workspace);
          }
        },
        [&](const LevelBlock& block) {
          store(block, u_, g_values_);
          return false;
        },
        {}, run_.interrupted);
    rows_from_stream_ = true;
  }

  // The level's threshold, failures and conditional probability, with F_{i+1} in indicator_ and, for
  // an intermediate level, the chains' seeds first in order_.
  SubsetLevel selectLevel(bool last) {
    SubsetLevel record;
    if (last) {
      record.threshold = 0.0;
      record.failures = failures();
      for (std::uint64_t i = 0; i < samples_; ++i) indicator_[i] = g_values_[i] <= 0.0 ? 1 : 0;
    } else {
      // The (p0 N) smallest g values, ties broken by sample index so the selection is deterministic.
      std::iota(order_.begin(), order_.end(), std::uint64_t{0});
      std::partial_sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(chains_ + 1),
                        order_.end(), [&](std::uint64_t a, std::uint64_t b) {
                          return g_values_[a] < g_values_[b] || (g_values_[a] == g_values_[b] && a < b);
                        });
      // Au & Beck: b_{i+1} between the (p0 N)-th and (p0 N + 1)-th smallest values; both exceed 0
      // here (fewer than p0 N samples failed), so the difference cannot overflow.
      const double below = g_values_[order_[chains_ - 1]];
      const double above = g_values_[order_[chains_]];
      record.threshold = std::isfinite(above) ? below + 0.5 * (above - below) : below;
      // P(F_{i+1} | F_i) = p0 exactly, with F_{i+1} the p0 N selected samples, even when copies of the
      // (p0 N)-th value (a chain that rejected its moves repeats its state) lie beyond position p0 N:
      // counting every copy, #{g <= b} / N, biased pf upwards (+15% +- 4% over 200 runs of
      // g = beta - |u_1|, n = 20, Pf = 2e-9, N = 2000, where acceptance falls to 5%), since the
      // threshold lands preferentially on heavily repeated values.
      record.failures = chains_;
      std::fill(indicator_.begin(), indicator_.end(), 0);
      for (std::uint64_t c = 0; c < chains_; ++c) indicator_[order_[c]] = 1;
    }
    record.conditional_probability = static_cast<double>(record.failures) / static_cast<double>(samples_);
    return record;
  }

  std::uint64_t failures() const {
    return static_cast<std::uint64_t>(
        std::count_if(g_values_.begin(), g_values_.end(), [](double value) { return value <= 0.0; }));
  }
  double chainCorrelation(double p) const {
    return chainCorrelationFactor(indicator_, chains_, chain_length_, p);
  }

  // The chains of level `level` + 1 from the seeds selected at `level`, conditioned on g <= threshold.
  // Returns the acceptance rate; adds the limit-state evaluations.
  double runChains(int level, double threshold, std::uint64_t& evaluations) {
    // Seeds: chain c starts at the c-th smallest sample; its step 0 is the seed itself.
    for (std::uint64_t c = 0; c < chains_; ++c) {
      const std::uint64_t seed_row = order_[c];
      double* seed = next_u_.data() + c * chain_length_ * n_;
      if (rows_from_stream_) {
        fillNormals(stream_, seed_row, std::span<double>(seed, n_));
      } else {
        std::copy_n(u_.begin() + static_cast<std::ptrdiff_t>(seed_row * n_), n_, seed);
      }
      next_g_values_[c * chain_length_] = g_values_[seed_row];
    }
    const std::uint64_t first_sample = (static_cast<std::uint64_t>(level) + 1) * samples_;
    // Every block of chains fills its own rows from its seeds; the reduction stores them and adds the
    // acceptance counts in chain order.
    std::uint64_t accepted = 0;
    runBlocks<LevelBlock, WorkerScratch>(
        chainPlan(), scratchFactory(),
        [&](std::uint64_t first, std::uint64_t count, WorkerScratch& local, LevelBlock& block) {
          block.tally = ChainTally{};
          block.first_row = first * chain_length_;
          block.u.resize(count * chain_length_ * n_);
          block.g.resize(count * chain_length_);
          for (std::uint64_t c = 0; c < count; ++c) {
            double* u = block.u.data() + c * chain_length_ * n_;
            double* g = block.g.data() + c * chain_length_;
            std::copy_n(
                next_u_.begin() + static_cast<std::ptrdiff_t>(block.first_row * n_ + c * chain_length_ * n_),
                n_, u);
            g[0] = next_g_values_[block.first_row + c * chain_length_];
            advanceChain(first_sample + block.first_row + c * chain_length_, threshold, local, block.tally, u,
                         g);
          }
        },
        [&](const LevelBlock& block) {
          store(block, next_u_, next_g_values_);
          accepted += block.tally.accepted;
          evaluations += block.tally.evaluations;
          return false;
        },
        {}, run_.interrupted);
    u_.swap(next_u_);
    g_values_.swap(next_g_values_);
    rows_from_stream_ = false;
    return static_cast<double>(accepted) / static_cast<double>(chains_ * (chain_length_ - 1));
  }

 private:
  BlockPlan levelZeroPlan() const {
    return spread({samples_, kLevelZeroBlock, kBlocksPerWave, run_.threads});
  }
  BlockPlan chainPlan() const { return spread({chains_, 1, kBlocksPerWave, run_.threads}); }
  BlockPlan spread(BlockPlan plan) const {
    plan.processes = run_.processes.get();
    return plan;
  }
  // A block's rows and g values into a level's arrays.
  void store(const LevelBlock& block, std::vector<double>& u, std::vector<double>& g) const {
    std::copy(block.u.begin(), block.u.end(), u.begin() + static_cast<std::ptrdiff_t>(block.first_row * n_));
    std::copy(block.g.begin(), block.g.end(), g.begin() + static_cast<std::ptrdiff_t>(block.first_row));
  }
  std::function<WorkerScratch()> scratchFactory() const {
    return [this] {
      return WorkerScratch{g_.makeWorkspace(), std::vector<double>(n_), std::vector<double>(n_)};
    };
  }

  // The candidate of one chain step from `current`; false when the modified Metropolis move left
  // every component where it was (no evaluation needed).
  bool propose(const double* current, std::uint64_t sample, WorkerScratch& local) const {
    const std::span<double> candidate(local.candidate), step(local.step);
    fillNormals(stream_, sample, step);
    if (!modified_metropolis_) {
      // Papaioannou et al. 2015: u' ~ N(r u, (1 - r^2) I) is reversible w.r.t. N(0, I).
      const double r = options_.proposal_correlation, innovation_scale = std::sqrt(1.0 - r * r);
      for (std::size_t d = 0; d < n_; ++d) candidate[d] = r * current[d] + innovation_scale * step[d];
      return true;
    }
    // Au & Beck Sect. 4: component k moves to xi_k = u_k + s z_k with probability
    // min(1, phi(xi_k) / phi(u_k)); the candidate is the current point if none moves.
    bool moved = false;
    for (std::size_t d = 0; d < n_; ++d) {
      const double proposed = current[d] + options_.proposal_spread * step[d];
      const double ratio = std::exp(0.5 * (current[d] * current[d] - proposed * proposed));
      const double uniform =
          CounterStream::openClosedUniform(stream_.bits(stream_.counter(sample, normal_slots_ + d)));
      const bool take = uniform <= ratio;
      candidate[d] = take ? proposed : current[d];
      moved = moved || take;
    }
    return moved;
  }

  // One chain: rows u[0..) and values g[0..) of its chain_length_ steps, step 0 the seed; step s is
  // sample `first_sample` + s of the stream.
  void advanceChain(std::uint64_t first_sample, double threshold, WorkerScratch& local, ChainTally& tally,
                    double* u, double* g) const {
    for (std::uint64_t s = 1; s < chain_length_; ++s) {
      const double* current = u + (s - 1) * n_;
      double* next = u + s * n_;
      if (propose(current, first_sample + s, local)) {
        const double value = checkedValue(g_, local.candidate, *local.workspace);
        ++tally.evaluations;
        if (value <= threshold) {
          std::copy_n(local.candidate.data(), n_, next);
          g[s] = value;
          ++tally.accepted;
          continue;
        }
      }
      std::copy_n(current, n_, next);
      g[s] = g[s - 1];
    }
  }

  const LimitState& g_;
  const SubsetOptions& options_;
  const RunControl& run_;
  const std::size_t n_;
  const std::uint64_t samples_, chains_, chain_length_;
  const bool modified_metropolis_;
  // Counters [0, normal_slots_) of a sample feed Box-Muller pairs, [normal_slots_, normal_slots_ + n)
  // the component-wise acceptance uniforms of the modified Metropolis move.
  const std::uint64_t normal_slots_;
  const CounterStream stream_;
  // The current level's samples (row i: u_i) and g values, and the next level's, swapped per level.
  std::vector<double> u_, next_u_, g_values_, next_g_values_;
  bool rows_from_stream_ = false;  // u_ holds no rows: level 0's are drawn from the stream again
  std::vector<std::uint64_t> order_;
  std::vector<unsigned char> indicator_;
};

}  // namespace

namespace {

// The estimate of a run's levels: p with Au-Beck's bound on its c.o.v. and the interval p (1 +- z cov).
Estimate subsetEstimate(SubsetDetail detail, double pf, std::uint64_t evaluations, double confidence) {
  Estimate e;
  e.estimator = Estimator::kSubsetSimulation;
  e.p = pf;
  e.cov = detail.cov_upper;
  e.standard_error = pf * detail.cov_upper;
  e.ess = std::numeric_limits<double>::quiet_NaN();
  e.reliable = pf > 0.0 && std::isfinite(detail.cov_upper) && detail.cov_upper > 0.0;
  setConfidence(e, confidence);
  e.samples = e.evaluations = evaluations;
  e.failures = detail.levels.empty() ? 0 : detail.levels.back().failures;
  e.detail = std::move(detail);
  return e;
}

}  // namespace

Estimate runSubsetSimulation(const LimitState& g, const SubsetOptions& options,
                             const RunControl& run_control) {
  throwIfInvalid(options.validationError());
  throwIfInvalid(run_control.validationError());
  const int dimension = g.dimension();
  if (dimension < 1) throw InputError("g.dimension(): must be >= 1, got " + std::to_string(dimension));
  const auto start = std::chrono::steady_clock::now();
  SubsetRun run(g, options, run_control);
  SubsetDetail detail;
  detail.samples_per_level = options.samples_per_level;
  detail.ranks = run_control.processes ? run_control.processes->size() : 1;
  detail.chains_per_level = run.chains();
  run.levelZero();
  std::uint64_t evaluations = options.samples_per_level;
  StopReason stop_reason = StopReason::kMaxLevels;
  double acceptance_rate = 1.0, sum_delta_squared = 0.0, sum_delta = 0.0, pf = 1.0;
  for (int level = 0;; ++level) {
    const bool failure_level = run.failures() >= run.chains();
    const bool last = failure_level || level + 1 == options.max_levels;
    SubsetLevel record = run.selectLevel(last);
    record.acceptance_rate = acceptance_rate;
    const double p = record.conditional_probability;
    record.gamma = level == 0 ? 0.0 : run.chainCorrelation(p);
    // Au & Beck Eq. 25 (level 0, independent samples) and Eq. 29 (chains).
    const double delta_squared =
        p > 0.0 ? std::max(0.0, (1.0 - p) / (p * static_cast<double>(options.samples_per_level)) *
                                    (1.0 + record.gamma))
                : std::numeric_limits<double>::infinity();
    record.cov = std::sqrt(delta_squared);
    sum_delta_squared += delta_squared;
    sum_delta += record.cov;
    pf *= p;
    detail.levels.push_back(record);
    if (last) {
      stop_reason = failure_level ? StopReason::kFailureLevel : StopReason::kMaxLevels;
      break;
    }
    acceptance_rate = run.runChains(level, record.threshold, evaluations);
  }
  detail.cov_au_beck = std::sqrt(sum_delta_squared);
  detail.cov_upper = sum_delta;
  detail.threads_given = run_control.threads;
  detail.threads_used = run.workers();
  Estimate e = subsetEstimate(std::move(detail), pf, evaluations, options.confidence);
  e.stop_reason = stop_reason;
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

}  // namespace mmrel::mc
