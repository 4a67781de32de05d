// The production kernel's layout: the input slots of every arm, the stream dimensions and Box-Muller
// draws, the clearances' steps in time, the counting rule of every system and the score figures:
// integers and indices only. Every number that reaches a sample's arithmetic is computed in
// kernel.cpp (BatchedKernel::prepareArithmetic), under the kernel's floating-point flags.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"
#include "mmrel/mc/engine/detail/stream.hpp"

namespace mmrel::mc {

namespace {
constexpr int B = kBatchSize;
}  // namespace

BatchedKernel::Joint::Twist BatchedKernel::twistOf(double alpha) {
  using Twist = Joint::Twist;
  constexpr double tol = 1e-15;
  if (std::abs(alpha) < tol) return Twist::kZero;
  if (std::abs(alpha - kPi / 2) < tol) return Twist::kPlus90;
  if (std::abs(alpha + kPi / 2) < tol) return Twist::kMinus90;
  return Twist::kGeneral;
}

KernelWorkspace::KernelWorkspace(const BatchedKernel& kernel)
    : normals((kernel.slotCount() + 1) * B, 0.0),
      inputs((kernel.slotCount() + 1) * B, 0.0),
      g(kernel.componentCount() * B, 0.0),
      fail(kernel.componentCount() * B, 0),
      system_fail(kernel.systemCount() * B, 0),
      lane_sums((2 * kernel.componentCount() + kernel.pairCount()) * kLanes, 0.0),
      shared_scores(kernel.inputIndexCount(), 0.0) {}

BatchedKernel::BatchedKernel(const VerificationSystem& system, std::uint64_t seed, bool scores) {
  system.validate();
  delta_ = system.delta;
  coupling_ = system.input_coupling;
  linear_ = system.sampled_model == SampledModel::kLinear;
  pairs_ = system.pairs;
  const std::vector<std::vector<int>> indices = system.systemIndices();
  for (std::size_t y = 0; y < system.systems.size(); ++y) {
    const System& s = system.systems[y];
    SystemCount count;
    count.components = indices[y];
    // Beyond the table's size only cut and link sets are accepted (VerificationSystem::validate).
    const bool large = s.components.size() > kMaxGeneralComponents;
    const bool link = s.structure.kind == SystemStructure::Kind::kLinkSets;
    count.rule = s.structure.isSeries()     ? SystemCount::Rule::kAny
                 : s.structure.isParallel() ? SystemCount::Rule::kAll
                 : !large                   ? SystemCount::Rule::kTable
                 : link                     ? SystemCount::Rule::kLinkSets
                                            : SystemCount::Rule::kCutSets;
    if (count.rule == SystemCount::Rule::kCutSets || count.rule == SystemCount::Rule::kLinkSets) {
      for (const std::vector<int>& set : s.structure.sets) {
        std::vector<int>& members = count.sets.emplace_back();
        for (int position : set) members.push_back(count.components[static_cast<std::size_t>(position)]);
      }
    }
    if (count.rule == SystemCount::Rule::kTable) {
      // The structure function as a table over the failure masks of its components.
      count.fails.resize(std::size_t{1} << count.components.size());
      for (std::uint32_t mask = 0; mask < count.fails.size(); ++mask)
        count.fails[mask] = s.structure.failsWhen(mask) ? 1 : 0;
    }
    systems_.push_back(std::move(count));
  }
  const std::vector<std::vector<int>> slot_of = assignSlots(system);
  if (scores) prepareScores(system, slot_of);
  stream_offset_ = CounterStream(seed, dimensions_).offset();
  prepareArithmetic(system, slot_of);
}

std::vector<std::vector<int>> BatchedKernel::assignSlots(const VerificationSystem& system) {
  // Input slots: one per (arm, input) with a non-zero sigma, and with coupling one shared slot per
  // input index used by any arm. Stream dimensions: arm i input k -> i * K + k, shared k -> m * K + k,
  // and one spare dimension (m + 1) * K for the partner of an odd last draw.
  std::size_t max_inputs = 0;
  for (const SampledArm& arm : system.arms)
    max_inputs = std::max<std::size_t>(max_inputs, arm.model.randomInputCount());
  const std::size_t m = system.arms.size();
  dimensions_ = (m + 1) * max_inputs + 1;
  input_index_count_ = max_inputs;
  std::vector<std::vector<int>> slot_of(m, std::vector<int>(max_inputs, -1));
  std::vector<int> shared_slot(max_inputs, -1);
  std::vector<std::pair<std::uint64_t, int>> wanted;  // (dimension, slot)
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::VectorXd sigma = system.arms[i].random.stackedSigma();
    for (Eigen::Index k = 0; k < sigma.size(); ++k) {
      if (!(sigma[k] > 0.0)) continue;
      slot_of[i][static_cast<std::size_t>(k)] = static_cast<int>(slot_count_);
      private_slots_.push_back(static_cast<int>(slot_count_));
      wanted.emplace_back(i * max_inputs + static_cast<std::size_t>(k), static_cast<int>(slot_count_++));
    }
  }
  for (std::size_t i = 0; coupling_ > 0.0 && i < m; ++i) {
    for (std::size_t k = 0; k < max_inputs; ++k) {
      if (slot_of[i][k] < 0) continue;
      if (shared_slot[k] < 0) {
        shared_slot[k] = static_cast<int>(slot_count_);
        wanted.emplace_back(m * max_inputs + k, static_cast<int>(slot_count_++));
      }
      couplings_.push_back({slot_of[i][k], shared_slot[k]});
    }
  }
  addClearanceSteps(system, slot_of, wanted);
  // Box-Muller pairs over the wanted dimensions in order; an odd last one takes the spare dimension.
  for (std::size_t w = 0; w < wanted.size(); w += 2) {
    Draw d;
    d.dimension_a = wanted[w].first;
    d.slot_a = wanted[w].second;
    if (w + 1 < wanted.size()) {
      d.dimension_b = wanted[w + 1].first;
      d.slot_b = wanted[w + 1].second;
    } else {
      d.dimension_b = dimensions_ - 1;
    }
    draws_.push_back(d);
  }
  return slot_of;
}

void BatchedKernel::addClearanceSteps(const VerificationSystem& system,
                                      const std::vector<std::vector<int>>& slot_of,
                                      std::vector<std::pair<std::uint64_t, int>>& wanted) {
  // Per arm, the last task step any of its components is at; without one the dimensions stay as they
  // are (a task with clearances fixed in time samples like the single-pose system).
  std::vector<std::size_t> last(system.arms.size(), 0);
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    const auto arm = static_cast<std::size_t>(system.components[c].id.arm);
    last[arm] = std::max(last[arm], system.clearanceStepOf(static_cast<int>(c)));
  }
  if (*std::max_element(last.begin(), last.end()) == 0) return;
  // Fresh clearance inputs for steps 1.. after every other dimension (the old spare one left unused),
  // then a new spare dimension last.
  std::uint64_t next = dimensions_;
  step_slots_.resize(system.arms.size());
  for (std::size_t a = 0; a < system.arms.size(); ++a) {
    const int n = system.arms[a].model.dof();
    for (std::size_t step = 1; step <= last[a]; ++step) {
      std::vector<int> slots = slot_of[a];
      const std::vector<int>& before = step == 1 ? slot_of[a] : step_slots_[a].back();
      const double carry = system.clearance_carry[step];
      for (int j = 0; j < n; ++j) {
        const auto input = static_cast<std::size_t>(2 * n + j);
        if (slots[input] < 0) continue;  // no randomness
        slots[input] = static_cast<int>(slot_count_);
        wanted.emplace_back(next++, static_cast<int>(slot_count_++));
        clearance_steps_.push_back({slots[input], before[input], carry});
      }
      step_slots_[a].push_back(std::move(slots));
    }
  }
  dimensions_ = next + 1;
}

void BatchedKernel::prepareScores(const VerificationSystem& system,
                                  const std::vector<std::vector<int>>& slot_of) {
  if (!clearance_steps_.empty())
    throw InputError("sampled_sensitivities: not available for clearances that change in time");
  auto addFigure = [&](const std::vector<int>& components) {
    std::vector<int> arms;  // in the order of the figure's components
    for (int c : components) {
      const int arm = system.components[static_cast<std::size_t>(c)].id.arm;
      if (std::find(arms.begin(), arms.end(), arm) == arms.end()) arms.push_back(arm);
    }
    ScoreFigure figure;
    figure.offset = score_count_;
    for (int arm : arms) {
      const Eigen::VectorXd sigma = system.arms[static_cast<std::size_t>(arm)].random.stackedSigma();
      const std::vector<int>& slots = slot_of[static_cast<std::size_t>(arm)];
      for (std::size_t k = 0; k < slots.size(); ++k) {
        if (slots[k] < 0) continue;
        int sharing = 0;  // the figure's arms with this input
        for (int other : arms) sharing += slot_of[static_cast<std::size_t>(other)][k] >= 0 ? 1 : 0;
        figure.inputs.push_back(
            {slots[k], arm, static_cast<int>(k), sigma[static_cast<Eigen::Index>(k)], sharing});
      }
    }
    score_count_ += figure.inputs.size();
    score_figures_.push_back(std::move(figure));
  };
  for (std::size_t c = 0; c < system.components.size(); ++c) addFigure({static_cast<int>(c)});
  for (const auto& [a, b] : pairs_) addFigure({a, b});
  for (const SystemCount& y : systems_) addFigure(y.components);
}

}  // namespace mmrel::mc
