#pragma once
// Shared fixtures of the tests: the paper's arm and a deterministic stream of random configurations.
#include <random>

#include <Eigen/Core>

#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace mmrel::test {

inline const Scenario& paperScenario() {
  static const Scenario s = defaultScenario();
  return s;
}

inline ArmModel paperArm() {
  return paperScenario().robots.at("six-axis").model();
}

/// Uniform joint angles in (-pi, pi], from a fixed-seed engine owned by the test.
inline Eigen::VectorXd randomConfiguration(std::mt19937_64& rng, int dof) {
  std::uniform_real_distribution<double> u(-kPi, kPi);
  Eigen::VectorXd q(dof);
  for (int i = 0; i < dof; ++i) q[i] = u(rng);
  return q;
}

inline Eigen::VectorXd degrees(std::initializer_list<double> values) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) q[i++] = degToRad(v);
  return q;
}

}  // namespace mmrel::test
