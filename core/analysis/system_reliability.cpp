#include "mmrel/core/analysis/system_reliability.hpp"

#include <algorithm>
#include <array>
#include <exception>
#include <limits>
#include <optional>
#include <string>

#include "mmrel/core/base/detail/parallel.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/correlation.hpp"

namespace mmrel {

namespace {

// The correlation matrix of the given components (indices into scenario.arms) under the scenario's
// correlation setting.
Eigen::MatrixXd betweenArmsCorrelation(const Scenario& s,
                                       const std::vector<ComponentReliability>& components) {
  const int m = static_cast<int>(components.size());
  auto arm = [&](int i) { return components[static_cast<std::size_t>(i)].component.id.arm; };
  const CorrelationSpec& c = s.correlation;
  switch (c.kind) {
    case CorrelationSpec::Kind::kCommon:
      return commonCorrelation(m, c.rho);
    case CorrelationSpec::Kind::kMatrix: {
      Eigen::MatrixXd r(m, m);
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) r(i, j) = c.matrix(arm(i), arm(j));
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
      r(i, j) = r(j, i) =
          derivedCorrelation(components[static_cast<std::size_t>(i)].reliability.error,
                             components[static_cast<std::size_t>(j)].reliability.error, c.input_coupling);
    }
  }
  return r;
}

// The paper's rho of the components: the scenario's between different arms; one arm at two
// configurations (a general system of an arm and its own follower) shares every input, which no rho of
// the scenario describes, so those pairs get the correlation of their linearized errors.
Eigen::MatrixXd componentCorrelation(const Scenario& s, const std::vector<ComponentReliability>& components) {
  Eigen::MatrixXd r = betweenArmsCorrelation(s, components);
  if (r.size() == 0) return r;  // implied: from the first-order model, which has these pairs
  for (std::size_t i = 0; i < components.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (components[i].component.id.arm == components[j].component.id.arm) {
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
    arms.push_back(components[static_cast<std::size_t>(i)].component.id.arm);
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
                                              double delta, const JointExceedanceOptions& options,
                                              JointExceedanceMemo& memo) {
  std::vector<GroupExceedance> results(groups.size());
  detail::parallelFor(groups.size(), [&](std::size_t g) {
    try {
      results[g].value =
          jointErrorNormExceedance(covarianceOf(components, groups[g], coupling), delta, options, &memo);
    } catch (const InputError& e) {
      results[g].error = e.what();
    }
  });
  return results;
}

// Every triple of the first-order model, or none (with the reason) where one is not resolved.
void addModelTriples(FirstOrderModel& model, const std::vector<ComponentReliability>& components,
                     double coupling, double delta, const JointExceedanceOptions& options,
                     JointExceedanceMemo& memo) {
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
  const std::vector<GroupExceedance> results =
      groupExceedances(components, groups, coupling, delta, options, memo);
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
  JointExceedanceMemo memo;  // the pairs, again in the triples that hold one
  const std::vector<GroupExceedance> results =
      groupExceedances(components, groups, coupling, delta, options, memo);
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
  addModelTriples(model, components, coupling, delta, options, memo);
  return model;
}

// Every pair of the system's components by Eq. 28.
void addPairs(SystemAnalysis& a) {
  const auto m = static_cast<Eigen::Index>(a.components.size());
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i + 1; j < m; ++j)
      a.pairs.push_back({a.components[static_cast<std::size_t>(i)].component.id,
                         a.components[static_cast<std::size_t>(j)].component.id, a.rho(i, j),
                         a.probabilities.pf_pair(i, j)});
}

// The components' reliability at their configurations, the first-order model, the paper's rho and the
// FOSM probabilities with the Eq. 28 pairs.
SystemAnalysis analyzeComponents(const Scenario& s, const System& system,
                                 const std::vector<Component>& components, const AnalysisOptions& options) {
  SystemAnalysis a;
  a.system = system;
  for (const Component& component : components) {
    const RobotSpec& robot = s.robotOf(s.arms[static_cast<std::size_t>(component.id.arm)]);
    ComponentReliability c{
        component, analyzeArmReliability(robot.model(), robot.random, component.q, s.delta), {}};
    if (options.sensitivities)
      c.sensitivities =
          linearExactSensitivities(c.reliability.error, robot.random, s.delta, c.reliability.linear_exact.pf);
    a.components.push_back(std::move(c));
  }
  a.model = firstOrderModelOf(a.components, s.correlation.input_coupling, s.delta, options);
  if (s.correlation.kind == CorrelationSpec::Kind::kImplied && !a.model.implied_rho.allFinite())
    throw InputError("correlation.rho: \"implied\": " + a.model.note);
  a.rho = s.correlation.kind == CorrelationSpec::Kind::kImplied ? a.model.implied_rho
                                                                : componentCorrelation(s, a.components);
  validateCorrelationMatrix(a.rho, "/correlation/rho");
  Eigen::VectorXd beta(static_cast<Eigen::Index>(a.components.size()));
  for (std::size_t k = 0; k < a.components.size(); ++k) {
    const double b = a.components[k].reliability.fosm.beta;
    if (!std::isfinite(b)) {
      throw InputError("arm \"" + s.armName(a.components[k].component.id) +
                       "\": the FOSM reliability index is not finite (" + formatValue(b) +
                       "): its inputs have no randomness");
    }
    beta[static_cast<Eigen::Index>(k)] = b;
  }
  a.probabilities = normalComponentProbabilities(beta, a.rho);
  addPairs(a);
  return a;
}

// The paper's triples, Phi3 of the FOSM indices and rho, for lp3 (3 to kMaxLp3ReportComponents components).
std::optional<TripleProbabilities> paperTriples(const SystemAnalysis& a) {
  const Eigen::Index m = a.probabilities.pf.size();
  if (m < 3 || m > kMaxLp3ReportComponents) return std::nullopt;
  Eigen::VectorXd beta(m);
  for (Eigen::Index i = 0; i < m; ++i)
    beta[i] = a.components[static_cast<std::size_t>(i)].reliability.fosm.beta;
  return normalTripleProbabilities(beta, a.rho);
}

// Every bounding method of the system's kind: the series or parallel methods (with lp3 from the
// triples), or the LP family of a general structure.
std::vector<NamedInterval> boundsByKind(const System& system, const ComponentProbabilities& p,
                                        const TripleProbabilities* triples) {
  switch (system.kind) {
    case SystemKind::kSeries:
      return seriesSystemBounds(p, triples);
    case SystemKind::kParallel:
      return parallelSystemBounds(p, triples);
    default:
      return lpFigureBounds(p, system.structure,
                            p.pf.size() >= 3 ? triples : static_cast<const TripleProbabilities*>(nullptr));
  }
}

// The paper's intervals, the series or parallel bounds' detail, and the model's intervals.
void addBounds(SystemAnalysis& a) {
  const std::optional<TripleProbabilities> triples = paperTriples(a);
  a.methods = boundsByKind(a.system, a.probabilities, triples ? &*triples : nullptr);
  if (a.system.kind == SystemKind::kSeries) a.series = seriesBounds(a.probabilities);
  if (a.system.kind == SystemKind::kParallel) a.parallel = parallelBounds(a.probabilities);
  FirstOrderModel& model = a.model;
  if (!model.probabilities.pf_pair.allFinite()) return;  // not available (model.note)
  model.methods = modelBoundMethods(
      boundsByKind(a.system, model.probabilities, model.triples ? &*model.triples : nullptr));
}

// The first-order model of some of the host's components (positions into it, in order): the pairs'
// and triples' submatrices; the note and the stated errors are the host's, whose numbers these are.
FirstOrderModel modelWithin(const FirstOrderModel& host, const std::vector<int>& at) {
  const auto m = static_cast<Eigen::Index>(at.size());
  FirstOrderModel model;
  model.note = host.note;
  model.triple_relative_error = host.triple_relative_error;
  model.absolute_error = host.absolute_error;
  ComponentProbabilities& p = model.probabilities;
  p.pf.resize(m);
  p.pf_pair.resize(m, m);
  model.implied_rho.resize(m, m);
  model.pair_relative_error.resize(m, m);
  p.nonnegative_correlation = host.probabilities.nonnegative_correlation;
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      const Eigen::Index a = at[static_cast<std::size_t>(i)], b = at[static_cast<std::size_t>(j)];
      p.pf_pair(i, j) = host.probabilities.pf_pair(a, b);
      model.implied_rho(i, j) = host.implied_rho(a, b);
      model.pair_relative_error(i, j) = host.pair_relative_error(a, b);
    }
  for (Eigen::Index i = 0; i < m; ++i) p.pf[i] = p.pf_pair(i, i);
  if (!host.triples) return model;
  const int hm = static_cast<int>(host.probabilities.pf.size());
  model.triples.emplace();
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i + 1; j < m; ++j)
      for (Eigen::Index k = j + 1; k < m; ++k) {
        std::array<int, 3> h = {at[static_cast<std::size_t>(i)], at[static_cast<std::size_t>(j)],
                                at[static_cast<std::size_t>(k)]};
        std::sort(h.begin(), h.end());
        model.triples->values.push_back(
            host.triples->values[TripleProbabilities::index(hm, h[0], h[1], h[2])]);
      }
  return model;
}

PercentMetric percent(const Interval& reference, const Interval& other) {
  return {lengthReductionPercent(reference, other), lengthReductionPercentRounded(reference, other)};
}

// A system with its components at their configurations: analyzeSystem's arguments.
struct ConfiguredSystem {
  System system;
  std::vector<Component> components;
};

// The series system of every arm at its desired configuration; the parallel system of the followers
// at their IK configurations (none without a leader).
ConfiguredSystem seriesOfArms(const Scenario& s) {
  std::vector<Component> components;
  std::vector<ComponentId> ids;
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    components.push_back({{static_cast<int>(i)}, s.arms[i].q});
    ids.push_back(components.back().id);
  }
  return {System::series(ids), components};
}

ConfiguredSystem parallelOfFollowers(const Scenario& s, const SystemGeometry& g) {
  std::vector<Component> components;
  std::vector<ComponentId> ids;
  if (g.leader)
    for (const FollowerSolution& f : g.followers) {
      components.push_back({{s.armIndex(f.name), ComponentRole::kFollower}, f.ik.best().q});
      ids.push_back(components.back().id);
    }
  return {System::parallel(ids), components};
}

// The scenario's general system on its own components (an arm's desired configuration, a follower's IK
// one), where it mixes arms and followers: the first-order model then joins an arm and its own follower
// through their shared inputs, and the paper's rho between them is their errors' correlation.
SystemAnalysis analyzeMixedSystem(const Scenario& s, const SystemGeometry& geometry,
                                  const AnalysisOptions& options) {
  std::vector<Component> components;
  for (const ComponentId& id : s.system->components) {
    const ArmSpec& arm = s.arms[static_cast<std::size_t>(id.arm)];
    if (!id.follower()) {
      components.push_back({id, arm.q});
      continue;
    }
    const auto f = std::find_if(geometry.followers.begin(), geometry.followers.end(),
                                [&](const FollowerSolution& x) { return x.name == arm.name; });
    if (f == geometry.followers.end())
      throw InputError("system: follower \"" + arm.name + "'\" has no IK configuration");
    components.push_back({id, f->ik.best().q});
  }
  return analyzeSystem(s, *s.system, components, options);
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

const ComponentReliability* SystemAnalysis::component(const ComponentId& id) const {
  const int at = system.positionOf(id);
  return at < 0 ? nullptr : &components[static_cast<std::size_t>(at)];
}

const SystemAnalysis* SystemReliability::find(SystemKind kind) const {
  for (const SystemAnalysis& a : systems)
    if (a.system.kind == kind) return &a;
  return nullptr;
}

const SystemAnalysis* SystemReliability::hostOf(const ComponentId& id) const {
  for (const SystemAnalysis& a : systems)
    if (a.component(id) != nullptr) return &a;
  return nullptr;
}

SystemAnalysis analyzeSystem(const Scenario& s, const System& system,
                             const std::vector<Component>& components, const AnalysisOptions& options) {
  SystemAnalysis a = analyzeComponents(s, system, components, options);
  addBounds(a);
  return a;
}

SystemAnalysis analyzeWithin(const Scenario& scenario, const SystemAnalysis& host, const System& system) {
  std::vector<int> at;
  for (const ComponentId& id : system.components) {
    const int position = host.system.positionOf(id);
    if (position < 0)
      throw InputError("system: component \"" + scenario.componentName(id) +
                       "\" is not part of the analysed system");
    at.push_back(position);
  }
  SystemAnalysis a;
  a.system = system;
  const auto m = static_cast<Eigen::Index>(at.size());
  Eigen::VectorXd beta(m);
  a.rho.resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int h = at[static_cast<std::size_t>(i)];
    a.components.push_back(host.components[static_cast<std::size_t>(h)]);
    beta[i] = a.components.back().reliability.fosm.beta;
    for (Eigen::Index j = 0; j < m; ++j) a.rho(i, j) = host.rho(h, at[static_cast<std::size_t>(j)]);
  }
  a.probabilities = normalComponentProbabilities(beta, a.rho);
  addPairs(a);
  a.model = modelWithin(host.model, at);
  addBounds(a);
  return a;
}

SystemReliability analyzeSystemReliability(const Scenario& s, const SystemGeometry& g,
                                           const AnalysisOptions& options) {
  if (const Validation e = options.validationError()) throw InputError(e->within("analysis"));
  SystemReliability r;
  r.rho_source = s.correlation.kind;
  const ConfiguredSystem arms = seriesOfArms(s), followers = parallelOfFollowers(s, g);
  // The series, the mixed and the parallel system are analysed concurrently (their model pairs
  // dominate); their errors are rethrown in that order, as a sequential run would meet them.
  const bool mixed = s.system && s.system->mixesRoles();
  std::optional<SystemAnalysis> series, mixed_system, parallel;
  std::exception_ptr series_error, mixed_error, parallel_error;
  detail::parallelInvoke(
      [&] {
        series_error = captured([&] { series = analyzeSystem(s, arms.system, arms.components, options); });
      },
      [&] {
        mixed_error = captured([&] {
          if (mixed) mixed_system = analyzeMixedSystem(s, g, options);
        });
      },
      [&] {
        parallel_error = captured([&] {
          if (!followers.components.empty())
            parallel = analyzeSystem(s, followers.system, followers.components, options);
        });
      });
  if (series_error) std::rethrow_exception(series_error);
  r.systems.push_back(std::move(*series));
  if (mixed_error) std::rethrow_exception(mixed_error);
  if (parallel_error) std::rethrow_exception(parallel_error);
  if (parallel) {
    r.systems.push_back(std::move(*parallel));
    const SeriesBounds& sb = *r.systems.front().series;
    const ParallelBounds& pb = *r.systems.back().parallel;
    ReliabilityMetrics m;
    m.eta_series = percent(sb.wide, sb.narrow);
    m.eta_parallel = percent(pb.wide, pb.narrow);
    m.lambda_wide = percent(sb.wide, pb.wide);
    m.lambda_narrow = percent(sb.narrow, pb.narrow);
    r.metrics = m;
  }
  if (mixed) {
    r.systems.push_back(std::move(*mixed_system));
  } else if (s.system) {
    const SystemAnalysis* host =
        r.find(s.system->allFollowers() ? SystemKind::kParallel : SystemKind::kSeries);
    r.systems.push_back(analyzeWithin(s, *host, *s.system));
  }
  return r;
}

}  // namespace mmrel
