#pragma once
// The limit state of one figure of a VerificationSystem (an arm's failure, a pair's joint failure, the
// series, parallel or general system) in the joint standard-normal space of the arms it involves, for
// the rare-event estimators. The space holds a private block per involved arm (its inputs with
// sigma > 0) and, with common-cause coupling c > 0, one shared block: the standardized input k of
// arm i is sqrt(c) Z_k + sqrt(1 - c) Z_ik, as in the crude sampler. Every component's g = delta - eps
// is the exact nonlinear forward kinematics, and components of one arm share its inputs (common
// random numbers). The figure's g is its structure's performance function (system_structure.hpp).
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/bounds/system_structure.hpp"
#include "mmrel/core/form/limit_state.hpp"
#include "mmrel/core/kinematics/arm.hpp"
#include "mmrel/mc/engine/system.hpp"

namespace mmrel::mc {

class SystemLimitState final : public LimitState {
 public:
  /// A block of the joint space: [offset, offset + size).
  struct ArmBlock {
    int arm = 0;                     ///< index into VerificationSystem::arms
    int offset = 0, size = 0;        ///< the private block
    std::vector<int> active_inputs;  ///< stacked input indices with sigma > 0
    Eigen::VectorXd active_sigma;
    std::vector<int> shared_position;  ///< per active input, its coordinate in the shared block
  };

  /// Throws InputError if a figure component has no random input. The limit state refers to `system`,
  /// which must outlive it; a temporary system is refused at compile time.
  SystemLimitState(const VerificationSystem& system, const System& figure);
  SystemLimitState(VerificationSystem&& system, const System& figure) = delete;
  SystemLimitState(const VerificationSystem&& system, const System& figure) = delete;

  int dimension() const override { return dimension_; }
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override;
  double value(std::span<const double> u, LimitStateWorkspace& workspace) const override;
  /// g of each figure component (in figure order) at u, into `g`.
  void componentValues(std::span<const double> u, LimitStateWorkspace& workspace, std::span<double> g) const;

  /// The standardized active inputs of block `block` at u (with coupling, sqrt(1-c) private + sqrt(c)
  /// shared), into `out` (size blocks()[block].size).
  void armInputs(std::span<const double> u, int block, std::span<double> out) const;

  const System& figure() const { return figure_; }
  /// The index into VerificationSystem::components of each figure component, in figure order.
  const std::vector<int>& componentIndices() const { return indices_; }
  /// The figure's minimal cut sets (over figure positions), enumerated once.
  const std::vector<std::vector<int>>& minimalCutSets() const { return minimal_cut_sets_; }
  const std::vector<ArmBlock>& blocks() const { return blocks_; }
  /// The block of each figure component (index into blocks()).
  const std::vector<int>& componentBlock() const { return component_block_; }
  int sharedOffset() const { return shared_offset_; }
  int sharedSize() const { return shared_size_; }
  double coupling() const { return coupling_; }
  const VerificationSystem& system() const { return *system_; }

 private:
  const VerificationSystem* system_;
  System figure_;
  std::vector<int> indices_;
  std::vector<std::vector<int>> minimal_cut_sets_;
  std::vector<ArmBlock> blocks_;
  std::vector<int> component_block_;
  std::vector<Eigen::Vector3d> nominal_;  ///< per figure component
  int dimension_ = 0, shared_offset_ = 0, shared_size_ = 0;
  double coupling_ = 0.0;
};

}  // namespace mmrel::mc
