#pragma once
// mmrel as a library: from a scenario to every verdict in one call.
//
//   const mmrel::Scenario scenario = mmrel::loadScenarioFile("my-system.json");
//   const mmrel::mc::VerificationReport report = mmrel::mc::verify(scenario, {});
//   for (const mmrel::mc::FigureVerification& f : report.figures)
//     for (const mmrel::mc::AnalyticCheck& c : f.checks) ... f.figure.name, c.method, c.verdict
//
// verify() runs the whole pipeline the command line runs: the geometry (calibration, leader-follower
// conversion, IK), the analytic reliability (FOSM, linear-exact, every bound), FORM/SORM of every
// component, the estimator choice (`auto`), the estimates of every figure and their verdicts against
// every analytic value. toJson() (report_json.hpp) writes the command line's JSON report.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/analysis/task_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/cell/cell_first_order.hpp"
#include "mmrel/core/form/form.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/ik.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/engine/run_control.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/estimators/cell_sampler.hpp"
#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/estimators/rare_event.hpp"
#include "mmrel/mc/estimators/sampler.hpp"

namespace mmrel::mc {

/// A task's run (arms with trajectories).
struct TaskSettings {
  /// The samples of its crude run, each evaluating every arm at every step with that sample's inputs.
  std::uint64_t samples = 1'000'000;
  /// Its first passages: crude (the task run's counts), is (importance sampling of each first passage,
  /// a mixture over the design points of its steps, at rare.importance.target_cov), or auto (is for a
  /// first passage the crude run saw fail fewer than kMinCrudeTaskFailures times). subset is refused.
  /// Crude stays for clearances that change in time and for link-set figures beyond 16 components (the
  /// parallel task's other reading), whose mixtures are not built.
  Estimator estimator = Estimator::kCrude;
};

/// The cell as built (a scenario's `cell`): its crude run, evaluating the whole cell per sample (the
/// touches, the estimators, the leader and every follower's IK), about 60,000 samples per second and core.
struct CellSettings {
  std::uint64_t samples = 200'000;
};

/// How the report's confidence holds over its many checks. kSidak (the default): it is family-wise, the
/// chance that any check of a correct analytic value reads `outside` anywhere in the report is at most
/// 1 - confidence, because every interval that carries a check is taken at Sidak's per-check level
/// (docs/monte-carlo.md). kNone: each interval at the confidence itself (the per-check reading).
enum class MultipleTesting { kSidak, kNone };
constexpr std::array<Named<MultipleTesting>, 2> nameTable(MultipleTesting) {
  return {{{MultipleTesting::kSidak, "sidak"}, {MultipleTesting::kNone, "none"}}};
}

/// Every setting of a verification; how it runs (seed, threads, processes, hooks) is RunControl's.
struct VerifyOptions {
  /// auto: crude unless the smallest first-order probability of a figure is below
  /// kCrudeFloorProbability (rare_event.hpp), then importance sampling.
  Estimator estimator = Estimator::kAuto;
  /// Of the whole report's verdicts (multiple_testing sidak), or of each (none).
  double confidence = 0.95;
  MultipleTesting multiple_testing = MultipleTesting::kSidak;
  /// What the crude kernel samples: the exact kinematics, or the first-order error model, under which
  /// every value of the first-order model is exact (crude sampling only; a cell is sampled exactly).
  SampledModel sampled_model = SampledModel::kExact;
  bool analytic_only = false;  ///< the geometry and the analytic values only, no sampling
  /// The batched crude kernel: the sample count, the relative half-width target and its figure, the
  /// block size, and the score-function dPf/dsigma of every figure from the same samples
  /// (FigureVerification::sensitivities; off by default: where most samples fail most figures, as in
  /// the default scenario, it costs about 3.8x the sampling time, where failures are rare next to
  /// nothing).
  CrudeSettings crude;
  /// is / subset, figure by figure: the sample limit per figure, importance sampling (its target CoV,
  /// control variate and proposal) and subset simulation (its target CoV and first run). With
  /// rare.importance.control_variate and estimator crude, crude samples on the scalar path, which
  /// evaluates the linearized failure too.
  RareEventSettings rare;
  /// The analytic part: the first-order model's accuracy and budget, a task's step pairs.
  AnalysisOptions analysis;
  FormOptions form;  ///< every component's multi-point FORM / SORM
  IkOptions ik;      ///< the followers' inverse kinematics (and along a task)
  TaskSettings task;
  CellSettings cell;

  /// The front ends' one sample count (--samples, samples=): crude's count and is / subset's limit per
  /// figure.
  void setSamples(std::uint64_t samples) { crude.samples = rare.max_samples_per_figure = samples; }
  /// The front ends' one target CoV (--target-cov, target_cov=): importance sampling's and subset's.
  void setTargetCov(double cov) { rare.importance.target_cov = rare.subset.target_cov = cov; }

  /// The violated constraint, naming the option by its path ("crude.samples", "rare.importance.target_cov").
  Validation validationError() const;
};

/// What an analytic value rests on: the paper's model (FOSM indices and an assumed rho), the
/// first-order error model's own marginals, pairs and triples (FirstOrderModel), or (is / subset) the
/// run's own estimates of the marginals joined by the model's implied normal copula (kEstimate).
enum class CheckBasis { kPaper, kFirstOrderModel, kEstimate };
constexpr std::array<Named<CheckBasis>, 3> nameTable(CheckBasis) {
  return {{{CheckBasis::kPaper, "paper"},
           {CheckBasis::kFirstOrderModel, "first_order_model"},
           {CheckBasis::kEstimate, "estimate"}}};
}

/// Which analytic value a check holds: a component's (fosm, linear-exact, FORM, SORM), a pair's (Eq. 28,
/// the first-order model's P_ij), the rare-event paths' first-order estimate (the product of the
/// linear-exact Pf over minimal cut sets), or a system's bound (AnalyticCheck::bound says which).
enum class CheckMethod {
  kFosm,
  kLinearExact,
  kFormSingle,
  kFormMulti,
  kSormBreitung,
  kSormHohenbichler,
  kSormTvedt,
  kEq28,
  kModelPair,
  kFirstOrderEstimate,
  kBound,
};
constexpr std::array<Named<CheckMethod>, 11> nameTable(CheckMethod) {
  return {{{CheckMethod::kFosm, "fosm"},
           {CheckMethod::kLinearExact, "linear_exact"},
           {CheckMethod::kFormSingle, "form_single"},
           {CheckMethod::kFormMulti, "form_multi"},
           {CheckMethod::kSormBreitung, "sorm_breitung"},
           {CheckMethod::kSormHohenbichler, "sorm_hohenbichler"},
           {CheckMethod::kSormTvedt, "sorm_tvedt"},
           {CheckMethod::kEq28, "eq28"},
           {CheckMethod::kModelPair, "pf"},
           {CheckMethod::kFirstOrderEstimate, "first_order"},
           {CheckMethod::kBound, "bound"}}};
}

/// One analytic value a figure's estimate is checked against.
struct AnalyticCheck {
  CheckMethod method = CheckMethod::kBound;
  BoundMethod bound = BoundMethod::kWide;  ///< with CheckMethod::kBound: which bound
  Interval value;                          ///< a single value has lower == upper
  Verdict verdict = Verdict::kUndecided;
  /// kFirstOrderModel: JSON model_verdict, text "model <method>"; kEstimate: JSON estimate_bounds and
  /// estimate_verdict, text "estimate <method>".
  CheckBasis basis = CheckBasis::kPaper;
  /// The value's stated numerical error (the first-order model's: its pairs' level differences and its
  /// triples' QMC errors, summed for a bound); the verdict allows for it (verdictOf with an error).
  double error = 0.0;
  /// The check's p-value (pValueOf): outside exactly when it is below 1 - the estimate's confidence;
  /// NaN where the check cannot be decided (no reliable estimate, no probability to check).
  double p_value = std::numeric_limits<double>::quiet_NaN();
  /// A single value of a component or pair method.
  static AnalyticCheck valueOf(CheckMethod method, double value, CheckBasis basis = CheckBasis::kPaper,
                               double error = 0.0) {
    return {method, BoundMethod::kWide, {value, value}, Verdict::kUndecided, basis, error};
  }
  /// A bound of a system.
  static AnalyticCheck boundOf(const NamedInterval& bound, CheckBasis basis, double error = 0.0) {
    return {CheckMethod::kBound, bound.method, bound.interval, Verdict::kUndecided, basis, error};
  }
  /// The method's name, the JSON reports' key: "fosm", "eq28", "pf", "lp3", ...
  const char* name() const { return method == CheckMethod::kBound ? toString(bound) : toString(method); }
  /// "model lp", "estimate lp", or the name.
  std::string label() const {
    return basis == CheckBasis::kFirstOrderModel ? std::string("model ") + name()
           : basis == CheckBasis::kEstimate      ? std::string("estimate ") + name()
                                                 : std::string(name());
  }
};

/// A figure (a system: one component, a pair, the series, parallel or general system; along a task,
/// a first passage), its estimate and the verdict of every analytic value.
struct FigureVerification {
  System figure;
  /// Whether `estimate` holds a run's estimate: false where nothing was sampled (a task's figures with
  /// analytic_only), whose checks then carry no verdict.
  bool sampled = true;
  Estimate estimate;
  std::vector<AnalyticCheck> checks;
  double rho_assumed = std::numeric_limits<double>::quiet_NaN();  ///< a pair: the rho of Eq. 28
  /// A task's first passage: the figure at every step, with its sampled P(t) and, for the systems, the
  /// paper's and the first-order model's intervals of that step.
  std::vector<FigureVerification> steps;
  /// A first passage importance-sampled (task.estimator is, or auto choosing it): the crude run's,
  /// kept beside it.
  std::optional<Estimate> crude_first_passage;
  /// A first passage: Rice's outcrossing estimate (an estimate, not a bound: no verdict).
  std::optional<Outcrossing> outcrossing;

  /// Every check's verdict and p-value against `estimate` (none where nothing was sampled).
  void decide();
  /// The check of that method (on that basis), or nullptr.
  const AnalyticCheck* check(CheckMethod method, CheckBasis basis = CheckBasis::kPaper) const;
  const AnalyticCheck* check(BoundMethod bound, CheckBasis basis = CheckBasis::kPaper) const;
  /// By the method's name ("fosm", "lp3"): the first check of that name on that basis, or nullptr.
  const AnalyticCheck* check(std::string_view name, CheckBasis basis = CheckBasis::kPaper) const;
};

/// task.estimator auto: below this many crude failures a first passage is importance-sampled.
inline constexpr std::uint64_t kMinCrudeTaskFailures = 100;

struct TaskVerification {
  TaskGeometry geometry;  ///< every component's configurations along the task
  TaskReliability analytic;
  std::uint64_t samples = 0;  ///< of the crude run (0 with analytic_only)
  int threads_used = 0;
  double seconds = 0.0;
  double step_evaluations_per_second = 0.0;  ///< samples x arms x steps per second
  /// Every figure's first passage (scope kFirstPassage; kEachAtSomeStep for the parallel task's other
  /// reading) with its bounds (TaskReliability) and verdicts: each component along its path (the arms in
  /// scenario order, then the followers), the series task, with a leader the parallel task and its other
  /// reading, with the scenario's general system its task.
  std::vector<FigureVerification> figures;

  /// The task of that system kind and scope, or nullptr.
  const FigureVerification* find(SystemKind kind, TaskScope scope = TaskScope::kFirstPassage) const;
  /// The first passage of a component's path (its arm and role), or nullptr.
  const FigureVerification* component(const ComponentId& path) const;
};

/// The cell's verification: its first-order model, its crude run, and its figures: each follower
/// (checked against its linear-exact Pf), each pair (the model's P_ij) and the parallel figure (the
/// model's value and its bounds), all on the first-order model's basis, each check allowing for the
/// model's stated error. Without a run (analytic_only) the figures are not sampled.
struct CellVerification {
  CellFirstOrderModel model;
  std::optional<CellSampleSummary> sampled;  ///< none with analytic_only
  /// The followers (CellModel order), the pairs (CellSampleSummary::pairs order), then the parallel.
  std::vector<FigureVerification> figures;
  const FigureVerification& follower(std::size_t i) const { return figures[i]; }
  const FigureVerification& parallel() const { return figures.back(); }
};

/// How the report's confidence was spread over its checks (VerifyOptions::multiple_testing).
struct MultipleTestingSummary {
  MultipleTesting method = MultipleTesting::kSidak;
  double confidence = 0.95;            ///< as asked: of the whole report (sidak) or of each check (none)
  double per_check_confidence = 0.95;  ///< of every interval and verdict: confidence^(1/intervals) (sidak)
  std::size_t intervals = 0;           ///< the estimates whose intervals carry a check that can be decided
  std::size_t checks = 0;              ///< the checks that can be decided (a finite p-value)
  /// Every check of the report by basis (CheckBasis order: the paper's, the model's, the estimate's)
  /// and verdict (Verdict order: inside, outside, undecided).
  std::array<std::array<std::size_t, 3>, 3> verdicts{};
  std::size_t count(CheckBasis basis, Verdict verdict) const {
    return verdicts[static_cast<std::size_t>(basis)][static_cast<std::size_t>(verdict)];
  }
};

/// The level of each interval that gives `confidence` over `intervals` intervals: Sidak's
/// confidence^(1/intervals) (computed as 1 - alpha_m without cancellation), or confidence itself with
/// kNone or at most one interval.
double perCheckConfidence(MultipleTesting method, double confidence, std::size_t intervals);

struct VerificationReport {
  VerifyOptions options;   ///< as asked
  std::uint64_t seed = 1;  ///< RunControl::seed
  int threads = 0;         ///< RunControl::threads, as given
  Scenario scenario;
  SystemGeometry geometry;
  SystemReliability analytic;
  VerificationSystem system;
  std::vector<ComponentFormAnalysis> forms;
  /// The estimator used (`auto` resolved); the smallest first-order probability `auto` looked at.
  Estimator estimator = Estimator::kCrude;
  double smallest_first_order_pf = 1.0;
  /// What verify() chose and why, for people ("estimator auto: ...", options that did not apply).
  std::vector<std::string> notes;
  std::optional<SamplerSummary> crude;           ///< the batched kernel's run
  std::optional<RareEventOptions> rare_options;  ///< what the rare-event estimators ran with
  double rare_seconds = 0.0;
  /// Every figure (figuresOf order) with its estimate and verdicts; empty with analytic_only.
  std::vector<FigureVerification> figures;
  /// The scenario's task, when its arms follow trajectories (sampled by the batched crude kernel).
  std::optional<TaskVerification> task;
  /// The cell as built, when the scenario has a `cell`.
  std::optional<CellVerification> cell;
  /// The confidence of every interval and verdict above, and the family it holds over.
  MultipleTestingSummary multiple_testing;

  /// Whether the sampled run is the batched crude kernel's (else is, subset or scalar crude).
  bool batched() const { return crude.has_value(); }
  /// The figure of that name ("R1", "R2'", "P(R1 R2)", "series", ...), or nullptr.
  const FigureVerification* figure(std::string_view name) const;
  /// The figure of a component, or of a system of that kind, or nullptr.
  const FigureVerification* componentFigure(const ComponentId& id) const;
  const FigureVerification* systemFigure(SystemKind kind) const;
};

/// `auto`: crude if its samples reach the smallest first-order probability of every figure with a
/// small CoV, else importance sampling. Other choices are returned as they are.
Estimator resolveEstimator(Estimator choice, double smallest_first_order_pf);

/// Throws InputError for invalid options or control (naming the option) or an invalid scenario, and
/// UnreachablePoseError when a follower's target cannot be reached.
VerificationReport verify(const Scenario& scenario, const VerifyOptions& options = {},
                          const RunControl& run = {});

/// The sampler options a crude verify() runs with: what a checkpoint's run identity is computed from
/// (checkpoint.hpp).
SamplerOptions crudeSamplerOptions(const VerifyOptions& options);

}  // namespace mmrel::mc
