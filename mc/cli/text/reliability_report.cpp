#include "reliability_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "mmrel/mc/io/report_json.hpp"
#include "output.hpp"

namespace mmrel::cli {

namespace {

void printComponents(std::ostream& out, const Scenario& scenario, const SystemAnalysis& a) {
  out << "  arm    E[eps] mm   mu_rho    sigma_rho   fosm beta   fosm Pf       linear-exact Pf   (beta)\n";
  for (const ComponentReliability& c : a.components) {
    const ArmReliability& r = c.reliability;
    char line[256];
    std::snprintf(line, sizeof line, "  %-5s  %9.4f  %9.4f  %9.4f  %10.4f   %.4e    %.4e        (%.4f)\n",
                  scenario.armName(c.component.id).c_str(), r.mean_error_mm, r.fosm.mu_rho, r.fosm.sigma_rho,
                  r.fosm.beta, r.fosm.pf, r.linear_exact.pf, r.linear_exact.beta);
    out << line;
  }
  for (const PairFailure& p : a.pairs) {
    out << "  P(E_" << scenario.armName(p.first) << " E_" << scenario.armName(p.second)
        << ") = " << scientific(p.pf) << "   (rho " << fixed(p.rho, 4) << ", Eq. 28)\n";
  }
}

void printSeries(std::ostream& out, const SeriesBounds& s) {
  out << "  wide   (Eq. 15)            " << intervalText(s.wide) << "\n";
  out << "  narrow (Eq. 17, 18)        " << intervalText(s.narrow) << "   given order\n";
  out << "  narrow, decreasing Pf      " << intervalText(s.narrow_decreasing_pf) << "\n";
  out << "  narrow, best ordering      " << intervalText(s.narrow_best_order)
      << (s.best_order_exhaustive          ? "   (every ordering tried)"
          : s.best_order_stopped_at_budget ? "   (heuristic search, stopped at its budget)"
                                           : "   (heuristic search)")
      << "\n";
  if (!s.note.empty()) out << "  note: " << s.note << "\n";
}

void printParallel(std::ostream& out, const ParallelBounds& b) {
  out << "  wide   (Eq. 26)            " << intervalText(b.wide) << "\n";
  out << "  narrow (Eq. 27)            " << intervalText(b.narrow) << "\n";
  if (b.narrow_upper_is_exact) {
    out << "  two components: P(E) = P_12 = " << scientific(b.exact) << " exactly (the narrow upper bound)\n";
  }
  if (!b.note.empty()) out << "  note: " << b.note << "\n";
}

}  // namespace

void printGeneralSystem(std::ostream& out, const Scenario& scenario, const SystemAnalysis& g) {
  std::vector<std::string> names;
  for (const ComponentId& id : g.system.components) names.push_back(scenario.componentName(id));
  out << "\nSystem \"" << g.system.name << "\" (" << g.system.structure.kindName()
      << "): " << mc::structureDescription(g.system, names) << "\n";
  for (const NamedInterval& n : g.methods) {
    char label[64];
    std::snprintf(label, sizeof label, "  %-12s", n.name());
    out << label << intervalText(n.interval) << "   eta " << fixed(n.eta, 2) << " %"
        << (n.method == BoundMethod::kFirstOrder ? "   (marginals only: the reference of eta)"
            : n.method == BoundMethod::kLp       ? "   (with the pairs)"
                                                 : "   (with the triples)")
        << "\n";
  }
}

void printReliability(std::ostream& out, const Scenario& scenario, const SystemReliability& r) {
  if (const SystemAnalysis* series = r.find(SystemKind::kSeries)) {
    out << "\nSeries system: every arm at its desired configuration (correlation: " << toString(r.rho_source)
        << ")\n";
    printComponents(out, scenario, *series);
    printSeries(out, *series->series);
  }
  if (const SystemAnalysis* parallel = r.find(SystemKind::kParallel)) {
    out << "\nParallel system: the followers at their IK configurations (the leader's Pf is 0)\n";
    printComponents(out, scenario, *parallel);
    printParallel(out, *parallel->parallel);
  }
  if (r.metrics) {
    const ReliabilityMetrics& m = *r.metrics;
    out << "\nMetrics (full precision; Table 5's form from 3-digit lengths in brackets)\n";
    out << "  eta    series " << fixed(m.eta_series.full, 4) << " % (" << fixed(m.eta_series.rounded, 2)
        << ")   parallel " << fixed(m.eta_parallel.full, 4) << " % (" << fixed(m.eta_parallel.rounded, 2)
        << ")\n";
    out << "  lambda wide   " << fixed(m.lambda_wide.full, 4) << " % (" << fixed(m.lambda_wide.rounded, 2)
        << ")   narrow   " << fixed(m.lambda_narrow.full, 4) << " % (" << fixed(m.lambda_narrow.rounded, 2)
        << ")\n";
  }
  if (const SystemAnalysis* general = r.find(SystemKind::kGeneral))
    printGeneralSystem(out, scenario, *general);
}

void printAllBounds(std::ostream& out, const AllBounds& all) {
  out << "Every method (eta: Eq. 32, the interval length's reduction against the wide bounds)\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-22s %-26s %10s   %-26s %10s\n", "method", "series", "eta %",
                "parallel", "eta %");
  out << line;
  std::vector<BoundMethod> methods;
  for (const NamedInterval& n : all.series) methods.push_back(n.method);
  for (const NamedInterval& n : all.parallel) {
    if (std::find(methods.begin(), methods.end(), n.method) == methods.end()) methods.push_back(n.method);
  }
  // The interval and eta of a method, or "-" where the system has no such method.
  auto cell = [](const std::vector<NamedInterval>& list, BoundMethod method) {
    for (const NamedInterval& n : list) {
      if (n.method == method)
        return std::pair<std::string, std::string>(intervalText(n.interval), fixed(n.eta, 4));
    }
    return std::pair<std::string, std::string>(std::string(1, '-'), std::string(1, '-'));
  };
  for (const BoundMethod m : methods) {
    const auto [si, se] = cell(all.series, m);
    const auto [pi, pe] = cell(all.parallel, m);
    std::snprintf(line, sizeof line, "  %-22s %-26s %10s   %-26s %10s\n", toString(m), si.c_str(), se.c_str(),
                  pi.c_str(), pe.c_str());
    out << line;
  }
  out << "  tightest: series " << all.tightestSeries().name() << ", parallel "
      << all.tightestParallel().name() << "\n";
}

void printBounds(std::ostream& out, const BoundsReport& report) {
  const ComponentProbabilities& p = report.probabilities;
  const SeriesBounds& s = report.series;
  const ParallelBounds& b = report.parallel;
  out << "Components: Pf_i = Phi(-beta_i)\n";
  for (Eigen::Index i = 0; i < p.pf.size(); ++i)
    out << "  P_" << i + 1 << " = " << scientific(p.pf[i]) << "\n";
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) {
    for (Eigen::Index j = i + 1; j < p.pf.size(); ++j) {
      out << "  P_" << i + 1 << j + 1 << " = " << scientific(p.pf_pair(i, j)) << "\n";
    }
  }
  out << "Series system\n";
  printSeries(out, s);
  out << "Parallel system\n";
  printParallel(out, b);
  out << "eta: series " << fixed(lengthReductionPercent(s.wide, s.narrow), 4) << " %, parallel "
      << fixed(lengthReductionPercent(b.wide, b.narrow), 4) << " %\n";
  if (report.every_method) printAllBounds(out, *report.every_method);
}

void printPaper(std::ostream& out, const std::vector<PaperValue>& values) {
  out << "Reproducible values (docs/reproduction.md)\n";
  char line[320];
  std::snprintf(line, sizeof line, "  %-14s %-38s %14s %14s %10s  %-12s %s\n", "section", "quantity",
                "printed", "mmrel", "rel diff", "tolerance", "ok");
  out << line;
  int failures = 0;
  for (const PaperValue& v : values) {
    if (!v.reproducible) continue;
    std::snprintf(line, sizeof line, "  %-14s %-38s %14.6g %14.6g %10.2e  %-12s %s\n", v.section.c_str(),
                  v.quantity.c_str(), v.printed, v.computed, v.relative_difference, v.tolerance.c_str(),
                  v.matches ? "yes" : "NO");
    out << line;
    if (!v.matches) ++failures;
  }
  out << "\nMisprints: the paper's value cannot be reproduced (mmrel's value and the reason)\n";
  for (const PaperValue& v : values) {
    if (v.reproducible) continue;
    std::snprintf(line, sizeof line, "  %-14s %-38s printed %-12.6g mmrel %-12.6g\n", v.section.c_str(),
                  v.quantity.c_str(), v.printed, v.computed);
    out << line << "      " << v.reason << "\n";
  }
  out << "\n";
  if (failures == 0) {
    out << "All reproducible values match.\n";
  } else {
    out << failures << " reproducible value(s) do NOT match.\n";
  }
}

namespace {

// A sampled dPf/dsigma in the scenario's units with its interval: "4.3779e-03 [3.96e-03, 4.80e-03]".
std::string sampledText(const mc::SampledSensitivity& s, int dof, double confidence) {
  const mc::SampledInUnits u = mc::inScenarioUnits(s, dof, confidence);
  char text[64];
  std::snprintf(text, sizeof text, "%.4e [%.3e, %.3e]", u.dpf_dsigma, u.interval.lower, u.interval.upper);
  return text;
}

// The figures other than components: their sampled sensitivities, the first kShown by elasticity.
void printSampledFigures(std::ostream& out, const mc::SensitivityReport& report) {
  constexpr std::size_t kShown = 8;
  for (const mc::FigureSensitivity& f : report.figures) {
    char line[200];
    std::snprintf(line, sizeof line, "\n%s  sampled Pf %.4e [%.4e, %.4e]\n", f.name.c_str(), f.estimate.p,
                  f.estimate.interval.lower, f.estimate.interval.upper);
    out << line;
    std::snprintf(line, sizeof line, "  %-6s %-12s %-12s %-42s %11s\n", "arm", "input", "sigma",
                  "sampled dPf/dsigma [interval]", "elasticity");
    out << line;
    for (std::size_t k = 0; k < f.inputs.size() && k < kShown; ++k) {
      const mc::SampledInput& in = f.inputs[k];
      const std::string name = randomInputName(in.value.input, in.dof);
      const mc::SampledInUnits u = mc::inScenarioUnits(in.value, in.dof);
      char sigma[32];
      std::snprintf(sigma, sizeof sigma, "%.4g %s", u.sigma, u.unit);
      std::snprintf(line, sizeof line, "  %-6s %-12s %-12s %-42s %11.4f\n", in.arm.c_str(), name.c_str(),
                    sigma, sampledText(in.value, in.dof, report.confidence).c_str(), in.elasticity);
      out << line;
    }
    if (f.inputs.size() > kShown) out << "  ... " << f.inputs.size() - kShown << " more in the JSON\n";
  }
}

}  // namespace

void printSensitivity(std::ostream& out, const mc::SensitivityReport& report) {
  out << "Which tolerance drives each component's failure probability (linear-exact Pf; ranked by\n"
         "the elasticity (sigma / Pf) dPf/dsigma; FORM's alpha^2 at the nearest design point beside it)\n";
  if (report.estimator) {
    out << "Sampled (" << mc::toString(*report.estimator)
        << "): the score-function dPf/dsigma from the run's own samples, with its "
        << 100.0 * report.confidence
        << " % normal interval;\ncheck: the analytic value inside it (at 95 %, about one input in 20 falls "
           "outside by chance)\n";
  }
  for (const mc::ComponentSensitivity& c : report.components) {
    char line[240];
    std::snprintf(line, sizeof line, "\n%s%s  Pf %.4e", c.name.c_str(),
                  c.component.follower() ? " (follower)" : "", c.pf_linear_exact);
    out << line;
    if (c.estimate) {
      std::snprintf(line, sizeof line, "   sampled %.4e [%.4e, %.4e]", c.estimate->p,
                    c.estimate->interval.lower, c.estimate->interval.upper);
      out << line;
    }
    std::snprintf(line, sizeof line, "\n  %-12s %-12s %-18s %11s %12s", "input", "sigma", "dPf/dsigma",
                  "elasticity", "FORM alpha^2");
    out << line << (c.estimate ? "  sampled dPf/dsigma [interval]               check\n" : "\n");
    for (const mc::RankedInput& input : c.inputs) {
      const InputSensitivity& k = input.analytic;
      const SensitivityInUnits u = inScenarioUnits(k, c.dof);
      char sigma[32], derivative[32], importance[32] = "-";
      std::snprintf(sigma, sizeof sigma, "%.4g %s", u.sigma, u.unit);
      std::snprintf(derivative, sizeof derivative, "%.4e /%s", u.dpf_dsigma, u.unit);
      if (input.form_importance) std::snprintf(importance, sizeof importance, "%.4f", *input.form_importance);
      std::snprintf(line, sizeof line, "  %-12s %-12s %-18s %11.4f %12s", k.name.c_str(), sigma, derivative,
                    k.elasticity, importance);
      out << line;
      if (input.sampled) {
        const mc::Verdict check = mc::verdictOf(*input.sampled, k.dpf_dsigma, report.confidence);
        std::snprintf(line, sizeof line, "  %-42s %s",
                      sampledText(*input.sampled, c.dof, report.confidence).c_str(), mc::toString(check));
        out << line;
      }
      out << "\n";
    }
  }
  printSampledFigures(out, report);
}

void printDesign(std::ostream& out, const mc::DesignResult& d) {
  char line[240];
  std::snprintf(line, sizeof line,
                "\nDesign: the largest scale s of the %s with P(%s) <= %.3e under the first-order model\n"
                "  s = %.6f   model P at s %.6e (at s = 1: %.6e; %d evaluations)\n",
                d.options.scope == mc::ToleranceScope::kClearances ? "clearance sigmas"
                                                                   : "sigmas (links and clearances)",
                d.options.figure.c_str(), d.options.target_pf, d.scale, d.pf_linear_exact, d.pf_at_unit_scale,
                d.evaluations);
  out << line;
  if (!d.mc) return;
  const mc::FigureVerification* f = d.mc->figure(d.options.figure);
  if (f == nullptr) return;
  std::snprintf(line, sizeof line, "  sampled at s (%s): %.6e [%.6e, %.6e]   against the model value: %s\n",
                mc::toString(f->estimate.estimator), f->estimate.p, f->estimate.interval.lower,
                f->estimate.interval.upper,
                mc::toString(mc::verdictOf(f->estimate, Interval{d.pf_linear_exact, d.pf_linear_exact})));
  out << line;
}

}  // namespace mmrel::cli
