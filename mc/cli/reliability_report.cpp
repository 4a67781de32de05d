#include "reliability_report.hpp"

#include <cmath>
#include <cstdio>

#include "output.hpp"

namespace mmrel::cli {

using nlohmann::json;

namespace {

json estimateJson(const ReliabilityEstimate& e) {
  return {{"mu_rho", e.mu_rho}, {"sigma_rho", e.sigma_rho}, {"beta", e.beta}, {"pf", e.pf}};
}

json componentJson(const ComponentReliability& c) {
  const ArmReliability& r = c.reliability;
  return {{"name", c.name},
          {"q", degreesJson(c.q)},
          {"mean_error_mm", r.mean_error_mm},
          {"error_covariance_eigenvalues_mm2",
           {r.error.eigenvalues[0], r.error.eigenvalues[1], r.error.eigenvalues[2]}},
          {"fosm", estimateJson(r.fosm)},
          {"linear_exact", estimateJson(r.linear_exact)}};
}

json pairsJson(const SystemAnalysis& a) {
  json pairs = json::array();
  for (const PairFailure& p : a.pairs) {
    pairs.push_back({{"arms",
                      {a.components[static_cast<std::size_t>(p.first)].name,
                       a.components[static_cast<std::size_t>(p.second)].name}},
                     {"rho", p.rho},
                     {"pf", p.pf}});
  }
  return pairs;
}

// Merges per-component reliability into the existing arms[] / followers[] entries by name.
void mergeComponents(json& list, const SystemAnalysis& a) {
  if (!list.is_array()) list = json::array();
  for (const ComponentReliability& c : a.components) {
    json entry = componentJson(c);
    bool merged = false;
    for (json& existing : list) {
      if (existing.value("name", "") == c.name) {
        for (auto& item : entry.items()) {
          if (item.key() != "q" || !existing.contains("q")) existing[item.key()] = item.value();
        }
        existing["q_analysed"] = entry["q"];
        merged = true;
      }
    }
    if (!merged) list.push_back(entry);
  }
}

void printComponents(std::ostream& out, const SystemAnalysis& a) {
  out << "  arm    E[eps] mm   mu_rho    sigma_rho   fosm beta   fosm Pf       linear-exact Pf   (beta)\n";
  for (const ComponentReliability& c : a.components) {
    const ArmReliability& r = c.reliability;
    char line[256];
    std::snprintf(line, sizeof line, "  %-5s  %9.4f  %9.4f  %9.4f  %10.4f   %.4e    %.4e        (%.4f)\n",
                  c.name.c_str(), r.mean_error_mm, r.fosm.mu_rho, r.fosm.sigma_rho, r.fosm.beta, r.fosm.pf,
                  r.linear_exact.pf, r.linear_exact.beta);
    out << line;
  }
  for (const PairFailure& p : a.pairs) {
    out << "  P(E_" << a.components[static_cast<std::size_t>(p.first)].name << " E_"
        << a.components[static_cast<std::size_t>(p.second)].name << ") = " << scientific(p.pf) << "   (rho "
        << fixed(p.rho, 4) << ", Eq. 28)\n";
  }
}

void printSeries(std::ostream& out, const SeriesBounds& s) {
  out << "  wide   (Eq. 15)            " << intervalText(s.wide) << "\n";
  out << "  narrow (Eq. 17, 18)        " << intervalText(s.narrow) << "   given order\n";
  out << "  narrow, decreasing Pf      " << intervalText(s.narrow_best_order) << "\n";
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

json intervalJson(const Interval& i) {
  return json::array({i.lower, i.upper});
}

json seriesJson(const SeriesBounds& s) {
  json order = json::array();
  for (int i : s.best_order) order.push_back(i);
  json j = {{"wide", intervalJson(s.wide)},
            {"narrow", intervalJson(s.narrow)},
            {"narrow_best_order", intervalJson(s.narrow_best_order)},
            {"best_order", order},
            {"wide_uses_product", s.wide_uses_product}};
  if (!s.note.empty()) j["note"] = s.note;
  return j;
}

json parallelJson(const ParallelBounds& b) {
  json j = {{"wide", intervalJson(b.wide)},
            {"narrow", intervalJson(b.narrow)},
            {"lower_uses_product", b.lower_uses_product},
            {"narrow_upper_is_exact", b.narrow_upper_is_exact}};
  if (b.narrow_upper_is_exact) j["exact"] = b.exact;
  if (!b.note.empty()) j["note"] = b.note;
  return j;
}

void addReliabilityJson(json& report, const SystemReliability& r) {
  mergeComponents(report["arms"], r.series_system);
  report["correlation"] = {{"source", r.rho_source}};
  report["pairs"] = pairsJson(r.series_system);
  report["series"] = seriesJson(r.series);
  if (r.parallel_system) {
    mergeComponents(report["followers"], *r.parallel_system);
    report["follower_pairs"] = pairsJson(*r.parallel_system);
    report["parallel"] = parallelJson(*r.parallel);
  }
  if (r.metrics) {
    const ReliabilityMetrics& m = *r.metrics;
    report["metrics"] = {
        {"eta", {{"series", m.eta_series.full}, {"parallel", m.eta_parallel.full}}},
        {"lambda", {{"wide", m.lambda_wide.full}, {"narrow", m.lambda_narrow.full}}},
        {"eta_rounded", {{"series", m.eta_series.rounded}, {"parallel", m.eta_parallel.rounded}}},
        {"lambda_rounded", {{"wide", m.lambda_wide.rounded}, {"narrow", m.lambda_narrow.rounded}}}};
  }
}

void printReliability(std::ostream& out, const SystemReliability& r) {
  out << "\nSeries system: every arm at its desired configuration (correlation: " << r.rho_source << ")\n";
  printComponents(out, r.series_system);
  printSeries(out, r.series);
  if (r.parallel_system) {
    out << "\nParallel system: the followers at their IK configurations (the leader's Pf is 0)\n";
    printComponents(out, *r.parallel_system);
    printParallel(out, *r.parallel);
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
}

json boundsJson(const ComponentProbabilities& p, const SeriesBounds& s, const ParallelBounds& b) {
  json pf = json::array(), pair = json::array();
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) {
    pf.push_back(p.pf[i]);
    json row = json::array();
    for (Eigen::Index j = 0; j < p.pf.size(); ++j) row.push_back(p.pf_pair(i, j));
    pair.push_back(row);
  }
  return {{"pf", pf},
          {"pf_pair", pair},
          {"series", seriesJson(s)},
          {"parallel", parallelJson(b)},
          {"metrics",
           {{"eta",
             {{"series", lengthReductionPercent(s.wide, s.narrow)},
              {"parallel", lengthReductionPercent(b.wide, b.narrow)}}}}}};
}

void printBounds(std::ostream& out, const ComponentProbabilities& p, const SeriesBounds& s,
                 const ParallelBounds& b) {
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
}

json paperJson(const std::vector<PaperValue>& values) {
  json list = json::array();
  for (const PaperValue& v : values) {
    json e = {{"section", v.section},
              {"quantity", v.quantity},
              {"printed", v.printed},
              {"computed", v.computed},
              {"relative_difference", v.relative_difference},
              {"reproducible", v.reproducible}};
    if (v.reproducible) {
      e["matches"] = v.matches;
      e["tolerance"] = v.tolerance;
    } else {
      e["reason"] = v.reason;
    }
    list.push_back(e);
  }
  return {{"values", list}, {"all_reproducible_match", allReproducibleMatch(values)}};
}

void printPaper(std::ostream& out, const std::vector<PaperValue>& values) {
  out << "Reproducible values (REPRODUCTION.md)\n";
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
  out << "\n"
      << (failures == 0 ? "All reproducible values match."
                        : std::to_string(failures) + " reproducible value(s) do NOT match.")
      << "\n";
}

}  // namespace mmrel::cli
