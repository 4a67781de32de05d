#include "mmrel/mc/importance_sampling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <boost/math/distributions/normal.hpp>

#include "mmrel/core/error.hpp"
#include "mmrel/mc/block_runner.hpp"
#include "mmrel/mc/stream.hpp"
#include "stream_normals.hpp"

namespace mmrel::mc {

namespace {

constexpr std::uint64_t kBlocksPerWave = 16;  // fixed: part of the deterministic reduction order
// The control-variate variance is estimated from the samples where the exact and the linearized
// failure disagree; with fewer of them than this the estimate of it is not trusted (with none it would
// be 0), and the plain IS estimate stays the headline.
constexpr std::uint64_t kMinDiscordantSamples = 30;

// Sums of one block, accumulated in sample order.
struct BlockSums {
  std::uint64_t samples = 0, failures = 0, discordant = 0;
  double w = 0, w2 = 0;          // all weights
  double y = 0, y2 = 0;          // y = w 1{fail}
  double c = 0, c2 = 0, yc = 0;  // c = w C (control)
  void add(const BlockSums& o) {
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

struct Scratch {
  std::unique_ptr<LimitStateWorkspace> workspace;
  std::vector<double> u, g, arm_u;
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

std::string ImportanceOptions::validationError() const {
  if (max_samples < 2) return "max_samples: must be >= 2, got " + std::to_string(max_samples);
  if (block_size == 0) return "block_size: must be >= 1, got 0";
  if (!std::isfinite(target_cov) || target_cov < 0.0)
    return "target_cov: must be >= 0 (0: off), got " + formatValue(target_cov);
  if (threads < 0) return "threads: must be >= 0 (0: all cores), got " + std::to_string(threads);
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0))
    return "confidence: must lie in (0, 1), got " + formatValue(confidence);
  return "";
}

ImportanceSummary runImportanceSampling(const SystemLimitState& g, const ImportanceProposal& proposal,
                                        const LinearControl* control, const ImportanceOptions& options) {
  const std::string error = options.validationError();
  if (!error.empty()) throw InputError(error);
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

  const auto started = std::chrono::steady_clock::now();
  const int n = g.dimension();
  const std::size_t nc = g.figure().components.size();
  // Dimension 0 picks the mixture component, 1..n feed Box-Muller pairs; an odd n needs one spare
  // dimension so that the last pair does not read the next sample's dimension 0.
  const CounterStream stream(options.seed,
                             static_cast<std::uint64_t>(n) + 1 + static_cast<std::uint64_t>(n & 1));
  // Cumulative mixture weights and the centres' log normalizers -|mu|^2 / 2.
  // log w_m - |mu_m|^2 / 2 of each centre, and the range of coordinates where its mean is non-zero
  // (the blocks of its cut set), over which alone the dot product mu_m . u runs.
  std::vector<double> cumulative, log_offset;
  std::vector<std::pair<int, int>> support;
  double running = proposal.defensive_weight;
  for (const MixtureCentre& m : proposal.centres) {
    running += m.weight;
    cumulative.push_back(running);
    log_offset.push_back(std::log(m.weight) - 0.5 * m.mean.squaredNorm());
    int first = 0, last = n;
    while (first < n && m.mean[first] == 0.0) ++first;
    while (last > first && m.mean[last - 1] == 0.0) --last;
    support.emplace_back(first, last);
  }
  int max_block = 0;
  for (const auto& b : g.blocks()) max_block = std::max(max_block, b.size);

  auto makeScratch = [&] {
    Scratch s;
    s.workspace = g.makeWorkspace();
    s.u.assign(static_cast<std::size_t>(n), 0.0);
    s.g.assign(nc, 0.0);
    s.arm_u.assign(static_cast<std::size_t>(max_block), 0.0);
    s.log_terms.assign(proposal.centres.size() + 1, 0.0);
    s.linear_fail.assign(nc, 0);
    return s;
  };

  auto evaluateBlock = [&](std::uint64_t first, std::uint64_t count, Scratch& s, BlockSums& sums) {
    sums = BlockSums{};
    for (std::uint64_t sample = first; sample < first + count; ++sample) {
      fillStreamNormals(stream, sample, 1, s.u);
      // The mixture component: dimension 0's uniform against the cumulative weights.
      const double pick = CounterStream::openClosedUniform(stream.bits(stream.counter(sample, 0)));
      if (pick > proposal.defensive_weight) {
        const std::size_t m = static_cast<std::size_t>(
            std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
        const Eigen::VectorXd& mean = proposal.centres[std::min(m, proposal.centres.size() - 1)].mean;
        for (int d = 0; d < n; ++d) s.u[static_cast<std::size_t>(d)] += mean[d];
      }
      // p/q = 1 / (w_0 + sum_m w_m exp(mu_m . u - |mu_m|^2 / 2)), by log-sum-exp.
      double weight = 1.0;
      if (!proposal.centres.empty()) {
        double largest = -std::numeric_limits<double>::infinity();
        std::size_t t = 0;
        if (proposal.defensive_weight > 0.0) {
          s.log_terms[t] = std::log(proposal.defensive_weight);
          largest = s.log_terms[t++];
        }
        for (std::size_t m = 0; m < proposal.centres.size(); ++m) {
          const Eigen::VectorXd& mean = proposal.centres[m].mean;
          double dot = 0.0;
          for (int d = support[m].first; d < support[m].second; ++d)
            dot += mean[d] * s.u[static_cast<std::size_t>(d)];
          s.log_terms[t] = log_offset[m] + dot;
          largest = std::max(largest, s.log_terms[t++]);
        }
        double sum = 0.0;
        for (std::size_t k = 0; k < t; ++k) sum += std::exp(s.log_terms[k] - largest);
        weight = std::exp(-(largest + std::log(sum)));
      }
      g.componentValues(s.u, *s.workspace, s.g);
      const bool failed = g.figure().structure.performance(s.g) <= 0.0;
      const double y = failed ? weight : 0.0;
      sums.samples += 1;
      sums.failures += failed ? 1 : 0;
      sums.w += weight;
      sums.w2 += weight * weight;
      sums.y += y;
      sums.y2 += y * y;
      if (control != nullptr) {
        for (std::size_t i = 0; i < nc; ++i) {
          const int b = g.componentBlock()[i];
          const int size = g.blocks()[static_cast<std::size_t>(b)].size;
          g.armInputs(s.u, b, std::span<double>(s.arm_u.data(), static_cast<std::size_t>(size)));
          const Eigen::Map<const Eigen::VectorXd> z(s.arm_u.data(), size);
          s.linear_fail[i] =
              (control->scaled_jacobians[i] * z).squaredNorm() > g.system().delta * g.system().delta;
        }
        double c = 0.0;
        for (const auto& cut : control->cut_sets) {
          bool all = true;
          for (int i : cut) all = all && s.linear_fail[static_cast<std::size_t>(i)];
          c += all ? 1.0 : 0.0;
        }
        sums.discordant += failed != (c > 0.0) ? 1 : 0;
        const double wc = weight * c;
        sums.c += wc;
        sums.c2 += wc * wc;
        sums.yc += y * wc;
      }
    }
  };

  ImportanceSummary r;
  r.options = options;
  r.threads_given = options.threads;
  const BlockPlan plan{options.max_samples, options.block_size, kBlocksPerWave, options.threads};
  r.threads_used = plan.workers();
  BlockSums total_sums;
  // Stop at the first block boundary where the headline estimate's CoV reaches the target.
  auto reduce = [&](const BlockSums& block) {
    total_sums.add(block);
    if (!(options.target_cov > 0.0) || total_sums.samples < options.min_samples) return false;
    const Estimates e = estimatesOf(total_sums, control);
    const bool cv = options.use_control_variate && total_sums.discordant >= kMinDiscordantSamples;
    const double p = cv ? e.pf_cv : e.pf_plain;
    const double var = cv ? e.var_cv : e.var_plain;
    return p > 0.0 && std::sqrt(var) / p <= options.target_cov;
  };
  const BlockRun run = runBlocks<BlockSums, Scratch>(plan, makeScratch, evaluateBlock, reduce);
  r.stop_reason = run.stopped ? "target_cov" : "max_samples";
  const Estimates e = estimatesOf(total_sums, control);
  r.samples = total_sums.samples;
  r.failures = total_sums.failures;
  r.pf_plain = e.pf_plain;
  r.standard_error_plain = std::sqrt(e.var_plain);
  r.has_control = control != nullptr;
  if (r.has_control) {
    r.pf_control = e.pf_cv;
    r.standard_error_control = std::sqrt(e.var_cv);
    r.control_coefficient = e.b;
    r.variance_reduction = e.var_cv > 0.0 ? e.var_plain / e.var_cv : 1.0;
  }
  r.control_discordant = total_sums.discordant;
  const bool cv =
      options.use_control_variate && r.has_control && total_sums.discordant >= kMinDiscordantSamples;
  r.control_used = cv;
  r.pf = cv ? r.pf_control : r.pf_plain;
  r.standard_error = cv ? r.standard_error_control : r.standard_error_plain;
  r.cov = r.pf > 0.0 ? r.standard_error / r.pf : std::numeric_limits<double>::infinity();
  r.ess = total_sums.w2 > 0.0 ? total_sums.w * total_sums.w / total_sums.w2 : 0.0;
  const double z = boost::math::quantile(boost::math::normal(), 0.5 + 0.5 * options.confidence);
  r.interval = {std::max(0.0, r.pf - z * r.standard_error), std::min(1.0, r.pf + z * r.standard_error)};
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace mmrel::mc
