#pragma once
// The production kernel: structure-of-arrays batches of samples, counter-based uniforms, Box-Muller
// normals and position-only forward kinematics (backward recursion of the tool point, the DH twists
// of 0 and +-90 degrees and zero-sigma inputs exploited), vectorized by the compiler for the CPU it
// runs on (AVX-512, AVX2 or baseline clones chosen at run time). Every operation is an IEEE basic
// operation or an fma evaluated in a fixed order, so the results are bit-identical on every
// instruction set and for any thread count. The distributions are exact: normals by Box-Muller from
// 52-bit uniforms (the tail is cut at 8.49 sigma, probability 2e-17), sin/cos/log accurate to about
// 1 ulp (kernel_math.hpp; the largest errors are measured in tests/mc/engine/test_kernel_math.cpp). A
// joint's sin and cos come from its nominal angle's and short polynomials in the clearance, with the
// full sincos for a sample whose clearance exceeds 1/8 rad. The layout is kernel_setup.cpp's, the
// arithmetic kernel.cpp's.
#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <vector>

#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/engine/tally.hpp"

namespace mmrel::mc {

inline constexpr int kBatchSize = 64;  ///< samples per SoA batch
inline constexpr int kLanes = 8;       ///< fixed accumulator lanes of the floating-point sums (Tally)

class BatchedKernel;

/// Storage on 64-byte boundaries: with kBatchSize a multiple of 8, every [row][sample] row of the
/// workspace starts on a cache line, so the kernel's SIMD loads never split one, whatever address the
/// process's allocator hands out (a Python process and the command line got different ones).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlignment); }
  friend bool operator==(const CacheLineAllocator&, const CacheLineAllocator&) { return true; }
};
template <class T>
using CacheLineVector = std::vector<T, CacheLineAllocator<T>>;

/// Per-thread workspace of the kernel: allocated once, reused for every block.
struct KernelWorkspace {
  explicit KernelWorkspace(const BatchedKernel& kernel);
  CacheLineVector<double> normals;            ///< [slot][sample]
  CacheLineVector<double> inputs;             ///< [slot][sample], after the common-cause combination
  CacheLineVector<double> g;                  ///< [component][sample]
  CacheLineVector<std::uint8_t> fail;         ///< [component][sample]
  CacheLineVector<std::uint8_t> system_fail;  ///< [system][sample]
  CacheLineVector<double> lane_sums;          ///< [sum][lane]
  std::vector<double> shared_scores;          ///< [input index]: a sample's score sums over arms
};

/// The kernel for one system and seed: immutable after construction, shared by all threads.
class BatchedKernel {
 public:
  /// With `scores`, evaluate() also sums every figure's input scores over its failing samples
  /// (Tally::score_sum, scoreFigures()); InputError for clearances that change in time (a task's).
  BatchedKernel(const VerificationSystem& system, std::uint64_t seed, bool scores = false);

  /// Evaluates the samples [first, first + count) into `tally` (overwritten). Allocation-free.
  void evaluate(std::uint64_t first, std::uint64_t count, KernelWorkspace& workspace, Tally& tally) const;
  /// The position error eps = |e| (mm) of one component for the samples [first, first + count) into
  /// out[0, count), from the same stream and arithmetic as evaluate(): a sample fails where
  /// eps^2 > delta^2, so the count of eps > delta is evaluate()'s failure count (barring a tie in the
  /// last bit). With `deviations`, also the sampled deviations of the component's arm as the kernel
  /// applies them, count rows of 3n in the stacked order [a_1..a_n (mm), d_1..d_n (mm), zeta_1..zeta_n
  /// (radians)] (0 for an input without randomness). Allocation-free.
  void errorNorms(std::uint64_t first, std::uint64_t count, std::size_t component, KernelWorkspace& workspace,
                  double* out, double* deviations = nullptr) const;

  std::size_t componentCount() const { return components_.size(); }
  std::size_t pairCount() const { return pairs_.size(); }
  std::size_t systemCount() const { return systems_.size(); }
  std::size_t slotCount() const { return slot_count_; }
  /// The longest arm's stacked input count: the input indices the common cause shares.
  std::size_t inputIndexCount() const { return input_index_count_; }

  /// One random input of a figure's scores: its slot, which arm and stacked input it is, its sigma,
  /// and with the common cause shrink = c / (1 - c + m c) over the figure's m arms that have it.
  struct ScoreInput {
    int slot = 0, arm = 0, input = 0;
    double sigma = 0.0;
    int sharing = 0;  ///< m
    double shrink = 0.0;
  };
  /// A figure whose failing samples carry scores: its arms' active inputs (arms in the order of its
  /// components), from `offset` in Tally::score_sum.
  struct ScoreFigure {
    std::vector<ScoreInput> inputs;
    std::size_t offset = 0;
  };
  /// With scores: the components (kernel order), then the pairs, then the systems; else empty.
  const std::vector<ScoreFigure>& scoreFigures() const { return score_figures_; }
  std::size_t scoreCount() const { return score_count_; }
  /// Random dimensions per sample (the stream's counter stride).
  std::uint64_t dimensions() const { return dimensions_; }
  /// Nominal tool position of a component as the kernel computes it (all deviations zero).
  std::array<double, 3> nominalPosition(std::size_t component) const;

  struct Joint {
    enum class Twist { kZero, kPlus90, kMinus90, kGeneral };
    Twist twist = Twist::kGeneral;
    double cos_alpha = 1.0, sin_alpha = 0.0;
    double theta0 = 0.0, a0 = 0.0, d0 = 0.0;
    double sin_theta0 = 0.0, cos_theta0 = 1.0;  ///< used when the clearance has no randomness
    double sigma_a = 0.0, sigma_d = 0.0, sigma_clearance = 0.0;
    int slot_a = -1, slot_d = -1, slot_clearance = -1;  ///< input slots, -1 when the sigma is 0
  };
  /// How a DH twist alpha is handled: 0 and +-90 degrees exactly, any other value in general.
  static Joint::Twist twistOf(double alpha);
  /// A column of the first-order model: e += (x, y, z) u_slot (SampledModel::kLinear).
  struct LinearColumn {
    int slot = 0;
    double x = 0.0, y = 0.0, z = 0.0;
  };
  struct PreparedComponent {
    std::vector<Joint> joints;
    std::vector<LinearColumn> linear;  ///< the scaled Jacobian's columns of active inputs, in stacked order
    double tool[3] = {0, 0, 0};
    double nominal[3] = {0, 0, 0};
  };
  /// One Box-Muller pair: two stream dimensions and the two normal slots they fill (slot_b may be -1).
  struct Draw {
    std::uint64_t dimension_a = 0, dimension_b = 0;
    int slot_a = -1, slot_b = -1;
  };
  /// A private input slot and the shared slot of the same input index (common-cause model).
  struct Coupling {
    int private_slot = 0, shared_slot = 0;
  };
  /// A clearance at one task step from its value at the step before: z = carry z_previous + fresh z.
  struct ClearanceStep {
    int slot = 0, previous_slot = 0;
    double carry = 0.0, fresh = 1.0;  ///< r and sqrt(1 - r^2)
  };

 private:
  /// The input slots of every arm ([arm][stacked input] -> slot, -1 without randomness), the shared
  /// slots of the coupling, the stream dimensions and the Box-Muller draws.
  std::vector<std::vector<int>> assignSlots(const VerificationSystem& system);
  /// A task's clearances in time: fresh slots and dimensions for every arm's clearances at each step
  /// after the first, and how each follows from the step before (clearance_steps_, step_slots_).
  void addClearanceSteps(const VerificationSystem& system, const std::vector<std::vector<int>>& slot_of,
                         std::vector<std::pair<std::uint64_t, int>>& wanted);
  /// The score figures of every component, pair and system (scoreFigures()).
  void prepareScores(const VerificationSystem& system, const std::vector<std::vector<int>>& slot_of);
  /// The numbers of the layout that reach a sample's arithmetic (kernel.cpp): the prepared components
  /// with their nominal positions, the clearance steps' fresh weights, the scores' shrinks.
  void prepareArithmetic(const VerificationSystem& system, const std::vector<std::vector<int>>& slot_of);

  std::vector<PreparedComponent> components_;
  std::vector<std::pair<int, int>> pairs_;
  /// How each system's failures are counted from its components' failure flags.
  struct SystemCount {
    /// series, parallel, cut or link sets over more components than a table holds, anything else
    enum class Rule { kAny, kAll, kCutSets, kLinkSets, kTable };
    Rule rule = Rule::kAny;
    std::vector<int> components;
    std::vector<std::uint8_t> fails;     ///< kTable: [failure mask over components]
    std::vector<std::vector<int>> sets;  ///< kCutSets, kLinkSets: component indices
  };
  std::vector<SystemCount> systems_;
  std::vector<Draw> draws_;
  std::vector<Coupling> couplings_;
  std::vector<ClearanceStep> clearance_steps_;  ///< in step order, applied after the normals
  /// [arm][step - 1]: the slots of the arm's inputs at that step (its clearances' own)
  std::vector<std::vector<std::vector<int>>> step_slots_;
  std::vector<int> private_slots_;
  std::size_t slot_count_ = 0;
  std::size_t input_index_count_ = 0;
  std::vector<ScoreFigure> score_figures_;
  std::size_t score_count_ = 0;
  std::uint64_t dimensions_ = 0;
  std::uint64_t stream_offset_ = 0;
  double delta_ = 0.0, delta2_ = 0.0, coupling_ = 0.0;
  bool linear_ = false;  ///< SampledModel::kLinear

  friend struct KernelAccess;
};

}  // namespace mmrel::mc
