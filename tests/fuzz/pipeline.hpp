#pragma once
// What the scenario harnesses share: the analysis at a budget that keeps a run short under the
// sanitizers, and the contract on a task's analytic report.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "contract.hpp"
#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/analysis/task_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/geometry/task_geometry.hpp"
#include "mmrel/core/io/scenario.hpp"

namespace mmrel::fuzz {

// The fuzzer's bytes as a scenario, or nothing when the parser refuses them with a message (the
// contract for bad input).
inline std::optional<Scenario> parsedScenario(std::string_view text) {
  try {
    return parseScenario(text, "fuzz");
  } catch (const InputError&) {
    return std::nullopt;
  }
}

// The first-order model's pairs and triples at the smallest budget: at the default one a coupled
// scenario's analysis takes about 40 s under the sanitizers (their accuracy is tested on its own).
inline AnalysisOptions smallBudget() {
  AnalysisOptions o;
  o.model.max_evaluations = 1000;
  o.model.max_triple_evaluations = 1000;
  o.model.qmc_points = 4096;
  o.step_pairs.qmc_points = 1024;
  o.max_all_pair_steps = 6;  // the LP of 2^K atoms stays small under the sanitizers
  return o;
}

// A task's per-step analysis, where its size keeps a run short (each step is one arm analysis).
inline constexpr std::size_t kMaxTaskEvaluations = 400;

// The task's analytic report: every step's probability and every first-passage interval. Returns
// whether the scenario had a task small enough to analyse.
inline bool checkTask(const Scenario& scenario, const SystemGeometry& geometry) {
  if (!scenario.hasTask() || scenario.taskTimes().size() * scenario.arms.size() > kMaxTaskEvaluations)
    return false;
  const TaskReliability task =
      analyzeTaskReliability(scenario, computeTaskGeometry(scenario, geometry), smallBudget());
  for (const TaskComponentReliability& c : task.components) {
    const std::string name = scenario.componentName(c.component);
    for (const ReliabilityIndex& step : c.linear_exact) requireProbability(name + " pf(t)", step.pf);
    for (std::size_t k = 0; k < c.new_failures.size(); ++k)
      requireProbability(name + " new failures(t)", c.new_failures[k]);
    requireMethods(name + " first passage", c.first_passage);
  }
  for (const TaskSystemReliability& system : task.systems) {
    requireMethods(system.system.name + " task", system.first_passage);
    for (const auto& step : system.paper_steps) requireMethods(system.system.name + " at a step", step);
    for (const auto& step : system.model_steps) requireMethods(system.system.name + " model at a step", step);
  }
  return true;
}

}  // namespace mmrel::fuzz
