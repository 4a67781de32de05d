#pragma once
// The straightforward scalar path the production kernel is measured and checked against:
// std::mt19937_64 with std::normal_distribution, and forward kinematics by Eigen 4x4 products per
// joint (mmrel::forwardKinematics). Same model, no batching, no vectorization.
#include <cstdint>

#include <Eigen/Core>

#include "mmrel/core/arm.hpp"
#include "mmrel/core/random_model.hpp"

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
