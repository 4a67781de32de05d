#include "mmrel/mc/estimators/importance_sampling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/detail/stream.hpp"
#include "mmrel/mc/engine/detail/stream_normals.hpp"

namespace mmrel::mc {

namespace {

constexpr std::uint64_t kBlocksPerWave = 16;  // per process: when interrupts are polled (BlockPlan)
// The control-variate variance is estimated from the samples where the exact and the linearized
// failure disagree; with fewer of them than this the estimate of it is not trusted (with none it would
// be 0), and the plain IS estimate stays the headline.
constexpr std::uint64_t kMinDiscordantSamples = 30;

// Sums of one block, accumulated in sample order.
struct BlockSums {
  std::uint64_t samples = 0, failures = 0, discordant = 0;
  double w = 0, w2 = 0;               // all weights
  double y = 0, y2 = 0;               // y = w 1{fail}
  double c = 0, c2 = 0, yc = 0;       // c = w C (control)
  std::vector<double> score, score2;  // y s_k and (y s_k)^2 per active input (SampledSensitivity)
  void add(const BlockSums& o) {
    if (score.size() < o.score.size()) {
      score.resize(o.score.size(), 0.0);
      score2.resize(o.score.size(), 0.0);
    }
    for (std::size_t k = 0; k < o.score.size(); ++k) {
      score[k] += o.score[k];
      score2[k] += o.score2[k];
    }
    samples += o.samples;
    failures += o.failures;
    discordant += o.discordant;
    w += o.w;
    w2 += o.w2;
    y += o.y;
    y2 += o.y2;
    c += o.c;
    c2 += o.c2;
    yc += o.yc;
  }
};

// Between processes: the scalar sums as bytes, then the two score vectors.
struct BlockScalars {
  std::uint64_t samples, failures, discordant;
  double w, w2, y, y2, c, c2, yc;
};
void appendBlockBytes(const BlockSums& s, std::vector<std::byte>& out) {
  mc::appendBlockBytes(
      BlockScalars{s.samples, s.failures, s.discordant, s.w, s.w2, s.y, s.y2, s.c, s.c2, s.yc}, out);
  mc::appendBlockBytes(s.score, out);
  mc::appendBlockBytes(s.score2, out);
}
std::span<const std::byte> readBlockBytes(std::span<const std::byte> in, BlockSums& s) {
  BlockScalars b{};
  in = mc::readBlockBytes(in, b);
  s.samples = b.samples;
  s.failures = b.failures;
  s.discordant = b.discordant;
  s.w = b.w;
  s.w2 = b.w2;
  s.y = b.y;
  s.y2 = b.y2;
  s.c = b.c;
  s.c2 = b.c2;
  s.yc = b.yc;
  in = mc::readBlockBytes(in, s.score);
  return mc::readBlockBytes(in, s.score2);
}

struct Scratch {
  std::unique_ptr<LimitStateWorkspace> workspace;
  std::vector<double> u, g, arm_u;
  std::vector<double> z, shared_sum;  // every block's standardized inputs; their sums per shared input
  std::vector<double> log_terms;
  std::vector<std::uint8_t> linear_fail;
};

struct Estimates {
  double pf_plain = 0, var_plain = 0, pf_cv = 0, var_cv = 0, b = 0;
};

Estimates estimatesOf(const BlockSums& s, const LinearControl* control) {
  Estimates e;
  const double n = static_cast<double>(s.samples);
  if (n < 2) return e;
  const double correction = n / (n - 1.0);
  e.pf_plain = s.y / n;
  const double var_y = std::max(0.0, (s.y2 / n - e.pf_plain * e.pf_plain) * correction);
  e.var_plain = var_y / n;
  e.pf_cv = e.pf_plain;
  e.var_cv = e.var_plain;
  if (control != nullptr) {
    const double mean_c = s.c / n;
    const double var_c = std::max(0.0, (s.c2 / n - mean_c * mean_c) * correction);
    const double cov_yc = (s.yc / n - e.pf_plain * mean_c) * correction;
    if (var_c > 0.0) {
      e.b = cov_yc / var_c;
      e.pf_cv = e.pf_plain - e.b * (mean_c - control->mean);
      e.var_cv = std::max(0.0, var_y - cov_yc * cov_yc / var_c) / n;
    }
  }
  return e;
}

}  // namespace

Validation ImportanceSettings::validationError() const {
  if (block_size == 0) return ValidationError{"block_size", "must be >= 1", "0"};
  if (!std::isfinite(target_cov) || target_cov < 0.0)
    return ValidationError{"target_cov", "must be >= 0 (0: off)", formatValue(target_cov)};
  if (!(defensive_weight > 0.0) || !(defensive_weight <= 1.0))
    return ValidationError{"defensive_weight", "must lie in (0, 1]", formatValue(defensive_weight)};
  if (max_centres < 1) return ValidationError{"max_centres", "must be >= 1", "0"};
  if (!std::isfinite(merge_radius) || merge_radius < 0.0)
    return ValidationError{"merge_radius", "must be >= 0 (0: off)", formatValue(merge_radius)};
  return std::nullopt;
}

Validation ImportanceOptions::validationError() const {
  if (max_samples < 2) return ValidationError{"max_samples", "must be >= 2", std::to_string(max_samples)};
  if (Validation e = ImportanceSettings::validationError()) return e;
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0))
    return ValidationError{"confidence", "must lie in (0, 1)", formatValue(confidence)};
  return std::nullopt;
}

namespace {

// Throws InputError for a proposal or control that does not fit the limit state.
void validateProposal(const SystemLimitState& g, const ImportanceProposal& proposal,
                      const LinearControl* control) {
  double total = proposal.defensive_weight;
  for (const MixtureCentre& m : proposal.centres) {
    if (!(m.weight >= 0.0) || m.mean.size() != g.dimension())
      throw InputError("importance proposal: a centre has a negative weight or the wrong dimension");
    total += m.weight;
  }
  if (!(proposal.defensive_weight >= 0.0) || std::abs(total - 1.0) > 1e-12)
    throw InputError("importance proposal: the weights must sum to 1, got " + formatValue(total));
  if (control != nullptr && control->scaled_jacobians.size() != g.figure().components.size())
    throw InputError("control variate: one scaled Jacobian per figure component is needed");
}

// The defensive mixture q = w_0 phi(u) + sum_m w_m phi(u - mu_m), prepared for sampling: the
// cumulative weights, log w_m - |mu_m|^2 / 2 of each centre, and the range of coordinates where its
// mean is non-zero (the blocks of its cut set), over which alone the dot product mu_m . u runs.
class Mixture {
 public:
  Mixture(const ImportanceProposal& proposal, int n) : proposal_(proposal) {
    double running = proposal.defensive_weight;
    for (const MixtureCentre& m : proposal.centres) {
      running += m.weight;
      cumulative_.push_back(running);
      log_offset_.push_back(std::log(m.weight) - 0.5 * m.mean.squaredNorm());
      int first = 0, last = n;
      while (first < n && m.mean[first] == 0.0) ++first;
      while (last > first && m.mean[last - 1] == 0.0) --last;
      support_.emplace_back(first, last);
    }
  }

  std::size_t centres() const { return proposal_.centres.size(); }

  // Moves a standard-normal u to the centre that the uniform `pick` selects (none: defensive).
  void shift(double pick, std::vector<double>& u) const {
    if (!(pick > proposal_.defensive_weight)) return;
    const auto m = static_cast<std::size_t>(std::lower_bound(cumulative_.begin(), cumulative_.end(), pick) -
                                            cumulative_.begin());
    const Eigen::VectorXd& mean = proposal_.centres[std::min(m, centres() - 1)].mean;
    for (std::size_t d = 0; d < u.size(); ++d) u[d] += mean[static_cast<Eigen::Index>(d)];
  }

  // p/q = 1 / (w_0 + sum_m w_m exp(mu_m . u - |mu_m|^2 / 2)), by log-sum-exp.
  double weight(const std::vector<double>& u, std::vector<double>& log_terms) const {
    if (proposal_.centres.empty()) return 1.0;
    double largest = -std::numeric_limits<double>::infinity();
    std::size_t t = 0;
    if (proposal_.defensive_weight > 0.0) {
      log_terms[t] = std::log(proposal_.defensive_weight);
      largest = log_terms[t++];
    }
    for (std::size_t m = 0; m < centres(); ++m) {
      const Eigen::VectorXd& mean = proposal_.centres[m].mean;
      double dot = 0.0;
      for (int d = support_[m].first; d < support_[m].second; ++d)
        dot += mean[d] * u[static_cast<std::size_t>(d)];
      log_terms[t] = log_offset_[m] + dot;
      largest = std::max(largest, log_terms[t++]);
    }
    double sum = 0.0;
    for (std::size_t k = 0; k < t; ++k) sum += std::exp(log_terms[k] - largest);
    return std::exp(-(largest + std::log(sum)));
  }

 private:
  const ImportanceProposal& proposal_;
  std::vector<double> cumulative_, log_offset_;
  std::vector<std::pair<int, int>> support_;
};

// C(u): the sum over the control's minimal cut sets of the product of the linearized failures.
double linearizedFailure(const SystemLimitState& g, const LinearControl& control, Scratch& s) {
  const std::size_t nc = g.figure().components.size();
  for (std::size_t i = 0; i < nc; ++i) {
    const int b = g.componentBlock()[i];
    const int size = g.blocks()[static_cast<std::size_t>(b)].size;
    g.armInputs(s.u, b, std::span<double>(s.arm_u.data(), static_cast<std::size_t>(size)));
    const Eigen::Map<const Eigen::VectorXd> z(s.arm_u.data(), size);
    s.linear_fail[i] = (control.scaled_jacobians[i] * z).squaredNorm() > g.system().delta * g.system().delta;
  }
  double c = 0.0;
  for (const auto& cut : control.cut_sets) {
    bool all = true;
    for (int i : cut) all = all && s.linear_fail[static_cast<std::size_t>(i)];
    c += all ? 1.0 : 0.0;
  }
  return c;
}

// The score s_k = z_k (R^-1 z)_k - 1 of every active input of the figure's arms (blocks in order) at u,
// into s.z: d log p / d sigma_k times sigma_k. Without coupling R = I and s_k = z_k^2 - 1; with it, the
// m arms sharing input k have correlation c, and R^-1 over them is (I - c / (1 - c + m c) 11') / (1 - c).
void scoresAt(const SystemLimitState& g, const std::vector<int>& shared_count, Scratch& s) {
  const double c = g.coupling();
  std::fill(s.shared_sum.begin(), s.shared_sum.end(), 0.0);
  std::size_t k = 0;
  for (std::size_t b = 0; b < g.blocks().size(); ++b) {
    const auto& block = g.blocks()[b];
    g.armInputs(s.u, static_cast<int>(b),
                std::span<double>(s.z.data() + k, static_cast<std::size_t>(block.size)));
    if (c > 0.0)
      for (int j = 0; j < block.size; ++j)
        s.shared_sum[static_cast<std::size_t>(block.shared_position[static_cast<std::size_t>(j)])] +=
            s.z[k + static_cast<std::size_t>(j)];
    k += static_cast<std::size_t>(block.size);
  }
  k = 0;
  for (const auto& block : g.blocks())
    for (int j = 0; j < block.size; ++j, ++k) {
      const double z = s.z[k];
      double shared_sum = 0.0, shrink = 0.0;
      if (c > 0.0) {
        const auto p = static_cast<std::size_t>(block.shared_position[static_cast<std::size_t>(j)]);
        const double m = shared_count[p];
        shared_sum = s.shared_sum[p];
        shrink = c / (1.0 - c + m * c);
      }
      s.z[k] = inputScore(z, shared_sum, shrink, c);
    }
}

// Whether the control-variate estimate is the headline: asked for, available, and with enough samples
// where exact and linearized failure disagree for its variance to be trusted.
bool controlIsHeadline(const BlockSums& sums, const LinearControl* control,
                       const ImportanceOptions& options) {
  return options.control_variate && control != nullptr && sums.discordant >= kMinDiscordantSamples;
}

// The headline estimate, its interval, and the plain and control-variate ones, from the sums.
// The estimate from the run's sums: the headline (the control-variate one where it is used), clipped to
// [0, 1], with its normal interval; reliable with at least kMinFailuresForVerdict failed samples and a
// finite, positive standard error (the normal interval of a handful of weighted failures understates
// the error).
Estimate estimateOf(const BlockSums& sums, const LinearControl* control, const ImportanceOptions& options) {
  const Estimates e = estimatesOf(sums, control);
  Estimate r;
  r.estimator = Estimator::kImportanceSampling;
  r.samples = r.evaluations = sums.samples;
  r.failures = sums.failures;
  ImportanceDetail d;
  d.pf_plain = e.pf_plain;
  d.standard_error_plain = std::sqrt(e.var_plain);
  d.has_control = control != nullptr;
  if (d.has_control) {
    d.pf_control = e.pf_cv;
    d.standard_error_control = std::sqrt(e.var_cv);
    d.control_coefficient = e.b;
    d.variance_reduction = e.var_cv > 0.0 ? e.var_plain / e.var_cv : 1.0;
  }
  d.control_discordant = sums.discordant;
  const bool cv = controlIsHeadline(sums, control, options);
  d.control_used = cv;
  r.p = cv ? d.pf_control : d.pf_plain;
  // The weighted mean is unbiased but not bounded: where nearly every sample fails, the weights' own
  // sampling error can carry it past 1 (clearance_sigma 90 deg: 1.00000007), and a control variate can
  // carry it below 0. The headline is a probability, clipped; pf_plain / pf_control keep the raw value.
  d.clipped_to_unit_interval = r.p < 0.0 || r.p > 1.0;
  r.p = std::clamp(r.p, 0.0, 1.0);
  r.standard_error = cv ? d.standard_error_control : d.standard_error_plain;
  r.cov = r.p > 0.0 ? r.standard_error / r.p : std::numeric_limits<double>::infinity();
  r.ess = sums.w2 > 0.0 ? sums.w * sums.w / sums.w2 : 0.0;
  r.reliable = r.failures >= kMinFailuresForVerdict && r.p > 0.0 && r.standard_error > 0.0 &&
               std::isfinite(r.standard_error);
  setConfidence(r, options.confidence);
  r.detail = d;
  return r;
}

}  // namespace

Estimate runImportanceSampling(const SystemLimitState& g, const ImportanceProposal& proposal,
                               const LinearControl* control, const ImportanceOptions& options,
                               const RunControl& run_control) {
  throwIfInvalid(options.validationError());
  throwIfInvalid(run_control.validationError());
  validateProposal(g, proposal, control);
  const auto started = std::chrono::steady_clock::now();
  const int n = g.dimension();
  const std::size_t nc = g.figure().components.size();
  // Dimension 0 picks the mixture component, 1..n feed Box-Muller pairs; an odd n needs one spare
  // dimension so that the last pair does not read the next sample's dimension 0.
  const CounterStream stream(run_control.seed,
                             static_cast<std::uint64_t>(n) + 1 + static_cast<std::uint64_t>(n & 1));
  const Mixture mixture(proposal, n);
  int max_block = 0;
  for (const auto& b : g.blocks()) max_block = std::max(max_block, b.size);
  std::size_t inputs = 0;  // active inputs over the figure's arms, and the arms sharing each shared input
  std::vector<int> shared_count(static_cast<std::size_t>(g.sharedSize()), 0);
  for (const auto& b : g.blocks()) {
    inputs += static_cast<std::size_t>(b.size);
    for (int p : b.shared_position) ++shared_count[static_cast<std::size_t>(p)];
  }
  auto makeScratch = [&] {
    Scratch s;
    s.z.assign(inputs, 0.0);
    s.shared_sum.assign(shared_count.size(), 0.0);
    s.workspace = g.makeWorkspace();
    s.u.assign(static_cast<std::size_t>(n), 0.0);
    s.g.assign(nc, 0.0);
    s.arm_u.assign(static_cast<std::size_t>(max_block), 0.0);
    s.log_terms.assign(mixture.centres() + 1, 0.0);
    s.linear_fail.assign(nc, 0);
    return s;
  };
  auto evaluateBlock = [&](std::uint64_t first, std::uint64_t count, Scratch& s, BlockSums& sums) {
    sums = BlockSums{};
    sums.score.assign(inputs, 0.0);
    sums.score2.assign(inputs, 0.0);
    for (std::uint64_t sample = first; sample < first + count; ++sample) {
      fillStreamNormals(stream, sample, 1, s.u);
      // The mixture component: dimension 0's uniform against the cumulative weights.
      mixture.shift(CounterStream::openClosedUniform(stream.bits(stream.counter(sample, 0))), s.u);
      const double weight = mixture.weight(s.u, s.log_terms);
      g.componentValues(s.u, *s.workspace, s.g);
      const bool failed = g.figure().structure.performance(s.g) <= 0.0;
      const double y = failed ? weight : 0.0;
      sums.samples += 1;
      sums.failures += failed ? 1 : 0;
      sums.w += weight;
      sums.w2 += weight * weight;
      sums.y += y;
      sums.y2 += y * y;
      if (failed) {
        scoresAt(g, shared_count, s);
        for (std::size_t k = 0; k < inputs; ++k) {
          const double ys = y * s.z[k];
          sums.score[k] += ys;
          sums.score2[k] += ys * ys;
        }
      }
      if (control == nullptr) continue;
      const double c = linearizedFailure(g, *control, s);
      sums.discordant += failed != (c > 0.0) ? 1 : 0;
      const double wc = weight * c;
      sums.c += wc;
      sums.c2 += wc * wc;
      sums.yc += y * wc;
    }
  };

  BlockPlan plan{options.max_samples, options.block_size, kBlocksPerWave, run_control.threads};
  plan.processes = run_control.processes.get();
  BlockSums total_sums;
  // Stop at the first block boundary where the headline estimate's CoV reaches the target.
  auto reduce = [&](const BlockSums& block) {
    total_sums.add(block);
    if (!(options.target_cov > 0.0) || total_sums.samples < options.min_samples) return false;
    const Estimates e = estimatesOf(total_sums, control);
    const bool cv = controlIsHeadline(total_sums, control, options);
    const double p = cv ? e.pf_cv : e.pf_plain;
    const double var = cv ? e.var_cv : e.var_plain;
    return p > 0.0 && std::sqrt(var) / p <= options.target_cov;
  };
  const BlockRun run =
      runBlocks<BlockSums, Scratch>(plan, makeScratch, evaluateBlock, reduce, {}, run_control.interrupted);
  Estimate r = estimateOf(total_sums, control, options);
  r.stop_reason = run.stopped ? StopReason::kTargetCov : StopReason::kMaxSamples;
  ImportanceDetail& detail = std::get<ImportanceDetail>(r.detail);
  detail.threads_used = plan.workers();
  detail.spread = run.spread;
  // dPf/dsigma_k = E_q[w 1_F s_k] / sigma_k, with the standard error of that sample mean.
  std::size_t k = 0;
  for (const auto& b : g.blocks())
    for (int j = 0; j < b.size && total_sums.samples > 1; ++j, ++k)
      r.sensitivities.push_back(sampledSensitivity(b.arm, b.active_inputs[static_cast<std::size_t>(j)],
                                                   b.active_sigma[j], total_sums.score[k],
                                                   total_sums.score2[k], total_sums.samples));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace mmrel::mc
