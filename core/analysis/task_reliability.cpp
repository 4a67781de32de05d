#include "mmrel/core/analysis/task_reliability.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "mmrel/core/base/detail/parallel.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/improved_bounds.hpp"

namespace mmrel {

Interval unionFirstOrderBounds(const std::vector<double>& p) {
  if (p.empty()) return {0.0, 0.0};
  // The sum in a fixed order: the same bits for the same steps.
  const double sum = std::accumulate(p.begin(), p.end(), 0.0);
  return {*std::max_element(p.begin(), p.end()), std::min(1.0, sum)};
}

Interval intersectionFirstOrderBounds(const std::vector<double>& p) {
  if (p.empty()) return {1.0, 1.0};
  const double sum = std::accumulate(p.begin(), p.end(), 0.0);
  return {std::max(0.0, sum - static_cast<double>(p.size() - 1)), *std::min_element(p.begin(), p.end())};
}

namespace {

// The lower and the upper ends of intervals.
std::pair<std::vector<double>, std::vector<double>> endsOf(const std::vector<Interval>& p) {
  std::pair<std::vector<double>, std::vector<double>> ends;
  for (const Interval& i : p) {
    ends.first.push_back(i.lower);
    ends.second.push_back(i.upper);
  }
  return ends;
}

}  // namespace

Interval unionFirstOrderBounds(const std::vector<Interval>& p) {
  const auto [lows, highs] = endsOf(p);
  return {unionFirstOrderBounds(lows).lower, unionFirstOrderBounds(highs).upper};
}

Interval intersectionFirstOrderBounds(const std::vector<Interval>& p) {
  const auto [lows, highs] = endsOf(p);
  return {intersectionFirstOrderBounds(lows).lower, intersectionFirstOrderBounds(highs).upper};
}

Interval chainBounds(const std::vector<double>& p, const std::vector<double>& fresh,
                     const std::vector<double>& error) {
  if (p.empty()) return {0.0, 0.0};
  constexpr double kErrors = 4.0;  // numerical standard errors that widen the bounds
  double upper = p[0], variance = 0.0, lower = *std::max_element(p.begin(), p.end());
  for (std::size_t k = 1; k < p.size(); ++k) {
    upper += fresh[k];
    variance += error[k] * error[k];
    lower = std::max(lower, p[k - 1] + fresh[k] - kErrors * error[k]);
  }
  upper = std::min(1.0, upper + kErrors * std::sqrt(variance));
  return {std::min(lower, upper), upper};
}

namespace {

// dS/dt at step k: the joint velocity q' by central differences of the steps (one-sided at the ends),
// and S differentiated along it, (S(q + h q') - S(q - h q')) / 2h with h q' of 1e-5 rad: the derivative
// of the Jacobian is then the path's, so an error that only turns stays tangential.
Eigen::Matrix<double, 3, Eigen::Dynamic> jacobianVelocity(const ArmModel& model, const RandomModel& random,
                                                          const std::vector<Eigen::VectorXd>& q,
                                                          const std::vector<double>& t, std::size_t k) {
  const std::size_t n = q.size(), before = k == 0 ? 0 : k - 1, after = k + 1 == n ? k : k + 1;
  const Eigen::Index inputs = 3 * q[k].size();
  const Eigen::VectorXd qdot = after == before
                                   ? Eigen::VectorXd::Zero(q[k].size())
                                   : Eigen::VectorXd((q[after] - q[before]) / (t[after] - t[before]));
  const double speed = qdot.cwiseAbs().maxCoeff();
  if (!(speed > 0.0)) return Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, inputs);
  const double h = 1e-5 / speed;
  return (firstOrderError(model, random, q[k] + h * qdot).scaled_jacobian -
          firstOrderError(model, random, q[k] - h * qdot).scaled_jacobian) /
         (2.0 * h);
}

// P(fails at step b but not at step a) of a path; nothing when b repeats a (the same q and clearances).
StepPairExceedance laterFailures(const Scenario& s, const TaskPath& path, const std::vector<double>& t,
                                 const std::vector<FirstOrderError>& errors, const StepPairIntegrator& pairs,
                                 std::size_t a, std::size_t b) {
  const double carry = s.time_model.carry(t[b] - t[a]);
  if (carry == 1.0 && path[a].q == path[b].q) return {};
  return pairs(stepPairCovariance(errors[a], errors[b], carry), s.delta);
}

// The bounds of a short path's first passage from every pair of its steps (P(E_j E_k) = P_k minus the
// later step's new failures against step j), widened by 4 times the pairs' summed standard errors.
std::vector<NamedInterval> allPairBounds(const Scenario& s, const TaskPath& path,
                                         const std::vector<double>& t, const std::vector<double>& pf,
                                         const std::vector<FirstOrderError>& errors,
                                         const StepPairIntegrator& pairs) {
  const auto m = static_cast<Eigen::Index>(pf.size());
  ComponentProbabilities p;
  p.pf = Eigen::Map<const Eigen::VectorXd>(pf.data(), m);
  p.pf_pair = p.pf.asDiagonal();
  double error = 0.0;
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index k = j + 1; k < m; ++k) {
      const auto a = static_cast<std::size_t>(j), b = static_cast<std::size_t>(k);
      const StepPairExceedance e = laterFailures(s, path, t, errors, pairs, a, b);
      const double both =
          std::clamp(pf[b] - e.only_later, std::max(0.0, pf[a] + pf[b] - 1.0), std::min(pf[a], pf[b]));
      error += e.only_later_error;
      p.pf_pair(j, k) = p.pf_pair(k, j) = both;
      if (both < pf[a] * pf[b]) p.nonnegative_correlation = false;
    }
  const SeriesBounds series = seriesBounds(p);
  const SeriesMethodBounds methods = seriesMethodBounds(p);
  std::vector<NamedInterval> kept = {{BoundMethod::kNarrowBestOrder, series.narrow_best_order},
                                     {BoundMethod::kKounias, methods.kounias},
                                     {BoundMethod::kHunter, methods.hunter}};
  try {
    for (const NamedInterval& n : lpFigureBounds(p, SystemStructure::series(static_cast<int>(m))))
      if (n.method == BoundMethod::kLp) kept.push_back(n);
  } catch (const InputError&) {
    // Nearly coincident steps whose pairs, within their numerical error, no joint distribution has:
    // the LP has no feasible point, and the other methods stand.
  }
  for (NamedInterval& n : kept)
    n.interval = {std::max(0.0, n.interval.lower - 4.0 * error),
                  std::min(1.0, n.interval.upper + 4.0 * error)};
  return kept;
}

// The units of work of a task's analysis done so far, reported to the caller's TaskProgress.
class WorkDone {
 public:
  WorkDone(const TaskProgress& progress, std::size_t total) : progress_(progress), total_(total) {}
  void add(std::size_t units) {
    done_ += units;
    if (progress_) progress_(done_, total_);
  }

 private:
  const TaskProgress& progress_;
  std::size_t total_, done_ = 0;
};

// Indices per parallel chunk between two progress reports.
constexpr std::size_t kProgressChunk = 64;

TaskComponentReliability analyzePath(const Scenario& s, const TaskPath& path, const std::vector<double>& t,
                                     const StepPairIntegrator& pairs, const AnalysisOptions& options,
                                     WorkDone& work) {
  const RobotSpec& robot = s.robotOf(s.arms[static_cast<std::size_t>(path.front().id.arm)]);
  const ArmModel model = robot.model();
  TaskComponentReliability c;
  c.component = path.front().id;
  // The steps, and then their consecutive pairs, each on its own: in parallel, kept in step order.
  std::vector<ArmReliability> steps(path.size());
  auto report = [&](std::size_t units) { work.add(units); };
  detail::parallelForInChunks(
      path.size(), kProgressChunk,
      [&](std::size_t k) { steps[k] = analyzeArmReliability(model, robot.random, path[k].q, s.delta); },
      report);
  std::vector<double> pf;
  std::vector<FirstOrderError> errors;
  std::vector<Eigen::VectorXd> q;  // the path's configurations
  for (std::size_t k = 0; k < path.size(); ++k) {
    q.push_back(path[k].q);
    c.fosm.push_back(steps[k].fosm);
    c.linear_exact.push_back(steps[k].linear_exact);
    pf.push_back(steps[k].linear_exact.pf);
    errors.push_back(std::move(steps[k].error));
  }
  std::vector<StepPairExceedance> later(pf.size());
  detail::parallelForInChunks(
      pf.size() - 1, kProgressChunk,
      [&](std::size_t k) { later[k + 1] = laterFailures(s, path, t, errors, pairs, k, k + 1); }, report);
  c.new_failures = {pf[0]};
  c.new_failures_error = {0.0};
  for (std::size_t k = 1; k < pf.size(); ++k) {
    c.new_failures.push_back(later[k].only_later);
    c.new_failures_error.push_back(later[k].only_later_error);
  }
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobians, velocities;
  for (std::size_t k = 0; s.time_model.clearance == ClearanceInTime::kFixed && k < errors.size(); ++k) {
    jacobians.push_back(errors[k].scaled_jacobian);
    velocities.push_back(jacobianVelocity(model, robot.random, q, t, k));
  }
  c.outcrossing = pathOutcrossing(jacobians, velocities, t, s.delta, pf[0], s.time_model.clearance);
  c.worst_step = static_cast<std::size_t>(std::max_element(pf.begin(), pf.end()) - pf.begin());
  c.first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(pf)});
  if (pf.size() > 1 && pf.size() <= options.max_all_pair_steps) {
    for (const NamedInterval& n : allPairBounds(s, path, t, pf, errors, pairs)) c.first_passage.push_back(n);
  } else {
    c.first_passage.push_back({BoundMethod::kHunter, chainBounds(pf, c.new_failures, c.new_failures_error)});
  }
  return c;
}

double intersectionProduct(const std::vector<double>& p) {
  return std::accumulate(p.begin(), p.end(), 1.0, std::multiplies<>());
}

// The linear-exact P(t) of the components [first, last) at step k.
std::vector<double> atStep(const std::vector<TaskComponentReliability>& c, std::size_t first,
                           std::size_t last, std::size_t k) {
  std::vector<double> p;
  for (std::size_t i = first; i < last; ++i) p.push_back(c[i].linear_exact[k].pf);
  return p;
}

// The interval of method `m` of a component's first passage.
Interval passageBounds(const TaskComponentReliability& c, BoundMethod m) {
  for (const NamedInterval& n : c.first_passage)
    if (n.method == m) return n.interval;
  throw InputError("passageBounds: no such method");
}

// The union of independent events with probabilities in these intervals: 1 - prod(1 - P_i), increasing
// in every P_i.
Interval independentUnion(const std::vector<Interval>& p) {
  double safe_lower = 1.0, safe_upper = 1.0;
  for (const Interval& i : p) {
    safe_lower *= 1.0 - i.upper;
    safe_upper *= 1.0 - i.lower;
  }
  return {1.0 - safe_upper, 1.0 - safe_lower};
}

// The parallel task with independent followers [first, last): G_k = every follower fails at step k,
// P(G_k) = prod_f P_fk and P(G_k \ G_(k-1)) = prod_f P_fk - prod_f B_fk with B_fk = P_fk - D_fk (both
// steps fail), summed telescopically so that nothing cancels: sum_f (prod_(g<f) B_gk) D_fk
// (prod_(g>f) P_gk).
Interval independentParallelChain(const std::vector<TaskComponentReliability>& c, std::size_t first,
                                  std::size_t last, std::size_t steps) {
  std::vector<double> p(steps, 1.0), fresh(steps, 0.0), error(steps, 0.0);
  for (std::size_t k = 0; k < steps; ++k) {
    for (std::size_t f = first; f < last; ++f) p[k] *= c[f].linear_exact[k].pf;
    if (k == 0) continue;
    double variance = 0.0;
    for (std::size_t f = first; f < last; ++f) {
      double term = c[f].new_failures[k], others = 1.0;
      for (std::size_t g = first; g < last; ++g) {
        if (g == f) continue;
        const double pg = c[g].linear_exact[k].pf;
        const double factor = g < f ? pg - c[g].new_failures[k] : pg;
        term *= factor;
        others *= pg;
      }
      fresh[k] += term;
      variance += others * others * c[f].new_failures_error[k] * c[f].new_failures_error[k];
    }
    error[k] = std::sqrt(variance);
  }
  return chainBounds(p, fresh, error);
}

// The first of the components [first, last) whose outcrossing does not apply, or nullptr.
const Outcrossing* inapplicable(const std::vector<TaskComponentReliability>& c, std::size_t first,
                                std::size_t last) {
  for (std::size_t i = first; i < last; ++i)
    if (!c[i].outcrossing.applies) return &c[i].outcrossing;
  return nullptr;
}

Outcrossing notForCoupledArms() {
  Outcrossing o;
  o.reason = "coupled arms (input_coupling > 0): the system's outcrossing needs the arms' joint process";
  return o;
}

// Rice for the series task of independent arms [0, arms): the arms' rates add.
Outcrossing seriesOutcrossing(const std::vector<TaskComponentReliability>& c, std::size_t arms,
                              bool independent) {
  if (!independent) return notForCoupledArms();
  if (const Outcrossing* no = inapplicable(c, 0, arms)) return *no;
  Outcrossing o;
  o.applies = true;
  o.rate.assign(c[0].outcrossing.rate.size(), 0.0);
  double safe = 1.0;
  for (std::size_t a = 0; a < arms; ++a) {
    safe *= 1.0 - c[a].linear_exact[0].pf;
    o.integrated_rate += c[a].outcrossing.integrated_rate;
    for (std::size_t k = 0; k < o.rate.size(); ++k) o.rate[k] += c[a].outcrossing.rate[k];
  }
  o.pf = std::min(1.0, 1.0 - safe + o.integrated_rate);
  return o;
}

// Rice for the parallel task of independent followers [first, last): the rate of entering "every
// follower failed" is sum_f nu_f prod_(g != f) P_g.
Outcrossing parallelOutcrossing(const std::vector<TaskComponentReliability>& c, std::size_t first,
                                std::size_t last, const std::vector<double>& t, bool independent) {
  if (!independent) return notForCoupledArms();
  if (const Outcrossing* no = inapplicable(c, first, last)) return *no;
  Outcrossing o;
  o.applies = true;
  o.rate.assign(t.size(), 0.0);
  for (std::size_t k = 0; k < t.size(); ++k)
    for (std::size_t f = first; f < last; ++f) {
      double others = c[f].outcrossing.rate[k];
      for (std::size_t g = first; g < last; ++g)
        if (g != f) others *= c[g].linear_exact[k].pf;
      o.rate[k] += others;
    }
  o.integrated_rate = integrateRate(o.rate, t);
  o.pf = std::min(1.0, intersectionProduct(atStep(c, first, last, 0)) + o.integrated_rate);
  return o;
}

// The paths [first, last) as a system's components.
std::vector<ComponentId> pathIds(const std::vector<TaskComponentReliability>& c, std::size_t first,
                                 std::size_t last) {
  std::vector<ComponentId> ids;
  for (std::size_t i = first; i < last; ++i) ids.push_back(c[i].component);
  return ids;
}

// The series task over the arms [0, arms) and the series system at each step.
TaskSystemReliability seriesTask(const TaskReliability& r, std::size_t arms, bool independent) {
  TaskSystemReliability series;
  series.system = System::series(pathIds(r.components, 0, arms));
  series.system.scope = TaskScope::kFirstPassage;
  std::vector<double> every;
  std::vector<Interval> hunter;
  for (std::size_t i = 0; i < arms; ++i) {
    for (const ReliabilityIndex& e : r.components[i].linear_exact) every.push_back(e.pf);
    hunter.push_back(passageBounds(r.components[i], BoundMethod::kHunter));
  }
  series.first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(every)});
  // Independent arms: exactly 1 - prod(1 - P_a); else the union bound over the arms.
  series.first_passage.push_back(
      {BoundMethod::kHunter, independent ? independentUnion(hunter) : unionFirstOrderBounds(hunter)});
  series.outcrossing = seriesOutcrossing(r.components, arms, independent);
  for (std::size_t k = 0; k < r.t.size(); ++k)
    series.steps.push_back(
        {{BoundMethod::kFirstOrder, unionFirstOrderBounds(atStep(r.components, 0, arms, k))}});
  return series;
}

// The parallel task over the followers [arms, all) and the parallel system at each step.
TaskSystemReliability parallelTask(const TaskReliability& r, std::size_t arms, std::size_t all,
                                   bool independent) {
  TaskSystemReliability parallel;
  parallel.system = System::parallel(pathIds(r.components, arms, all));
  parallel.system.scope = TaskScope::kFirstPassage;
  std::vector<Interval> steps;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    steps.push_back(intersectionFirstOrderBounds(atStep(r.components, arms, all, k)));
    parallel.steps.push_back({{BoundMethod::kFirstOrder, steps.back()}});
  }
  // Fréchet for the union over steps of the intersections, from each step's bounds.
  parallel.first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(steps)});
  if (independent)
    parallel.first_passage.push_back(
        {BoundMethod::kHunter, independentParallelChain(r.components, arms, all, r.t.size())});
  parallel.outcrossing = parallelOutcrossing(r.components, arms, all, r.t, independent);
  return parallel;
}

// The parallel task's other reading: every follower [arms, all) fails at some step, the intersection of
// their first passages, from their bounds: Fréchet (first_order), and the products of their hunter
// bounds and of their outcrossing estimates when they are independent.
TaskSystemReliability eachAtSomeStep(const TaskReliability& r, std::size_t arms, std::size_t all,
                                     bool independent) {
  TaskSystemReliability each;
  each.system = System::parallel(pathIds(r.components, arms, all), "parallel, each at some step");
  each.system.scope = TaskScope::kEachAtSomeStep;
  std::vector<Interval> first_order, hunter;
  std::vector<double> rice;
  for (std::size_t i = arms; i < all; ++i) {
    first_order.push_back(passageBounds(r.components[i], BoundMethod::kFirstOrder));
    hunter.push_back(passageBounds(r.components[i], BoundMethod::kHunter));
    rice.push_back(r.components[i].outcrossing.pf);
  }
  each.first_passage.push_back({BoundMethod::kFirstOrder, intersectionFirstOrderBounds(first_order)});
  if (!independent) {
    each.outcrossing = notForCoupledArms();
    return each;
  }
  const auto [hunter_lows, hunter_highs] = endsOf(hunter);
  each.first_passage.push_back(
      {BoundMethod::kHunter, {intersectionProduct(hunter_lows), intersectionProduct(hunter_highs)}});
  if (const Outcrossing* no = inapplicable(r.components, arms, all)) {
    each.outcrossing = *no;
  } else {
    each.outcrossing.applies = true;
    each.outcrossing.pf = intersectionProduct(rice);
  }
  return each;
}

// The systems at every step by the paper's and the model's intervals: the arms in series, the followers
// in parallel, and the scenario's general system within the one of its kind.
void analyzeStepSystems(const Scenario& s, const TaskGeometry& task, TaskReliability& r,
                        const AnalysisOptions& options, WorkDone& work) {
  AnalysisOptions per_step = options;
  per_step.first_order_model = s.correlation.input_coupling == 0.0;
  per_step.sensitivities = false;  // the steps' reports carry intervals only
  if (!per_step.first_order_model) {
    r.step_systems_note = "coupled arms: the first-order model's intervals are not computed per step";
    if (s.correlation.kind == CorrelationSpec::Kind::kImplied) {
      r.step_systems_note += ", nor the paper's, whose rho is \"implied\" by them";
      return;
    }
  }
  // The system of the paths [first, last) at step k.
  auto system = [&](std::size_t first, std::size_t last, std::size_t k, bool series) {
    std::vector<Component> components;
    std::vector<ComponentId> ids;
    for (std::size_t p = first; p < last; ++p) {
      components.push_back(task.path(p)[k]);
      ids.push_back(components.back().id);
    }
    try {
      return analyzeSystem(s, series ? System::series(ids) : System::parallel(ids), components, per_step);
    } catch (const InputError& e) {
      throw InputError("at t = " + formatValue(r.t[k]) + " s (step " + std::to_string(k) + "): " + e.what());
    }
  };
  TaskSystemReliability *series = nullptr, *parallel = nullptr, *general = nullptr;
  for (TaskSystemReliability& y : r.systems) {
    if (y.system.scope != TaskScope::kFirstPassage) continue;
    (y.system.kind == SystemKind::kSeries     ? series
     : y.system.kind == SystemKind::kParallel ? parallel
                                              : general) = &y;
  }
  auto addStep = [](TaskSystemReliability& y, SystemAnalysis&& a) {
    y.paper_steps.push_back(std::move(a.methods));
    y.model_steps.push_back(std::move(a.model.methods));
  };
  // Every step on its own, in parallel; the steps' systems are kept in step order.
  struct Step {
    std::optional<SystemAnalysis> arms, followers, general;
  };
  std::vector<Step> steps(r.t.size());
  auto evaluate = [&](std::size_t k) {
    Step& step = steps[k];
    step.arms = system(0, task.arms, k, true);
    if (general && !s.system->allFollowers())
      step.general = analyzeWithin(s, *step.arms, s.system->atStep(k));
    if (task.followers() == 0) return;
    step.followers = system(task.arms, task.pathCount(), k, false);
    if (general && s.system->allFollowers())
      step.general = analyzeWithin(s, *step.followers, s.system->atStep(k));
  };
  detail::parallelForInChunks(r.t.size(), kProgressChunk, evaluate,
                              [&](std::size_t units) { work.add(units); });
  for (Step& step : steps) {
    if (step.general) addStep(*general, std::move(*step.general));
    addStep(*series, std::move(*step.arms));
    if (step.followers) addStep(*parallel, std::move(*step.followers));
  }
}

// The general system along the task from the linear-exact marginals alone: at each step the LP's
// first_order bounds, and over the steps the union's.
TaskSystemReliability generalTask(const Scenario& s, const TaskGeometry& task, const TaskReliability& r) {
  TaskSystemReliability general;
  general.system = *s.system;
  general.system.scope = TaskScope::kFirstPassage;
  general.outcrossing.reason = "a general system's outcrossing is not computed";
  std::vector<std::size_t> members;  // indices into r.components
  for (const ComponentId& id : s.system->components) members.push_back(task.pathOf(id));
  std::vector<Interval> steps;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    ComponentProbabilities p;
    p.pf.resize(static_cast<Eigen::Index>(members.size()));
    for (std::size_t i = 0; i < members.size(); ++i)
      p.pf[static_cast<Eigen::Index>(i)] = r.components[members[i]].linear_exact[k].pf;
    p.pf_pair = p.pf * p.pf.transpose();  // consistent pairs; first_order does not read them
    p.pf_pair.diagonal() = p.pf;
    for (const NamedInterval& n : lpFigureBounds(p, s.system->structure))
      if (n.method == BoundMethod::kFirstOrder) {
        general.steps.push_back({n});
        steps.push_back(n.interval);
      }
  }
  general.first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(steps)});
  return general;
}

}  // namespace

TaskReliability analyzeTaskReliability(const Scenario& s, const TaskGeometry& task,
                                       const AnalysisOptions& options, const TaskProgress& progress) {
  if (const Validation e = options.validationError()) throw InputError(e->within("analysis"));
  const StepPairIntegrator pairs(options.step_pairs);
  TaskReliability r;
  r.t = task.t;
  r.time_model = s.time_model;
  const std::size_t steps = task.t.size();
  WorkDone work(progress,
                task.pathCount() * (2 * steps - 1) + steps);  // the paths' steps and pairs, the steps
  for (std::size_t c = 0; c < task.pathCount(); ++c)
    r.components.push_back(analyzePath(s, task.path(c), task.t, pairs, options, work));
  const bool independent = s.correlation.input_coupling == 0.0;
  r.systems.push_back(seriesTask(r, task.arms, independent));
  if (task.followers() > 0) {
    r.systems.push_back(parallelTask(r, task.arms, r.components.size(), independent));
    r.systems.push_back(eachAtSomeStep(r, task.arms, r.components.size(), independent));
  }
  if (s.system) r.systems.push_back(generalTask(s, task, r));
  analyzeStepSystems(s, task, r, options, work);
  return r;
}

const TaskSystemReliability* TaskReliability::find(SystemKind kind, TaskScope scope) const {
  for (const TaskSystemReliability& y : systems)
    if (y.system.kind == kind && y.system.scope == scope) return &y;
  return nullptr;
}

const TaskComponentReliability* TaskReliability::component(const ComponentId& path) const {
  for (const TaskComponentReliability& c : components)
    if (c.component.samePath(path)) return &c;
  return nullptr;
}

}  // namespace mmrel
