#include "mmrel/core/task_reliability.hpp"

#include <algorithm>
#include <numeric>

#include "mmrel/core/error.hpp"

namespace mmrel {

Interval unionFirstOrderBounds(const std::vector<double>& p) {
  if (p.empty()) return {0.0, 0.0};
  // The sum in a fixed order: the same bits for the same steps.
  const double sum = std::accumulate(p.begin(), p.end(), 0.0);
  return {*std::max_element(p.begin(), p.end()), std::min(1.0, sum)};
}

TaskReliability analyzeTaskReliability(const Scenario& s) {
  if (!s.hasTask()) throw InputError("task: no arm has a trajectory");
  TaskReliability r;
  r.t = s.taskTimes();
  r.time_model = s.time_model;
  const std::size_t steps = r.t.size();
  std::vector<double> all;  // every arm at every step, arm-major
  std::vector<std::vector<double>> at_step(steps);
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    const ArmSpec& arm = s.arms[i];
    const RobotSpec& robot = s.robotOf(arm);
    const ArmModel model = robot.model();
    TaskComponentReliability c;
    c.name = arm.name;
    c.arm = static_cast<int>(i);
    std::vector<double> pf;
    for (std::size_t k = 0; k < steps; ++k) {
      const ArmReliability a =
          analyzeArmReliability(model, robot.random, s.configurationAt(static_cast<int>(i), k), s.delta);
      c.fosm.push_back(a.fosm);
      c.linear_exact.push_back(a.linear_exact);
      pf.push_back(a.linear_exact.pf);
      at_step[k].push_back(a.linear_exact.pf);
    }
    c.worst_step = static_cast<std::size_t>(std::max_element(pf.begin(), pf.end()) - pf.begin());
    c.first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(pf)});
    all.insert(all.end(), pf.begin(), pf.end());
    r.components.push_back(std::move(c));
  }
  for (const std::vector<double>& p : at_step)
    r.series_steps.push_back({{BoundMethod::kFirstOrder, unionFirstOrderBounds(p)}});
  r.series_first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(all)});
  return r;
}

}  // namespace mmrel
