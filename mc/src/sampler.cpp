#include "mmrel/mc/sampler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "mmrel/core/error.hpp"
#include "mmrel/mc/block_runner.hpp"

namespace mmrel::mc {

namespace {

constexpr std::uint64_t kBlocksPerWave = 64;  // fixed: part of the deterministic reduction order

Estimate estimateOf(std::uint64_t k, std::uint64_t n, double confidence) {
  return crudeEstimate(k, n, confidence);
}

}  // namespace

std::string SamplerOptions::validationError() const {
  if (samples == 0) return "samples: must be >= 1, got 0";
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0)) {
    return "confidence: must lie in (0, 1), got " + formatValue(confidence);
  }
  if (threads < 0) return "threads: must be >= 0 (0: all cores), got " + std::to_string(threads);
  if (!std::isfinite(target_rel_halfwidth) || target_rel_halfwidth < 0.0) {
    return "target_rel_halfwidth: must be >= 0 (0: off), got " + formatValue(target_rel_halfwidth);
  }
  if (block_size == 0 || block_size % kBatchSize != 0) {
    return "block_size: must be a positive multiple of " + std::to_string(kBatchSize) + ", got " +
           std::to_string(block_size);
  }
  return "";
}

SamplerSummary runSampler(const VerificationSystem& system, const SamplerOptions& options) {
  const std::string error = options.validationError();
  if (!error.empty()) throw InputError(error);
  system.validate();

  // The quantity a relative-half-width target applies to.
  std::string target = options.target_quantity;
  if (target.empty()) target = system.parallel.empty() ? "series" : "parallel";
  int target_component = -1;
  if (target != "series" && target != "parallel" && target != "system") {
    for (std::size_t c = 0; c < system.components.size(); ++c) {
      if (system.components[c].name == target) target_component = static_cast<int>(c);
    }
    if (target_component < 0) throw InputError("target_quantity: no such quantity \"" + target + "\"");
  }
  if (target == "parallel" && system.parallel.empty()) {
    throw InputError("target_quantity: \"parallel\" but the system has no parallel part (no leader)");
  }
  if (target == "system" && !system.general) {
    throw InputError("target_quantity: \"system\" but the scenario defines no general system");
  }

  const BatchedKernel kernel(system, options.seed);
  SamplerSummary summary;
  summary.options = options;
  summary.threads_given = options.threads;
  summary.target_quantity = options.target_rel_halfwidth > 0.0 ? target : "";
  summary.tally.reset(kernel.componentCount(), kernel.pairCount());
  const BlockPlan plan{options.samples, options.block_size, kBlocksPerWave, options.threads};
  // The failures the relative half-width target looks at.
  auto targetFailures = [&](const Tally& t) {
    return target == "series"     ? t.series_failures
           : target == "parallel" ? t.parallel_failures
           : target == "system"   ? t.general_failures
                                  : t.component_failures[static_cast<std::size_t>(target_component)];
  };
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const BlockRun run = runBlocks<Tally, KernelWorkspace>(
      plan, [&] { return KernelWorkspace(kernel); },
      [&](std::uint64_t first, std::uint64_t count, KernelWorkspace& workspace, Tally& tally) {
        kernel.evaluate(first, count, workspace, tally);
      },
      [&](const Tally& block) {
        summary.tally.add(block);
        if (!(options.target_rel_halfwidth > 0.0)) return false;
        const std::uint64_t k = targetFailures(summary.tally);
        if (k == 0) return false;
        const Interval ci = clopperPearson(k, summary.tally.samples, options.confidence);
        const double p = static_cast<double>(k) / static_cast<double>(summary.tally.samples);
        return 0.5 * ci.length() / p <= options.target_rel_halfwidth;
      },
      [&](std::uint64_t done) {
        if (options.progress) options.progress({done, options.samples, seconds()});
      });
  summary.seconds = seconds();
  summary.samples = summary.tally.samples;
  summary.blocks = run.blocks;
  summary.threads_used = plan.workers();
  summary.stop_reason = run.stopped ? "target" : "samples";
  summary.samples_per_second =
      summary.seconds > 0 ? static_cast<double>(summary.samples) / summary.seconds : 0.0;
  summary.arm_samples_per_second = summary.samples_per_second * static_cast<double>(kernel.componentCount());

  // Estimates.
  const Tally& t = summary.tally;
  const double n = static_cast<double>(t.samples);
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    ComponentEstimate e;
    e.name = system.components[c].name;
    e.pf = estimateOf(t.component_failures[c], t.samples, options.confidence);
    e.mean_g = t.sum_g[c] / n;
    e.sd_g = std::sqrt(std::max(0.0, t.sum_g2[c] / n - e.mean_g * e.mean_g));
    summary.components.push_back(e);
  }
  for (std::size_t p = 0; p < system.pairs.size(); ++p) {
    PairEstimate e;
    e.first = system.pairs[p].first;
    e.second = system.pairs[p].second;
    e.pf = estimateOf(t.pair_failures[p], t.samples, options.confidence);
    const ComponentEstimate& a = summary.components[static_cast<std::size_t>(e.first)];
    const ComponentEstimate& b = summary.components[static_cast<std::size_t>(e.second)];
    e.rho_implied = impliedCorrelation(a.pf.p, b.pf.p, e.pf.p);
    const double cov = t.sum_gg[p] / n - a.mean_g * b.mean_g;
    e.g_correlation = a.sd_g > 0 && b.sd_g > 0 ? cov / (a.sd_g * b.sd_g) : std::nan("");
    summary.pairs.push_back(e);
  }
  summary.series = estimateOf(t.series_failures, t.samples, options.confidence);
  summary.has_parallel = !system.parallel.empty();
  if (summary.has_parallel) summary.parallel = estimateOf(t.parallel_failures, t.samples, options.confidence);
  summary.has_general = system.general.has_value();
  if (summary.has_general) summary.general = estimateOf(t.general_failures, t.samples, options.confidence);
  return summary;
}

}  // namespace mmrel::mc
