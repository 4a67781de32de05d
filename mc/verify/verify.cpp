#include "mmrel/mc/verify/verify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include <tbb/task_arena.h>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/task.hpp"

namespace mmrel::mc {

namespace {

// The rare-event estimators' sample limit is per figure and must allow a first subset level.
Validation rareEventSamplesError(const VerifyOptions& options, Estimator estimator) {
  const std::uint64_t samples = options.rare.max_samples_per_figure;
  if (samples >= kMinRareEventSamples) return std::nullopt;
  return ValidationError{
      "rare.max_samples_per_figure",
      "must be >= " + std::to_string(kMinRareEventSamples) + " with estimator " + toString(estimator),
      std::to_string(samples)};
}

std::string scientificText(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4e", v);
  return buffer;
}

// The analytic system that holds a component (the followers' parallel system, else the series
// system) and the component's position in it.
std::pair<const SystemAnalysis*, std::size_t> hostOf(const SystemReliability& analytic,
                                                     const VerificationSystem& system, int component) {
  const bool follower = system.isFollower(component) && analytic.parallel_system;
  const std::vector<int>& members = system.membersOf(follower ? FigureKind::kParallel : FigureKind::kSeries);
  const auto position =
      static_cast<std::size_t>(std::find(members.begin(), members.end(), component) - members.begin());
  const SystemAnalysis* host = follower ? &*analytic.parallel_system : &analytic.series_system;
  if (position >= host->components.size())  // the analytic and the sampled models disagree
    throw std::logic_error("verify: component " + std::to_string(component) + " has no analytic value");
  return {host, position};
}

// The analytic values a figure is checked against, into f.checks (and a pair's rho). The rare-event
// paths add the FORM / SORM values of a component and every figure's first-order estimate, which the
// crude report does not list.
void addAnalyticValues(const VerificationReport& report, FigureVerification& f) {
  const Figure& figure = f.figure;
  const FigureEstimate* rare = f.rare ? &*f.rare : nullptr;
  std::vector<AnalyticCheck>& values = f.checks;
  auto point = [&](CheckMethod method, double v) { values.push_back(AnalyticCheck::valueOf(method, v)); };
  const SystemReliability& analytic = report.analytic;
  switch (figure.kind) {
    case FigureKind::kComponent: {
      const int c = figure.components[0];
      const auto [host, k] = hostOf(analytic, report.system, c);
      point(CheckMethod::kFosm, host->components[k].reliability.fosm.pf);
      point(CheckMethod::kLinearExact, host->components[k].reliability.linear_exact.pf);
      if (rare == nullptr) break;
      const FormResult& form = report.forms[static_cast<std::size_t>(c)].form.form;
      point(CheckMethod::kFormSingle, form.pf_single);
      point(CheckMethod::kFormMulti, form.pf_multi);
      point(CheckMethod::kSormBreitung, form.sorm_multi_breitung);
      point(CheckMethod::kSormHohenbichler, form.sorm_multi_hohenbichler);
      point(CheckMethod::kSormTvedt, form.sorm_multi_tvedt);
      break;
    }
    case FigureKind::kPair: {
      const auto [host, a] = hostOf(analytic, report.system, figure.components[0]);
      const std::size_t b = hostOf(analytic, report.system, figure.components[1]).second;
      for (const PairFailure& p : host->pairs) {
        if (static_cast<std::size_t>(p.first) != a || static_cast<std::size_t>(p.second) != b) continue;
        point(CheckMethod::kEq28, p.pf);
        f.rho_assumed = p.rho;
        // The model's value, with its stated numerical error.
        const double model = host->model.probabilities.pf_pair(p.first, p.second);
        const double error = host->model.pair_relative_error(p.first, p.second) * model;
        if (std::isfinite(model))
          values.push_back(
              AnalyticCheck::valueOf(CheckMethod::kModelPair, model, CheckBasis::kFirstOrderModel, error));
      }
      break;
    }
    case FigureKind::kSeries:
    case FigureKind::kParallel:
    case FigureKind::kSystem: {
      if (figure.kind == FigureKind::kSystem && !analytic.general_system)
        throw std::logic_error("verify: the general system has no analytic value");
      const std::vector<NamedInterval>& methods = figure.kind == FigureKind::kSeries ? analytic.series_methods
                                                  : figure.kind == FigureKind::kParallel
                                                      ? analytic.parallel_methods
                                                      : analytic.general_system->methods;
      for (const NamedInterval& n : methods) values.push_back(AnalyticCheck::boundOf(n, CheckBasis::kPaper));
      const FirstOrderModel& host = figure.kind == FigureKind::kSeries     ? analytic.series_system.model
                                    : figure.kind == FigureKind::kParallel ? analytic.parallel_system->model
                                                                           : analytic.generalSystemModel();
      const std::vector<NamedInterval>& model =
          figure.kind == FigureKind::kSystem ? analytic.general_system->model_methods : host.methods;
      for (const NamedInterval& n : model)
        values.push_back(AnalyticCheck::boundOf(n, CheckBasis::kFirstOrderModel, host.absolute_error));
      break;
    }
  }
  if (rare != nullptr) point(CheckMethod::kFirstOrderEstimate, rare->first_order_pf);
  for (AnalyticCheck& c : values) c.verdict = verdictOf(f.estimate, c.value, c.error);
}

// The batched crude kernel's estimates of every figure.
void verifyCrude(VerificationReport& report, const RunControl& run) {
  report.crude = runSampler(report.system, crudeSamplerOptions(report.options), run);
  const SamplerSummary& s = *report.crude;
  if (s.stop_reason == StopReason::kInterrupted) {
    report.notes.push_back("interrupted after " + std::to_string(s.samples) + " of " +
                           std::to_string(s.options.samples) +
                           " samples: a partial report, whose estimates and intervals are those of the "
                           "samples so far");
  }
  std::size_t pair = 0;
  for (const Figure& figure : figuresOf(report.system)) {
    FigureVerification f;
    f.figure = figure;
    switch (figure.kind) {
      case FigureKind::kComponent: {
        const ComponentEstimate& c = s.components[static_cast<std::size_t>(figure.components[0])];
        f.estimate = c.pf;
        f.mean_g = c.mean_g;
        f.sd_g = c.sd_g;
        f.sensitivities = c.sensitivities;
        break;
      }
      case FigureKind::kPair: {
        const PairEstimate& p = s.pairs[pair++];
        f.estimate = p.pf;
        f.rho_implied = p.rho_implied;
        f.g_correlation = p.g_correlation;
        f.sensitivities = p.sensitivities;
        break;
      }
      case FigureKind::kSeries:
      case FigureKind::kParallel:
      case FigureKind::kSystem: {
        const SystemEstimate& system = *s.systemOf(figure.kind);
        f.estimate = system.estimate;
        f.sensitivities = system.sensitivities;
        break;
      }
    }
    addAnalyticValues(report, f);
    report.figures.push_back(std::move(f));
  }
}

// The bounds of a series or parallel structure from marginals p (joined by the normal copula rho), by
// the model's methods (modelBoundMethods).
std::vector<NamedInterval> copulaBounds(const Eigen::VectorXd& p, const Eigen::MatrixXd& rho, bool series) {
  Eigen::VectorXd beta(p.size());
  for (Eigen::Index i = 0; i < p.size(); ++i) beta[i] = normalSfQuantile(p[i]);
  const ComponentProbabilities probabilities = normalComponentProbabilities(beta, rho);
  std::optional<TripleProbabilities> triples;
  if (p.size() >= 3 && p.size() <= kMaxLp3ReportComponents) triples = normalTripleProbabilities(beta, rho);
  const TripleProbabilities* t = triples ? &*triples : nullptr;
  return modelBoundMethods(series ? seriesSystemBounds(probabilities, t)
                                  : parallelSystemBounds(probabilities, t));
}

// The bounds of the series and parallel figures from the run's own estimates of their components'
// marginals, joined by the first-order model's implied normal copula (P_ij = Phi2(-b_i, -b_j; model
// rho), b_i = -Phi^-1(P_i), triples by Phi3): bounds resting on an estimate (CheckBasis::kEstimate).
// The marginals' sampling error enters: the lower bound is taken at the lower ends of their confidence
// intervals, the upper bound at the upper ends (both bounds increase with every marginal).
void addEstimateChecks(VerificationReport& report) {
  const SystemReliability& analytic = report.analytic;
  for (FigureVerification& f : report.figures) {
    if (f.figure.kind != FigureKind::kSeries && f.figure.kind != FigureKind::kParallel) continue;
    const auto m = static_cast<Eigen::Index>(f.figure.components.size());
    Eigen::VectorXd low(m), high(m);
    Eigen::MatrixXd rho(m, m);
    bool usable = true;
    for (Eigen::Index i = 0; i < m && usable; ++i) {
      const int c = f.figure.components[static_cast<std::size_t>(i)];
      const FigureVerification* member = nullptr;
      for (const FigureVerification& g : report.figures)
        if (g.figure.kind == FigureKind::kComponent && g.figure.components[0] == c) member = &g;
      usable =
          member != nullptr && member->estimate.interval.lower > 0.0 && member->estimate.interval.upper < 1.0;
      if (!usable) break;
      low[i] = member->estimate.interval.lower;
      high[i] = member->estimate.interval.upper;
      const auto [host, k] = hostOf(analytic, report.system, c);
      for (Eigen::Index j = 0; j < m; ++j) {
        const std::size_t kj =
            hostOf(analytic, report.system, f.figure.components[static_cast<std::size_t>(j)]).second;
        rho(i, j) = host->model.implied_rho(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(kj));
      }
    }
    if (!usable || !rho.allFinite()) continue;
    const bool series = f.figure.kind == FigureKind::kSeries;
    const std::vector<NamedInterval> at_low = copulaBounds(low, rho, series),
                                     at_high = copulaBounds(high, rho, series);
    for (std::size_t n = 0; n < at_low.size() && n < at_high.size(); ++n) {
      const Interval bounds{std::min(at_low[n].interval.lower, at_high[n].interval.lower),
                            std::max(at_low[n].interval.upper, at_high[n].interval.upper)};
      AnalyticCheck c = AnalyticCheck::boundOf({at_low[n].method, bounds, 0.0}, CheckBasis::kEstimate);
      c.verdict = verdictOf(f.estimate, bounds);
      f.checks.push_back(c);
    }
  }
}

// A task figure's checks of one basis: a first passage's (the first-order model's) or one step's.
void addTaskChecks(std::vector<AnalyticCheck>& checks, const std::vector<NamedInterval>& bounds,
                   const std::optional<Estimate>& e, CheckBasis basis = CheckBasis::kFirstOrderModel) {
  for (const NamedInterval& n : bounds) {
    AnalyticCheck c = AnalyticCheck::boundOf(n, basis);
    if (e) c.verdict = verdictOf(*e, c.value);
    checks.push_back(c);
  }
}

// The paper's and the model's intervals of a task's system at every step, against its sampled P(t).
void addStepChecks(TaskFigureVerification& f, const std::vector<std::vector<NamedInterval>>& paper,
                   const std::vector<std::vector<NamedInterval>>& model) {
  for (std::size_t k = 0; k < std::max(paper.size(), model.size()); ++k) {
    std::optional<Estimate> e;
    if (k < f.steps.size()) e = f.steps[k];
    std::vector<AnalyticCheck>& checks = f.step_checks.emplace_back();
    if (k < paper.size()) addTaskChecks(checks, paper[k], e, CheckBasis::kPaper);
    if (k < model.size()) addTaskChecks(checks, model[k], e);
  }
}

// Whether a task's first passage is importance-sampled: always with is, with auto when the crude run saw
// it fail fewer than kMinCrudeTaskFailures times.
bool rareFirstPassage(Estimator estimator, const Estimate& crude) {
  return estimator == Estimator::kImportanceSampling ||
         (estimator == Estimator::kAuto && crude.failures < kMinCrudeTaskFailures);
}

RareEventOptions rareEventOptions(const VerifyOptions& options, Estimator estimator) {
  return {options.rare, estimator, options.confidence};
}

// Whether system `system` of the task can be importance-sampled. The mixture is centred on the minimal
// cut sets: given as cut sets, or found over the 2^n failure states (the other reading of the parallel
// task, link sets over every follower step, stays crude). Its joint space holds each arm's inputs once,
// so clearances that change in time stay crude too.
bool importanceSamplable(const VerificationSystem& task, std::size_t system) {
  const SystemStructure& structure = task.systems[system].structure;
  return task.clearance_carry.empty() && (structure.kind == SystemStructure::Kind::kCutSets ||
                                          structure.components <= SystemStructure::kMaxEnumeratedComponents);
}

// System `system` of the task system by importance sampling: a mixture over the design points of every
// step of its members (designPointProposal over the figure's minimal cut sets, at most 256 centres).
Estimate importanceSampledPassage(const VerificationSystem& task, std::size_t system,
                                  std::optional<std::vector<ComponentFormAnalysis>>& forms,
                                  const VerifyOptions& options, const RunControl& run) {
  if (!forms) forms = analyzeComponentForms(task, options.form);
  const SampledSystem& s = task.systems[system];
  const Figure figure{s.name, FigureKind::kSystem, s.components, s.structure};
  RareEventOptions rare = rareEventOptions(options, Estimator::kImportanceSampling);
  rare.max_samples_per_figure = options.task.samples;  // the task's budget, not the single pose's
  rare.importance.merge_radius = kTaskMergeRadius;
  return estimateFigure(task, figure, *forms, rare, run).estimate;
}

// The task: its analytic values and, unless analytic_only, one crude run of the task system (every
// arm at every step per sample) for the per-step and first-passage estimates.
TaskVerification verifyTask(const Scenario& scenario, const SystemGeometry& geometry,
                            const VerifyOptions& options, const RunControl& run_control) {
  TaskVerification task;
  task.geometry = computeTaskGeometry(scenario, geometry, options.ik);
  task.analytic = analyzeTaskReliability(scenario, task.geometry, options.analysis);
  std::optional<SamplerSummary> run;
  std::optional<VerificationSystem> task_system;
  if (!options.analytic_only) {
    // The task's own sample count, without the main run's stopping rule and target or sampled
    // sensitivities (a task's clearances may change in time), at the main run's block size.
    SamplerOptions o;
    o.samples = options.task.samples;
    o.block_size = options.crude.block_size;
    o.confidence = options.confidence;
    task_system = makeTaskSystem(scenario, task.geometry);
    run = runSampler(*task_system, o, run_control);
    task.samples = run->samples;
    task.threads_used = run->threads_used;
    task.seconds = run->seconds;
    task.step_evaluations_per_second = run->arm_samples_per_second;
  }
  const TaskLayout layout = taskLayout(task.geometry);
  std::optional<std::vector<ComponentFormAnalysis>> forms;  // made on the first importance-sampled figure
  // A figure's first passage (system `system` of the task) and its checks; with `step`, its sampled
  // P(t) at every step too.
  auto figure = [&](std::string name, std::size_t system, const std::vector<NamedInterval>& bounds,
                    const Outcrossing& outcrossing,
                    const std::function<const Estimate&(std::size_t)>& step = nullptr) {
    TaskFigureVerification f;
    f.name = std::move(name);
    f.outcrossing = outcrossing;
    if (run) {
      for (std::size_t k = 0; step && k < layout.steps; ++k) f.steps.push_back(step(k));
      f.first_passage = run->systems[system].estimate;
      if (rareFirstPassage(options.task.estimator, *f.first_passage) &&
          importanceSamplable(*task_system, system)) {
        f.crude_first_passage = f.first_passage;
        f.first_passage = importanceSampledPassage(*task_system, system, forms, options, run_control);
      }
    }
    addTaskChecks(f.checks, bounds, f.first_passage);
    return f;
  };
  auto component = [&](int c) -> const Estimate& { return run->components[static_cast<std::size_t>(c)].pf; };
  const std::vector<TaskComponentReliability>& analytic = task.analytic.components;
  for (std::size_t a = 0; a < layout.arms; ++a)
    task.components.push_back(
        figure(analytic[a].name, layout.firstPassage(a), analytic[a].first_passage, analytic[a].outcrossing,
               [&](std::size_t k) -> const Estimate& { return component(layout.component(a, k)); }));
  for (std::size_t f = 0; f < layout.followers; ++f) {
    const TaskComponentReliability& r = analytic[layout.arms + f];
    task.components.push_back(
        figure(r.name, layout.followerPassage(f), r.first_passage, r.outcrossing,
               [&](std::size_t k) -> const Estimate& { return component(layout.follower(f, k)); }));
  }
  auto system = [&](std::size_t s) -> const Estimate& { return run->systems[s].estimate; };
  const TaskReliability& a = task.analytic;
  task.series = figure("series", layout.seriesTask(), a.series_first_passage, a.series_outcrossing,
                       [&](std::size_t k) -> const Estimate& { return system(layout.seriesAt(k)); });
  addStepChecks(task.series, a.series_paper_steps, a.series_model_steps);
  if (layout.followers > 0) {
    task.parallel =
        figure("parallel", layout.parallelTask(), a.parallel_first_passage, a.parallel_outcrossing,
               [&](std::size_t k) -> const Estimate& { return system(layout.parallelAt(k)); });
    addStepChecks(*task.parallel, a.parallel_paper_steps, a.parallel_model_steps);
    task.parallel_each_at_some_step = figure("parallel, each at some step", layout.parallelEachAtSomeStep(),
                                             task.analytic.parallel_each_at_some_step,
                                             task.analytic.parallel_each_at_some_step_outcrossing);
  }
  if (scenario.system) {
    Outcrossing none;
    none.reason = "a general system's outcrossing is not computed";
    task.system = figure(scenario.system->name, layout.generalTask(), a.system_first_passage, none,
                         [&](std::size_t k) -> const Estimate& { return system(layout.generalAt(k)); });
    addStepChecks(*task.system, a.system_paper_steps, a.system_model_steps);
  }
  return task;
}

// Importance sampling, subset simulation or scalar crude sampling, figure by figure.
void verifyRareEvent(VerificationReport& report, const RunControl& run) {
  const VerifyOptions& options = report.options;
  report.rare_options = rareEventOptions(options, report.estimator);
  if (options.estimator == Estimator::kAuto && report.estimator != Estimator::kCrude) {
    report.notes.push_back("estimator auto: the smallest first-order probability to verify is " +
                           scientificText(report.smallest_first_order_pf) + " < " +
                           scientificText(kCrudeFloorProbability) + ", so " + toString(report.estimator));
  }
  if (options.crude.target_rel_halfwidth > 0.0 || !options.crude.target.empty()) {
    report.notes.push_back(
        "the relative half-width target applies to the batched crude sampler only; here the target CoV "
        "stops each figure");
  }
  if (options.rare.importance.control_variate && report.estimator == Estimator::kSubsetSimulation)
    report.notes.push_back("the control variate does not apply to subset");
  const auto started = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  const std::vector<Figure> figures = figuresOf(report.system);
  for (const Figure& figure : figures) {
    FigureEstimate e =
        estimateFigure(report.system, figure, report.forms, *report.rare_options, run.withoutHooks());
    FigureVerification f;
    f.figure = figure;
    f.estimate = e.estimate;
    if (e.importance) f.sensitivities = e.importance->sensitivities;
    f.rare = std::move(e);
    addAnalyticValues(report, f);
    report.figures.push_back(std::move(f));
    // The rare-event estimators stop each figure at its target CoV, so figures are the unit of progress.
    if (run.progress) run.progress({report.figures.size(), figures.size(), seconds(), "figures"});
  }
  addEstimateChecks(report);
  report.rare_seconds = seconds();
}

}  // namespace

Validation VerifyOptions::validationError() const {
  if (Validation e = crude.validationError()) return e->within("crude");
  const bool rare_event =
      estimator == Estimator::kImportanceSampling || estimator == Estimator::kSubsetSimulation;
  if (rare_event) {
    if (Validation error = rareEventSamplesError(*this, estimator)) return error;
  }
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0))
    return ValidationError{"confidence", "must lie in (0, 1)", formatValue(confidence)};
  if (Validation e = rare.importance.validationError()) return e->within("rare.importance");
  if (Validation e = rare.subset.validationError()) return e->within("rare.subset");
  if (Validation e = analysis.validationError()) return e->within("analysis");
  if (Validation e = form.validationError()) return e->within("form");
  if (Validation e = ik.validationError()) return e->within("ik");
  if (task.samples == 0) return ValidationError{"task.samples", "must be >= 1", "0"};
  if (task.estimator == Estimator::kSubsetSimulation)
    return ValidationError{"task.estimator", "must be crude, is or auto", "subset"};
  return std::nullopt;
}

const AnalyticCheck* FigureVerification::check(CheckMethod method, CheckBasis basis) const {
  for (const AnalyticCheck& c : checks)
    if (c.method == method && c.basis == basis) return &c;
  return nullptr;
}

const AnalyticCheck* FigureVerification::check(BoundMethod bound, CheckBasis basis) const {
  for (const AnalyticCheck& c : checks)
    if (c.method == CheckMethod::kBound && c.bound == bound && c.basis == basis) return &c;
  return nullptr;
}

const AnalyticCheck* FigureVerification::check(std::string_view name, CheckBasis basis) const {
  for (const AnalyticCheck& c : checks)
    if (c.name() == name && c.basis == basis) return &c;
  return nullptr;
}

const FigureVerification* VerificationReport::figure(std::string_view name) const {
  for (const FigureVerification& f : figures) {
    if (f.figure.name == name) return &f;
  }
  return nullptr;
}

Estimator resolveEstimator(Estimator choice, double smallest_first_order_pf) {
  if (choice != Estimator::kAuto) return choice;
  return smallest_first_order_pf >= kCrudeFloorProbability ? Estimator::kCrude
                                                           : Estimator::kImportanceSampling;
}

SamplerOptions crudeSamplerOptions(const VerifyOptions& options) {
  return {options.crude, options.confidence};
}

VerificationReport verify(const Scenario& scenario, const VerifyOptions& options, const RunControl& run) {
  throwIfInvalid(options.validationError());
  throwIfInvalid(run.validationError());
  VerificationReport report;
  report.options = options;
  report.seed = run.seed;
  report.threads = run.threads;
  report.scenario = scenario;
  report.geometry = computeSystemGeometry(scenario, options.ik);
  // The model's pairs, triples and systems are computed concurrently, on the threads the sampler may use.
  tbb::task_arena arena(threadsOnThisMachine(run.threads));
  report.analytic =
      arena.execute([&] { return analyzeSystemReliability(scenario, report.geometry, options.analysis); });
  report.system = makeVerificationSystem(scenario, report.geometry);
  report.forms = analyzeComponentForms(report.system, options.form);
  for (const Figure& f : figuresOf(report.system))
    report.smallest_first_order_pf =
        std::min(report.smallest_first_order_pf, firstOrderEstimate(f, report.forms));
  report.estimator = resolveEstimator(options.estimator, report.smallest_first_order_pf);
  // The task's run reports no progress: the caller's progress counts the main run's samples.
  if (scenario.hasTask()) report.task = verifyTask(scenario, report.geometry, options, run.withoutHooks());
  if (options.analytic_only) return report;
  // Crude with the control variate runs on the scalar path, which evaluates the linearized failure too.
  if (report.estimator == Estimator::kCrude && !options.rare.importance.control_variate) {
    verifyCrude(report, run);
    return report;
  }
  if (run.resume || run.checkpoint) {
    throw InputError(
        std::string("checkpoints continue crude sampling (the batched kernel); this run's estimator is ") +
        (report.estimator == Estimator::kCrude ? "crude with the control variate"
                                               : toString(report.estimator)));
  }
  throwIfInvalid(rareEventSamplesError(options, report.estimator));  // also where auto chose is
  verifyRareEvent(report, run);
  return report;
}

}  // namespace mmrel::mc
