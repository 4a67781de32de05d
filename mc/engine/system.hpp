#pragma once
// The one model of the sampled system: the arms with their random inputs, the components (an arm at a
// configuration), and the systems over them, each a structure over some components: the series system
// (every arm at its desired configuration), the parallel system (the followers at their IK
// configurations after the leader-follower conversion) and the scenario's general system.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/random_model.hpp"
#include "mmrel/core/kinematics/system_geometry.hpp"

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
  /// 0: the arm's own clearances; k >= 1: the arm's clearances at step k of a task whose clearances
  /// change in time (VerificationSystem::clearance_carry).
  int clearance_step = 0;
};

/// What a figure is: one component, a pair's joint failure, the series system, the parallel system
/// (the followers), or the scenario's general system.
enum class FigureKind { kComponent, kPair, kSeries, kParallel, kSystem };
constexpr std::array<Named<FigureKind>, 5> nameTable(FigureKind) {
  return {{{FigureKind::kComponent, "component"},
           {FigureKind::kPair, "pair"},
           {FigureKind::kSeries, "series"},
           {FigureKind::kParallel, "parallel"},
           {FigureKind::kSystem, "system"}}};
}

/// A system over some components: kSeries, kParallel or kSystem.
struct SampledSystem {
  std::string name;  ///< "series", "parallel", or the general system's name
  FigureKind kind = FigureKind::kSeries;
  std::vector<int> components;  ///< component indices
  SystemStructure structure;    ///< over positions in `components`

  static SampledSystem series(std::vector<int> components);
  static SampledSystem parallel(std::vector<int> components);
};

/// Components of a system that is neither series nor parallel (its structure is counted by a table of
/// 2^n entries).
inline constexpr std::size_t kMaxGeneralComponents = 16;

struct VerificationSystem {
  double delta = 0.0;           ///< mm
  double input_coupling = 0.0;  ///< c: input k of every arm is sqrt(c) Z_k + sqrt(1 - c) Z_ik
  /// A task's clearances in time, index k >= 1: the correlation r_k of a clearance at step k with its
  /// value at step k - 1, zeta_k = r_k zeta_(k-1) + sqrt(1 - r_k^2) sigma Z_k (a stationary AR(1); 0:
  /// drawn afresh). Needed by every component with clearance_step >= 1; index 0 is unused.
  std::vector<double> clearance_carry;
  std::vector<SampledArm> arms;
  std::vector<Component> components;
  /// Component pairs whose joint failures are counted: every pair within the series and within the
  /// parallel system.
  std::vector<std::pair<int, int>> pairs;
  /// The series system first, then the parallel system (with a leader), then the general system.
  std::vector<SampledSystem> systems;

  /// The system of that kind, or nullptr.
  const SampledSystem* find(FigureKind kind) const;
  /// Its components (empty when there is none).
  const std::vector<int>& membersOf(FigureKind kind) const;

  /// Throws InputError naming the violated constraint.
  void validate() const;
  /// Whether a component is a follower at its IK configuration (one of the parallel system's).
  bool isFollower(int component) const;
  /// The component of that name ("R1", "R2'" for a follower), or -1.
  int componentIndex(std::string_view name) const;
  /// The name of a component's arm ("R2" for both R2 and the follower R2').
  const std::string& armNameOf(int component) const;
};

/// The scenario's arms with their random inputs, delta and coupling; no component or system yet.
VerificationSystem armsOf(const Scenario& scenario);

/// The series system of the scenario and, with a leader, the parallel system of its followers.
VerificationSystem makeVerificationSystem(const Scenario& scenario, const SystemGeometry& geometry);

}  // namespace mmrel::mc
