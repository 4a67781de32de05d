// The production kernel's arithmetic: everything that computes a sample's numbers, from the layout's
// nominal values to the batch loop. This translation unit alone is compiled with -ffp-contract=off
// -fno-math-errno -fno-trapping-math (mc/CMakeLists.txt): no contraction the compiler might do
// differently per instruction set, and sqrt without errno so that it vectorizes. The layout (slots,
// stream dimensions, counting rules) is kernel_setup.cpp's.
#include "mmrel/mc/engine/detail/kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/detail/kernel_math.hpp"
#include "mmrel/mc/engine/detail/stream.hpp"
#include "mmrel/mc/estimators/estimate.hpp"

// One build holds AVX-512, AVX2 and baseline clones of the batch function, chosen at run time. The
// test suite also builds the kernel for a single target (MMREL_KERNEL_SINGLE_TARGET) to check that
// every instruction set gives the same bits.
#ifdef MMREL_KERNEL_SINGLE_TARGET
#define MMREL_KERNEL_CLONES
#else
#define MMREL_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif

namespace mmrel::mc {

namespace {

constexpr int B = kBatchSize;
using Joint = BatchedKernel::Joint;
using Twist = Joint::Twist;

// u in (0, 1] from 64 random bits: 2 - [1, 2) with 52 random mantissa bits (exact, vectorizes).
MMREL_ALWAYS_INLINE double uniformOpenClosed(std::uint64_t bits) {
  return 2.0 - std::bit_cast<double>((bits >> 12) | 0x3FF0000000000000ULL);
}

}  // namespace

namespace {

// One component's joints with their nominal values, sigmas and input slots (slots: the arm's stacked
// inputs a, d, clearance -> slot, -1 without randomness).
BatchedKernel::PreparedComponent prepareComponent(const Component& c, const SampledArm& arm,
                                                  const std::vector<int>& slots) {
  const int n = arm.model.dof();
  BatchedKernel::PreparedComponent p;
  for (int j = 0; j < n; ++j) {
    const DhLink& l = arm.model.link(j);
    BatchedKernel::Joint joint;
    joint.twist = BatchedKernel::twistOf(l.alpha);
    joint.cos_alpha = std::cos(l.alpha);
    joint.sin_alpha = std::sin(l.alpha);
    joint.theta0 = c.q[j] + l.offset;
    detail::sincos(joint.theta0, joint.sin_theta0, joint.cos_theta0);
    joint.a0 = l.a;
    joint.d0 = l.d;
    joint.sigma_a = arm.random.sigma_a[j];
    joint.sigma_d = arm.random.sigma_d[j];
    joint.sigma_clearance = arm.random.sigma_clearance[j];
    joint.slot_a = slots[static_cast<std::size_t>(j)];
    joint.slot_d = slots[static_cast<std::size_t>(n + j)];
    joint.slot_clearance = slots[static_cast<std::size_t>(2 * n + j)];
    p.joints.push_back(joint);
  }
  const Eigen::Vector3d t = arm.model.tool().translation();
  for (int k = 0; k < 3; ++k) p.tool[k] = t[k];
  // The first-order model's columns come from the core's Jacobian (one build, the same numbers for
  // every clone of the kernel).
  const Eigen::Matrix<double, 3, Eigen::Dynamic> j =
      firstOrderError(arm.model, arm.random, c.q).scaled_jacobian;
  for (int k = 0; k < 3 * n; ++k)
    if (slots[static_cast<std::size_t>(k)] >= 0)
      p.linear.push_back({slots[static_cast<std::size_t>(k)], j(0, k), j(1, k), j(2, k)});
  return p;
}

}  // namespace

std::array<double, 3> BatchedKernel::nominalPosition(std::size_t component) const {
  const PreparedComponent& p = components_.at(component);
  return {p.nominal[0], p.nominal[1], p.nominal[2]};
}

struct KernelAccess {
  // Normals of one batch: Box-Muller pairs from the counter stream.
  MMREL_ALWAYS_INLINE static void fillNormals(const BatchedKernel& k, std::uint64_t first, double* normals) {
    const std::uint64_t step = k.dimensions_ * kGoldenGamma;
    double* spare = normals + k.slot_count_ * B;
    for (const BatchedKernel::Draw& d : k.draws_) {
      const std::uint64_t base_a = k.stream_offset_ + (first * k.dimensions_ + d.dimension_a) * kGoldenGamma;
      const std::uint64_t base_b = k.stream_offset_ + (first * k.dimensions_ + d.dimension_b) * kGoldenGamma;
      double* __restrict za = normals + static_cast<std::size_t>(d.slot_a) * B;
      double* __restrict zb = d.slot_b >= 0 ? normals + static_cast<std::size_t>(d.slot_b) * B : spare;
      for (int s = 0; s < B; ++s) {
        const std::uint64_t offset = static_cast<std::uint64_t>(s) * step;
        const double u1 = uniformOpenClosed(splitMix64Mix(base_a + offset));
        const double u2 = uniformOpenClosed(splitMix64Mix(base_b + offset));
        detail::boxMuller(u1, u2, za[s], zb[s]);
      }
    }
  }

  // sin and cos of one joint's angle theta0 + zeta for the batch (Eq. 3): from the nominal angle's
  // sin and cos and short polynomials in zeta, and for a sample whose |zeta| exceeds their range the
  // full sincos of theta0 + zeta, so that each sample's result depends on that sample only.
  MMREL_ALWAYS_INLINE static void jointAngles(const Joint& j, const double* __restrict uc,
                                              double* __restrict sn, double* __restrict cs) {
    std::uint64_t large = 0;  // an integer flag: a bool reduction would stop the loop vectorizing
    for (int s = 0; s < B; ++s) {
      const double zeta = j.sigma_clearance * uc[s];
      large |= std::abs(zeta) > detail::kSmallAngle ? 1 : 0;
      detail::sincosShifted(j.sin_theta0, j.cos_theta0, zeta, sn[s], cs[s]);
    }
    if (large == 0) return;
    for (int s = 0; s < B; ++s) {
      const double zeta = j.sigma_clearance * uc[s];
      if (std::abs(zeta) > detail::kSmallAngle) detail::sincos(j.theta0 + zeta, sn[s], cs[s]);
    }
  }

  // One joint of the backward recursion on the point, in one pass over the batch: Rx(alpha), then
  // Tx(a) with a = a0 + sigma_a u, Rz(theta) from the angles' sin and cos, Tz(d) with d = d0 + sigma_d u.
  // An input without randomness reads a row of zeros, which adds exactly nothing.
  template <Twist kTwist, bool kRandomAngle>
  MMREL_ALWAYS_INLINE static void jointStep(const Joint& j, const double* __restrict ua,
                                            const double* __restrict ud, const double* __restrict sn,
                                            const double* __restrict cs, double* __restrict x,
                                            double* __restrict y, double* __restrict z) {
    for (int s = 0; s < B; ++s) {
      double wy, wz;
      if constexpr (kTwist == Twist::kZero) {
        wy = y[s];
        wz = z[s];
      } else if constexpr (kTwist == Twist::kPlus90) {
        wy = -z[s];
        wz = y[s];
      } else if constexpr (kTwist == Twist::kMinus90) {
        wy = z[s];
        wz = -y[s];
      } else {
        wy = j.cos_alpha * y[s] - j.sin_alpha * z[s];
        wz = j.sin_alpha * y[s] + j.cos_alpha * z[s];
      }
      const double wx = x[s] + (j.a0 + j.sigma_a * ua[s]);
      const double st = kRandomAngle ? sn[s] : j.sin_theta0;
      const double ct = kRandomAngle ? cs[s] : j.cos_theta0;
      x[s] = ct * wx - st * wy;
      y[s] = st * wx + ct * wy;
      z[s] = wz + (j.d0 + j.sigma_d * ud[s]);
    }
  }

  template <Twist kTwist>
  MMREL_ALWAYS_INLINE static void jointStep(const Joint& j, const double* ua, const double* ud,
                                            const double* sn, const double* cs, double* x, double* y,
                                            double* z) {
    if (j.slot_clearance >= 0)
      jointStep<kTwist, true>(j, ua, ud, sn, cs, x, y, z);
    else
      jointStep<kTwist, false>(j, ua, ud, sn, cs, x, y, z);
  }

  // Position of the tool point of one component for the batch: the backward recursion of Eq. 1-2 on
  // the point only (the SIMD form of toolPoint in core/kinematics/arm.cpp, tested equal to it).
  MMREL_ALWAYS_INLINE static void toolPoints(const BatchedKernel::PreparedComponent& p, const double* inputs,
                                             double* __restrict x, double* __restrict y,
                                             double* __restrict z) {
    alignas(64) static constexpr double kZeros[B] = {};
    auto row = [inputs](int slot) { return slot < 0 ? kZeros : inputs + static_cast<std::size_t>(slot) * B; };
    for (int s = 0; s < B; ++s) {
      x[s] = p.tool[0];
      y[s] = p.tool[1];
      z[s] = p.tool[2];
    }
    for (auto it = p.joints.rbegin(); it != p.joints.rend(); ++it) {
      const Joint& j = *it;
      alignas(64) double sn[B], cs[B];
      if (j.slot_clearance >= 0) jointAngles(j, row(j.slot_clearance), sn, cs);
      const double *ua = row(j.slot_a), *ud = row(j.slot_d);
      switch (j.twist) {
        case Twist::kZero:
          jointStep<Twist::kZero>(j, ua, ud, sn, cs, x, y, z);
          break;
        case Twist::kPlus90:
          jointStep<Twist::kPlus90>(j, ua, ud, sn, cs, x, y, z);
          break;
        case Twist::kMinus90:
          jointStep<Twist::kMinus90>(j, ua, ud, sn, cs, x, y, z);
          break;
        case Twist::kGeneral:
          jointStep<Twist::kGeneral>(j, ua, ud, sn, cs, x, y, z);
          break;
      }
    }
  }

  // The failure flag and g = delta - eps of one component for the batch.
  MMREL_ALWAYS_INLINE static void evaluateComponent(const BatchedKernel& k,
                                                    const BatchedKernel::PreparedComponent& p,
                                                    const double* inputs, double* __restrict g,
                                                    std::uint8_t* __restrict fail) {
    alignas(64) double x[B], y[B], z[B];
    samplePoints(k, p, inputs, x, y, z);
    const double delta = k.delta_, delta2 = k.delta2_;
    for (int s = 0; s < B; ++s) {
      const double eps2 = squaredError(p, x[s], y[s], z[s]);
      fail[s] = eps2 > delta2 ? 1 : 0;  // Eq. 6: failure when eps > delta
      g[s] = delta - std::sqrt(eps2);
    }
  }

  // The first-order model's tool points for the batch: nominal + sum_k column_k u_k, in stacked order.
  MMREL_ALWAYS_INLINE static void linearPoints(const BatchedKernel::PreparedComponent& p,
                                               const double* inputs, double* __restrict x,
                                               double* __restrict y, double* __restrict z) {
    alignas(64) double ex[B] = {}, ey[B] = {}, ez[B] = {};
    for (const BatchedKernel::LinearColumn& c : p.linear) {
      const double* u = inputs + static_cast<std::size_t>(c.slot) * B;
      for (int s = 0; s < B; ++s) {
        ex[s] += c.x * u[s];
        ey[s] += c.y * u[s];
        ez[s] += c.z * u[s];
      }
    }
    for (int s = 0; s < B; ++s) {
      x[s] = p.nominal[0] + ex[s];
      y[s] = p.nominal[1] + ey[s];
      z[s] = p.nominal[2] + ez[s];
    }
  }

  // The sampled tool points of the model the kernel samples (SampledModel).
  MMREL_ALWAYS_INLINE static void samplePoints(const BatchedKernel& k,
                                               const BatchedKernel::PreparedComponent& p,
                                               const double* inputs, double* x, double* y, double* z) {
    if (k.linear_)
      linearPoints(p, inputs, x, y, z);
    else
      toolPoints(p, inputs, x, y, z);
  }

  // |e|^2 of a sampled tool point: the one expression evaluateComponent and errorNormBatch share.
  MMREL_ALWAYS_INLINE static double squaredError(const BatchedKernel::PreparedComponent& p, double x,
                                                 double y, double z) {
    const double ex = x - p.nominal[0], ey = y - p.nominal[1], ez = z - p.nominal[2];
    return ex * ex + ey * ey + ez * ez;
  }

  MMREL_KERNEL_CLONES static void errorNormBatch(const BatchedKernel& k, std::uint64_t first, int count,
                                                 std::size_t component, KernelWorkspace& w, double* out,
                                                 double* deviations) {
    const BatchedKernel::PreparedComponent& p = k.components_[component];
    alignas(64) double x[B], y[B], z[B];
    const double* inputs = batchInputs(k, first, w);
    samplePoints(k, p, inputs, x, y, z);
    for (int s = 0; s < count; ++s) out[s] = std::sqrt(squaredError(p, x[s], y[s], z[s]));
    if (deviations == nullptr) return;
    const std::size_t n = p.joints.size();
    for (std::size_t j = 0; j < n; ++j) {
      const BatchedKernel::Joint& joint = p.joints[j];
      const int slots[3] = {joint.slot_a, joint.slot_d, joint.slot_clearance};
      const double sigmas[3] = {joint.sigma_a, joint.sigma_d, joint.sigma_clearance};
      for (std::size_t kind = 0; kind < 3; ++kind) {
        const double* u = slots[kind] < 0 ? nullptr : inputs + static_cast<std::size_t>(slots[kind]) * B;
        for (int s = 0; s < count; ++s)  // the product toolPoints adds to the nominal value
          deviations[static_cast<std::size_t>(s) * 3 * n + kind * n + j] = u ? sigmas[kind] * u[s] : 0.0;
      }
    }
  }

  // The batch's random inputs by slot: the stream's normals, combined with the common cause if any.
  MMREL_ALWAYS_INLINE static const double* batchInputs(const BatchedKernel& k, std::uint64_t first,
                                                       KernelWorkspace& w) {
    double* normals = w.normals.data();
    fillNormals(k, first, normals);
    // Clearances in time (a task): each step's from the one before, in step order, in place.
    for (const BatchedKernel::ClearanceStep& c : k.clearance_steps_) {
      const double* previous = normals + static_cast<std::size_t>(c.previous_slot) * B;
      double* z = normals + static_cast<std::size_t>(c.slot) * B;
      for (int s = 0; s < B; ++s) z[s] = c.carry * previous[s] + c.fresh * z[s];
    }
    if (k.couplings_.empty()) return normals;
    // Common cause: input k of every arm is sqrt(c) Z_k + sqrt(1 - c) Z_ik.
    const double own = std::sqrt(1.0 - k.coupling_), common = std::sqrt(k.coupling_);
    double* combined = w.inputs.data();
    for (const BatchedKernel::Coupling& c : k.couplings_) {
      const double* zp = normals + static_cast<std::size_t>(c.private_slot) * B;
      const double* zs = normals + static_cast<std::size_t>(c.shared_slot) * B;
      double* out = combined + static_cast<std::size_t>(c.private_slot) * B;
      for (int s = 0; s < B; ++s) out[s] = own * zp[s] + common * zs[s];
    }
    return combined;
  }

  // acc |= f (any) or acc &= f (all), sample by sample.
  MMREL_ALWAYS_INLINE static void accumulate(std::uint8_t* __restrict acc, const std::uint8_t* __restrict f,
                                             bool any) {
    if (any)
      for (int s = 0; s < B; ++s) acc[s] |= f[s];
    else
      for (int s = 0; s < B; ++s) acc[s] &= f[s];
  }

  // The samples of the batch where the system fails (acc), from its components' failure flags: any of
  // them (series), all of them (parallel), some cut set all failed or every link set with a failure
  // (sets beyond a table's size), or the structure's table over their failure mask. Components in the
  // outer loop and samples in the inner one, so that the loops vectorize.
  MMREL_ALWAYS_INLINE static void systemFailures(const BatchedKernel::SystemCount& system,
                                                 const std::uint8_t* fail, std::uint8_t* __restrict acc) {
    using Rule = BatchedKernel::SystemCount::Rule;
    auto flags = [fail](int c) { return fail + static_cast<std::size_t>(c) * B; };
    if (system.rule == Rule::kTable) {
      alignas(64) std::uint32_t mask[B] = {};
      for (std::size_t j = 0; j < system.components.size(); ++j) {
        const std::uint8_t* f = flags(system.components[j]);
        for (int s = 0; s < B; ++s) mask[s] |= static_cast<std::uint32_t>(f[s]) << j;
      }
      for (int s = 0; s < B; ++s) acc[s] = system.fails[mask[s]];
      return;
    }
    if (system.rule == Rule::kCutSets || system.rule == Rule::kLinkSets) {
      // Cut sets: any set whose members all fail. Link sets: all sets with any member failed.
      const bool cut = system.rule == Rule::kCutSets;
      alignas(64) std::uint8_t set_failed[B];
      std::fill(acc, acc + B, cut ? 0 : 1);
      for (const std::vector<int>& set : system.sets) {
        std::fill(set_failed, set_failed + B, cut ? 1 : 0);
        for (int c : set) accumulate(set_failed, flags(c), !cut);
        accumulate(acc, set_failed, cut);
      }
    } else {
      const bool any = system.rule == Rule::kAny;
      std::fill(acc, acc + B, any ? 0 : 1);
      for (int c : system.components) accumulate(acc, flags(c), any);
    }
  }

  // Whether any of a batch's flags is set: eight words at a time.
  MMREL_ALWAYS_INLINE static bool anyFlag(const std::uint8_t* flags) {
    std::uint64_t any = 0;
    for (int s = 0; s < B; s += 8) {
      std::uint64_t word;
      std::memcpy(&word, flags + s, sizeof word);
      any |= word;
    }
    return any != 0;
  }

  // One failing sample's scores of a figure's inputs (inputScore), added to its sums in input order.
  MMREL_ALWAYS_INLINE static void addScores(const BatchedKernel& k, const BatchedKernel::ScoreFigure& f,
                                            const double* inputs, int s, double* shared, Tally& tally) {
    const double c = k.coupling_;
    auto input = [&](const BatchedKernel::ScoreInput& in) {
      return inputs[static_cast<std::size_t>(in.slot) * B + static_cast<std::size_t>(s)];
    };
    if (c > 0.0) {
      for (const BatchedKernel::ScoreInput& in : f.inputs) shared[in.input] = 0.0;
      for (const BatchedKernel::ScoreInput& in : f.inputs) shared[in.input] += input(in);
    }
    for (std::size_t j = 0; j < f.inputs.size(); ++j) {
      const BatchedKernel::ScoreInput& in = f.inputs[j];
      const double score = inputScore(input(in), c > 0.0 ? shared[in.input] : 0.0, in.shrink, c);
      tally.score_sum[f.offset + j] += score;
      tally.score_sum2[f.offset + j] += score * score;
    }
  }

  // Every score figure's sums over its failing samples of the batch, sample by sample in order (so
  // they are reproducible); a batch without a failure of the figure costs one test.
  MMREL_ALWAYS_INLINE static void accumulateScores(const BatchedKernel& k, const double* inputs,
                                                   KernelWorkspace& w, int count, Tally& tally) {
    const std::size_t nc = k.components_.size(), np = k.pairs_.size();
    alignas(64) std::uint8_t pair_fail[B];
    for (std::size_t f = 0; f < k.score_figures_.size(); ++f) {
      const std::uint8_t* flags = nullptr;
      if (f < nc) {
        flags = w.fail.data() + f * B;
      } else if (f < nc + np) {
        const std::uint8_t* fa = w.fail.data() + static_cast<std::size_t>(k.pairs_[f - nc].first) * B;
        const std::uint8_t* fb = w.fail.data() + static_cast<std::size_t>(k.pairs_[f - nc].second) * B;
        for (int s = 0; s < B; ++s) pair_fail[s] = fa[s] & fb[s];
        flags = pair_fail;
      } else {
        flags = w.system_fail.data() + (f - nc - np) * B;
      }
      if (!anyFlag(flags)) continue;
      for (int s = 0; s < count; ++s)
        if (flags[s]) addScores(k, k.score_figures_[f], inputs, s, w.shared_scores.data(), tally);
    }
  }

  MMREL_KERNEL_CLONES static void evaluateBatch(const BatchedKernel& k, std::uint64_t first, int count,
                                                KernelWorkspace& w, Tally& tally) {
    const double* inputs = batchInputs(k, first, w);
    const std::size_t nc = k.components_.size();
    for (std::size_t c = 0; c < nc; ++c) {
      double* g = w.g.data() + c * B;
      std::uint8_t* fail = w.fail.data() + c * B;
      evaluateComponent(k, k.components_[c], inputs, g, fail);
      for (int s = count; s < B; ++s) {  // a partial last batch: the extra samples count for nothing
        g[s] = 0.0;
        fail[s] = 0;
      }
    }
    // Failure counts (Eq. 10 for the series system, Eq. 24 for the parallel system).
    for (std::size_t c = 0; c < nc; ++c) {
      const std::uint8_t* fail = w.fail.data() + c * B;
      std::uint64_t n = 0;
      for (int s = 0; s < B; ++s) n += fail[s];
      tally.component_failures[c] += n;
    }
    for (std::size_t p = 0; p < k.pairs_.size(); ++p) {
      const std::uint8_t* fa = w.fail.data() + static_cast<std::size_t>(k.pairs_[p].first) * B;
      const std::uint8_t* fb = w.fail.data() + static_cast<std::size_t>(k.pairs_[p].second) * B;
      std::uint64_t n = 0;
      for (int s = 0; s < B; ++s) n += fa[s] & fb[s];
      tally.pair_failures[p] += n;
    }
    for (std::size_t y = 0; y < k.systems_.size(); ++y) {
      std::uint8_t* failed = w.system_fail.data() + y * B;
      systemFailures(k.systems_[y], w.fail.data(), failed);
      std::uint64_t n = 0;
      for (int s = 0; s < count; ++s) n += failed[s];
      tally.system_failures[y] += n;
    }
    if (!k.score_figures_.empty()) accumulateScores(k, inputs, w, count, tally);
    // Sums for the sample correlations, in kLanes fixed lanes (reproducible on every ISA).
    double* lanes = w.lane_sums.data();
    for (std::size_t c = 0; c < nc; ++c) {
      const double* g = w.g.data() + c * B;
      double* sg = lanes + (2 * c) * kLanes;
      double* sg2 = lanes + (2 * c + 1) * kLanes;
      for (int s = 0; s < B; s += kLanes) {
        for (int l = 0; l < kLanes; ++l) {
          sg[l] += g[s + l];
          sg2[l] += g[s + l] * g[s + l];
        }
      }
    }
    for (std::size_t p = 0; p < k.pairs_.size(); ++p) {
      const double* ga = w.g.data() + static_cast<std::size_t>(k.pairs_[p].first) * B;
      const double* gb = w.g.data() + static_cast<std::size_t>(k.pairs_[p].second) * B;
      double* sgg = lanes + (2 * nc + p) * kLanes;
      for (int s = 0; s < B; s += kLanes) {
        for (int l = 0; l < kLanes; ++l) sgg[l] += ga[s + l] * gb[s + l];
      }
    }
  }
};

// Every number of the layout that reaches a sample's arithmetic, computed here (with the kernel's
// floating-point flags) rather than in the layout's unit: the joints' nominal sines and cosines, the
// nominal positions, the clearances' AR(1) coefficients and the scores' coupling shrinks.
void BatchedKernel::prepareArithmetic(const VerificationSystem& system,
                                      const std::vector<std::vector<int>>& slot_of) {
  delta2_ = delta_ * delta_;
  for (std::size_t i = 0; i < system.components.size(); ++i) {
    const Component& c = system.components[i];
    const auto arm = static_cast<std::size_t>(c.id.arm);
    const std::size_t clearance_step = system.clearanceStepOf(static_cast<int>(i));
    const std::vector<int>& slots = clearance_step == 0 ? slot_of[arm] : step_slots_[arm][clearance_step - 1];
    components_.push_back(prepareComponent(c, system.arms[arm], slots));
  }
  // Nominal positions by the kernel's own recursion with every input at 0, so that zero deviations
  // give an error of exactly 0.
  const std::vector<double> zeros((slot_count_ + 1) * B, 0.0);
  for (PreparedComponent& p : components_) {
    alignas(64) double x[B], y[B], z[B];
    KernelAccess::toolPoints(p, zeros.data(), x, y, z);
    p.nominal[0] = x[0];
    p.nominal[1] = y[0];
    p.nominal[2] = z[0];
  }
  for (ClearanceStep& c : clearance_steps_) c.fresh = std::sqrt(1.0 - c.carry * c.carry);
  const double c = coupling_;
  for (ScoreFigure& figure : score_figures_)
    for (ScoreInput& in : figure.inputs) in.shrink = c > 0.0 ? c / (1.0 - c + in.sharing * c) : 0.0;
}

void BatchedKernel::evaluate(std::uint64_t first, std::uint64_t count, KernelWorkspace& w,
                             Tally& tally) const {
  tally.reset(components_.size(), pairs_.size(), systems_.size(), score_count_);
  std::fill(w.lane_sums.begin(), w.lane_sums.end(), 0.0);
  for (std::uint64_t done = 0; done < count; done += B) {
    const int n = static_cast<int>(std::min<std::uint64_t>(B, count - done));
    KernelAccess::evaluateBatch(*this, first + done, n, w, tally);
  }
  tally.samples = count;
  const std::size_t nc = components_.size();
  auto fold = [&](std::size_t row) {
    double sum = 0.0;
    for (int l = 0; l < kLanes; ++l) sum += w.lane_sums[row * kLanes + static_cast<std::size_t>(l)];
    return sum;
  };
  for (std::size_t c = 0; c < nc; ++c) {
    tally.sum_g[c] = fold(2 * c);
    tally.sum_g2[c] = fold(2 * c + 1);
  }
  for (std::size_t p = 0; p < pairs_.size(); ++p) tally.sum_gg[p] = fold(2 * nc + p);
}

void BatchedKernel::errorNorms(std::uint64_t first, std::uint64_t count, std::size_t component,
                               KernelWorkspace& w, double* out, double* deviations) const {
  if (component >= components_.size())
    throw std::out_of_range("errorNorms: component " + std::to_string(component) + " does not exist");
  for (std::uint64_t done = 0; done < count; done += B) {
    const int n = static_cast<int>(std::min<std::uint64_t>(B, count - done));
    double* rows =
        deviations == nullptr ? nullptr : deviations + done * 3 * components_[component].joints.size();
    KernelAccess::errorNormBatch(*this, first + done, n, component, w, out + done, rows);
  }
}

}  // namespace mmrel::mc
