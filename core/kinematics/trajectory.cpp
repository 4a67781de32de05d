#include "mmrel/core/kinematics/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

double TimeModel::carry(double dt) const {
  switch (clearance) {
    case ClearanceInTime::kFixed:
      return 1.0;
    case ClearanceInTime::kIndependent:
      return 0.0;
    case ClearanceInTime::kCorrelated:
      return std::exp(-dt / correlation_time);
  }
  return 1.0;
}

Trajectory interpolateWaypoints(const std::vector<Eigen::VectorXd>& waypoints, TrajectoryProfile profile,
                                std::size_t steps, double duration) {
  if (profile == TrajectoryProfile::kSamples)
    throw InputError("trajectory: waypoints need the profile \"linear\" or \"quintic\"");
  if (waypoints.size() < 2)
    throw InputError("trajectory waypoints: at least 2 are needed, got " + std::to_string(waypoints.size()));
  if (steps < 2 || steps > kMaxTrajectorySteps)
    throw InputError("trajectory steps: must lie in [2, " + std::to_string(kMaxTrajectorySteps) + "], got " +
                     std::to_string(steps));
  if (!std::isfinite(duration) || !(duration > 0.0))
    throw InputError("trajectory duration: must be finite and > 0, got " + formatValue(duration));
  Trajectory out;
  out.profile = profile;
  const auto segments = static_cast<double>(waypoints.size() - 1);
  for (std::size_t k = 0; k < steps; ++k) {
    const double fraction = static_cast<double>(k) / static_cast<double>(steps - 1);  // of the task
    // The segment and its elapsed fraction u; the last step sits exactly on the last waypoint.
    const double position = fraction * segments;
    const auto segment = std::min(static_cast<std::size_t>(position), waypoints.size() - 2);
    const double u = position - static_cast<double>(segment);
    const double s = profile == TrajectoryProfile::kLinear ? u : u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
    out.t.push_back(fraction * duration);
    out.q.push_back(waypoints[segment] + s * (waypoints[segment + 1] - waypoints[segment]));
  }
  return out;
}

}  // namespace mmrel
