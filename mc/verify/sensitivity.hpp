#pragma once
// Which tolerance drives each component's failure probability (`mmrel sensitivity`): for every random
// input of every component (an arm at its configuration, a follower at its IK configuration), the
// derivative of the linear-exact Pf with respect to that input's sigma, its elasticity, and the FORM
// importance factor alpha_k^2 at the component's nearest design point; ranked by the elasticity. With
// sampling, beside them the score-function estimates of the same derivatives from verify()'s own
// samples, and those of every other figure (pairs, series, parallel, the general system).
#include <optional>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/estimators/estimate.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc {

struct RankedInput {
  InputSensitivity analytic;                  ///< of the linear-exact Pf (core linearExactSensitivities)
  std::optional<double> form_importance;      ///< alpha_k^2 at the nearest design point; none without one
  std::optional<SampledSensitivity> sampled;  ///< with sampling: the run's own estimate of dPf/dsigma
};

struct ComponentSensitivity {
  ComponentId component;
  std::string name;  ///< the arm's name (a follower's too, as in a run report's followers[])
  int dof = 0;
  double pf_linear_exact = 0.0;
  std::vector<RankedInput> inputs;   ///< inputs with sigma > 0, largest |elasticity| first
  std::optional<Estimate> estimate;  ///< with sampling: the component's sampled Pf
};

/// One sampled input of a figure over several arms.
struct SampledInput {
  std::string arm;  ///< the arm's name
  int dof = 0;
  SampledSensitivity value;
  double elasticity = 0.0;  ///< (sigma / Pf) dPf/dsigma with the sampled Pf and derivative
};

/// A figure other than a component (a pair, series, parallel, the general system), sampled.
struct FigureSensitivity {
  std::string name;  ///< as in a run report ("P(R1 R2)", "series", ...)
  Estimate estimate;
  std::vector<SampledInput> inputs;  ///< every active input of the figure's arms, largest |elasticity| first
};

/// A sampled dPf/dsigma in the scenario's units (core inScenarioUnits): sigma in mm or degrees, the
/// derivative, its standard error and its interval's ends per that unit.
struct SampledInUnits {
  double sigma = 0.0, dpf_dsigma = 0.0, standard_error = 0.0;
  Interval interval;  ///< sensitivityInterval at the confidence given
  const char* unit = "mm";
};
SampledInUnits inScenarioUnits(const SampledSensitivity& sampled, int dof, double confidence = 0.95);

struct SensitivityOptions {
  /// Also sample: verify() with these options and sampled_sensitivities on. subset gives no
  /// sensitivities and is refused; auto resolves as in verify().
  std::optional<VerifyOptions> sample;
  /// Empty if usable, else the violated constraint ("sample.estimator: ...", or verify()'s own).
  Validation validationError() const;
};

struct SensitivityReport {
  std::vector<ComponentSensitivity> components;  ///< in the order of VerificationSystem::components
  /// With sampling: the estimator used and its confidence, and the figures besides the components.
  std::optional<Estimator> estimator;
  double confidence = 0.95;
  std::vector<FigureSensitivity> figures;
};

/// The sensitivities of every component of the scenario's system, and with options.sample every
/// figure's sampled ones. Throws InputError as the analysis, or for options that fail validationError().
SensitivityReport analyzeSensitivity(const Scenario& scenario, const SensitivityOptions& options = {},
                                     const RunControl& run = {});

/// The report as JSON: {"mmrel_version", "scenario", "arms": [...], "followers": [...]}, each entry
/// {"name", "pf_linear_exact", "sensitivity": [...]} with the keys of a run report's arms[].sensitivity[];
/// with sampling also "estimator", each component's "mc" and sensitivity[].sampled, and "figures": [...]
/// each {"name", "mc", "sensitivity": [{"arm", "input", "sigma", "sigma_unit", "elasticity", "sampled"}]}.
std::string toJson(const SensitivityReport& report, const Scenario& scenario, int indent = 2);

}  // namespace mmrel::mc
