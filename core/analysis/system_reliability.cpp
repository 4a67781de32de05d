#include "mmrel/core/analysis/system_reliability.hpp"

#include <algorithm>
#include <array>
#include <exception>
#include <limits>
#include <optional>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/correlation.hpp"

namespace mmrel {

namespace {

// The correlation matrix of the given components (indices into scenario.arms) under the scenario's
// correlation setting.
Eigen::MatrixXd betweenArmsCorrelation(const Scenario& s, const std::vector<int>& arm_indices,
                                       const std::vector<ComponentReliability>& components) {
  const int m = static_cast<int>(arm_indices.size());
  const CorrelationSpec& c = s.correlation;
  switch (c.kind) {
    case CorrelationSpec::Kind::kCommon:
      return commonCorrelation(m, c.rho);
    case CorrelationSpec::Kind::kMatrix: {
      Eigen::MatrixXd r(m, m);
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) r(i, j) = c.matrix(arm_indices[i], arm_indices[j]);
      }
      return r;
    }
    case CorrelationSpec::Kind::kImplied:
      return {};  // filled in from the first-order model
    case CorrelationSpec::Kind::kDerived:
      break;
  }
  Eigen::MatrixXd r = Eigen::MatrixXd::Identity(m, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < i; ++j) {
      r(i, j) = r(j, i) = derivedCorrelation(components[i].reliability.error, components[j].reliability.error,
                                             c.input_coupling);
    }
  }
  return r;
}

// The paper's rho of the components: the scenario's between different arms; one arm at two
// configurations (a general system of an arm and its own follower) shares every input, which no rho of
// the scenario describes, so those pairs get the correlation of their linearized errors.
Eigen::MatrixXd componentCorrelation(const Scenario& s, const std::vector<int>& arm_indices,
                                     const std::vector<ComponentReliability>& components) {
  Eigen::MatrixXd r = betweenArmsCorrelation(s, arm_indices, components);
  if (r.size() == 0) return r;  // implied: from the first-order model, which has these pairs
  for (std::size_t i = 0; i < arm_indices.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (arm_indices[i] == arm_indices[j]) {
        const auto a = static_cast<Eigen::Index>(i), b = static_cast<Eigen::Index>(j);
        r(a, b) = r(b, a) =
            sameArmCorrelation(components[i].reliability.error, components[j].reliability.error);
      }
  return r;
}

// The joint error covariance of the given components (indices into `components`).
Eigen::MatrixXd covarianceOf(const std::vector<ComponentReliability>& components,
                             const std::vector<int>& which, double coupling) {
  std::vector<const FirstOrderError*> errors;
  std::vector<int> arms;
  for (int i : which) {
    errors.push_back(&components[static_cast<std::size_t>(i)].reliability.error);
    arms.push_back(components[static_cast<std::size_t>(i)].arm);
  }
  return jointErrorCovariance(errors, arms, coupling);
}

// The exception `work` throws, if any, for the caller to rethrow in a fixed order.
template <class Work>
std::exception_ptr captured(Work&& work) {
  try {
    work();
  } catch (...) {
    return std::current_exception();
  }
  return nullptr;
}

// jointErrorNormExceedance of each group of components (pairs or triples, indices into `components`), in
// parallel. Every result goes to its own slot, so the model is the same for any thread count; an
// InputError stays with its group (`error`), for the caller to act on the first in order, as a sequential
// loop would.
struct GroupExceedance {
  JointExceedance value;
  std::string error;
};

std::vector<GroupExceedance> groupExceedances(const std::vector<ComponentReliability>& components,
                                              const std::vector<std::vector<int>>& groups, double coupling,
                                              double delta, const JointExceedanceOptions& options) {
  std::vector<GroupExceedance> results(groups.size());
  tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
    try {
      results[g].value =
          jointErrorNormExceedance(covarianceOf(components, groups[g], coupling), delta, options);
    } catch (const InputError& e) {
      results[g].error = e.what();
    }
  });
  return results;
}

// Every triple of the first-order model, or none (with the reason) where one is not resolved.
void addModelTriples(FirstOrderModel& model, const std::vector<ComponentReliability>& components,
                     double coupling, double delta, const JointExceedanceOptions& options) {
  const int m = static_cast<int>(components.size());
  if (m < 3) return;
  if (m > kMaxModelTripleComponents) {
    model.note = "lp3: the model's triples are computed for at most " +
                 std::to_string(kMaxModelTripleComponents) + " components";
    return;
  }
  std::vector<std::vector<int>> groups;  // in TripleProbabilities' order
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      for (int k = j + 1; k < m; ++k) groups.push_back({i, j, k});
  const std::vector<GroupExceedance> results = groupExceedances(components, groups, coupling, delta, options);
  TripleProbabilities triples;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (!results[g].error.empty()) throw InputError(results[g].error);
    const JointExceedance& t = results[g].value;
    // Independent components: the product of the very marginals reported, as for the pairs.
    double product = 1.0;
    for (int c : groups[g]) product *= components[static_cast<std::size_t>(c)].reliability.linear_exact.pf;
    triples.values.push_back(t.method == JointExceedanceMethod::kProduct ? product : t.probability);
    model.triple_relative_error = std::max(model.triple_relative_error, t.relative_error);
  }
  if (model.triple_relative_error > kModelTripleTolerance) {
    model.note = "lp3: a triple of the model is resolved only to " +
                 formatValue(model.triple_relative_error) + " relative (more than " +
                 formatValue(kModelTripleTolerance) + ") within the evaluation budget";
    return;
  }
  for (double t : triples.values) model.absolute_error += model.triple_relative_error * t;
  model.triples = std::move(triples);
}

// The model with its marginals only: the pairs and the implied rho not reported (NaN), and why.
FirstOrderModel withoutPairs(FirstOrderModel model, std::string note) {
  model.note = std::move(note);
  model.probabilities.pf_pair.setConstant(std::numeric_limits<double>::quiet_NaN());
  model.implied_rho.setConstant(std::numeric_limits<double>::quiet_NaN());
  return model;
}

// Marginals, pairs, implied rho and triples of the first-order model (FirstOrderModel).
FirstOrderModel firstOrderModelOf(const std::vector<ComponentReliability>& components, double coupling,
                                  double delta, const AnalysisOptions& analysis) {
  const JointExceedanceOptions& options = analysis.model;
  const auto m = static_cast<Eigen::Index>(components.size());
  FirstOrderModel model;
  ComponentProbabilities& p = model.probabilities;
  p.pf.resize(m);
  p.pf_pair.resize(m, m);
  model.implied_rho = Eigen::MatrixXd::Identity(m, m);
  model.pair_relative_error = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    p.pf_pair(i, i) = p.pf[i] = components[static_cast<std::size_t>(i)].reliability.linear_exact.pf;
  if (!analysis.first_order_model)
    return withoutPairs(std::move(model),
                        "the first-order model's joint probabilities were not computed "
                        "(AnalysisOptions)");
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j) groups.push_back({i, j});
  const std::vector<GroupExceedance> results = groupExceedances(components, groups, coupling, delta, options);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const Eigen::Index i = groups[g][0], j = groups[g][1];
    if (!results[g].error.empty()) {
      // An arm with fewer than three random error directions, correlated with another: the split's
      // isotropic part does not exist. The model's pairs and intervals are then not reported.
      return withoutPairs(
          std::move(model),
          "the first-order model's joint probabilities are not available: " + results[g].error);
    }
    const JointExceedance& pair = results[g].value;
    // Independent components: the product of the very marginals reported.
    const double pij = pair.method == JointExceedanceMethod::kProduct ? p.pf[i] * p.pf[j] : pair.probability;
    p.pf_pair(i, j) = p.pf_pair(j, i) = pij;
    model.pair_relative_error(i, j) = model.pair_relative_error(j, i) = pair.relative_error;
    model.implied_rho(i, j) = model.implied_rho(j, i) =
        pair.method == JointExceedanceMethod::kProduct
            ? 0.0
            : impliedCorrelation(components[static_cast<std::size_t>(i)].reliability.linear_exact.beta,
                                 components[static_cast<std::size_t>(j)].reliability.linear_exact.beta, pij);
    if (pij < p.pf[i] * p.pf[j]) p.nonnegative_correlation = false;
    model.absolute_error += pair.relative_error * pij;
  }
  addModelTriples(model, components, coupling, delta, options);
  return model;
}

SystemAnalysis analyzeComponents(const Scenario& s, const std::vector<int>& arm_indices,
                                 const std::vector<Eigen::VectorXd>& configurations,
                                 const AnalysisOptions& options) {
  SystemAnalysis a;
  for (std::size_t k = 0; k < arm_indices.size(); ++k) {
    const ArmSpec& arm = s.arms[static_cast<std::size_t>(arm_indices[k])];
    const RobotSpec& robot = s.robotOf(arm);
    ComponentReliability c{arm.name,
                           arm_indices[k],
                           configurations[k],
                           analyzeArmReliability(robot.model(), robot.random, configurations[k], s.delta),
                           {}};
    c.sensitivities =
        linearExactSensitivities(c.reliability.error, robot.random, s.delta, c.reliability.linear_exact.pf);
    a.components.push_back(std::move(c));
  }
  a.model = firstOrderModelOf(a.components, s.correlation.input_coupling, s.delta, options);
  if (s.correlation.kind == CorrelationSpec::Kind::kImplied && !a.model.implied_rho.allFinite())
    throw InputError("correlation.rho: \"implied\": " + a.model.note);
  a.rho = s.correlation.kind == CorrelationSpec::Kind::kImplied
              ? a.model.implied_rho
              : componentCorrelation(s, arm_indices, a.components);
  validateCorrelationMatrix(a.rho, "/correlation/rho");
  Eigen::VectorXd beta(static_cast<Eigen::Index>(a.components.size()));
  for (std::size_t k = 0; k < a.components.size(); ++k) {
    const double b = a.components[k].reliability.fosm.beta;
    if (!std::isfinite(b)) {
      throw InputError("arm \"" + a.components[k].name + "\": the FOSM reliability index is not finite (" +
                       formatValue(b) + "): its inputs have no randomness");
    }
    beta[static_cast<Eigen::Index>(k)] = b;
  }
  a.probabilities = normalComponentProbabilities(beta, a.rho);
  for (Eigen::Index i = 0; i < beta.size(); ++i) {
    for (Eigen::Index j = i + 1; j < beta.size(); ++j) {
      a.pairs.push_back(
          {static_cast<int>(i), static_cast<int>(j), a.rho(i, j), a.probabilities.pf_pair(i, j)});
    }
  }
  return a;
}

// Every bounding method; with three or more components also lp3 from the trivariate probabilities.
std::vector<NamedInterval> methodsOf(const SystemAnalysis& a, bool series) {
  const Eigen::Index m = a.probabilities.pf.size();
  std::optional<TripleProbabilities> triples;
  if (m >= 3 && m <= kMaxLp3ReportComponents) {
    Eigen::VectorXd beta(m);
    for (Eigen::Index i = 0; i < m; ++i)
      beta[i] = a.components[static_cast<std::size_t>(i)].reliability.fosm.beta;
    triples = normalTripleProbabilities(beta, a.rho);
  }
  return series ? seriesSystemBounds(a.probabilities, triples ? &*triples : nullptr)
                : parallelSystemBounds(a.probabilities, triples ? &*triples : nullptr);
}

void addModelMethods(FirstOrderModel& model, bool series) {
  if (!model.probabilities.pf_pair.allFinite()) return;  // not available (model.note)
  const TripleProbabilities* triples = model.triples ? &*model.triples : nullptr;
  model.methods = modelBoundMethods(series ? seriesSystemBounds(model.probabilities, triples)
                                           : parallelSystemBounds(model.probabilities, triples));
}

PercentMetric percent(const Interval& reference, const Interval& other) {
  return {lengthReductionPercent(reference, other), lengthReductionPercentRounded(reference, other)};
}

}  // namespace

std::vector<NamedInterval> modelBoundMethods(const std::vector<NamedInterval>& all) {
  std::vector<NamedInterval> kept;
  for (const NamedInterval& n : all) {
    if (n.method == BoundMethod::kNarrowBestOrder || n.method == BoundMethod::kHunter ||
        n.method == BoundMethod::kLp || n.method == BoundMethod::kLp3)
      kept.push_back(n);
  }
  return kept;
}

Validation AnalysisOptions::validationError() const {
  if (const Validation e = model.validationError()) return e->within("model");
  if (const Validation e = step_pairs.validationError()) return e->within("step_pairs");
  if (max_all_pair_steps > 16)
    return ValidationError{"max_all_pair_steps", "must be at most 16 (the LP has 2^K atoms)",
                           std::to_string(max_all_pair_steps)};
  return std::nullopt;
}

SystemAtConfigurations analyzeSystemAt(const Scenario& s, const std::vector<int>& arms,
                                       const std::vector<Eigen::VectorXd>& configurations, bool series,
                                       const AnalysisOptions& options) {
  SystemAtConfigurations r;
  r.analysis = analyzeComponents(s, arms, configurations, options);
  r.methods = methodsOf(r.analysis, series);
  addModelMethods(r.analysis.model, series);
  return r;
}

SystemReliability analyzeSystemReliability(const Scenario& s, const SystemGeometry& g,
                                           const AnalysisOptions& options) {
  if (const Validation e = options.validationError()) throw InputError(e->within("analysis"));
  SystemReliability r;
  r.rho_source = s.correlation.kind;
  std::vector<int> all;
  std::vector<Eigen::VectorXd> desired;
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    all.push_back(static_cast<int>(i));
    desired.push_back(s.arms[i].q);
  }
  std::vector<int> followers;
  std::vector<Eigen::VectorXd> adjusted;
  if (g.leader)
    for (const FollowerSolution& f : g.followers) {
      followers.push_back(s.armIndex(f.name));
      adjusted.push_back(f.ik.best().q);
    }
  // The series, the mixed and the parallel system are analysed concurrently (their model pairs
  // dominate); their errors are rethrown in that order, as a sequential run would meet them.
  const bool mixed = s.system && s.system->mixed();
  SystemAtConfigurations series;
  std::optional<GeneralSystemAnalysis> mixed_system;
  std::optional<SystemAtConfigurations> parallel;
  std::exception_ptr series_error, mixed_error, parallel_error;
  tbb::parallel_invoke(
      [&] {
        series_error = captured([&] { series = analyzeSystemAt(s, all, desired, /*series=*/true, options); });
      },
      [&] {
        mixed_error = captured([&] {
          if (mixed) mixed_system = analyzeMixedSystem(s, g, options);
        });
      },
      [&] {
        parallel_error = captured([&] {
          if (!followers.empty())
            parallel = analyzeSystemAt(s, followers, adjusted, /*series=*/false, options);
        });
      });
  if (series_error) std::rethrow_exception(series_error);
  r.series_system = std::move(series.analysis);
  r.series = seriesBounds(r.series_system.probabilities);
  r.series_methods = std::move(series.methods);

  if (mixed_error) std::rethrow_exception(mixed_error);
  if (mixed)
    r.general_system = std::move(mixed_system);
  else if (s.system && !s.system->followers)
    r.general_system = analyzeGeneralSystem(s, r.series_system);
  if (parallel_error) std::rethrow_exception(parallel_error);
  if (!parallel) return r;
  r.parallel_system = std::move(parallel->analysis);
  r.parallel = parallelBounds(r.parallel_system->probabilities);
  r.parallel_methods = std::move(parallel->methods);
  ReliabilityMetrics m;
  m.eta_series = percent(r.series.wide, r.series.narrow);
  m.eta_parallel = percent(r.parallel->wide, r.parallel->narrow);
  m.lambda_wide = percent(r.series.wide, r.parallel->wide);
  m.lambda_narrow = percent(r.series.narrow, r.parallel->narrow);
  r.metrics = m;
  if (s.system && s.system->followers) r.general_system = analyzeGeneralSystem(s, *r.parallel_system);
  return r;
}

GeneralSystemAnalysis analyzeGeneralSystem(const Scenario& scenario, const SystemAnalysis& host) {
  std::vector<int> indices;
  for (const ComponentRef& component : scenario.system->components) {
    int index = -1;
    for (std::size_t c = 0; c < host.components.size(); ++c) {
      if (host.components[c].name == scenario.arms[static_cast<std::size_t>(component.arm)].name)
        index = static_cast<int>(c);
    }
    if (index < 0)
      throw InputError("system: component \"" + scenario.componentName(component) +
                       "\" is not part of the analysed system");
    indices.push_back(index);
  }
  return generalSystemOver(scenario, host, indices);
}

GeneralSystemAnalysis analyzeMixedSystem(const Scenario& s, const SystemGeometry& geometry,
                                         const AnalysisOptions& options) {
  std::vector<int> arms, indices;
  std::vector<Eigen::VectorXd> configurations;
  for (const ComponentRef& component : s.system->components) {
    const ArmSpec& arm = s.arms[static_cast<std::size_t>(component.arm)];
    arms.push_back(component.arm);
    indices.push_back(static_cast<int>(indices.size()));
    if (!component.follower) {
      configurations.push_back(arm.q);
      continue;
    }
    const auto f = std::find_if(geometry.followers.begin(), geometry.followers.end(),
                                [&](const FollowerSolution& x) { return x.name == arm.name; });
    if (f == geometry.followers.end())
      throw InputError("system: follower \"" + arm.name + "'\" has no IK configuration");
    configurations.push_back(f->ik.best().q);
  }
  SystemAtConfigurations own = analyzeSystemAt(s, arms, configurations, /*series=*/true, options);
  GeneralSystemAnalysis g = generalSystemOver(s, own.analysis, indices);
  g.own = std::move(own.analysis);
  return g;
}

GeneralSystemAnalysis generalSystemOver(const Scenario& scenario, const SystemAnalysis& host,
                                        const std::vector<int>& indices) {
  const SystemSpec& spec = *scenario.system;
  GeneralSystemAnalysis g;
  g.name = spec.name;
  g.structure = spec.structure;
  g.followers = spec.followers;
  g.components = indices;
  for (const ComponentRef& component : spec.components)
    g.component_names.push_back(scenario.componentName(component));
  const auto m = static_cast<Eigen::Index>(g.components.size());
  Eigen::VectorXd beta(m);
  Eigen::MatrixXd rho(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int a = g.components[static_cast<std::size_t>(i)];
    beta[i] = host.components[static_cast<std::size_t>(a)].reliability.fosm.beta;
    for (Eigen::Index j = 0; j < m; ++j) rho(i, j) = host.rho(a, g.components[static_cast<std::size_t>(j)]);
  }
  g.probabilities = normalComponentProbabilities(beta, rho);
  std::optional<TripleProbabilities> triples;
  if (m >= 3 && m <= kMaxLp3ReportComponents) triples = normalTripleProbabilities(beta, rho);
  g.methods = lpFigureBounds(g.probabilities, spec.structure, triples ? &*triples : nullptr);
  // The same LPs from the host's first-order model, where it has its pairs.
  const FirstOrderModel& model = host.model;
  if (!model.probabilities.pf_pair.allFinite()) return g;
  ComponentProbabilities mp;
  mp.pf.resize(m);
  mp.pf_pair.resize(m, m);
  mp.nonnegative_correlation = model.probabilities.nonnegative_correlation;
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      mp.pf_pair(i, j) = model.probabilities.pf_pair(g.components[static_cast<std::size_t>(i)],
                                                     g.components[static_cast<std::size_t>(j)]);
  for (Eigen::Index i = 0; i < m; ++i) mp.pf[i] = mp.pf_pair(i, i);
  std::optional<TripleProbabilities> model_triples;
  if (model.triples && m >= 3) {
    const int hm = static_cast<int>(host.components.size());
    model_triples.emplace();
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = i + 1; j < m; ++j)
        for (Eigen::Index k = j + 1; k < m; ++k) {
          std::array<int, 3> h = {g.components[static_cast<std::size_t>(i)],
                                  g.components[static_cast<std::size_t>(j)],
                                  g.components[static_cast<std::size_t>(k)]};
          std::sort(h.begin(), h.end());
          model_triples->values.push_back(
              model.triples->values[TripleProbabilities::index(hm, h[0], h[1], h[2])]);
        }
  }
  g.model_methods =
      modelBoundMethods(lpFigureBounds(mp, spec.structure, model_triples ? &*model_triples : nullptr));
  return g;
}

}  // namespace mmrel
