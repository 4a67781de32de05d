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

Interval intersectionFirstOrderBounds(const std::vector<double>& p) {
  if (p.empty()) return {1.0, 1.0};
  const double sum = std::accumulate(p.begin(), p.end(), 0.0);
  return {std::max(0.0, sum - static_cast<double>(p.size() - 1)), *std::min_element(p.begin(), p.end())};
}

namespace {

TaskComponentReliability analyzePath(const Scenario& s, const TaskPath& path) {
  const RobotSpec& robot = s.robotOf(s.arms[static_cast<std::size_t>(path.arm)]);
  const ArmModel model = robot.model();
  TaskComponentReliability c;
  c.name = path.name;
  c.arm = path.arm;
  c.follower = path.follower;
  std::vector<double> pf;
  for (const Eigen::VectorXd& q : path.q) {
    const ArmReliability a = analyzeArmReliability(model, robot.random, q, s.delta);
    c.fosm.push_back(a.fosm);
    c.linear_exact.push_back(a.linear_exact);
    pf.push_back(a.linear_exact.pf);
  }
  c.worst_step = static_cast<std::size_t>(std::max_element(pf.begin(), pf.end()) - pf.begin());
  c.first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(pf)});
  return c;
}

// The linear-exact P(t) of the components [first, last) at step k.
std::vector<double> atStep(const std::vector<TaskComponentReliability>& c, std::size_t first,
                           std::size_t last, std::size_t k) {
  std::vector<double> p;
  for (std::size_t i = first; i < last; ++i) p.push_back(c[i].linear_exact[k].pf);
  return p;
}

}  // namespace

TaskReliability analyzeTaskReliability(const Scenario& s, const TaskGeometry& task) {
  TaskReliability r;
  r.t = task.t;
  r.time_model = s.time_model;
  for (std::size_t c = 0; c < task.pathCount(); ++c) r.components.push_back(analyzePath(s, task.path(c)));
  const std::size_t arms = task.arms.size(), all = r.components.size();
  std::vector<double> every, lower, upper;
  for (std::size_t i = 0; i < arms; ++i)
    for (const ReliabilityEstimate& e : r.components[i].linear_exact) every.push_back(e.pf);
  r.series_first_passage.push_back({BoundMethod::kFirstOrder, unionFirstOrderBounds(every)});
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    r.series_steps.push_back(
        {{BoundMethod::kFirstOrder, unionFirstOrderBounds(atStep(r.components, 0, arms, k))}});
    if (task.followers.empty()) continue;
    const Interval step = intersectionFirstOrderBounds(atStep(r.components, arms, all, k));
    r.parallel_steps.push_back({{BoundMethod::kFirstOrder, step}});
    lower.push_back(step.lower);
    upper.push_back(step.upper);
  }
  if (!task.followers.empty()) {
    // Fréchet for the union over steps of the intersections, from each step's bounds.
    const Interval below = unionFirstOrderBounds(lower), above = unionFirstOrderBounds(upper);
    r.parallel_first_passage.push_back({BoundMethod::kFirstOrder, {below.lower, above.upper}});
    // Fréchet for the intersection of the followers' first passages, from their bounds.
    std::vector<double> lows, highs;
    for (std::size_t i = arms; i < all; ++i) {
      lows.push_back(r.components[i].first_passage[0].interval.lower);
      highs.push_back(r.components[i].first_passage[0].interval.upper);
    }
    r.parallel_each_at_some_step.push_back(
        {BoundMethod::kFirstOrder,
         {intersectionFirstOrderBounds(lows).lower, intersectionFirstOrderBounds(highs).upper}});
  }
  return r;
}

}  // namespace mmrel
