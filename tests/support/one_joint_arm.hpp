#pragma once
// One-joint arms, whose failure probabilities have closed forms: shared by the sampler and the
// rare-event tests.
#include <cmath>
#include <string>

#include "mmrel/core/normal/normal.hpp"
#include "mmrel/mc/engine/system.hpp"

namespace mmrel::test {

// A link of length L rotating about z with clearance sigma (and optionally a random length).
inline mc::SampledArm oneJointArm(const std::string& name, double length, double clearance_sigma_rad,
                                  double sigma_a = 0.0) {
  RandomModel r;
  r.sigma_a = Eigen::VectorXd::Constant(1, sigma_a);
  r.sigma_d = Eigen::VectorXd::Zero(1);
  r.sigma_clearance = Eigen::VectorXd::Constant(1, clearance_sigma_rad);
  return {name, ArmModel({DhLink{length, 0.0, 0.0, 0.0}}, Transform::Identity()), r};
}

// eps = 2 L |sin(zeta / 2)| > delta  <=>  |zeta| > 2 asin(delta / (2 L)).
inline double oneJointPf(double length, double sigma, double delta) {
  return 2.0 * normalSf(2.0 * std::asin(delta / (2.0 * length)) / sigma);
}

// Arms A (L = 500 mm) and B (L = 300 mm), delta = 10 mm: in series at q = 0 and in parallel at q = 1
// (a one-joint arm's Pf does not depend on q).
inline mc::VerificationSystem twoOneJointArms(double sigma_a, double sigma_b, double coupling = 0.0) {
  mc::VerificationSystem s;
  s.delta = 10.0;
  s.input_coupling = coupling;
  s.arms = {oneJointArm("A", 500.0, sigma_a), oneJointArm("B", 300.0, sigma_b)};
  Eigen::VectorXd q0(1), q1(1);
  q0 << 0.0;
  q1 << 1.0;
  const ComponentId a{0}, b{1}, a_follower{0, ComponentRole::kFollower},
      b_follower{1, ComponentRole::kFollower};
  s.components = {{a, q0}, {b, q0}, {a_follower, q1}, {b_follower, q1}};
  s.systems = {System::series({a, b}), System::parallel({a_follower, b_follower})};
  s.pairs = {{0, 1}, {2, 3}};
  return s;
}

}  // namespace mmrel::test
