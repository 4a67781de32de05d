#include "mmrel/mc/estimators/rare_event.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/distributions/normal.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/normal/normal.hpp"

#include <Eigen/SVD>

namespace mmrel::mc {

std::vector<ComponentFormAnalysis> analyzeComponentForms(const VerificationSystem& system,
                                                         const FormOptions& options) {
  std::vector<ComponentFormAnalysis> forms;
  for (const Component& c : system.components) {
    const SampledArm& arm = system.arms[static_cast<std::size_t>(c.id.arm)];
    ComponentFormAnalysis f;
    f.component = c.id;
    f.form = analyzeArmForm(arm.model, arm.random, c.q, system.delta, options);
    // Only the first-order error and its exceedance (linear-exact) are needed, not the FOSM moments.
    const FirstOrderError error = firstOrderError(arm.model, arm.random, c.q);
    f.linear_exact_pf = errorNormExceedance(error.eigenvalues, system.delta);
    f.scaled_jacobian.resize(3, static_cast<Eigen::Index>(f.form.active_inputs.size()));
    for (std::size_t j = 0; j < f.form.active_inputs.size(); ++j)
      f.scaled_jacobian.col(static_cast<Eigen::Index>(j)) =
          error.scaled_jacobian.col(f.form.active_inputs[j]);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(f.scaled_jacobian), Eigen::ComputeThinV);
    const Eigen::Index rank = std::min<Eigen::Index>(3, svd.singularValues().size());
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) {
        for (int c = -1; c <= 1; ++c) {
          if (a == 0 && b == 0 && c == 0) continue;
          Eigen::Vector3d d(a, b, c);
          d.normalize();
          Eigen::VectorXd u = Eigen::VectorXd::Zero(f.scaled_jacobian.cols());
          for (Eigen::Index k = 0; k < rank; ++k) u += d[k] * svd.matrixV().col(k);
          const double stretch = (f.scaled_jacobian * u).norm();
          if (stretch > 0.0 && u.norm() > 0.5) f.first_order_points.push_back(u * (system.delta / stretch));
        }
      }
    }
    forms.push_back(std::move(f));
  }
  return forms;
}

namespace {

const ComponentFormAnalysis& formOf(const SystemLimitState& g,
                                    const std::vector<ComponentFormAnalysis>& forms, std::size_t position) {
  return forms.at(static_cast<std::size_t>(g.componentIndices()[position]));
}

struct CentrePoint {
  Eigen::VectorXd u;
  double weight;
};

// A component's centres: every converged stationary point of its exact limit state (FORM), and the
// first-order points around the tube, each weighted by Phi(-|u|).
std::vector<CentrePoint> centresOf(const ComponentFormAnalysis& f) {
  std::vector<CentrePoint> points;
  for (const DesignPoint& p : f.form.form.design_points) {
    if (p.converged && std::isfinite(p.beta) && p.beta > 0.0) points.push_back({p.u, normalSf(p.beta)});
  }
  for (const Eigen::VectorXd& u : f.first_order_points) points.push_back({u, normalSf(u.norm())});
  return points;
}

// Centres (heaviest first) with each one closer than `radius` to a heavier kept one merged into it,
// heaviest first again.
std::vector<MixtureCentre> mergedCentres(std::vector<MixtureCentre> centres, double radius) {
  std::vector<MixtureCentre> kept;
  const double r2 = radius * radius;
  for (MixtureCentre& c : centres) {
    auto near = std::find_if(kept.begin(), kept.end(),
                             [&](const MixtureCentre& k) { return (k.mean - c.mean).squaredNorm() < r2; });
    if (near != kept.end()) {
      near->weight += c.weight;
    } else {
      kept.push_back(std::move(c));
    }
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const MixtureCentre& a, const MixtureCentre& b) { return a.weight > b.weight; });
  return kept;
}

}  // namespace

ImportanceProposal designPointProposal(const SystemLimitState& g,
                                       const std::vector<ComponentFormAnalysis>& forms,
                                       double defensive_weight, std::size_t max_centres,
                                       double merge_radius) {
  if (!(defensive_weight > 0.0) || !(defensive_weight <= 1.0))
    throw InputError("defensive_weight: must lie in (0, 1], got " + formatValue(defensive_weight));
  const double own = std::sqrt(1.0 - g.coupling()), common = std::sqrt(g.coupling());
  std::vector<MixtureCentre> centres;
  for (const std::vector<int>& cut : g.minimalCutSets()) {
    std::vector<std::vector<CentrePoint>> choices;
    for (int position : cut)
      choices.push_back(centresOf(formOf(g, forms, static_cast<std::size_t>(position))));
    if (std::any_of(choices.begin(), choices.end(), [](const auto& c) { return c.empty(); })) continue;
    // The heaviest combinations of one point per member, by a beam over the members: at most
    // max_centres partial products are kept at each step, so the count stays bounded for any cut set.
    struct Partial {
      double weight;
      std::vector<std::size_t> pick;
    };
    std::vector<Partial> beam{{1.0, {}}};
    for (std::size_t k = 0; k < cut.size(); ++k) {
      std::vector<Partial> next;
      for (const Partial& partial : beam) {
        for (std::size_t c = 0; c < choices[k].size(); ++c) {
          Partial extended = partial;
          extended.weight *= choices[k][c].weight;
          extended.pick.push_back(c);
          next.push_back(std::move(extended));
        }
      }
      std::stable_sort(next.begin(), next.end(),
                       [](const Partial& a, const Partial& b) { return a.weight > b.weight; });
      if (next.size() > max_centres) next.resize(max_centres);
      beam = std::move(next);
    }
    for (const Partial& partial : beam) {
      MixtureCentre centre{Eigen::VectorXd::Zero(g.dimension()), partial.weight};
      for (std::size_t k = 0; k < cut.size(); ++k) {
        const CentrePoint& p = choices[k][partial.pick[k]];
        const auto& block =
            g.blocks()[static_cast<std::size_t>(g.componentBlock()[static_cast<std::size_t>(cut[k])])];
        centre.mean.segment(block.offset, block.size) += own * p.u;
        for (int j = 0; j < block.size && g.sharedSize() > 0; ++j)
          centre.mean[g.sharedOffset() + block.shared_position[static_cast<std::size_t>(j)]] +=
              common * p.u[j];
      }
      centres.push_back(std::move(centre));
    }
  }
  std::stable_sort(centres.begin(), centres.end(),
                   [](const MixtureCentre& a, const MixtureCentre& b) { return a.weight > b.weight; });
  if (merge_radius > 0.0) centres = mergedCentres(std::move(centres), merge_radius);
  if (centres.size() > max_centres) centres.resize(max_centres);
  double total = 0.0;
  for (const MixtureCentre& c : centres) total += c.weight;
  ImportanceProposal proposal;
  if (centres.empty() || !(total > 0.0)) return proposal;  // crude: no design point found
  proposal.defensive_weight = defensive_weight;
  for (MixtureCentre& c : centres) c.weight *= (1.0 - defensive_weight) / total;
  // The weights must sum to 1 exactly up to rounding: fold the residue into the defensive weight.
  double sum = 0.0;
  for (const MixtureCentre& c : centres) sum += c.weight;
  proposal.defensive_weight = 1.0 - sum;
  proposal.centres = std::move(centres);
  return proposal;
}

std::optional<LinearControl> linearControl(const SystemLimitState& g,
                                           const std::vector<ComponentFormAnalysis>& forms) {
  LinearControl control;
  control.cut_sets = g.minimalCutSets();
  const bool singletons = std::all_of(control.cut_sets.begin(), control.cut_sets.end(),
                                      [](const std::vector<int>& c) { return c.size() == 1; });
  if (g.coupling() > 0.0 && !singletons) return std::nullopt;  // E[C] not known in closed form
  // The product of the members' Pf is E[prod] only for members on distinct (independent) arms.
  for (const std::vector<int>& cut : control.cut_sets) {
    for (std::size_t a = 0; a < cut.size(); ++a) {
      for (std::size_t b = a + 1; b < cut.size(); ++b) {
        if (g.componentBlock()[static_cast<std::size_t>(cut[a])] ==
            g.componentBlock()[static_cast<std::size_t>(cut[b])])
          return std::nullopt;
      }
    }
  }
  for (std::size_t i = 0; i < g.figure().components.size(); ++i)
    control.scaled_jacobians.push_back(formOf(g, forms, i).scaled_jacobian);
  control.mean = 0.0;
  for (const std::vector<int>& cut : control.cut_sets) {
    double product = 1.0;
    for (int i : cut) product *= formOf(g, forms, static_cast<std::size_t>(i)).linear_exact_pf;
    control.mean += product;
  }
  return control;
}

double firstOrderEstimate(const VerificationSystem& system, const System& figure,
                          const std::vector<ComponentFormAnalysis>& forms) {
  const std::vector<int> indices = system.indicesOf(figure);
  double sum = 0.0;
  for (const std::vector<int>& cut : figure.structure.minimalCutSets()) {
    double product = 1.0;
    for (int i : cut)
      product *= forms.at(static_cast<std::size_t>(indices[static_cast<std::size_t>(i)])).linear_exact_pf;
    sum += product;
  }
  return std::min(sum, 1.0);
}

Validation SubsetSettings::validationError() const {
  if (!std::isfinite(target_cov) || target_cov < 0.0)
    return ValidationError{"target_cov", "must be >= 0 (0: off)", formatValue(target_cov)};
  if (first_run.samples_per_level < kMinRareEventSamples)
    return ValidationError{"first_run.samples_per_level",
                           "must be >= " + std::to_string(kMinRareEventSamples),
                           std::to_string(first_run.samples_per_level)};
  if (Validation e = first_run.validationError()) return e->within("first_run");
  return std::nullopt;
}

Validation RareEventSettings::validationError() const {
  if (max_samples_per_figure < kMinRareEventSamples)
    return ValidationError{"max_samples_per_figure", "must be >= " + std::to_string(kMinRareEventSamples),
                           std::to_string(max_samples_per_figure)};
  if (Validation e = importance.validationError()) return e->within("importance");
  if (Validation e = subset.validationError()) return e->within("subset");
  return std::nullopt;
}

Validation RareEventOptions::validationError() const {
  if (estimator == Estimator::kAuto)
    return ValidationError{"estimator", "must be is, subset or crude (verify() resolves auto)", "auto"};
  if (!std::isfinite(confidence) || !(confidence > 0.0) || !(confidence < 1.0))
    return ValidationError{"confidence", "must lie in (0, 1)", formatValue(confidence)};
  return RareEventSettings::validationError();
}

namespace {

// The samples per level that the levels' chains divide evenly: multiples of 1 / p0 (10 for p0 = 0.1).
std::uint64_t samplesPerLevelUnit(const SubsetOptions& o) {
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / o.level_probability)));
}

}  // namespace

Estimate estimateFigure(const VerificationSystem& system, const System& figure,
                        const std::vector<ComponentFormAnalysis>& forms, const RareEventOptions& options,
                        const RunControl& run) {
  throwIfInvalid(options.validationError());
  throwIfInvalid(run.validationError());
  const SystemLimitState g(system, figure);
  if (options.estimator != Estimator::kSubsetSimulation) {
    // crude: the same estimator with no centres (every weight 1), for the control variate.
    const ImportanceSettings& is = options.importance;
    const ImportanceProposal proposal =
        options.estimator == Estimator::kImportanceSampling
            ? designPointProposal(g, forms, is.defensive_weight, is.max_centres, is.merge_radius)
            : ImportanceProposal{};
    const std::optional<LinearControl> control = linearControl(g, forms);
    ImportanceOptions o{is, options.max_samples_per_figure, options.confidence};
    o.control_variate = is.control_variate && control.has_value();
    Estimate e = runImportanceSampling(g, proposal, control ? &*control : nullptr, o, run);
    e.estimator = options.estimator;
    return e;
  }
  // Subset simulation: a first run; if its CoV misses the target, one more run sized by CoV ~ 1 / sqrt(N)
  // (its result alone is reported, with the evaluations and time of both).
  const SubsetSettings& settings = options.subset;
  SubsetOptions o = settings.first_run;
  o.confidence = options.confidence;
  const std::uint64_t unit = samplesPerLevelUnit(o);
  const std::uint64_t most = options.max_samples_per_figure / unit * unit;
  o.samples_per_level = std::min(o.samples_per_level, most);
  Estimate e = runSubsetSimulation(g, o, run);
  const double target_cov = settings.target_cov, cov = e.subset()->cov_upper;
  if (target_cov > 0.0 && cov > target_cov && std::isfinite(cov)) {
    const double scale = 1.2 * (cov / target_cov) * (cov / target_cov);
    std::uint64_t n = static_cast<std::uint64_t>(std::ceil(static_cast<double>(o.samples_per_level) * scale /
                                                           static_cast<double>(unit))) *
                      unit;
    n = std::min<std::uint64_t>(n, most);
    if (n > o.samples_per_level) {
      o.samples_per_level = n;
      const std::uint64_t first_evaluations = e.evaluations;
      const double first_seconds = e.seconds;
      e = runSubsetSimulation(g, o, run);
      e.samples = e.evaluations = e.evaluations + first_evaluations;
      e.seconds += first_seconds;
    }
  }
  return e;
}

}  // namespace mmrel::mc
