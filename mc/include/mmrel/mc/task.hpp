#pragma once
// The sampled task: every arm at every step of its trajectory as a component of one VerificationSystem,
// with the scenario's arms and inputs, so that the random numbers of a step are those of the
// single-pose system at that configuration (the same seed gives the same failures, bit for bit). With
// the clearances "fixed" in time every step of an arm shares that arm's inputs, which is what the
// kernel does for the components of one arm.
#include <cstddef>

#include "mmrel/core/scenario.hpp"
#include "mmrel/mc/system.hpp"

namespace mmrel::mc {

/// Where the task's components and systems sit in the task system.
struct TaskLayout {
  std::size_t arms = 0, steps = 0;
  /// Component of arm a at step k (arm-major).
  int component(std::size_t arm, std::size_t step) const { return static_cast<int>(arm * steps + step); }
  /// Systems: the series task (every component) first, then each arm's first passage (its steps),
  /// then the series system at each step (every arm at that step).
  std::size_t seriesTask() const { return 0; }
  std::size_t firstPassage(std::size_t arm) const { return 1 + arm; }
  std::size_t seriesAt(std::size_t step) const { return 1 + arms + step; }
};

TaskLayout taskLayout(const Scenario& scenario);

/// Throws InputError if the scenario has no task.
VerificationSystem makeTaskSystem(const Scenario& scenario);

}  // namespace mmrel::mc
