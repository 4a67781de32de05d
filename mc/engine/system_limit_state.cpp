#include "mmrel/mc/engine/system_limit_state.hpp"

#include <algorithm>
#include <cmath>

#include "mmrel/core/base/error.hpp"

namespace mmrel::mc {

namespace {

// Per thread: the standardized inputs, deviations and FK frames of every block, and the components' g.
struct Workspace final : LimitStateWorkspace {
  std::vector<Eigen::VectorXd> arm_u;  ///< per block, the standardized active inputs
  std::vector<ArmDeviation> deviation;
  std::vector<double> g;
};

}  // namespace

SystemLimitState::SystemLimitState(const VerificationSystem& system, const System& figure)
    : system_(&system),
      figure_(figure),
      indices_(system.indicesOf(figure)),
      minimal_cut_sets_(figure.structure.minimalCutSets()),
      coupling_(system.input_coupling) {
  std::vector<int> shared_inputs;  // stacked input indices that some involved arm draws
  for (int c : indices_) {
    const int arm = system.components[static_cast<std::size_t>(c)].id.arm;
    auto found =
        std::find_if(blocks_.begin(), blocks_.end(), [&](const ArmBlock& b) { return b.arm == arm; });
    if (found == blocks_.end()) {
      ArmBlock block;
      block.arm = arm;
      const Eigen::VectorXd sigma = system.arms[static_cast<std::size_t>(arm)].random.stackedSigma();
      for (Eigen::Index k = 0; k < sigma.size(); ++k) {
        if (sigma[k] > 0.0) block.active_inputs.push_back(static_cast<int>(k));
      }
      if (block.active_inputs.empty()) {
        throw InputError("arm \"" + system.arms[static_cast<std::size_t>(arm)].name +
                         "\": no random input (every sigma is 0), so it never fails");
      }
      block.size = static_cast<int>(block.active_inputs.size());
      block.active_sigma.resize(block.size);
      for (int j = 0; j < block.size; ++j)
        block.active_sigma[j] = sigma[block.active_inputs[static_cast<std::size_t>(j)]];
      block.offset = dimension_;
      dimension_ += block.size;
      for (int k : block.active_inputs) {
        if (std::find(shared_inputs.begin(), shared_inputs.end(), k) == shared_inputs.end())
          shared_inputs.push_back(k);
      }
      blocks_.push_back(std::move(block));
      found = blocks_.end() - 1;
    }
    component_block_.push_back(static_cast<int>(found - blocks_.begin()));
    const Component& component = system.components[static_cast<std::size_t>(c)];
    nominal_.push_back(toolPoint(system.arms[static_cast<std::size_t>(arm)].model, component.q));
  }
  if (coupling_ > 0.0) {
    std::sort(shared_inputs.begin(), shared_inputs.end());
    shared_offset_ = dimension_;
    shared_size_ = static_cast<int>(shared_inputs.size());
    dimension_ += shared_size_;
    for (ArmBlock& b : blocks_) {
      for (int k : b.active_inputs) {
        b.shared_position.push_back(static_cast<int>(
            std::lower_bound(shared_inputs.begin(), shared_inputs.end(), k) - shared_inputs.begin()));
      }
    }
  }
}

std::unique_ptr<LimitStateWorkspace> SystemLimitState::makeWorkspace() const {
  auto w = std::make_unique<Workspace>();
  for (const ArmBlock& b : blocks_) {
    const int dof = system_->arms[static_cast<std::size_t>(b.arm)].model.dof();
    w->arm_u.emplace_back(Eigen::VectorXd::Zero(b.size));
    w->deviation.push_back(
        {Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Zero(dof)});
  }
  w->g.assign(figure_.components.size(), 0.0);
  return w;
}

void SystemLimitState::componentValues(std::span<const double> u, LimitStateWorkspace& workspace,
                                       std::span<double> g) const {
  auto& w = static_cast<Workspace&>(workspace);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const ArmBlock& block = blocks_[b];
    ArmDeviation& dev = w.deviation[b];
    Eigen::VectorXd& z = w.arm_u[b];
    armInputs(u, static_cast<int>(b), std::span<double>(z.data(), static_cast<std::size_t>(z.size())));
    for (int j = 0; j < block.size; ++j)
      dev.setStacked(block.active_inputs[static_cast<std::size_t>(j)], block.active_sigma[j] * z[j]);
  }
  for (std::size_t i = 0; i < indices_.size(); ++i) {
    const Component& component = system_->components[static_cast<std::size_t>(indices_[i])];
    const ArmModel& model = system_->arms[static_cast<std::size_t>(component.id.arm)].model;
    const Eigen::Vector3d p =
        toolPoint(model, component.q, &w.deviation[static_cast<std::size_t>(component_block_[i])]);
    g[i] = system_->delta - (p - nominal_[i]).norm();
  }
}

void SystemLimitState::armInputs(std::span<const double> u, int block_index, std::span<double> out) const {
  const ArmBlock& block = blocks_[static_cast<std::size_t>(block_index)];
  const double own = std::sqrt(1.0 - coupling_), common = std::sqrt(coupling_);
  for (int j = 0; j < block.size; ++j) {
    double z = u[static_cast<std::size_t>(block.offset + j)];
    if (shared_size_ > 0) {
      z = own * z + common * u[static_cast<std::size_t>(shared_offset_ +
                                                        block.shared_position[static_cast<std::size_t>(j)])];
    }
    out[static_cast<std::size_t>(j)] = z;
  }
}

double SystemLimitState::value(std::span<const double> u, LimitStateWorkspace& workspace) const {
  auto& w = static_cast<Workspace&>(workspace);
  componentValues(u, workspace, w.g);
  return figure_.structure.performance(w.g);
}

}  // namespace mmrel::mc
