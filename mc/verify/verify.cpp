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
#include "mmrel/mc/verify/detail/multiple_testing.hpp"
#include "mmrel/mc/verify/detail/task_verification.hpp"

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

// The first-order error model is sampled by the batched crude kernel only (the scalar and rare-event
// paths evaluate the exact limit state).
Validation linearModelError(const VerifyOptions& options, Estimator resolved, const Scenario& scenario) {
  if (options.sampled_model != SampledModel::kLinear || options.analytic_only) return std::nullopt;
  const std::string only = "linear is sampled by the batched crude kernel only, not with ";
  if (resolved != Estimator::kCrude || options.rare.importance.control_variate)
    return ValidationError{"sampled_model",
                           only + "estimator " + toString(resolved) +
                               (options.rare.importance.control_variate ? " and the control variate" : ""),
                           ""};
  if (scenario.hasTask() && options.task.estimator != Estimator::kCrude)
    return ValidationError{"sampled_model", only + "task.estimator " + toString(options.task.estimator), ""};
  return std::nullopt;
}

std::string scientificText(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4e", v);
  return buffer;
}

// The analytic system that holds a component and the component's reliability there.
const ComponentReliability& reliabilityOf(const SystemReliability& analytic, const ComponentId& id) {
  const SystemAnalysis* host = analytic.hostOf(id);
  if (host == nullptr) throw std::logic_error("verify: a component has no analytic value");
  return *host->component(id);
}

// A component's values: fosm and linear-exact; the rare-event paths add its FORM / SORM values.
void addComponentValues(const VerificationReport& report, const System& figure, bool rare,
                        std::vector<AnalyticCheck>& values) {
  auto point = [&](CheckMethod method, double v) { values.push_back(AnalyticCheck::valueOf(method, v)); };
  const ComponentId& id = figure.components[0];
  const ComponentReliability& c = reliabilityOf(report.analytic, id);
  point(CheckMethod::kFosm, c.reliability.fosm.pf);
  point(CheckMethod::kLinearExact, c.reliability.linear_exact.pf);
  if (!rare) return;
  const FormResult& form = report.forms[static_cast<std::size_t>(report.system.indexOf(id))].form.form;
  point(CheckMethod::kFormSingle, form.pf_single);
  point(CheckMethod::kFormMulti, form.pf_multi);
  point(CheckMethod::kSormBreitung, form.sorm_multi_breitung);
  point(CheckMethod::kSormHohenbichler, form.sorm_multi_hohenbichler);
  point(CheckMethod::kSormTvedt, form.sorm_multi_tvedt);
}

// A pair's values: Eq. 28 with the paper's rho, and the first-order model's P_ij with its stated error.
void addPairValues(const SystemReliability& analytic, FigureVerification& f) {
  const ComponentId &a = f.figure.components[0], &b = f.figure.components[1];
  const SystemAnalysis* host = analytic.hostOf(a);
  for (const PairFailure& p : host->pairs) {
    if (p.first != a || p.second != b) continue;
    f.checks.push_back(AnalyticCheck::valueOf(CheckMethod::kEq28, p.pf));
    f.rho_assumed = p.rho;
    const int i = host->system.positionOf(a), j = host->system.positionOf(b);
    const double model = host->model.probabilities.pf_pair(i, j);
    const double error = host->model.pair_relative_error(i, j) * model;
    if (std::isfinite(model))
      f.checks.push_back(
          AnalyticCheck::valueOf(CheckMethod::kModelPair, model, CheckBasis::kFirstOrderModel, error));
  }
}

// A system's intervals: the paper's by every method and the first-order model's, with its stated error.
void addSystemValues(const SystemReliability& analytic, FigureVerification& f) {
  const SystemAnalysis* a = analytic.find(f.figure.kind);
  if (a == nullptr) throw std::logic_error("verify: a system has no analytic value");
  for (const NamedInterval& n : a->methods) f.checks.push_back(AnalyticCheck::boundOf(n, CheckBasis::kPaper));
  for (const NamedInterval& n : a->model.methods)
    f.checks.push_back(AnalyticCheck::boundOf(n, CheckBasis::kFirstOrderModel, a->model.absolute_error));
}

// The analytic values a figure is checked against, with their verdicts. The rare-event paths add the
// FORM / SORM values of a component and every figure's first-order estimate, which the crude report
// does not list.
void addAnalyticValues(const VerificationReport& report, FigureVerification& f, bool rare) {
  switch (f.figure.kind) {
    case SystemKind::kComponent:
      addComponentValues(report, f.figure, rare, f.checks);
      break;
    case SystemKind::kPair:
      addPairValues(report.analytic, f);
      break;
    case SystemKind::kSeries:
    case SystemKind::kParallel:
    case SystemKind::kGeneral:
      addSystemValues(report.analytic, f);
      break;
  }
  if (rare) {
    f.checks.push_back(AnalyticCheck::valueOf(CheckMethod::kFirstOrderEstimate,
                                              firstOrderEstimate(report.system, f.figure, report.forms)));
  }
  f.decide();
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
  for (std::size_t i = 0; i < s.figures.size(); ++i) {
    FigureVerification f;
    f.figure = s.figures[i];
    f.estimate = s.estimates[i];
    addAnalyticValues(report, f, /*rare=*/false);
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
  for (FigureVerification& f : report.figures) {
    if (f.figure.kind != SystemKind::kSeries && f.figure.kind != SystemKind::kParallel) continue;
    const SystemAnalysis* host = report.analytic.find(f.figure.kind);
    const auto m = static_cast<Eigen::Index>(f.figure.components.size());
    Eigen::VectorXd low(m), high(m);
    Eigen::MatrixXd rho(m, m);
    bool usable = true;
    for (Eigen::Index i = 0; i < m && usable; ++i) {
      const ComponentId& id = f.figure.components[static_cast<std::size_t>(i)];
      const FigureVerification* member = report.componentFigure(id);
      // A member's interval enters only where it is reliable: the family-wise level covers those.
      usable = member != nullptr && member->estimate.reliable && member->estimate.interval.lower > 0.0 &&
               member->estimate.interval.upper < 1.0;
      if (!usable) break;
      low[i] = member->estimate.interval.lower;
      high[i] = member->estimate.interval.upper;
      for (Eigen::Index j = 0; j < m; ++j)
        rho(i, j) = host->model.implied_rho(
            host->system.positionOf(id),
            host->system.positionOf(f.figure.components[static_cast<std::size_t>(j)]));
    }
    if (!usable || !rho.allFinite()) continue;
    const bool series = f.figure.kind == SystemKind::kSeries;
    const std::vector<NamedInterval> at_low = copulaBounds(low, rho, series),
                                     at_high = copulaBounds(high, rho, series);
    for (std::size_t n = 0; n < at_low.size() && n < at_high.size(); ++n) {
      const Interval bounds{std::min(at_low[n].interval.lower, at_high[n].interval.lower),
                            std::max(at_low[n].interval.upper, at_high[n].interval.upper)};
      f.checks.push_back(AnalyticCheck::boundOf({at_low[n].method, bounds, 0.0}, CheckBasis::kEstimate));
    }
    f.decide();
  }
}

// The cell's figures with the model's checks (each allowing for the model's stated error), the
// estimates of its crude run where there is one.
std::vector<FigureVerification> cellFigures(const CellVerification& cell, const Scenario& scenario) {
  const CellFirstOrderModel& m = cell.model;
  const CellSampleSummary* run = cell.sampled ? &*cell.sampled : nullptr;
  std::vector<FigureVerification> figures;
  auto add = [&](System figure, const Estimate* estimate, double model) {
    FigureVerification f;
    f.figure = std::move(figure);
    f.sampled = estimate != nullptr;
    if (estimate) f.estimate = *estimate;
    const CheckMethod method =
        f.figure.kind == SystemKind::kComponent ? CheckMethod::kLinearExact : CheckMethod::kModelPair;
    f.checks.push_back(
        AnalyticCheck::valueOf(method, model, CheckBasis::kFirstOrderModel, m.relative_error * model));
    figures.push_back(std::move(f));
  };
  const std::size_t k = m.components.size();
  for (std::size_t i = 0; i < k; ++i)
    add(System::component(m.components[i], scenario.componentName(m.components[i])),
        run ? &run->followers[i] : nullptr, m.followers[i].linear_exact.pf);
  std::size_t pair = 0;
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = a + 1; b < k; ++b, ++pair)
      add(System::pair(m.components[a], m.components[b],
                       "P(" + scenario.componentName(m.components[a]) + " " +
                           scenario.componentName(m.components[b]) + ")"),
          run ? &run->pairs[pair] : nullptr,
          m.pair_pf(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)));
  add(System::parallel(m.components), run ? &run->parallel : nullptr,
      m.parallel_pf.value_or(std::numeric_limits<double>::quiet_NaN()));
  // The bounds rest on the model's pairs, each within its stated relative error.
  for (const NamedInterval& bound : m.parallel_bounds)
    figures.back().checks.push_back(
        AnalyticCheck::boundOf(bound, CheckBasis::kFirstOrderModel, m.relative_error * bound.interval.upper));
  for (FigureVerification& f : figures) f.decide();
  return figures;
}

// The cell as built: its first-order model, unless analytic_only its crude run, and its figures. Every
// other figure of the report is the idealized cell's.
CellVerification verifyCell(const VerificationReport& report, const RunControl& run) {
  const CellModel model(report.scenario, report.geometry);
  CellVerification cell;
  cell.model = cellFirstOrderModel(model, report.scenario.delta, report.options.analysis.model);
  if (!report.options.analytic_only)
    cell.sampled = sampleCell(model, report.scenario.delta, report.options.cell.samples,
                              report.options.confidence, run.withoutHooks());
  cell.figures = cellFigures(cell, report.scenario);
  return cell;
}

RareEventOptions rareEventOptions(const VerifyOptions& options, Estimator estimator) {
  return {options.rare, estimator, options.confidence};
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
  const std::vector<System> figures = figuresOf(report.system);
  for (const System& figure : figures) {
    FigureVerification f;
    f.figure = figure;
    f.estimate =
        estimateFigure(report.system, figure, report.forms, *report.rare_options, run.withoutHooks());
    addAnalyticValues(report, f, /*rare=*/true);
    report.figures.push_back(std::move(f));
    // The rare-event estimators stop each figure at its target CoV, so figures are the unit of progress.
    if (run.progress) run.progress({report.figures.size(), figures.size(), seconds(), "figures"});
  }
  report.rare_seconds = seconds();
}

// From this many steps a task's analysis takes over 5 s on 2 cores (1000 steps: 6 s).
constexpr std::size_t kLongTaskSteps = 1000;

// A task whose analysis takes tens of seconds: which setting makes it cheaper. Decided by the task's
// size, not by the clock, so that the report stays a function of the scenario and the options.
std::string longTaskNote(const Scenario& scenario, const AnalysisOptions& analysis) {
  if (!scenario.hasTask()) return "";
  const std::size_t steps = scenario.taskTimes().size();
  if (steps < kLongTaskSteps || analysis.step_pairs.qmc_points <= 1024) return "";
  return "the task's " + std::to_string(steps) + " steps take about 6 ms each to analyse on 2 cores (" +
         std::to_string(analysis.step_pairs.qmc_points) +
         " points per step pair); --set analysis.step_pairs.qmc_points=1024 makes the step pairs 8 times "
         "cheaper, with larger standard errors that widen the first-passage bounds";
}

}  // namespace

Validation VerifyOptions::validationError() const {
  if (Validation e = crude.validationError()) return e->within("crude");
  if (cell.samples == 0) return ValidationError{"cell.samples", "must be >= 1", "0"};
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

void FigureVerification::decide() {
  if (!sampled) return;
  for (AnalyticCheck& c : checks) {
    c.verdict = verdictOf(estimate, c.value, c.error);
    c.p_value = pValueOf(estimate, c.value, c.error);
  }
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

const FigureVerification* TaskVerification::find(SystemKind kind, TaskScope scope) const {
  for (const FigureVerification& f : figures)
    if (f.figure.kind == kind && f.figure.scope == scope) return &f;
  return nullptr;
}

const FigureVerification* TaskVerification::component(const ComponentId& path) const {
  for (const FigureVerification& f : figures)
    if (f.figure.kind == SystemKind::kComponent && f.figure.components[0].samePath(path)) return &f;
  return nullptr;
}

const FigureVerification* VerificationReport::figure(std::string_view name) const {
  for (const FigureVerification& f : figures) {
    if (f.figure.name == name) return &f;
  }
  return nullptr;
}

const FigureVerification* VerificationReport::componentFigure(const ComponentId& id) const {
  for (const FigureVerification& f : figures)
    if (f.figure.kind == SystemKind::kComponent && f.figure.components[0] == id) return &f;
  return nullptr;
}

const FigureVerification* VerificationReport::systemFigure(SystemKind kind) const {
  for (const FigureVerification& f : figures)
    if (f.figure.kind == kind) return &f;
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

namespace {

// The run's progress hook for a task's analysis (a 5000-step trajectory's takes about 30 s): its units
// of work, in "analysis steps".
TaskProgress taskAnalysisProgress(const RunControl& run) {
  if (!run.progress) return {};
  const auto start = std::chrono::steady_clock::now();
  return [&run, start](std::size_t done, std::size_t total) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run.progress({done, total, seconds, "analysis steps"});
  };
}

}  // namespace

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
  report.system.sampled_model = options.sampled_model;
  report.forms = analyzeComponentForms(report.system, options.form);
  for (const System& f : figuresOf(report.system))
    report.smallest_first_order_pf =
        std::min(report.smallest_first_order_pf, firstOrderEstimate(report.system, f, report.forms));
  report.estimator = resolveEstimator(options.estimator, report.smallest_first_order_pf);
  throwIfInvalid(linearModelError(options, report.estimator, scenario));
  if (options.sampled_model == SampledModel::kLinear && scenario.cell)
    report.notes.push_back(
        "sampled_model linear: the idealized figures sample the first-order error model; the "
        "cell as built is sampled exactly");
  // The task's run reports no progress: the caller's progress counts the main run's samples.
  if (scenario.hasTask())
    report.task = verify_detail::verifyTask(scenario, report.geometry, options, run.withoutHooks(),
                                            taskAnalysisProgress(run));
  if (const std::string note = longTaskNote(scenario, options.analysis); !note.empty())
    report.notes.push_back(note);
  if (scenario.cell) {
    report.cell = verifyCell(report, run);
    report.notes.push_back(
        "cell: the cell as built is in its own table; every other figure is the idealized cell's (its "
        "calibrations exact, from the touches' nominal points)");
    if (!report.cell->model.note.empty()) report.notes.push_back("cell: " + report.cell->model.note);
  }
  if (options.analytic_only) {
    verify_detail::applyMultipleTesting(report);
    return report;
  }
  // Crude with the control variate runs on the scalar path, which evaluates the linearized failure too.
  if (report.estimator == Estimator::kCrude && !options.rare.importance.control_variate) {
    verifyCrude(report, run);
    verify_detail::applyMultipleTesting(report);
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
  verify_detail::applyMultipleTesting(report);
  // The estimate's bounds rest on the marginals' intervals, at the per-check level now.
  addEstimateChecks(report);
  verify_detail::countDecidableChecks(report);
  return report;
}

}  // namespace mmrel::mc
