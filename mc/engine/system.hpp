#pragma once
// The sampled system: the arms with their random inputs, the components (an arm at a configuration,
// identified as in the analysis) and the systems over them, each a core System over some components: the
// series system (every arm at its desired configuration), the parallel system (the followers at their IK
// configurations after the leader-follower conversion) and the scenario's general system; along a
// task, every path at every step and the systems over them (task.hpp). The figures a verification
// estimates are systems too: each component, each counted pair, and these systems (figuresOf).
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/core/kinematics/random_model.hpp"
#include "mmrel/core/model/component.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/core/model/system.hpp"

namespace mmrel::mc {

struct SampledArm {
  std::string name;
  ArmModel model;
  RandomModel random;
};

/// Components of a system that is neither series nor parallel (its structure is counted by a table of
/// 2^n entries).
inline constexpr std::size_t kMaxGeneralComponents = 16;

/// What the batched kernel samples: the exact nonlinear kinematics, or the first-order error model
/// e = J diag(sigma) u of each component (J = randomInputJacobian at its configuration), under which every
/// value of the first-order model (linear-exact, the model's pairs, triples and bounds) is exact: the
/// linearization's error apart from a bound's.
enum class SampledModel { kExact, kLinear };
constexpr std::array<Named<SampledModel>, 2> nameTable(SampledModel) {
  return {{{SampledModel::kExact, "exact"}, {SampledModel::kLinear, "linear"}}};
}

struct VerificationSystem {
  double delta = 0.0;  ///< mm
  SampledModel sampled_model = SampledModel::kExact;
  double input_coupling = 0.0;  ///< c: input k of every arm is sqrt(c) Z_k + sqrt(1 - c) Z_ik
  /// A task's clearances in time, index k >= 1: the correlation r_k of a clearance at step k with its
  /// value at step k - 1, zeta_k = r_k zeta_(k-1) + sqrt(1 - r_k^2) sigma Z_k (a stationary AR(1); 0:
  /// drawn afresh). Empty: clearances fixed in time (every step of an arm shares its inputs).
  std::vector<double> clearance_carry;
  std::vector<SampledArm> arms;
  /// The same sample of an arm's inputs drives all of its components (common random numbers across the
  /// series and parallel systems and the steps of a task).
  std::vector<Component> components;
  /// Component pairs whose joint failures are counted (indices into `components`): every pair within
  /// the series and within the parallel system.
  std::vector<std::pair<int, int>> pairs;
  /// Over the components: the series system first, then the parallel system (with a leader), then the
  /// general system; a task's systems in makeTaskSystem's order.
  std::vector<System> systems;

  /// The system of that kind and scope, or nullptr.
  const System* find(SystemKind kind, TaskScope scope = TaskScope::kAtStep) const;
  /// The index of a component in `components`, or -1.
  int indexOf(const ComponentId& id) const;
  /// The indices of a system's components, in its order. Throws InputError for a component that is
  /// not sampled.
  std::vector<int> indicesOf(const System& system) const;
  /// indicesOf of every system, in order (one index of the components for all).
  std::vector<std::vector<int>> systemIndices() const;
  /// The task step whose clearances a component's sample uses: its step where clearances change in
  /// time, else 0 (the arm's own).
  std::size_t clearanceStepOf(int component) const;
  /// A component's name: its arm's, a prime for a follower ("R2'"), "@k" at a task's step k > 0.
  std::string nameOf(const ComponentId& id) const;
  /// The component of that name ("R1", "R2'" for a follower), or -1.
  int componentIndex(std::string_view name) const;

  /// Throws InputError naming the violated constraint.
  void validate() const;
};

/// The scenario's arms with their random inputs, delta and coupling; no component or system yet.
VerificationSystem armsOf(const Scenario& scenario);

/// The series system of the scenario and, with a leader, the parallel system of its followers, with
/// the scenario's general system.
VerificationSystem makeVerificationSystem(const Scenario& scenario, const SystemGeometry& geometry);

/// The figure a name addresses, as the command line, the Python module and the reports name it:
/// "series", "parallel", "system" (the general system), or a component ("R1", "R2'" for a follower);
/// nothing where the system has no such figure.
std::optional<System> figureNamed(const VerificationSystem& system, std::string_view name);

/// Every figure the estimators report, as a system: each component, each counted pair ("P(R1 R2)"), then
/// the system's systems in order.
std::vector<System> figuresOf(const VerificationSystem& system);

}  // namespace mmrel::mc
