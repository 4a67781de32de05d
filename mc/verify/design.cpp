#include "mmrel/mc/verify/design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/tools/roots.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/mc/io/detail/json_support.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"

namespace mmrel::mc {

Validation DesignOptions::validationError() const {
  static_assert(kMinDesignTargetPf == 1e-30, "the message below names the least target");
  if (!(target_pf >= kMinDesignTargetPf && target_pf < 1.0))
    return ValidationError{"target_pf",
                           "must lie in [1e-30, 1) (the first-order model's integrals below it take minutes)",
                           formatValue(target_pf)};
  if (figure.empty())
    return ValidationError{"figure", "must name series, parallel, system or a component", ""};
  if (verify) {
    if (const Validation e = verify_options.validationError()) return e->within("verify_options");
  }
  return std::nullopt;
}

Scenario withScaledTolerances(const Scenario& scenario, double s, ToleranceScope scope) {
  Scenario scaled = scenario;
  for (auto& [name, robot] : scaled.robots) {
    robot.random.sigma_clearance *= s;
    if (scope == ToleranceScope::kAll) {
      robot.random.sigma_a *= s;
      robot.random.sigma_d *= s;
    }
  }
  return scaled;
}

namespace {

double tightestUpper(const std::vector<NamedInterval>& methods, const std::string& figure) {
  double upper = std::numeric_limits<double>::infinity();
  for (const NamedInterval& n : methods) upper = std::min(upper, n.interval.upper);
  if (!std::isfinite(upper))
    throw InputError("design figure \"" + figure + "\": the first-order model gives it no interval");
  return upper;
}

// The figure's probability under the first-order model (DesignResult::pf_linear_exact).
double modelProbability(const Scenario& scenario, const SystemGeometry& geometry, const std::string& figure) {
  const std::optional<System> named = figureNamed(makeVerificationSystem(scenario, geometry), figure);
  if (!named) {
    if (figure == "parallel") throw InputError("design figure \"parallel\": the scenario has no followers");
    if (figure == "system") throw InputError("design figure \"system\": the scenario has no general system");
    throw InputError("design figure \"" + figure +
                     "\": not series, parallel, system or a component of the scenario");
  }
  AnalysisOptions probabilities_only;
  probabilities_only.sensitivities = false;
  const SystemReliability r = analyzeSystemReliability(scenario, geometry, probabilities_only);
  if (named->kind == SystemKind::kComponent) {
    const SystemAnalysis* host = r.hostOf(named->components[0]);
    return host->component(named->components[0])->reliability.linear_exact.pf;
  }
  return tightestUpper(r.find(named->kind)->model.methods, figure);
}

}  // namespace

DesignResult designToleranceScale(const Scenario& scenario, const DesignOptions& options,
                                  const RunControl& run) {
  if (const Validation e = options.validationError()) throw InputError(e->within("design"));
  const SystemGeometry geometry = computeSystemGeometry(scenario);  // sigmas do not move the geometry
  DesignResult d;
  d.options = options;
  double last_pf = 0.0;  // the model's probability at the last scale tried
  auto pfAt = [&](double s) {
    ++d.evaluations;
    return last_pf =
               modelProbability(withScaledTolerances(scenario, s, options.scope), geometry, options.figure);
  };
  // log P - log target increases with s: bracket by factors of 2 from s = 1, then a bracketed root. A
  // probability that underflows to 0 counts as the least double, so that the residual stays finite.
  auto residual = [&](double s) {
    return std::log(std::max(pfAt(s), std::numeric_limits<double>::denorm_min())) -
           std::log(options.target_pf);
  };
  double lo = 1.0, hi = 1.0, f_lo = residual(1.0), f_hi = f_lo;
  d.pf_at_unit_scale = last_pf;
  while (f_lo > 0.0) {
    hi = lo;
    f_hi = f_lo;
    lo /= 2.0;
    if (lo < 1e-6) {
      throw InputError("design: target_pf " + formatValue(options.target_pf) +
                       " is out of reach: at scale 1e-6 of the " + toString(options.scope) +
                       " sigmas the model's P(" + options.figure + ") is still " + formatValue(last_pf) +
                       (options.scope == ToleranceScope::kClearances
                            ? " (the link sigmas alone; try --tolerances all)"
                            : ""));
    }
    f_lo = residual(lo);
  }
  while (f_hi < 0.0) {
    lo = hi;
    f_lo = f_hi;
    hi *= 2.0;
    if (hi > 1e6)
      throw InputError("design: target_pf " + formatValue(options.target_pf) + " needs a scale above 1e6");
    f_hi = residual(hi);
  }
  std::uintmax_t iterations = 100;
  const auto [a, b] = boost::math::tools::toms748_solve(
      residual, lo, hi, f_lo, f_hi, [](double x, double y) { return std::abs(y - x) <= 1e-10 * std::abs(x); },
      iterations);
  d.scale = 0.5 * (a + b);
  d.scaled = withScaledTolerances(scenario, d.scale, options.scope);
  d.pf_linear_exact = pfAt(d.scale);
  if (options.verify) d.mc = verify(d.scaled, options.verify_options, run);
  return d;
}

namespace {

json_detail::json designJson(const DesignResult& d) {
  using json_detail::json;
  json design = {{"target_pf", d.options.target_pf},
                 {"figure", d.options.figure},
                 {"tolerances", toString(d.options.scope)},
                 {"scale", d.scale},
                 {"pf_linear_exact", d.pf_linear_exact},
                 {"pf_at_unit_scale", d.pf_at_unit_scale},
                 {"evaluations", d.evaluations}};
  if (d.mc) {
    const FigureVerification* f = d.mc->figure(d.options.figure);
    if (f != nullptr) {
      const Interval model{d.pf_linear_exact, d.pf_linear_exact};
      design["mc"] = {
          {"pf", f->estimate.p},
          {"ci", json_detail::intervalJson(f->estimate.interval)},
          {"estimator", toString(f->estimate.estimator)},
          {"target_verdict", toString(verdictOf(f->estimate, Interval{0.0, d.options.target_pf}))},
          {"verdict", toString(verdictOf(f->estimate, model))}};
    }
  }
  return design;
}

}  // namespace

std::string toJson(const DesignResult& d, int indent) {
  return json_detail::dumpReport(json_detail::json{{"design", designJson(d)}}, indent);
}

std::string toJson(const SensitivityReport& report, const Scenario& scenario, const DesignResult& design,
                   int indent) {
  json_detail::json document = json_detail::sensitivityDocument(report, scenario);
  document["design"] = designJson(design);
  return json_detail::dumpReport(document, indent);
}

}  // namespace mmrel::mc
