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

void printShares(std::ostream& out, const std::string& name, const CellVarianceShare& s) {
  out << "  " << name << "  leader " << fixed(100 * s.leader, 1) << " %, itself "
      << fixed(100 * s.follower, 1) << " %";
  if (s.other_followers > 0.0) out << ", other followers " << fixed(100 * s.other_followers, 1) << " %";
  for (const auto& [frames, share] : s.touches)
    if (share > 0.0) out << ", touches " << frames << " " << fixed(100 * share, 1) << " %";
  if (s.noise > 0.0) out << ", probe noise " << fixed(100 * s.noise, 2) << " %";
  if (s.sensor > 0.0) out << ", sensor " << fixed(100 * s.sensor, 1) << " %";
  if (s.pose > 0.0) out << ", poses " << fixed(100 * s.pose, 1) << " %";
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
  out << "  what drives each follower's mismatch (shares of tr Cov(m_i)):\n";
  for (std::size_t i = 0; i < m.followers.size(); ++i) printShares(out, names[i], m.shares[i]);
  if (sampled)
    out << "  " << sampled->samples << " cell samples in " << fixed(sampled->seconds, 2)
        << " s; the followers' IK took " << sampled->newton_steps << " Newton steps, " << sampled->closed_form
        << " solves left to the closed form\n";
}

}  // namespace mmrel::cli
