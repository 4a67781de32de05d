#include "mmrel/mc/estimators/sampler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"

namespace mmrel::mc {

namespace {

constexpr std::uint64_t kBlocksPerWave =
    64;  // per process: when progress, checkpoints and interrupts happen (BlockPlan)

Estimate estimateOf(std::uint64_t k, std::uint64_t n, double confidence) {
  return crudeEstimate(k, n, confidence);
}

}  // namespace

Validation CrudeSettings::validationError() const {
  if (samples == 0) return ValidationError{"samples", "must be >= 1", "0"};
  if (!std::isfinite(target_rel_halfwidth) || target_rel_halfwidth < 0.0) {
    return ValidationError{"target_rel_halfwidth", "must be >= 0 (0: off)",
                           formatValue(target_rel_halfwidth)};
  }
  if (block_size == 0 || block_size % kBatchSize != 0) {
    return ValidationError{"block_size", "must be a positive multiple of " + std::to_string(kBatchSize),
                           std::to_string(block_size)};
  }
  return std::nullopt;
}

Validation SamplerOptions::validationError() const {
  if (Validation e = CrudeSettings::validationError()) return e;
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0))
    return ValidationError{"confidence", "must lie in (0, 1)", formatValue(confidence)};
  return std::nullopt;
}

namespace {

// The quantity a relative-half-width target applies to: one of the systems, or one component.
struct Target {
  int system = -1, component = -1;  ///< index into VerificationSystem::systems or ::components
  std::string name;
  std::uint64_t failures(const Tally& t) const {
    return system >= 0 ? t.system_failures[static_cast<std::size_t>(system)]
                       : t.component_failures[static_cast<std::size_t>(component)];
  }
};

// Throws InputError naming target_quantity (the sampler's name of CrudeSettings::target in its errors,
// which the command line reads as --target) when the system has no such quantity.
Target resolveTarget(const VerificationSystem& system, const std::string& asked) {
  Target t;
  const bool has_parallel = system.find(SystemKind::kParallel) != nullptr;
  t.name = asked.empty() ? (has_parallel ? "parallel" : "series") : asked;
  const std::optional<System> figure = figureNamed(system, t.name);
  if (!figure) {
    const std::string constraint =
        t.name == "parallel" ? "\"parallel\" but the system has no parallel part (no leader)"
        : t.name == "system" ? "\"system\" but the scenario defines no general system"
                             : "no such quantity \"" + t.name + "\"";
    throw InputError(ValidationError{"target_quantity", constraint, ""});
  }
  if (figure->kind == SystemKind::kComponent) {
    t.component = system.indexOf(figure->components[0]);
  } else {
    t.system = static_cast<int>(system.find(figure->kind) - system.systems.data());
  }
  return t;
}

// Every estimate of the summary from its reduced tally, in figuresOf order.
void addEstimates(const VerificationSystem& system, double confidence, SamplerSummary& summary) {
  const Tally& t = summary.tally;
  const double n = static_cast<double>(t.samples);
  summary.figures = figuresOf(system);
  summary.component_count = system.components.size();
  summary.pair_count = system.pairs.size();
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    Estimate e = estimateOf(t.component_failures[c], t.samples, confidence);
    CrudeDetail& d = std::get<CrudeDetail>(e.detail);
    d.mean_g = t.sum_g[c] / n;
    d.sd_g = std::sqrt(std::max(0.0, t.sum_g2[c] / n - d.mean_g * d.mean_g));
    summary.estimates.push_back(std::move(e));
  }
  for (std::size_t p = 0; p < system.pairs.size(); ++p) {
    Estimate e = estimateOf(t.pair_failures[p], t.samples, confidence);
    const Estimate& a = summary.component(static_cast<std::size_t>(system.pairs[p].first));
    const Estimate& b = summary.component(static_cast<std::size_t>(system.pairs[p].second));
    const CrudeDetail &da = *a.crude(), &db = *b.crude();
    CrudeDetail& d = std::get<CrudeDetail>(e.detail);
    d.rho_implied = impliedCorrelation(a.p, b.p, e.p);
    const double cov = t.sum_gg[p] / n - da.mean_g * db.mean_g;
    d.g_correlation = da.sd_g > 0 && db.sd_g > 0 ? cov / (da.sd_g * db.sd_g) : std::nan("");
    summary.estimates.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < system.systems.size(); ++i)
    summary.estimates.push_back(estimateOf(t.system_failures[i], t.samples, confidence));
}

// The score-function dPf/dsigma of every score figure (components, pairs, systems) from its sums.
void addSensitivities(const BatchedKernel& kernel, SamplerSummary& summary) {
  const Tally& t = summary.tally;
  const std::vector<BatchedKernel::ScoreFigure>& figures = kernel.scoreFigures();
  for (std::size_t f = 0; f < figures.size(); ++f) {
    // The kernel's score figures are the components, the pairs, the systems: figuresOf order.
    std::vector<SampledSensitivity>& out = summary.estimates[f].sensitivities;
    for (std::size_t j = 0; j < figures[f].inputs.size(); ++j) {
      const BatchedKernel::ScoreInput& in = figures[f].inputs[j];
      const std::size_t at = figures[f].offset + j;
      out.push_back(
          sampledSensitivity(in.arm, in.input, in.sigma, t.score_sum[at], t.score_sum2[at], t.samples));
    }
  }
}

std::uint64_t ceilDiv(std::uint64_t a, std::uint64_t b) {
  return a / b + (a % b != 0 ? 1 : 0);
}

// A state the run cannot resume from, as a violation of RunControl::resume (front ends name their file).
[[noreturn]] void refuseResume(std::string why) {
  throw InputError(ValidationError{"resume", std::move(why), ""});
}

// A checkpoint continues this run only if it has this system's tally shape and holds exactly the
// samples of its blocks under this plan (another block size or sample count shows there).
void checkResumable(const SamplerCheckpoint& c, const Tally& shape, const BlockPlan& plan,
                    const std::vector<std::pair<int, int>>& pairs) {
  const Tally& t = c.tally;
  if (t.component_failures.size() != shape.component_failures.size() ||
      t.pair_failures.size() != shape.pair_failures.size() ||
      t.system_failures.size() != shape.system_failures.size() || t.sum_g.size() != shape.sum_g.size() ||
      t.sum_g2.size() != shape.sum_g2.size() || t.sum_gg.size() != shape.sum_gg.size() ||
      t.score_sum.size() != shape.score_sum.size() || t.score_sum2.size() != shape.score_sum2.size()) {
    refuseResume("the checkpoint's tally has " + std::to_string(t.component_failures.size()) +
                 " components, " + std::to_string(t.pair_failures.size()) + " pairs and " +
                 std::to_string(t.system_failures.size()) + " systems and " +
                 std::to_string(t.score_sum.size()) + " score sums (sampled_sensitivities); this run has " +
                 std::to_string(shape.component_failures.size()) + ", " +
                 std::to_string(shape.pair_failures.size()) + ", " +
                 std::to_string(shape.system_failures.size()) + " and " +
                 std::to_string(shape.score_sum.size()));
  }
  if (c.next_block > plan.blockCount()) {
    refuseResume("next_block " + std::to_string(c.next_block) + " is beyond this run's " +
                 std::to_string(plan.blockCount()) + " blocks (samples " + std::to_string(plan.items) + ")");
  }
  for (const std::vector<std::uint64_t>* counts :
       {&t.component_failures, &t.pair_failures, &t.system_failures}) {
    for (std::uint64_t k : *counts) {
      if (k > t.samples) {
        refuseResume("the checkpoint counts " + std::to_string(k) + " failures in " +
                     std::to_string(t.samples) + " samples");
      }
    }
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {  // both members fail in a pair's failing samples
    const auto [a, b] = pairs[k];
    const std::uint64_t fewest = std::min(t.component_failures[static_cast<std::size_t>(a)],
                                          t.component_failures[static_cast<std::size_t>(b)]);
    if (t.pair_failures[k] > fewest) {
      refuseResume("the checkpoint counts " + std::to_string(t.pair_failures[k]) + " failures of pair " +
                   std::to_string(k) + " (tally.pair_failures), more than its " + "components' " +
                   std::to_string(fewest));
    }
  }
  for (const std::vector<double>* sums : {&t.sum_g, &t.sum_g2, &t.sum_gg}) {
    for (double v : *sums) {
      if (!std::isfinite(v)) refuseResume("the checkpoint's sums of g hold " + formatValue(v));
    }
  }
  const std::uint64_t expected = std::min(plan.items, c.next_block * plan.block_size);
  if (t.samples != expected) {
    refuseResume("the checkpoint holds " + std::to_string(t.samples) + " samples in " +
                 std::to_string(c.next_block) + " blocks; blocks of " + std::to_string(plan.block_size) +
                 " (block_size) give " + std::to_string(expected));
  }
}

}  // namespace

const Estimate* SamplerSummary::find(SystemKind kind, TaskScope scope) const {
  for (std::size_t f = component_count + pair_count; f < figures.size(); ++f)
    if (figures[f].kind == kind && figures[f].scope == scope) return &estimates[f];
  return nullptr;
}

SamplerSummary runSampler(const VerificationSystem& system, const SamplerOptions& options,
                          const RunControl& run_control) {
  throwIfInvalid(options.validationError());
  throwIfInvalid(run_control.validationError());
  system.validate();
  const Target target = resolveTarget(system, options.target);

  const BatchedKernel kernel(system, run_control.seed, options.sampled_sensitivities);
  SamplerSummary summary;
  summary.options = options;
  summary.seed = run_control.seed;
  summary.threads_given = run_control.threads;
  summary.target = options.target_rel_halfwidth > 0.0 ? target.name : "";
  summary.tally.reset(kernel.componentCount(), kernel.pairCount(), kernel.systemCount(), kernel.scoreCount());
  BlockPlan plan{options.samples, options.block_size, kBlocksPerWave, run_control.threads};
  plan.processes = run_control.processes.get();
  plan.return_when_interrupted = run_control.report_when_interrupted;
  const std::optional<SamplerCheckpoint>& resume = run_control.resume;
  if (resume) {
    checkResumable(*resume, summary.tally, plan, system.pairs);
    summary.tally = resume->tally;
    plan.first_block = resume->next_block;
    // Ranks resuming different tallies could disagree on whether the target is already met, and then
    // one would skip the exchanges the others wait in: all refuse instead.
    if (plan.processes != nullptr) {
      std::vector<std::byte> state;
      appendBlockBytes(summary.tally, state);
      block_detail::agreeOnBytes(
          *plan.processes, state, "runSampler", "resumed another state",
          "the checkpoints' tallies differ: every rank must resume the same checkpoint");
    }
  }
  // The target, checked at each block boundary.
  auto target_met = [&](const Tally& t) {
    const std::uint64_t k = target.failures(t);
    if (!(options.target_rel_halfwidth > 0.0) || k == 0) return false;
    const Interval ci = clopperPearson(k, t.samples, options.confidence);
    const double p = static_cast<double>(k) / static_cast<double>(t.samples);
    return 0.5 * ci.length() / p <= options.target_rel_halfwidth;
  };
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // A checkpoint written after the target was met (the run's last) resumes to the same finished run.
  BlockRun run;
  run.blocks = plan.first_block;
  run.items = summary.tally.samples;
  run.stopped = resume && target_met(summary.tally);
  if (!run.stopped) {
    run = runBlocks<Tally, KernelWorkspace>(
        plan, [&] { return KernelWorkspace(kernel); },
        [&](std::uint64_t first, std::uint64_t count, KernelWorkspace& workspace, Tally& tally) {
          kernel.evaluate(first, count, workspace, tally);
        },
        [&](const Tally& block) {
          summary.tally.add(block);
          return target_met(summary.tally);
        },
        [&](std::uint64_t done) {
          if (run_control.progress) run_control.progress({done, options.samples, seconds()});
          if (run_control.checkpoint) run_control.checkpoint({ceilDiv(done, plan.block_size), summary.tally});
        },
        run_control.interrupted);
  }
  summary.seconds = seconds();
  summary.samples = summary.tally.samples;
  summary.blocks = run.blocks;
  summary.threads_used = plan.workers();
  summary.spread = run.spread;
  summary.spread.ranks = plan.processes ? plan.processes->size() : 1;
  summary.stop_reason = run.stopped       ? StopReason::kTarget
                        : run.interrupted ? StopReason::kInterrupted
                                          : StopReason::kSamples;
  const std::uint64_t sampled_here =  // a resumed run's rate counts its own samples
      summary.samples - (resume ? resume->tally.samples : 0);
  summary.samples_per_second =
      summary.seconds > 0 ? static_cast<double>(sampled_here) / summary.seconds : 0.0;
  summary.arm_samples_per_second = summary.samples_per_second * static_cast<double>(kernel.componentCount());
  addEstimates(system, options.confidence, summary);
  addSensitivities(kernel, summary);
  return summary;
}

void sampleErrorNorms(const VerificationSystem& system, int component, std::span<double> out,
                      const RunControl& run, std::span<double> deviations) {
  system.validate();
  throwIfInvalid(run.validationError());
  if (component < 0 || component >= static_cast<int>(system.components.size())) {
    throw InputError("component: index " + std::to_string(component) + " outside [0, " +
                     std::to_string(system.components.size()) + ")");
  }
  const auto& comp = system.components[static_cast<std::size_t>(component)];
  const std::size_t row = 3 * system.arms[static_cast<std::size_t>(comp.id.arm)].model.links().size();
  if (!deviations.empty() && deviations.size() != out.size() * row) {
    throw InputError("deviations: expected " + std::to_string(out.size() * row) + " values, got " +
                     std::to_string(deviations.size()));
  }
  const BatchedKernel kernel(system, run.seed);
  struct Nothing {};
  const BlockPlan plan{out.size(), SamplerOptions{}.block_size, kBlocksPerWave, run.threads};
  runBlocks<Nothing, KernelWorkspace>(
      plan, [&] { return KernelWorkspace(kernel); },
      [&](std::uint64_t first, std::uint64_t count, KernelWorkspace& workspace, Nothing&) {
        kernel.errorNorms(first, count, static_cast<std::size_t>(component), workspace, out.data() + first,
                          deviations.empty() ? nullptr : deviations.data() + first * row);
      },
      [](const Nothing&) { return false; }, {}, run.interrupted);
}

}  // namespace mmrel::mc
