#pragma once
// Importance sampling of a figure's failure probability in the joint standard-normal space
// (system_limit_state.hpp), with a defensive Gaussian mixture centred at the design points:
//   q(u) = w_0 phi(u) + sum_m w_m phi(u - mu_m),
// phi the standard normal density. Each centre mu_m is one minimal cut set of the figure with one
// design point chosen for each of its arms (the product of the arms' mixtures: for a parallel system
// the centres put every follower at a design point at once); w_0 (defensive) keeps every weight
// p/q <= 1 / w_0. Weights are exact: p/q = 1 / (w_0 + sum_m w_m exp(mu_m . u - |mu_m|^2 / 2)).
// With no centre (w_0 = 1) this is crude Monte Carlo on the scalar path.
//
// Control variate: the figure's first-order indicator C(u) = sum over minimal cut sets of the product
// of the linearized failure indicators 1{|J_i diag(sigma_i) u_i| > delta}, whose mean is known exactly
// from the linear-exact Pf_i (the sum of products over the cut sets, for independent arms, or with one
// component per cut set). The estimate mean(w I) - b (mean(w C) - E[C]) with the sample-optimal b.
//
// Every random number is a pure function of (seed, sample, dimension); samples run in blocks that are
// reduced in block order and the target CoV is checked at block boundaries, so the result is
// bit-identical for any thread count.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/engine/run_control.hpp"
#include "mmrel/mc/engine/system_limit_state.hpp"
#include "mmrel/mc/estimators/estimate.hpp"

namespace mmrel::mc {

struct MixtureCentre {
  Eigen::VectorXd mean;  ///< in the joint space
  double weight = 0.0;
};

struct ImportanceProposal {
  double defensive_weight = 1.0;  ///< w_0
  std::vector<MixtureCentre> centres;
};

/// The linearized failure of a figure (the control variate); empty `scaled_jacobians` means none.
struct LinearControl {
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> scaled_jacobians;  ///< per figure component
  std::vector<std::vector<int>> cut_sets;  ///< minimal cut sets over figure positions
  double mean = 0.0;                       ///< E[C] under the nominal density, exact
};

/// How importance sampling runs, apart from its sample limit and confidence (ImportanceOptions) and
/// how it is carried out (RunControl): verify() holds these as VerifyOptions::rare.importance. The
/// proposal's settings (the defensive weight, the centres kept, the merge radius) are
/// designPointProposal's (rare_event.hpp).
struct ImportanceSettings {
  double target_cov = 0.02;          ///< stop at the first block boundary with CoV <= this (0: off)
  std::uint64_t min_samples = 8192;  ///< before the target CoV may stop a run
  std::uint64_t block_size = 4096;
  bool control_variate = false;   ///< the headline estimate is the control-variate one (where reliable)
  double defensive_weight = 0.1;  ///< w_0 of the proposal, in (0, 1]
  std::size_t max_centres = 256;  ///< the proposal's heaviest centres kept
  /// Centres closer than this to a heavier one are merged into it (0: off; a task's first passages use
  /// kTaskMergeRadius).
  double merge_radius = 0.0;

  Validation validationError() const;
};

struct ImportanceOptions : ImportanceSettings {
  std::uint64_t max_samples = 4'000'000;
  double confidence = 0.95;

  Validation validationError() const;
};

/// Throws InputError for invalid options or a proposal whose weights do not sum to 1.
/// The estimate (with its ImportanceDetail) of the figure's failure probability: the plain weighted
/// mean, or with options.control_variate the control-variate one where it is reliable; the normal
/// interval at options.confidence; reliable with at least kMinFailuresForVerdict failed samples and a
/// finite, positive standard error; the sampled dPf/dsigma of every active input (plain weights).
Estimate runImportanceSampling(const SystemLimitState& limit_state, const ImportanceProposal& proposal,
                               const LinearControl* control, const ImportanceOptions& options,
                               const RunControl& run = {});

}  // namespace mmrel::mc
