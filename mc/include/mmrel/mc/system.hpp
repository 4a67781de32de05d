#pragma once
// What the sampler samples: the arms with their random inputs, and the components (an arm at a
// configuration) that form the series system (every arm at its desired configuration) and the
// parallel system (the followers at their IK configurations after the leader-follower conversion).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/arm.hpp"
#include "mmrel/core/random_model.hpp"
#include "mmrel/core/scenario.hpp"
#include "mmrel/core/system_geometry.hpp"
#include "mmrel/core/system_structure.hpp"

namespace mmrel::mc {

struct SampledArm {
  std::string name;
  ArmModel model;
  RandomModel random;
};

/// An arm at one configuration. The same sample of an arm's inputs drives all of its components
/// (common random numbers across the series and parallel systems).
struct Component {
  std::string name;
  int arm = 0;
  Eigen::VectorXd q;  ///< radians
};

/// The scenario's general system (cut sets, link sets, k-out-of-n) over some components.
struct SampledGeneralSystem {
  std::string name;
  SystemStructure structure;    ///< over positions in `components`
  std::vector<int> components;  ///< component indices
};

inline constexpr std::size_t kMaxGeneralComponents = 16;

struct VerificationSystem {
  double delta = 0.0;           ///< mm
  double input_coupling = 0.0;  ///< c: input k of every arm is sqrt(c) Z_k + sqrt(1 - c) Z_ik
  std::vector<SampledArm> arms;
  std::vector<Component> components;
  std::vector<int> series;    ///< component indices; failure = any
  std::vector<int> parallel;  ///< component indices; failure = all (empty: no parallel system)
  /// Component pairs whose joint failures are counted: every pair within the series and within the
  /// parallel system.
  std::vector<std::pair<int, int>> pairs;
  std::optional<SampledGeneralSystem> general;

  /// Throws InputError naming the violated constraint.
  void validate() const;
  /// Whether a component is a follower at its IK configuration (one of the parallel system's).
  bool isFollower(int component) const;
  /// The name of a component's arm ("R2" for both R2 and the follower R2').
  const std::string& armNameOf(int component) const;
};

/// The series system of the scenario and, with a leader, the parallel system of its followers.
VerificationSystem makeVerificationSystem(const Scenario& scenario, const SystemGeometry& geometry);

}  // namespace mmrel::mc
