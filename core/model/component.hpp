#pragma once
// A component of the system: an arm at one configuration. Its identity is the arm, the role its
// configuration comes from (the arm's desired configuration, or a follower's IK configuration after the
// leader-follower conversion) and, along a task, the step; a component along a task path is the same
// arm and role at every step. Every analytic result, sampled estimate and task result refers to a
// component by this identity; names ("R2'") are for people and reports.
#include <array>
#include <compare>
#include <cstddef>

#include <Eigen/Core>

#include "mmrel/core/base/names.hpp"

namespace mmrel {

/// Where a component's configuration comes from.
enum class ComponentRole {
  kArm,       ///< the arm's desired configuration (along a task: its trajectory's)
  kFollower,  ///< the follower's IK configuration tracking the leader's actual pose (Eq. 30, 31)
};
constexpr std::array<Named<ComponentRole>, 2> nameTable(ComponentRole) {
  return {{{ComponentRole::kArm, "arm"}, {ComponentRole::kFollower, "follower"}}};
}

struct ComponentId {
  int arm = 0;  ///< index into Scenario::arms
  ComponentRole role = ComponentRole::kArm;
  std::size_t step = 0;  ///< the task step (0 at a single pose)

  bool follower() const { return role == ComponentRole::kFollower; }
  /// The same arm and role at another step: the component's path along a task.
  ComponentId atStep(std::size_t k) const { return {arm, role, k}; }
  /// Whether both are the same arm in the same role (at any steps).
  bool samePath(const ComponentId& other) const { return arm == other.arm && role == other.role; }
  friend auto operator<=>(const ComponentId&, const ComponentId&) = default;
};

/// A component with its configuration.
struct Component {
  ComponentId id;
  Eigen::VectorXd q;  ///< radians
};

}  // namespace mmrel
