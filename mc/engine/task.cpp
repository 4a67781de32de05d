#include "mmrel/mc/engine/task.hpp"

#include <string>

namespace mmrel::mc {

namespace {

// A series or parallel system over some components, by name.
SampledSystem systemOver(std::vector<int> components, bool series, std::string name, FigureKind kind) {
  SampledSystem s =
      series ? SampledSystem::series(std::move(components)) : SampledSystem::parallel(std::move(components));
  s.name = std::move(name);
  s.kind = kind;
  return s;
}

// The components of every path at every step, path-major (TaskLayout's order), and per path and per
// step the systems over them: each path's first passage (a series over its steps), each step's series
// (or parallel) system over the paths.
void addPaths(VerificationSystem& s, const std::vector<TaskPath>& paths, std::size_t steps, bool series,
              std::vector<int>& every, std::vector<SampledSystem>& per_path,
              std::vector<SampledSystem>& per_step) {
  std::vector<std::vector<int>> at_step(steps);
  for (const TaskPath& path : paths) {
    std::vector<int> mine;
    for (std::size_t k = 0; k < steps; ++k) {
      const int c = static_cast<int>(s.components.size());
      // Clearances that change in time: step k's own (the arm's at that step, whichever path).
      const int clearance_step = s.clearance_carry.empty() ? 0 : static_cast<int>(k);
      s.components.push_back({path.name + "@" + std::to_string(k), path.arm, path.q[k], clearance_step});
      mine.push_back(c);
      at_step[k].push_back(c);
      every.push_back(c);
    }
    per_path.push_back(systemOver(mine, true, path.name + " first passage", FigureKind::kSystem));
  }
  const std::string kind = series ? "series@" : "parallel@";
  for (std::size_t k = 0; k < steps; ++k)
    per_step.push_back(systemOver(at_step[k], series, kind + std::to_string(k), FigureKind::kSystem));
}

// The scenario's general system along the task: at step k its structure over its components at that
// step, and the system task, every minimal cut set at every step.
void addGeneralSystem(VerificationSystem& s, const Scenario& scenario, const TaskGeometry& task,
                      const TaskLayout& layout) {
  const SystemSpec& spec = *scenario.system;
  std::vector<int> every;
  std::vector<std::vector<int>> at_step(layout.steps);
  for (std::size_t k = 0; k < layout.steps; ++k)
    for (const ComponentRef& ref : spec.components) {
      const int c = layout.atStep(task.pathOf(ref), k);
      at_step[k].push_back(c);
      every.push_back(c);
    }
  const auto m = static_cast<int>(spec.components.size());
  std::vector<std::vector<int>> cuts;
  for (const std::vector<int>& cut : spec.structure.minimalCutSets())
    for (std::size_t k = 0; k < layout.steps; ++k) {
      std::vector<int>& c = cuts.emplace_back();
      for (int i : cut) c.push_back(static_cast<int>(k) * m + i);  // positions in `every`
    }
  s.systems.push_back({spec.name + " task", FigureKind::kSystem, every,
                       SystemStructure::cutSets(static_cast<int>(every.size()), std::move(cuts))});
  for (std::size_t k = 0; k < layout.steps; ++k)
    s.systems.push_back(
        {spec.name + "@" + std::to_string(k), FigureKind::kSystem, at_step[k], spec.structure});
}

}  // namespace

TaskLayout taskLayout(const TaskGeometry& task) {
  return {task.arms.size(), task.followers.size(), task.t.size()};
}

VerificationSystem makeTaskSystem(const Scenario& scenario, const TaskGeometry& task) {
  const TaskLayout layout = taskLayout(task);
  VerificationSystem s = armsOf(scenario);  // the same arms, so the same inputs per sample
  if (scenario.time_model.clearance != ClearanceInTime::kFixed) {
    s.clearance_carry.assign(layout.steps, 0.0);
    for (std::size_t k = 1; k < layout.steps; ++k)
      s.clearance_carry[k] = scenario.time_model.carry(task.t[k] - task.t[k - 1]);
  }
  std::vector<int> arms, followers;
  std::vector<SampledSystem> arm_passages, series_steps, follower_passages, parallel_steps;
  addPaths(s, task.arms, layout.steps, true, arms, arm_passages, series_steps);
  addPaths(s, task.followers, layout.steps, false, followers, follower_passages, parallel_steps);
  s.systems.push_back(systemOver(arms, true, "series task", FigureKind::kSeries));
  s.systems.insert(s.systems.end(), arm_passages.begin(), arm_passages.end());
  s.systems.insert(s.systems.end(), series_steps.begin(), series_steps.end());
  if (layout.followers > 0) {
    // The parallel task fails when every follower fails at one step: a cut set per step.
    std::vector<std::vector<int>> cuts(layout.steps);
    for (std::size_t f = 0; f < layout.followers; ++f)
      for (std::size_t k = 0; k < layout.steps; ++k)
        cuts[k].push_back(static_cast<int>(f * layout.steps + k));  // positions in `followers`
    const int n = static_cast<int>(followers.size());
    s.systems.push_back(
        {"parallel task", FigureKind::kParallel, followers, SystemStructure::cutSets(n, cuts)});
    s.systems.insert(s.systems.end(), follower_passages.begin(), follower_passages.end());
    s.systems.insert(s.systems.end(), parallel_steps.begin(), parallel_steps.end());
    // The other reading: every follower fails at some step, not necessarily the same one (a link set
    // per follower: its steps).
    std::vector<std::vector<int>> links(layout.followers);
    for (std::size_t f = 0; f < layout.followers; ++f)
      for (std::size_t k = 0; k < layout.steps; ++k)
        links[f].push_back(static_cast<int>(f * layout.steps + k));
    s.systems.push_back(
        {"parallel, each at some step", FigureKind::kSystem, followers, SystemStructure::linkSets(n, links)});
  }
  if (scenario.system) addGeneralSystem(s, scenario, task, layout);
  s.validate();
  return s;
}

}  // namespace mmrel::mc
