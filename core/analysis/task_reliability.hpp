#pragma once
#include <functional>
// The analytic side of a task (a scenario whose arms or leader follow trajectories): every
// component's fosm and linear-exact failure probability at every step, and bounds on the
// first-passage probabilities. An arm fails the task if its error exceeds delta at any step; the
// series task fails if any arm does; the parallel task (with a leader) fails if at some step every
// follower has failed at that same step, which is when the carried object is lost.
#include <cstddef>
#include <string>
#include <vector>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/first_order/outcrossing.hpp"
#include "mmrel/core/geometry/task_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

/// One component along the task (an arm along its path, or a follower).
struct TaskComponentReliability {
  ComponentId component;                             ///< the path's identity (its arm and role; step 0)
  std::vector<ReliabilityIndex> fosm, linear_exact;  ///< per step
  std::size_t worst_step = 0;                        ///< the step of the largest linear-exact Pf
  /// Per step k, under the first-order model: P(fails at t_k but not at t_(k-1)) (StepPairIntegrator;
  /// at step 0 its Pf), and the numerical standard error of that integral.
  std::vector<double> new_failures, new_failures_error;
  /// Bounds of the first passage (the union of the steps' failures) by method, from the linear-exact
  /// P(t): first_order, the LP with the marginals only, which for a union is max_t P(t) <= P <=
  /// min(1, sum_t P(t)) (valid whatever the dependence between the steps); hunter, from the pairs of
  /// consecutive steps (chainBounds); for at most AnalysisOptions::max_all_pair_steps steps, from every pair:
  /// narrow_best_order, kounias, hunter and lp, each widened by 4 times the pairs' summed numerical
  /// standard errors.
  std::vector<NamedInterval> first_passage;
  /// Rice's estimate of the first passage of the continuous path (pathOutcrossing).
  Outcrossing outcrossing;
};

/// A system along the task: the series system of the arms (the series task fails when any arm fails at
/// any step), the parallel system of the followers (the parallel task: at some step every follower has
/// failed at that same step, when the carried object is lost) and its other reading (every follower
/// fails at some step, not necessarily the same one), the scenario's general system.
struct TaskSystemReliability {
  /// Scope kFirstPassage (kEachAtSomeStep: the parallel task's other reading); its components the
  /// paths it is over (step 0).
  System system;
  /// Per step, from the linear-exact marginals alone (first_order): the series system's
  /// [max P_i, min(1, sum P_i)], the parallel's [max(0, sum P_i - (n - 1)), min P_i], the general
  /// system's LP with the marginals only. Empty for the other reading.
  std::vector<std::vector<NamedInterval>> steps;
  /// Per step, the paper's intervals (FOSM and the scenario's rho, every method) and the first-order
  /// model's (narrow_best_order, hunter, lp, lp3, or the general system's lp, lp3). The model's are left
  /// out (empty) when the arms are coupled, and the paper's too when its rho is then "implied":
  /// TaskReliability::step_systems_note says so.
  std::vector<std::vector<NamedInterval>> paper_steps, model_steps;
  /// The task (the system fails at some step), by method: first_order from the steps' first_order,
  /// [max_k lower_k, min(1, sum_k upper_k)]; hunter where the components are independent.
  std::vector<NamedInterval> first_passage;
  /// Rice's estimates with independent arms (input_coupling 0): the series task
  /// 1 - prod_a(1 - P_a(t_0)) + sum_a int nu_a dt (every outcrossing of the series safe set is one
  /// arm's); the parallel task prod_f P_f(t_0) + int sum_f nu_f prod_(g != f) P_g dt (a follower crossing
  /// out while every other one is failed); the other reading prod_f of the followers' estimates.
  Outcrossing outcrossing;
};

struct TaskReliability {
  std::vector<double> t;  ///< the steps, s
  TimeModel time_model;
  std::vector<TaskComponentReliability> components;  ///< the arms in scenario order, then the followers
  /// The series system; with a leader, the parallel system and its other reading; the scenario's general
  /// system, if any.
  std::vector<TaskSystemReliability> systems;
  std::string step_systems_note;

  /// The system of that kind and scope, or nullptr.
  const TaskSystemReliability* find(SystemKind kind, TaskScope scope = TaskScope::kFirstPassage) const;
  /// The component along the task of that path (its arm and role), or nullptr.
  const TaskComponentReliability* component(const ComponentId& path) const;
};

/// The bounds of a union of events of these probabilities from the marginals alone (BoundMethod::
/// kFirstOrder): [max p, min(1, sum p)].
Interval unionFirstOrderBounds(const std::vector<double>& p);
/// The same for an intersection: [max(0, sum p - (n - 1)), min p].
Interval intersectionFirstOrderBounds(const std::vector<double>& p);
/// The same for events whose probabilities are known within intervals: the lower bound from the lower
/// ends, the upper from the upper ends (each bound is increasing in every probability).
Interval unionFirstOrderBounds(const std::vector<Interval>& p);
Interval intersectionFirstOrderBounds(const std::vector<Interval>& p);

/// Hunter's upper bound of a union with the chain of consecutive events as the spanning tree,
/// P(U_k E_k) <= P_0 + sum_(k>=1) P(E_k \ E_(k-1)), and below the largest union of two consecutive
/// events, max(max_k P_k, max_k P_(k-1) + P(E_k \ E_(k-1))). `fresh[k]` = P(E_k \ E_(k-1)) for k >= 1
/// (fresh[0] is not read) with numerical standard errors `error[k]`: 4 of them (their sum in quadrature
/// above) widen the bounds, so that they hold the exact values.
Interval chainBounds(const std::vector<double>& p, const std::vector<double>& fresh,
                     const std::vector<double>& error);

/// Throws InputError for a bad random model, like analyzeArmReliability, or invalid options. The
/// systems' hunter bounds combine the components' exactly when the arms' inputs are independent
/// (input_coupling 0): 1 - prod(1 - P_a) for the series task, products for the parallel task; with
/// coupling, the series task's is the union bound of the arms' and the parallel task has none.
/// `progress(done, total)`, if given, is called from the calling thread as the analysis's units of work
/// (a path's step, a pair of consecutive steps, a step's systems) finish: a long trajectory's analysis
/// (5000 steps take about 30 s) shows how far it is.
using TaskProgress = std::function<void(std::size_t done, std::size_t total)>;
TaskReliability analyzeTaskReliability(const Scenario& scenario, const TaskGeometry& task,
                                       const AnalysisOptions& options = {},
                                       const TaskProgress& progress = {});

}  // namespace mmrel
