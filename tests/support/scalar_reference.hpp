#pragma once
// Validation only (tests and benchmarks, not the library): the straightforward scalar path the
// production kernel is measured and checked against: Boost.Random's mt19937_64 and normal
// distribution (the same numbers with every standard library), and forward kinematics by Eigen 4x4
// products per joint (mmrel::forwardKinematics). Same model, no batching, no vectorization.
#include <cstdint>

#include <Eigen/Core>

#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/random_model.hpp"

namespace mmrel::mc {

struct ScalarReferenceCount {
  std::uint64_t samples = 0;
  std::uint64_t failures = 0;
};

/// Samples the arm's random inputs `samples` times and counts eps > delta.
ScalarReferenceCount scalarReferenceFailures(const ArmModel& model, const RandomModel& random,
                                             const Eigen::VectorXd& q, double delta, std::uint64_t samples,
                                             std::uint64_t seed);

}  // namespace mmrel::mc
