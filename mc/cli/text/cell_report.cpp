#include "cell_report.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "output.hpp"

namespace mmrel::cli {

namespace {

// One figure: the model's value (and FOSM for a follower), the sampled estimate and the verdict.
void cellRow(std::ostream& out, const std::string& figure, const std::string& model, const std::string& fosm,
             const mc::Estimate* sampled, const mc::Verdict* verdict) {
  char line[400];
  std::snprintf(line, sizeof line, "  %-14s %-13s %-13s %-11s %-24s %s\n", figure.c_str(), model.c_str(),
                fosm.c_str(), sampled ? scientific(sampled->p, 4).c_str() : "-",
                sampled ? intervalText(sampled->interval, 3).c_str() : "-",
                verdict ? mc::toString(*verdict) : "-");
  out << line;
}

std::string valueText(double p) {
  return std::isfinite(p) ? scientific(p, 4) : std::string("n/a");
}

// A share in percent: one decimal, or two significant digits below 0.1 % (the probe's noise).
std::string percentText(double share) {
  const double percent = 100.0 * share;
  return (percent >= 0.1 ? fixed(percent, 1) : scientific(percent, 1)) + " %";
}

void printShares(std::ostream& out, const std::string& name, const CellVarianceShare& s) {
  out << "  " << name << "  leader " << percentText(s.leader) << ", itself " << percentText(s.follower);
  if (s.other_followers > 0.0) out << ", other followers " << percentText(s.other_followers);
  for (const auto& [frames, share] : s.touches)
    if (share > 0.0) out << ", touches " << frames << " " << percentText(share);
  if (s.noise > 0.0) out << ", probe noise " << percentText(s.noise);
  if (s.sensor > 0.0) out << ", sensor " << percentText(s.sensor);
  if (s.pose > 0.0) out << ", poses " << percentText(s.pose);
  out << "\n";
}

}  // namespace

void printCell(std::ostream& out, const mc::VerificationReport& report) {
  if (!report.cell) return;
  const mc::CellVerification& cell = *report.cell;
  const CellFirstOrderModel& m = cell.model;
  const mc::CellSampleSummary* sampled = cell.sampled ? &*cell.sampled : nullptr;
  out << "\nCell as built: calibrations recorded by the arms' touches, followers aiming at the leader's "
      << (report.scenario.cell->leader == LeaderPoseSource::kReported ? "reported" : "sensed") << " pose\n";
  char line[400];
  std::snprintf(line, sizeof line, "  %-14s %-13s %-13s %-11s %-24s %s\n", "figure", "model (lin.)",
                "model (fosm)", "sampled",
                sampled ? (fixed(report.options.confidence * 100, 0) + "% CI").c_str() : "", "verdict");
  out << line;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < m.followers.size(); ++i) {
    names.push_back(report.scenario.componentName(m.components[i]));
    cellRow(out, names.back(), valueText(m.followers[i].linear_exact.pf), valueText(m.followers[i].fosm.pf),
            sampled ? &sampled->followers[i] : nullptr, sampled ? &cell.follower_verdicts[i] : nullptr);
  }
  std::size_t pair = 0;
  for (Eigen::Index a = 0; a < m.pair_pf.rows(); ++a)
    for (Eigen::Index b = a + 1; b < m.pair_pf.rows(); ++b, ++pair)
      cellRow(out, "P(" + names[static_cast<std::size_t>(a)] + " " + names[static_cast<std::size_t>(b)] + ")",
              valueText(m.pair_pf(a, b)), "", sampled ? &sampled->pairs[pair] : nullptr,
              sampled ? &cell.pair_verdicts[pair] : nullptr);
  cellRow(out, "parallel", m.parallel_pf ? valueText(*m.parallel_pf) : "n/a", "",
          sampled ? &sampled->parallel : nullptr,
          sampled && cell.parallel_verdict ? &*cell.parallel_verdict : nullptr);
  if (const SystemAnalysis* paper = report.analytic.find(SystemKind::kParallel))
    if (paper->parallel)
      out << "  the paper's parallel interval (idealized cell, Eq. 27): "
          << intervalText(paper->parallel->narrow) << "\n";
  if (!m.parallel_bounds.empty()) {
    std::size_t narrowest = 0;
    for (std::size_t b = 1; b < m.parallel_bounds.size(); ++b)
      if (m.parallel_bounds[b].interval.length() < m.parallel_bounds[narrowest].interval.length())
        narrowest = b;
    out << "  the model's parallel interval (the cell's own marginals and pairs, "
        << m.parallel_bounds[narrowest].name()
        << "): " << intervalText(m.parallel_bounds[narrowest].interval);
    if (sampled) out << ", " << toString(cell.parallel_bound_verdicts[narrowest]);
    out << "\n";
  }
  out << "  what drives each follower's mismatch (shares of tr Cov(m_i)):\n";
  for (std::size_t i = 0; i < m.followers.size(); ++i) printShares(out, names[i], m.shares[i]);
  if (sampled)
    out << "  " << sampled->samples << " cell samples in " << fixed(sampled->seconds, 2)
        << " s; the followers' IK took " << sampled->newton_steps << " Newton steps, " << sampled->closed_form
        << " solves left to the closed form\n";
}

}  // namespace mmrel::cli
