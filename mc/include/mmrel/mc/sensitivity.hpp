#pragma once
// Which tolerance drives each component's failure probability (`mmrel sensitivity`): for every random
// input of every component (an arm at its configuration, a follower at its IK configuration), the
// derivative of the linear-exact Pf with respect to that input's sigma, its elasticity, and the FORM
// importance factor alpha_k^2 at the component's nearest design point; ranked by the elasticity.
#include <optional>
#include <string>
#include <vector>

#include "mmrel/core/arm_reliability.hpp"
#include "mmrel/core/scenario.hpp"

namespace mmrel::mc {

struct RankedInput {
  InputSensitivity analytic;              ///< of the linear-exact Pf (core linearExactSensitivities)
  std::optional<double> form_importance;  ///< alpha_k^2 at the nearest design point; none without one
};

struct ComponentSensitivity {
  std::string name;  ///< the arm's name (a follower's too, as in a run report's followers[])
  bool follower = false;
  int dof = 0;
  double pf_linear_exact = 0.0;
  std::vector<RankedInput> inputs;  ///< inputs with sigma > 0, largest |elasticity| first
};

struct SensitivityReport {
  std::vector<ComponentSensitivity> components;  ///< in the order of VerificationSystem::components
};

/// The sensitivities of every component of the scenario's system. Throws InputError as the analysis.
SensitivityReport analyzeSensitivity(const Scenario& scenario);

/// The report as JSON: {"mmrel_version", "scenario", "arms": [...], "followers": [...]}, each entry
/// {"name", "pf_linear_exact", "sensitivity": [...]} with the keys of a run report's arms[].sensitivity[].
std::string toJson(const SensitivityReport& report, const Scenario& scenario, int indent = 2);

}  // namespace mmrel::mc
