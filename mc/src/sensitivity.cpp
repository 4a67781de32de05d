#include "mmrel/mc/sensitivity.hpp"

#include <algorithm>
#include <cmath>

#include "json_support.hpp"
#include "mmrel/core/system_geometry.hpp"
#include "mmrel/mc/rare_event.hpp"
#include "mmrel/mc/report_json.hpp"
#include "mmrel/mc/system.hpp"

namespace mmrel::mc {

SensitivityReport analyzeSensitivity(const Scenario& scenario) {
  const VerificationSystem system = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(system);
  SensitivityReport report;
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    const Component& component = system.components[c];
    const SampledArm& arm = system.arms[static_cast<std::size_t>(component.arm)];
    const ArmReliability r = analyzeArmReliability(arm.model, arm.random, component.q, system.delta);
    const std::vector<InputSensitivity> sensitivities =
        linearExactSensitivities(r.error, arm.random, system.delta, r.linear_exact.pf);
    ComponentSensitivity out;
    out.name = system.armNameOf(static_cast<int>(c));
    out.follower = system.isFollower(static_cast<int>(c));
    out.dof = arm.model.dof();
    out.pf_linear_exact = r.linear_exact.pf;
    // FORM's standard space holds the same inputs (sigma > 0) in the same stacked order.
    const std::vector<double> importance = forms[c].form.form.importanceFactors();
    for (std::size_t k = 0; k < sensitivities.size(); ++k) {
      RankedInput input{sensitivities[k], std::nullopt};
      if (importance.size() == sensitivities.size()) input.form_importance = importance[k];
      out.inputs.push_back(input);
    }
    std::stable_sort(out.inputs.begin(), out.inputs.end(), [](const RankedInput& a, const RankedInput& b) {
      return std::abs(a.analytic.elasticity) > std::abs(b.analytic.elasticity);
    });
    report.components.push_back(std::move(out));
  }
  return report;
}

namespace json_detail {

json sensitivityDocument(const SensitivityReport& report, const Scenario& scenario) {
  json arms = json::array(), followers = json::array();
  for (const ComponentSensitivity& c : report.components) {
    std::vector<InputSensitivity> analytic;
    for (const RankedInput& input : c.inputs) analytic.push_back(input.analytic);
    json list = sensitivityJson(analytic, c.dof);
    for (std::size_t k = 0; k < c.inputs.size(); ++k) {
      if (c.inputs[k].form_importance) list[k]["form_importance"] = *c.inputs[k].form_importance;
    }
    (c.follower ? followers : arms)
        .push_back({{"name", c.name}, {"pf_linear_exact", c.pf_linear_exact}, {"sensitivity", list}});
  }
  json document = {{"mmrel_version", mmrelVersion()}, {"scenario", scenarioJson(scenario)}, {"arms", arms}};
  if (!followers.empty()) document["followers"] = followers;
  return document;
}

}  // namespace json_detail

std::string toJson(const SensitivityReport& report, const Scenario& scenario, int indent) {
  return json_detail::dumpReport(json_detail::sensitivityDocument(report, scenario), indent);
}

}  // namespace mmrel::mc
