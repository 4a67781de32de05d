#pragma once
// A task's time grid and an arm's configurations along it, and how the random inputs behave in time.
// A trajectory is given as explicit samples {t, q} or as joint-space waypoints with a profile; either
// way it becomes the configurations q(t_k) at the steps t_k. The link dimensions of an arm are the
// same along the whole task; its clearances are the same ("fixed"), drawn afresh at every step
// ("independent") or a stationary Gaussian process with correlation time tau ("correlated", AR(1) on
// the step grid).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/names.hpp"

namespace mmrel {

/// How a trajectory was given: explicit samples, or waypoints joined linearly or by the quintic
/// s(u) = 10u^3 - 15u^4 + 6u^5 (zero velocity and acceleration at every waypoint).
enum class TrajectoryProfile { kSamples, kLinear, kQuintic };
constexpr std::array<Named<TrajectoryProfile>, 3> nameTable(TrajectoryProfile) {
  return {{{TrajectoryProfile::kSamples, "samples"},
           {TrajectoryProfile::kLinear, "linear"},
           {TrajectoryProfile::kQuintic, "quintic"}}};
}

enum class ClearanceInTime { kFixed, kIndependent, kCorrelated };
constexpr std::array<Named<ClearanceInTime>, 3> nameTable(ClearanceInTime) {
  return {{{ClearanceInTime::kFixed, "fixed"},
           {ClearanceInTime::kIndependent, "independent"},
           {ClearanceInTime::kCorrelated, "correlated"}}};
}

/// The scenario's `time_model`.
struct TimeModel {
  ClearanceInTime clearance = ClearanceInTime::kFixed;
  double correlation_time = 0.0;  ///< s, kCorrelated only

  /// The correlation of a clearance at time t_k with its value at t_(k-1): 1 fixed, 0 independent,
  /// exp(-(t_k - t_(k-1)) / tau) correlated (a stationary Ornstein-Uhlenbeck process on the steps).
  double carry(double dt) const;
};

/// Steps of one trajectory: each is a component of the sampled task, so the count bounds the work.
inline constexpr std::size_t kMaxTrajectorySteps = 5000;

struct Trajectory {
  TrajectoryProfile profile = TrajectoryProfile::kSamples;
  std::vector<double> t;           ///< s, strictly increasing
  std::vector<Eigen::VectorXd> q;  ///< radians, q[k] at t[k]
};

/// Waypoints w_0..w_K (radians) visited at equal time intervals over [0, duration], sampled at
/// `steps` equally spaced times t_k = k duration / (steps - 1): within segment i, q = w_i + s(u)
/// (w_{i+1} - w_i) with u the segment's elapsed fraction and s(u) = u (linear) or the quintic. Throws
/// InputError for fewer than 2 waypoints or steps, a non-positive duration, or kSamples.
Trajectory interpolateWaypoints(const std::vector<Eigen::VectorXd>& waypoints, TrajectoryProfile profile,
                                std::size_t steps, double duration);

}  // namespace mmrel
