#pragma once
// Rare-event verification of every figure of a VerificationSystem (each arm, each pair, the series,
// parallel and general systems) by importance sampling at the design points or by subset simulation,
// and the rule that picks an estimator: crude Monte Carlo where it reaches the probabilities to verify,
// importance sampling below that.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/form/arm_limit_state.hpp"
#include "mmrel/mc/engine/system_limit_state.hpp"
#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/estimators/importance_sampling.hpp"
#include "mmrel/mc/estimators/subset_simulation.hpp"

namespace mmrel::mc {

/// FORM of one component (an arm at a configuration) in its own standard space, and its first-order
/// error for the control variate.
struct ComponentFormAnalysis {
  ComponentId component;
  ArmFormAnalysis form;
  Eigen::Matrix<double, 3, Eigen::Dynamic> scaled_jacobian;  ///< active columns of J diag(sigma)
  double linear_exact_pf = 0.0;
  /// Points of the first-order limit surface |J diag(sigma) u| = delta in 26 directions of the span of
  /// the leading right singular vectors (the axes, face and corner diagonals of that 3-D subspace):
  /// where the failure domain is a near-circular tube, its mass lies all around it, not only at the
  /// two design points, and a mixture without these centres underestimates (weight degeneracy).
  std::vector<Eigen::VectorXd> first_order_points;
};

/// Multi-point FORM of every component of the system (core analyzeArmForm).
std::vector<ComponentFormAnalysis> analyzeComponentForms(const VerificationSystem& system,
                                                         const FormOptions& options = {});

/// The defensive mixture for a figure: one centre per (minimal cut set, choice of a design point per
/// member), the member arms' blocks at their design points (with coupling c, sqrt(1-c) u* in the
/// private and the sum of sqrt(c) u* in the shared block), weighted by the product of the points'
/// Phi(-beta); at most `max_centres` of the heaviest. With merge_radius > 0, centres closer than that to
/// a heavier one are merged into it first (their weights added): a task's steps give nearly the same
/// design points over and over, and without merging the heaviest centres could all be one side's.
ImportanceProposal designPointProposal(const SystemLimitState& limit_state,
                                       const std::vector<ComponentFormAnalysis>& forms,
                                       double defensive_weight = 0.1, std::size_t max_centres = 256,
                                       double merge_radius = 0.0);
/// The first-order control variate of a figure, when its mean is known exactly: arms independent
/// (c = 0) or every minimal cut set a single component.
std::optional<LinearControl> linearControl(const SystemLimitState& limit_state,
                                           const std::vector<ComponentFormAnalysis>& forms);

/// The merge radius of a task's first-passage mixtures, in the standard space: a tenth of the unit
/// spread of each mixture component.
inline constexpr double kTaskMergeRadius = 0.1;

/// The least sample limit per figure of the rare-event estimators (room for a first subset level).
inline constexpr std::uint64_t kMinRareEventSamples = 100;

/// How subset simulation estimates a figure: a first run and, where its CoV misses the target, one
/// more run sized by CoV ~ 1 / sqrt(N) (its result alone is reported, not a mix of both).
struct SubsetSettings {
  double target_cov = 0.05;  ///< 0: the first run alone
  /// The first run (its samples_per_level at most the sample limit) and the chains' move of both.
  SubsetOptions first_run{.samples_per_level = 2000};

  Validation validationError() const;
};

/// What the rare-event estimators run with, figure by figure, apart from the estimator, the confidence
/// (RareEventOptions) and how they run (RunControl): verify() holds these as VerifyOptions::rare.
struct RareEventSettings {
  /// The most samples of one figure: importance sampling's samples, subset simulation's per level.
  std::uint64_t max_samples_per_figure = 4'000'000;
  ImportanceSettings importance;  ///< also the scalar crude path's (no centres): its control variate
  SubsetSettings subset;

  Validation validationError() const;
};

struct RareEventOptions : RareEventSettings {
  /// kImportanceSampling, kSubsetSimulation, or kCrude (scalar crude sampling, for its control variate;
  /// the batched kernel is runSampler's)
  Estimator estimator = Estimator::kImportanceSampling;
  double confidence = 0.95;

  Validation validationError() const;
};

/// The first-order estimate of a figure: sum over minimal cut sets of the product of the members'
/// linear-exact Pf (exact for the linearized model with independent arms).
double firstOrderEstimate(const VerificationSystem& system, const System& figure,
                          const std::vector<ComponentFormAnalysis>& forms);

/// Estimates one figure. The confidence interval is the normal one for IS and, for subset simulation,
/// p (1 +- z cov_upper) (Au-Beck's bound with fully correlated levels, the honest one).
Estimate estimateFigure(const VerificationSystem& system, const System& figure,
                        const std::vector<ComponentFormAnalysis>& forms, const RareEventOptions& options,
                        const RunControl& run = {});

/// Below this first-order probability `auto` leaves crude Monte Carlo: 2e8 crude samples give a CoV of
/// 2.2 % at 1e-5.
inline constexpr double kCrudeFloorProbability = 1e-5;

}  // namespace mmrel::mc
