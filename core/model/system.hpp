#pragma once
// The one definition of a system: what it is (its kind), the components it is over (by identity) and
// its structure (when it fails). A component alone and a pair's joint failure are systems too, as the
// figures a verification reports; so is a system along a task, at one step or over the task.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/model/component.hpp"

namespace mmrel {

/// What a system is: one component, a pair's joint failure, the series system of the arms, the
/// parallel system of the followers, or the scenario's general system (cut sets, link sets,
/// k-out-of-n over arms and followers).
enum class SystemKind { kComponent, kPair, kSeries, kParallel, kGeneral };
/// The reports' names: "system" is the general system's.
constexpr std::array<Named<SystemKind>, 5> nameTable(SystemKind) {
  return {{{SystemKind::kComponent, "component"},
           {SystemKind::kPair, "pair"},
           {SystemKind::kSeries, "series"},
           {SystemKind::kParallel, "parallel"},
           {SystemKind::kGeneral, "system"}}};
}

/// Along a task, when a system fails: at its components' configurations (a single pose, or one step),
/// at some step (its first passage: the task fails), or once each component has failed at some step,
/// not necessarily the same one (the parallel task's other reading).
enum class TaskScope { kAtStep, kFirstPassage, kEachAtSomeStep };
constexpr std::array<Named<TaskScope>, 3> nameTable(TaskScope) {
  return {{{TaskScope::kAtStep, "step"},
           {TaskScope::kFirstPassage, "first_passage"},
           {TaskScope::kEachAtSomeStep, "each_at_some_step"}}};
}

struct System {
  SystemKind kind = SystemKind::kSeries;
  TaskScope scope = TaskScope::kAtStep;
  std::string name;  ///< for people and reports: "R1", "P(R1 R2)", "series", the general system's name
  /// Distinct components; over a task, every step of each path the system involves.
  std::vector<ComponentId> components;
  SystemStructure structure;  ///< over positions in `components`

  /// One component; a pair's joint failure; the series (parallel) system of some components.
  static System component(ComponentId id, std::string name);
  static System pair(ComponentId first, ComponentId second, std::string name);
  static System series(std::vector<ComponentId> components, std::string name = "series");
  static System parallel(std::vector<ComponentId> components, std::string name = "parallel");

  /// The same system over its components at step k of a task.
  System atStep(std::size_t k) const;
  /// The position of a component in `components`, or -1.
  int positionOf(const ComponentId& id) const;
  /// Whether every component is a follower / some are arms and some followers.
  bool allFollowers() const;
  bool mixesRoles() const;
};

}  // namespace mmrel
