#pragma once
// The analytic side of a task (a scenario whose arms follow trajectories): every arm's fosm and
// linear-exact failure probability at every step, and bounds on the first-passage probabilities (an
// arm fails the task if its error exceeds delta at any step; the series task fails if any arm does).
#include <cstddef>
#include <string>
#include <vector>

#include "mmrel/core/arm_reliability.hpp"
#include "mmrel/core/bound_methods.hpp"
#include "mmrel/core/scenario.hpp"

namespace mmrel {

/// One arm along the task.
struct TaskComponentReliability {
  std::string name;
  int arm = 0;                                          ///< index into Scenario::arms
  std::vector<ReliabilityEstimate> fosm, linear_exact;  ///< per step
  std::size_t worst_step = 0;                           ///< the step of the largest linear-exact Pf
  /// Bounds of the first passage (the union of the steps' failures) by method: first_order, the LP
  /// with the marginals only, which for a union is max_t P(t) <= P <= min(1, sum_t P(t)) (valid whatever
  /// the dependence between the steps), from the linear-exact P(t).
  std::vector<NamedInterval> first_passage;
};

struct TaskReliability {
  std::vector<double> t;  ///< the steps, s
  TimeModel time_model;
  std::vector<TaskComponentReliability> components;  ///< one per arm, in scenario order
  /// Per step: the series system of the arms at that step, by method (first_order as above).
  std::vector<std::vector<NamedInterval>> series_steps;
  /// The series task (any arm at any step), by method.
  std::vector<NamedInterval> series_first_passage;
};

/// The bounds of a union of events of these probabilities from the marginals alone (BoundMethod::
/// kFirstOrder): [max p, min(1, sum p)].
Interval unionFirstOrderBounds(const std::vector<double>& p);

/// Throws InputError if the scenario has no task, like analyzeArmReliability for a bad random model.
TaskReliability analyzeTaskReliability(const Scenario& scenario);

}  // namespace mmrel
