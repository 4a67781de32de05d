#pragma once
// The tolerance-scale design question (`mmrel sensitivity --target-pf`): the largest common scale s of
// the clearance sigmas (or of every sigma) for which a figure's failure probability under the
// first-order model is at most a target, then that probability verified by sampling at s.
#include <array>
#include <optional>
#include <string>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/base/names.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc {

/// Which sigmas the scale multiplies.
enum class ToleranceScope { kClearances, kAll };
constexpr std::array<Named<ToleranceScope>, 2> nameTable(ToleranceScope) {
  return {{{ToleranceScope::kClearances, "clearance"}, {ToleranceScope::kAll, "all"}}};
}

/// The least target of the design question. Below it the first-order model's sphere integrals of the
/// linear-exact Pf cost minutes per evaluation (1e-40: 2 s for the whole search on the paper's cell;
/// 1e-60: over 100 s), and no sampler could verify the answer.
inline constexpr double kMinDesignTargetPf = 1e-30;

struct DesignOptions {
  /// In [kMinDesignTargetPf, 1).
  double target_pf = 1e-6;
  /// "series", "parallel", "system", or a component ("R1", "R2'" for a follower).
  std::string figure = "series";
  ToleranceScope scope = ToleranceScope::kClearances;
  bool verify = true;  ///< sample the scaled scenario (verify() with `verify_options`)
  VerifyOptions verify_options;
  /// Empty if valid, else the violated constraint naming the option.
  Validation validationError() const;
};

struct DesignResult {
  DesignOptions options;  ///< as asked
  double scale = 1.0;     ///< s: the figure's model probability at s equals the target (1e-9 relative in s)
  /// The figure's probability under the first-order model at s: a component's linear-exact Pf; a
  /// system's tightest upper bound from the model (FirstOrderModel::methods), so P <= target holds.
  double pf_linear_exact = 0.0;
  double pf_at_unit_scale = 0.0;         ///< the same at s = 1 (the scenario as given)
  int evaluations = 0;                   ///< analytic evaluations of the root search
  Scenario scaled;                       ///< the scenario at s
  std::optional<VerificationReport> mc;  ///< verify(scaled) with options.verify
};

/// Every sigma of `scope` multiplied by s (every robot type).
Scenario withScaledTolerances(const Scenario& scenario, double s, ToleranceScope scope);

/// Throws InputError for invalid options, an unknown figure, or a target the model cannot reach for
/// s in [1e-6, 1e6].
DesignResult designToleranceScale(const Scenario& scenario, const DesignOptions& options,
                                  const RunControl& run = {});

/// design.{target_pf, figure, tolerances, scale, pf_linear_exact, pf_at_unit_scale, mc: {pf, ci,
/// estimator, verdict}} as a JSON object (text).
std::string toJson(const DesignResult& design, int indent = 2);

struct SensitivityReport;
/// The sensitivity report's JSON (sensitivity.hpp) with the design question's `design` object.
std::string toJson(const SensitivityReport& report, const Scenario& scenario, const DesignResult& design,
                   int indent = 2);

}  // namespace mmrel::mc
