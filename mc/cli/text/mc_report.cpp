#include "mc_report.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <string>

#include "output.hpp"

namespace mmrel::cli {

namespace {

using mc::AnalyticCheck;
using mc::FigureVerification;

void row(std::ostream& out, const std::string& quantity, const std::string& analytic, const mc::Estimate& e,
         mc::Verdict verdict) {
  char line[400];
  std::snprintf(line, sizeof line, "  %-32s %-28s %-11s %-24s %s\n", quantity.c_str(), analytic.c_str(),
                scientific(e.p, 4).c_str(), intervalText(e.interval, 3).c_str(), mc::toString(verdict));
  out << line;
}

void header(std::ostream& out, double confidence) {
  char line[300];
  std::snprintf(line, sizeof line, "  %-32s %-28s %-11s %-24s %s\n", "quantity", "analytic", "sampled",
                (confidenceText(confidence) + " CI").c_str(), "verdict");
  out << line;
}

std::string componentName(const mc::VerificationReport& r, const ComponentId& id) {
  return r.system.nameOf(id);
}

void figureRows(std::ostream& out, const mc::VerificationReport& r, const FigureVerification& f,
                const std::string& system_label) {
  switch (f.figure.kind) {
    case SystemKind::kComponent: {
      const std::string name = componentName(r, f.figure.components[0]);
      for (const AnalyticCheck& c : f.checks) {
        row(out, name + (c.method == mc::CheckMethod::kFosm ? " Pf, fosm" : " Pf, linear-exact"),
            scientific(c.value.lower, 4), f.estimate, c.verdict);
      }
      break;
    }
    case SystemKind::kPair: {
      for (const AnalyticCheck& c : f.checks) {
        const bool model = c.basis == mc::CheckBasis::kFirstOrderModel;
        row(out,
            "P(E_" + componentName(r, f.figure.components[0]) + " E_" +
                componentName(r, f.figure.components[1]) + ")" + (model ? ", model" : ""),
            scientific(c.value.lower, 4) + (model ? "" : " (rho " + fixed(f.rho_assumed, 2) + ")"),
            f.estimate, c.verdict);
      }
      const mc::CrudeDetail& d = *f.estimate.crude();
      out << "      sampled: rho implied by Phi2 "
          << (std::isnan(d.rho_implied) ? "n/a" : fixed(d.rho_implied, 4)) << ", correlation of g "
          << (std::isnan(d.g_correlation) ? "n/a" : fixed(d.g_correlation, 4)) << "\n";
      break;
    }
    default:
      for (const AnalyticCheck& c : f.checks)
        row(out, "P(" + system_label + "), " + c.label(), intervalText(c.value, 3), f.estimate, c.verdict);
  }
}

// One table: the figures of the series system (arms at their desired configurations), of the
// parallel system (the followers), or the general system.
void table(std::ostream& out, const mc::VerificationReport& r, bool followers, SystemKind system_kind,
           const std::string& system_label) {
  header(out, r.multiple_testing.per_check_confidence);
  for (const FigureVerification& f : r.figures) {
    const bool member = f.figure.kind == SystemKind::kComponent || f.figure.kind == SystemKind::kPair;
    if (member && system_kind != SystemKind::kGeneral && f.figure.components[0].follower() == followers)
      figureRows(out, r, f, system_label);
  }
  for (const FigureVerification& f : r.figures) {
    if (f.figure.kind == system_kind) figureRows(out, r, f, system_label);
  }
}

void printVerdictLegend(std::ostream& out, const mc::VerificationReport& r) {
  const mc::MultipleTestingSummary& m = r.multiple_testing;
  out << "  verdicts at " << confidenceText(m.confidence)
      << (m.method == mc::MultipleTesting::kSidak
              ? " for the whole report (Sidak over its " + std::to_string(m.intervals) +
                    " checked intervals, each at " + confidenceText(m.per_check_confidence) + ")"
              : " for each check (--per-check-confidence: of the report's " + std::to_string(m.intervals) +
                    " checked intervals, about " +
                    fixed((1.0 - m.confidence) * static_cast<double>(m.intervals), 1) + " miss by chance)")
      << ":\n"
         "  outside = the interval excludes the analytic value or interval; inside = it contains the\n"
         "  value, or lies within the interval; undecided = it overlaps an end of the interval (more\n"
         "  samples narrow it), or there is no reliable estimate\n";
}

}  // namespace

void printMonteCarlo(std::ostream& out, const mc::VerificationReport& r) {
  const mc::SamplerSummary& summary = *r.crude;
  out << "\nMonte Carlo verification: " << summary.samples << " samples, seed " << summary.seed << ", "
      << (summary.spread.ranks > 1 ? std::to_string(summary.spread.ranks) + " ranks x " : "")
      << summary.threads_used << " thread(s), " << fixed(summary.seconds, 2) << " s ("
      << scientific(summary.arm_samples_per_second, 3) << " arm-samples/s)"
      << (summary.stop_reason == mc::StopReason::kTarget        ? ", stopped at the target half-width"
          : summary.stop_reason == mc::StopReason::kInterrupted ? ", interrupted: a partial report"
                                                                : "")
      << "\n";
  out << "  sampled model: "
      << (r.system.sampled_model == mc::SampledModel::kLinear
              ? "the first-order error model e = J u (--sampled-model linear)"
              : "exact nonlinear forward kinematics")
      << "; input coupling c = " << r.system.input_coupling
      << "; the bounds assume rho: " << toString(r.analytic.rho_source)
      << "; intervals: Clopper-Pearson (exact)\n";
  printVerdictLegend(out, r);
  out << "\nSeries system\n";
  table(out, r, /*followers=*/false, SystemKind::kSeries, "series");
  if (r.analytic.find(SystemKind::kParallel) != nullptr && r.system.find(SystemKind::kParallel) != nullptr) {
    out << "\nParallel system (followers)\n";
    table(out, r, /*followers=*/true, SystemKind::kParallel, "parallel");
  }
  const SystemAnalysis* general = r.analytic.find(SystemKind::kGeneral);
  if (general != nullptr && r.system.find(SystemKind::kGeneral) != nullptr) {
    out << "\nSystem \"" << general->system.name << "\" (" << general->system.structure.kindName() << ")\n";
    table(out, r, /*followers=*/false, SystemKind::kGeneral, "system");
  }
}

void printVerdictSummary(std::ostream& out, const mc::VerificationReport& r) {
  const mc::MultipleTestingSummary& m = r.multiple_testing;
  if (r.options.analytic_only) return;
  out << "\nVerdicts (" << confidenceText(m.confidence)
      << (m.method == mc::MultipleTesting::kSidak ? " family-wise" : " per check") << "):";
  const char* separator = " ";
  for (const Named<mc::CheckBasis>& basis : nameTable(mc::CheckBasis{})) {
    const std::size_t inside = m.count(basis.value, mc::Verdict::kInside),
                      outside = m.count(basis.value, mc::Verdict::kOutside),
                      undecided = m.count(basis.value, mc::Verdict::kUndecided);
    if (inside + outside + undecided == 0) continue;
    out << separator
        << (basis.value == mc::CheckBasis::kPaper             ? "the paper's"
            : basis.value == mc::CheckBasis::kFirstOrderModel ? "the model's"
                                                              : "the estimate's")
        << " " << inside << " inside, " << outside << " outside, " << undecided << " undecided";
    separator = "; ";
  }
  out << "\n";
}

void printForm(std::ostream& out, const mc::VerificationReport& r) {
  out << "\nFORM / SORM on the exact limit state (every design point; multi-point = union of their "
         "half-spaces)\n";
  out << "  arm    design points (beta)          FORM 1 point  FORM all     Breitung     "
         "Hohenbichler  Tvedt        linear-exact\n";
  // A SORM value outside [0, 1] is marked "!": not a probability.
  auto sorm = [](double v) { return scientific(v) + (std::isfinite(v) && (v < 0.0 || v > 1.0) ? "!" : ""); };
  std::vector<std::string> notes;
  for (std::size_t c = 0; c < r.system.components.size(); ++c) {
    const FormResult& form = r.forms[c].form.form;
    const std::string name = r.system.nameOf(r.system.components[c].id);
    if (!form.note.empty()) notes.push_back(name + ": " + form.note);
    std::string betas;
    for (const DesignPoint& p : form.design_points) {
      if (!betas.empty()) betas.append(" ");
      betas.append(fixed(p.beta, 3)).append(p.local_minimum ? "" : "s");
    }
    char line[400];
    std::snprintf(line, sizeof line, "  %-5s  %-28s  %-12s  %-11s  %-11s  %-12s  %-11s  %s\n", name.c_str(),
                  betas.c_str(), scientific(form.pf_single).c_str(), scientific(form.pf_multi).c_str(),
                  sorm(form.sorm_multi_breitung).c_str(), sorm(form.sorm_multi_hohenbichler).c_str(),
                  sorm(form.sorm_multi_tvedt).c_str(), scientific(r.forms[c].linear_exact_pf).c_str());
    out << line;
  }
  out << "  (s: a saddle point of the distance, kept for inspection, not in the multi-point union; !: "
         "outside "
         "[0, 1], not a probability)\n";
  for (const std::string& note : notes) out << "  note: " << note << "\n";
}

void printRareEvent(std::ostream& out, const mc::VerificationReport& r) {
  const mc::RareEventOptions& options = *r.rare_options;
  const bool subset = options.estimator == mc::Estimator::kSubsetSimulation;
  const std::string name = options.estimator == mc::Estimator::kImportanceSampling
                               ? "importance sampling at the design points"
                           : options.estimator == mc::Estimator::kCrude
                               ? "crude Monte Carlo on the scalar path"
                               : std::string("subset simulation (Au-Beck, ") +
                                     toString(options.subset.first_run.proposal) + " moves)";
  out << "\nRare-event verification: " << name << ", target CoV "
      << (subset ? options.subset.target_cov : options.importance.target_cov) << ", seed " << r.seed << ", "
      << fixed(r.rare_seconds, 2) << " s\n";
  out << "  exact nonlinear forward kinematics; CI: "
      << confidenceText(r.multiple_testing.per_check_confidence)
      << (options.estimator != mc::Estimator::kSubsetSimulation
              ? " normal interval of the estimate"
              : " interval p (1 +- z cov), cov = Au-Beck's bound with correlated levels")
      << "\n";
  printVerdictLegend(out, r);
  char line[400];
  std::snprintf(line, sizeof line, "  %-16s %-7s %-11s %-24s %-7s %-8s %-9s %-7s  %s\n", "quantity", "estim.",
                "estimate", "CI", "CoV", "ESS", "evals", "s", "verdicts (analytic value: verdict)");
  out << line;
  for (const FigureVerification& f : r.figures) {
    const mc::Estimate& e = f.estimate;
    std::string verdicts;
    for (const AnalyticCheck& c : f.checks)
      verdicts += (verdicts.empty() ? "" : ", ") + c.label() + " " + mc::toString(c.verdict);
    std::snprintf(
        line, sizeof line, "  %-16s %-7s %-11s %-24s %-7s %-8s %-9llu %-7s  %s\n", f.figure.name.c_str(),
        mc::toString(e.estimator), scientific(e.p, 4).c_str(), intervalText(e.interval, 3).c_str(),
        std::isfinite(e.cov) ? fixed(e.cov * 100, 2).append("%").c_str() : "inf",
        std::isfinite(e.ess) ? fixed(e.ess, 0).c_str() : "-", static_cast<unsigned long long>(e.evaluations),
        fixed(e.seconds, 3).c_str(), verdicts.c_str());
    out << line;
  }
}

void printSettings(std::ostream& out, const std::vector<mc::SettingInfo>& settings) {
  out << "Every setting of a run (--set PATH=VALUE), with the value this run would use\n";
  for (const mc::SettingInfo& s : settings) {
    std::string type = toString(s.type);
    if (!s.names.empty()) {
      type.clear();
      for (const std::string& name : s.names) type += (type.empty() ? "" : "|") + name;
    }
    out << "  " << std::left << std::setw(43) << s.path << " " << std::setw(38) << type << " "
        << std::setw(12) << (s.value.empty() ? "\"\"" : s.value) << "  " << s.description << "\n";
  }
}

}  // namespace mmrel::cli
