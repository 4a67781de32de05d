#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

int Scenario::armIndex(const std::string& name) const {
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool Scenario::hasTask() const {
  return !taskTimes().empty();
}

const std::vector<double>& Scenario::taskTimes() const {
  static const std::vector<double> none;
  for (const ArmSpec& a : arms)
    if (a.trajectory) return a.trajectory->t;
  return leader && leader->trajectory ? leader->trajectory->t : none;
}

const Eigen::VectorXd& Scenario::leaderConfigurationAt(std::size_t step) const {
  return leader->trajectory ? leader->trajectory->q.at(step) : leader->q_actual;
}

const Eigen::VectorXd& Scenario::configurationAt(int arm, std::size_t step) const {
  const ArmSpec& a = arms.at(static_cast<std::size_t>(arm));
  return a.trajectory ? a.trajectory->q.at(step) : a.q;
}

std::string Scenario::componentName(const ComponentId& component) const {
  const std::string& arm = armName(component);
  return component.follower() ? arm + "'" : arm;
}

const std::string& Scenario::armName(const ComponentId& component) const {
  return arms.at(static_cast<std::size_t>(component.arm)).name;
}

}  // namespace mmrel
