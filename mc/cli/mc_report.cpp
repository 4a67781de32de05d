#include "mc_report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "output.hpp"
#include "reliability_report.hpp"

namespace mmrel::cli {

using nlohmann::json;

namespace {

std::string intervalText3(const Interval& i) {
  return intervalText(i, 3);
}

// A point value checked against the estimate's interval: inside when the interval contains it.
mc::Verdict pointVerdict(double analytic, const Interval& ci) {
  return ci.contains(analytic) ? mc::Verdict::kInside : mc::Verdict::kOutside;
}

json estimateJson(const mc::ProportionEstimate& e) {
  // At p = 0 the CoV is infinite, which the JSON writer emits as null like every non-finite number.
  const double cov = e.p > 0.0 ? e.standard_error / e.p : std::numeric_limits<double>::infinity();
  return {{"estimator", "crude"},
          {"cov", cov},
          {"ess", e.samples},
          {"p", e.p},
          {"pf", e.p},
          {"failures", e.failures},
          {"samples", e.samples},
          {"standard_error", e.standard_error},
          {"ci", intervalJson(e.clopper_pearson)},
          {"wilson", intervalJson(e.wilson)},
          {"confidence", e.confidence}};
}

json componentMc(const mc::ComponentEstimate& c) {
  json j = estimateJson(c.pf);
  j["mean_g"] = c.mean_g;
  j["sd_g"] = c.sd_g;
  return j;
}

// Adds .mc and .verdict to the entries of `list` (arms[] or followers[]) from the sampled components.
void mergeComponents(json& list, const SystemAnalysis& analytic, const std::vector<int>& indices,
                     const mc::SamplerSummary& summary) {
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const mc::ComponentEstimate& e = summary.components[static_cast<std::size_t>(indices[k])];
    const ArmReliability& r = analytic.components[k].reliability;
    json& entry = list[k];
    entry["mc"] = componentMc(e);
    entry["verdict"] = {
        {"fosm", mc::toString(pointVerdict(r.fosm.pf, e.pf.clopper_pearson))},
        {"linear_exact", mc::toString(pointVerdict(r.linear_exact.pf, e.pf.clopper_pearson))}};
  }
}

void mergePairs(json& list, const SystemAnalysis& analytic, const std::vector<int>& indices,
                const mc::VerificationSystem& system, const mc::SamplerSummary& summary) {
  for (std::size_t k = 0; k < analytic.pairs.size(); ++k) {
    const int a = indices[static_cast<std::size_t>(analytic.pairs[k].first)];
    const int b = indices[static_cast<std::size_t>(analytic.pairs[k].second)];
    for (std::size_t p = 0; p < system.pairs.size(); ++p) {
      if (system.pairs[p].first != a || system.pairs[p].second != b) continue;
      const mc::PairEstimate& e = summary.pairs[p];
      json mc = estimateJson(e.pf);
      mc["rho_implied"] = e.rho_implied;
      mc["g_correlation"] = e.g_correlation;
      list[k]["mc"] = mc;
      list[k]["verdict"] = mc::toString(pointVerdict(analytic.pairs[k].pf, e.pf.clopper_pearson));
    }
  }
}

void row(std::ostream& out, const std::string& quantity, const std::string& analytic,
         const mc::ProportionEstimate& e, mc::Verdict verdict) {
  char line[400];
  std::snprintf(line, sizeof line, "  %-32s %-28s %-11s %-24s %s\n", quantity.c_str(), analytic.c_str(),
                scientific(e.p, 4).c_str(), intervalText3(e.clopper_pearson).c_str(), mc::toString(verdict));
  out << line;
}

void header(std::ostream& out, double confidence) {
  char line[300];
  std::snprintf(line, sizeof line, "  %-32s %-28s %-11s %-24s %s\n", "quantity", "analytic", "sampled",
                (fixed(confidence * 100, 0) + "% CI (Clopper-Pearson)").c_str(), "verdict");
  out << line;
}

void componentRows(std::ostream& out, const SystemAnalysis& analytic, const std::vector<int>& indices,
                   const mc::SamplerSummary& summary) {
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const mc::ComponentEstimate& e = summary.components[static_cast<std::size_t>(indices[k])];
    const ArmReliability& r = analytic.components[k].reliability;
    row(out, e.name + " Pf, fosm", scientific(r.fosm.pf, 4), e.pf,
        pointVerdict(r.fosm.pf, e.pf.clopper_pearson));
    row(out, e.name + " Pf, linear-exact", scientific(r.linear_exact.pf, 4), e.pf,
        pointVerdict(r.linear_exact.pf, e.pf.clopper_pearson));
  }
}

void pairRows(std::ostream& out, const SystemAnalysis& analytic, const std::vector<int>& indices,
              const mc::VerificationSystem& system, const mc::SamplerSummary& summary) {
  for (const PairFailure& pf : analytic.pairs) {
    const int a = indices[static_cast<std::size_t>(pf.first)],
              b = indices[static_cast<std::size_t>(pf.second)];
    for (std::size_t p = 0; p < system.pairs.size(); ++p) {
      if (system.pairs[p].first != a || system.pairs[p].second != b) continue;
      const mc::PairEstimate& e = summary.pairs[p];
      row(out,
          std::string("P(E_") + system.components[static_cast<std::size_t>(a)].name + " E_" +
              system.components[static_cast<std::size_t>(b)].name + ")",
          scientific(pf.pf, 4) + " (rho " + fixed(pf.rho, 2) + ")", e.pf,
          pointVerdict(pf.pf, e.pf.clopper_pearson));
      out << "      sampled: rho implied by Phi2 "
          << (std::isnan(e.rho_implied) ? "n/a" : fixed(e.rho_implied, 4)) << ", correlation of g "
          << (std::isnan(e.g_correlation) ? "n/a" : fixed(e.g_correlation, 4)) << "\n";
    }
  }
}

}  // namespace

void addMonteCarloJson(json& report, const SystemReliability& analytic, const mc::VerificationSystem& system,
                       const mc::SamplerSummary& summary) {
  mergeComponents(report["arms"], analytic.series_system, system.series, summary);
  mergePairs(report["pairs"], analytic.series_system, system.series, system, summary);
  report["series"]["mc"] = estimateJson(summary.series);
  json series_verdicts = json::object();
  for (const NamedInterval& n : analytic.series_methods) {
    series_verdicts[n.method] = mc::toString(mc::verdictOf(summary.series.clopper_pearson, n.interval));
  }
  report["series"]["verdict"] = series_verdicts;
  if (summary.has_parallel && analytic.parallel_system) {
    mergeComponents(report["followers"], *analytic.parallel_system, system.parallel, summary);
    mergePairs(report["follower_pairs"], *analytic.parallel_system, system.parallel, system, summary);
    report["parallel"]["mc"] = estimateJson(summary.parallel);
    json parallel_verdicts = json::object();
    for (const NamedInterval& n : analytic.parallel_methods) {
      parallel_verdicts[n.method] = mc::toString(mc::verdictOf(summary.parallel.clopper_pearson, n.interval));
    }
    report["parallel"]["verdict"] = parallel_verdicts;
  }
  if (summary.has_general && analytic.general_system) {
    report["system"]["mc"] = estimateJson(summary.general);
    json verdicts = json::object();
    for (const NamedInterval& n : analytic.general_system->methods) {
      verdicts[n.method] = mc::toString(mc::verdictOf(summary.general.clopper_pearson, n.interval));
    }
    report["system"]["verdict"] = verdicts;
  }
  report["correlation"]["assumed_by_bounds"] = analytic.rho_source;
  report["correlation"]["sampled_input_coupling"] = system.input_coupling;
  report["run"] = {{"samples", summary.samples},
                   {"samples_requested", summary.options.samples},
                   {"seed", summary.options.seed},
                   {"threads_given", summary.threads_given},
                   {"threads_used", summary.threads_used},
                   {"block_size", summary.options.block_size},
                   {"blocks", summary.blocks},
                   {"confidence", summary.options.confidence},
                   {"stop_reason", summary.stop_reason},
                   {"target_quantity", summary.target_quantity},
                   {"target_rel_halfwidth", summary.options.target_rel_halfwidth},
                   {"seconds", summary.seconds},
                   {"samples_per_second", summary.samples_per_second},
                   {"arm_samples_per_second", summary.arm_samples_per_second}};
}

void printMonteCarlo(std::ostream& out, const SystemReliability& analytic,
                     const mc::VerificationSystem& system, const mc::SamplerSummary& summary) {
  out << "\nMonte Carlo verification: " << summary.samples << " samples, seed " << summary.options.seed
      << ", " << summary.threads_used << " thread(s), " << fixed(summary.seconds, 2) << " s ("
      << scientific(summary.arm_samples_per_second, 3) << " arm-samples/s)"
      << (summary.stop_reason == "target" ? ", stopped at the target half-width" : "") << "\n";
  out << "  sampled model: exact nonlinear forward kinematics; input coupling c = " << system.input_coupling
      << "; the bounds assume rho: " << analytic.rho_source << "\n";
  out << "  verdicts: inside = the confidence interval lies within the analytic interval (for a single "
         "value: the\n"
         "  interval contains it), outside = disjoint, undecided = overlapping\n";
  out << "\nSeries system\n";
  header(out, summary.options.confidence);
  componentRows(out, analytic.series_system, system.series, summary);
  pairRows(out, analytic.series_system, system.series, system, summary);
  for (const NamedInterval& n : analytic.series_methods) {
    row(out, std::string("P(series), ") + n.method, intervalText3(n.interval), summary.series,
        mc::verdictOf(summary.series.clopper_pearson, n.interval));
  }
  if (summary.has_parallel && analytic.parallel_system) {
    out << "\nParallel system (followers)\n";
    header(out, summary.options.confidence);
    componentRows(out, *analytic.parallel_system, system.parallel, summary);
    pairRows(out, *analytic.parallel_system, system.parallel, system, summary);
    for (const NamedInterval& n : analytic.parallel_methods) {
      row(out, std::string("P(parallel), ") + n.method, intervalText3(n.interval), summary.parallel,
          mc::verdictOf(summary.parallel.clopper_pearson, n.interval));
    }
  }
  if (summary.has_general && analytic.general_system) {
    out << "\nSystem \"" << analytic.general_system->name << "\" ("
        << analytic.general_system->structure.kindName() << ")\n";
    header(out, summary.options.confidence);
    for (const NamedInterval& n : analytic.general_system->methods) {
      row(out, std::string("P(system), ") + n.method, intervalText3(n.interval), summary.general,
          mc::verdictOf(summary.general.clopper_pearson, n.interval));
    }
  }
}

}  // namespace mmrel::cli
