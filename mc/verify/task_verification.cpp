// A task's verification: every figure's first passage and its steps, from the analytic task and one
// crude run of the task system.
#include <optional>
#include <string>
#include <vector>

#include "mmrel/mc/engine/task.hpp"
#include "mmrel/mc/verify/detail/task_verification.hpp"

namespace mmrel::mc::verify_detail {

namespace {

// A figure's checks of one basis: a first passage's (the first-order model's) or one step's.
void addChecks(FigureVerification& f, const std::vector<NamedInterval>& bounds,
               CheckBasis basis = CheckBasis::kFirstOrderModel) {
  for (const NamedInterval& n : bounds) f.checks.push_back(AnalyticCheck::boundOf(n, basis));
  f.decide();
}

// Whether a task's first passage is importance-sampled: always with is, with auto when the crude run saw
// it fail fewer than kMinCrudeTaskFailures times.
bool rareFirstPassage(Estimator estimator, const Estimate& crude) {
  return estimator == Estimator::kImportanceSampling ||
         (estimator == Estimator::kAuto && crude.failures < kMinCrudeTaskFailures);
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

// The task system and its crude run, with what its importance-sampled first passages need.
struct TaskRun {
  const VerifyOptions& options;
  const RunControl& control;
  TaskLayout layout;
  std::optional<VerificationSystem> system;
  std::optional<SamplerSummary> summary;
  std::optional<std::vector<ComponentFormAnalysis>> forms;  // made on the first importance-sampled figure

  // System `s` of the task system by importance sampling: a mixture over the design points of every
  // step of its members (designPointProposal over the figure's minimal cut sets, at most max_centres).
  Estimate importanceSampled(std::size_t s) {
    if (!forms) forms = analyzeComponentForms(*system, options.form);
    RareEventOptions rare{options.rare, Estimator::kImportanceSampling, options.confidence};
    rare.max_samples_per_figure = options.task.samples;  // the task's budget, not the single pose's
    rare.importance.merge_radius = kTaskMergeRadius;
    return estimateFigure(*system, system->systems[s], *forms, rare, control);
  }

  // The first passage of system `s` of the task system: its crude estimate, or where task.estimator
  // asks, its importance-sampled one with the crude one beside it.
  void estimate(FigureVerification& f, std::size_t s) {
    f.sampled = summary.has_value();
    if (!f.sampled) return;
    f.estimate = summary->system(s);
    if (rareFirstPassage(options.task.estimator, f.estimate) && importanceSamplable(*system, s)) {
      f.crude_first_passage = f.estimate;
      f.estimate = importanceSampled(s);
    }
  }
};

// A step of a first passage: the figure at step k with its estimate.
FigureVerification stepOf(const System& figure, bool sampled, const Estimate& estimate) {
  FigureVerification f;
  f.figure = figure;
  f.sampled = sampled;
  if (sampled) f.estimate = estimate;
  return f;
}

// A component's first passage along its path: its bounds and Rice's estimate, its P(t) at every step.
FigureVerification componentPassage(const Scenario& s, const TaskComponentReliability& c, std::size_t path,
                                    std::size_t passage, TaskRun& run) {
  FigureVerification f;
  f.figure = System::component(c.component, s.componentName(c.component));
  f.figure.scope = TaskScope::kFirstPassage;
  run.estimate(f, passage);
  addChecks(f, c.first_passage);
  f.outcrossing = c.outcrossing;
  for (std::size_t k = 0; k < run.layout.steps; ++k) {
    const Estimate none;
    const int at = run.layout.atStep(path, k);
    f.steps.push_back(stepOf(System::component(c.component.atStep(k), s.componentName(c.component)),
                             f.sampled,
                             f.sampled ? run.summary->component(static_cast<std::size_t>(at)) : none));
  }
  return f;
}

// A system's task: its bounds and Rice's estimate; at every step (at_step(k): the task system's index of
// the system at step k) its P(t) and the paper's and the model's intervals of that step.
FigureVerification systemPassage(const TaskSystemReliability& y, std::size_t passage,
                                 const std::function<std::size_t(std::size_t)>& at_step, TaskRun& run) {
  FigureVerification f;
  f.figure = y.system;
  run.estimate(f, passage);
  addChecks(f, y.first_passage);
  f.outcrossing = y.outcrossing;
  if (!at_step) return f;
  for (std::size_t k = 0; k < run.layout.steps; ++k) {
    const Estimate none;
    System at = y.system.atStep(k);
    at.scope = TaskScope::kAtStep;
    FigureVerification step = stepOf(at, f.sampled, f.sampled ? run.summary->system(at_step(k)) : none);
    if (k < y.paper_steps.size()) addChecks(step, y.paper_steps[k], CheckBasis::kPaper);
    if (k < y.model_steps.size()) addChecks(step, y.model_steps[k]);
    f.steps.push_back(std::move(step));
  }
  return f;
}

}  // namespace

TaskVerification verifyTask(const Scenario& scenario, const SystemGeometry& geometry,
                            const VerifyOptions& options, const RunControl& control,
                            const TaskProgress& analysis_progress) {
  TaskVerification task;
  task.geometry = computeTaskGeometry(scenario, geometry, options.ik);
  task.analytic = analyzeTaskReliability(scenario, task.geometry, options.analysis, analysis_progress);
  TaskRun run{options, control, taskLayout(task.geometry), {}, {}, {}};
  if (!options.analytic_only) {
    // The task's own sample count, without the main run's stopping rule and target or sampled
    // sensitivities (a task's clearances may change in time), at the main run's block size.
    SamplerOptions o;
    o.samples = options.task.samples;
    o.block_size = options.crude.block_size;
    o.confidence = options.confidence;
    run.system = makeTaskSystem(scenario, task.geometry);
    run.system->sampled_model = options.sampled_model;
    run.summary = runSampler(*run.system, o, control);
    task.samples = run.summary->samples;
    task.threads_used = run.summary->threads_used;
    task.seconds = run.summary->seconds;
    task.step_evaluations_per_second = run.summary->arm_samples_per_second;
  }
  const TaskLayout& layout = run.layout;
  const TaskReliability& a = task.analytic;
  for (std::size_t p = 0; p < a.components.size(); ++p) {
    const std::size_t passage =
        p < layout.arms ? layout.firstPassage(p) : layout.followerPassage(p - layout.arms);
    task.figures.push_back(componentPassage(scenario, a.components[p], p, passage, run));
  }
  task.figures.push_back(systemPassage(
      *a.find(SystemKind::kSeries), layout.seriesTask(), [&](std::size_t k) { return layout.seriesAt(k); },
      run));
  if (layout.followers > 0) {
    task.figures.push_back(systemPassage(
        *a.find(SystemKind::kParallel), layout.parallelTask(),
        [&](std::size_t k) { return layout.parallelAt(k); }, run));
    task.figures.push_back(systemPassage(*a.find(SystemKind::kParallel, TaskScope::kEachAtSomeStep),
                                         layout.parallelEachAtSomeStep(), nullptr, run));
  }
  if (scenario.system) {
    task.figures.push_back(systemPassage(
        *a.find(SystemKind::kGeneral), layout.generalTask(),
        [&](std::size_t k) { return layout.generalAt(k); }, run));
  }
  return task;
}

}  // namespace mmrel::mc::verify_detail
