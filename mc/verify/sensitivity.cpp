#include "mmrel/mc/verify/sensitivity.hpp"

#include <algorithm>
#include <cmath>

#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/estimators/rare_event.hpp"
#include "mmrel/mc/io/detail/json_support.hpp"
#include "mmrel/mc/io/report_json.hpp"

namespace mmrel::mc {

namespace {

// Largest |elasticity| first, ties in input order.
template <class T, class Elasticity>
void rankByElasticity(std::vector<T>& inputs, Elasticity elasticity) {
  std::stable_sort(inputs.begin(), inputs.end(),
                   [&](const T& a, const T& b) { return std::abs(elasticity(a)) > std::abs(elasticity(b)); });
}

// verify()'s estimates beside the analytic ones: each component's by input, the other figures ranked by
// their sampled elasticity.
void addSampled(const VerificationReport& sampled, SensitivityReport& report) {
  report.estimator = sampled.estimator;
  report.confidence = sampled.options.confidence;
  for (const FigureVerification& f : sampled.figures) {
    if (f.figure.kind == SystemKind::kComponent) {
      ComponentSensitivity& c =
          report.components[static_cast<std::size_t>(sampled.system.indexOf(f.figure.components[0]))];
      c.estimate = f.estimate;
      for (RankedInput& input : c.inputs)
        for (const SampledSensitivity& s : f.estimate.sensitivities)
          if (s.input == input.analytic.input) input.sampled = s;
      continue;
    }
    FigureSensitivity out{f.figure.name, f.estimate, {}};
    for (const SampledSensitivity& s : f.estimate.sensitivities) {
      const SampledArm& arm = sampled.system.arms[static_cast<std::size_t>(s.arm)];
      const double elasticity = f.estimate.p > 0.0 ? s.sigma * s.dpf_dsigma / f.estimate.p : 0.0;
      out.inputs.push_back({arm.name, arm.model.dof(), s, elasticity});
    }
    rankByElasticity(out.inputs, [](const SampledInput& k) { return k.elasticity; });
    report.figures.push_back(std::move(out));
  }
}

}  // namespace

SampledInUnits inScenarioUnits(const SampledSensitivity& sampled, int dof, double confidence) {
  auto perUnit = [&](double per_radian_or_mm) {
    return mmrel::inScenarioUnits({sampled.input, "", sampled.sigma, per_radian_or_mm, 0.0}, dof);
  };
  const SensitivityInUnits value = perUnit(sampled.dpf_dsigma);
  const Interval i = sensitivityInterval(sampled, confidence);
  return {value.sigma,
          value.dpf_dsigma,
          perUnit(sampled.standard_error).dpf_dsigma,
          {perUnit(i.lower).dpf_dsigma, perUnit(i.upper).dpf_dsigma},
          value.unit};
}

Validation SensitivityOptions::validationError() const {
  if (!sample) return std::nullopt;
  if (sample->estimator == Estimator::kSubsetSimulation)
    return ValidationError{"sample.estimator",
                           "subset simulation gives no sampled sensitivities; use crude, is or auto", ""};
  if (sample->analytic_only) return ValidationError{"sample.analytic_only", "sampling needs it false", ""};
  if (const Validation e = sample->validationError()) return e->within("sample");
  return std::nullopt;
}

SensitivityReport analyzeSensitivity(const Scenario& scenario, const SensitivityOptions& options,
                                     const RunControl& run) {
  throwIfInvalid(options.validationError());
  const VerificationSystem system = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  const std::vector<ComponentFormAnalysis> forms = analyzeComponentForms(system);
  SensitivityReport report;
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    const Component& component = system.components[c];
    const SampledArm& arm = system.arms[static_cast<std::size_t>(component.id.arm)];
    const ArmReliability r = analyzeArmReliability(arm.model, arm.random, component.q, system.delta);
    const std::vector<InputSensitivity> sensitivities =
        linearExactSensitivities(r.error, arm.random, system.delta, r.linear_exact.pf);
    ComponentSensitivity out;
    out.component = component.id;
    out.name = arm.name;
    out.dof = arm.model.dof();
    out.pf_linear_exact = r.linear_exact.pf;
    // FORM's standard space holds the same inputs (sigma > 0) in the same stacked order.
    const std::vector<double> importance = forms[c].form.form.importanceFactors();
    for (std::size_t k = 0; k < sensitivities.size(); ++k) {
      RankedInput input{sensitivities[k], std::nullopt, std::nullopt};
      if (importance.size() == sensitivities.size()) input.form_importance = importance[k];
      out.inputs.push_back(input);
    }
    rankByElasticity(out.inputs, [](const RankedInput& k) { return k.analytic.elasticity; });
    report.components.push_back(std::move(out));
  }
  if (options.sample) {
    VerifyOptions o = *options.sample;
    o.crude.sampled_sensitivities = true;
    addSampled(verify(scenario, o, run), report);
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
      if (c.inputs[k].sampled) list[k]["sampled"] = sampledSensitivityJson(*c.inputs[k].sampled, c.dof);
    }
    json entry = {{"name", c.name}, {"pf_linear_exact", c.pf_linear_exact}, {"sensitivity", list}};
    if (c.estimate) entry["mc"] = briefEstimateJson(*c.estimate);
    (c.component.follower() ? followers : arms).push_back(std::move(entry));
  }
  json document = {{"mmrel_version", mmrelVersion()}, {"scenario", scenarioJson(scenario)}, {"arms", arms}};
  if (!followers.empty()) document["followers"] = followers;
  if (!report.estimator) return document;
  document["estimator"] = toString(*report.estimator);
  json figures = json::array();
  for (const FigureSensitivity& f : report.figures) {
    json list = json::array();
    for (const SampledInput& k : f.inputs) {
      const SampledInUnits u = inScenarioUnits(k.value, k.dof);
      list.push_back({{"arm", k.arm},
                      {"input", randomInputName(k.value.input, k.dof)},
                      {"sigma", u.sigma},
                      {"sigma_unit", u.unit},
                      {"elasticity", k.elasticity},
                      {"sampled", sampledSensitivityJson(k.value, k.dof)}});
    }
    figures.push_back({{"name", f.name}, {"mc", briefEstimateJson(f.estimate)}, {"sensitivity", list}});
  }
  document["figures"] = figures;
  return document;
}

}  // namespace json_detail

std::string toJson(const SensitivityReport& report, const Scenario& scenario, int indent) {
  return json_detail::dumpReport(json_detail::sensitivityDocument(report, scenario), indent);
}

}  // namespace mmrel::mc
