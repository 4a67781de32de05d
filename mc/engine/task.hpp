#pragma once
// The sampled task: every arm at every step of its path and, with a leader, every follower at every
// step of its tracking path, as components of one VerificationSystem with the scenario's arms and
// inputs, so that the random numbers of a step are those of the single-pose system at that
// configuration (the same seed gives the same failures, bit for bit). With the clearances "fixed" in
// time every step of an arm shares that arm's inputs, which is what the kernel does for the components
// of one arm (an arm and its follower configurations included).
#include <cstddef>

#include "mmrel/core/geometry/task_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/system.hpp"

namespace mmrel::mc {

/// Where the task's components and systems sit in the task system.
struct TaskLayout {
  std::size_t arms = 0, followers = 0, steps = 0;
  /// Component of path p (TaskGeometry::path order: the arms, then the followers) at step k.
  int atStep(std::size_t path, std::size_t step) const { return static_cast<int>(path * steps + step); }
  /// Component of arm a at step k (arm-major), then of follower f at step k.
  int component(std::size_t arm, std::size_t step) const { return atStep(arm, step); }
  int follower(std::size_t f, std::size_t step) const { return atStep(arms + f, step); }
  /// Systems: the series task (every arm at every step) first, then each arm's first passage (its
  /// steps), then the series system at each step (every arm at that step); with followers, then the
  /// parallel task (cut sets: the followers at one step), each follower's first passage, the
  /// parallel system at each step, and the parallel task's other reading (link sets).
  std::size_t seriesTask() const { return 0; }
  std::size_t firstPassage(std::size_t arm) const { return 1 + arm; }
  std::size_t seriesAt(std::size_t step) const { return 1 + arms + step; }
  std::size_t parallelTask() const { return 1 + arms + steps; }
  std::size_t followerPassage(std::size_t f) const { return parallelTask() + 1 + f; }
  std::size_t parallelAt(std::size_t step) const { return parallelTask() + 1 + followers + step; }
  /// The other reading of the parallel task: every follower fails at some step (not the same one).
  std::size_t parallelEachAtSomeStep() const { return parallelAt(steps); }
  /// With the scenario's general system, last: the system task (the system fails at some step: its
  /// minimal cut sets at every step), then the system at each step.
  std::size_t generalTask() const { return followers > 0 ? parallelEachAtSomeStep() + 1 : parallelTask(); }
  std::size_t generalAt(std::size_t step) const { return generalTask() + 1 + step; }
};

TaskLayout taskLayout(const TaskGeometry& task);

VerificationSystem makeTaskSystem(const Scenario& scenario, const TaskGeometry& task);

}  // namespace mmrel::mc
