#include "mmrel/core/system_reliability.hpp"

#include <optional>

#include "mmrel/core/correlation.hpp"
#include "mmrel/core/error.hpp"

namespace mmrel {

namespace {

// The correlation matrix of the given components (indices into scenario.arms) under the scenario's
// correlation setting.
Eigen::MatrixXd componentCorrelation(const Scenario& s, const std::vector<int>& arm_indices,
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

SystemAnalysis analyzeComponents(const Scenario& s, const std::vector<int>& arm_indices,
                                 const std::vector<Eigen::VectorXd>& configurations) {
  SystemAnalysis a;
  for (std::size_t k = 0; k < arm_indices.size(); ++k) {
    const ArmSpec& arm = s.arms[static_cast<std::size_t>(arm_indices[k])];
    const RobotSpec& robot = s.robotOf(arm);
    ComponentReliability c{arm.name,
                           configurations[k],
                           analyzeArmReliability(robot.model(), robot.random, configurations[k], s.delta),
                           {}};
    c.sensitivities =
        linearExactSensitivities(c.reliability.error, robot.random, s.delta, c.reliability.linear_exact.pf);
    a.components.push_back(std::move(c));
  }
  a.rho = componentCorrelation(s, arm_indices, a.components);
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

PercentMetric percent(const Interval& reference, const Interval& other) {
  return {lengthReductionPercent(reference, other), lengthReductionPercentRounded(reference, other)};
}

}  // namespace

SystemReliability analyzeSystemReliability(const Scenario& s, const SystemGeometry& g) {
  SystemReliability r;
  r.rho_source = s.correlation.kind == CorrelationSpec::Kind::kCommon   ? "given"
                 : s.correlation.kind == CorrelationSpec::Kind::kMatrix ? "matrix"
                                                                        : "derived";
  std::vector<int> all;
  std::vector<Eigen::VectorXd> desired;
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    all.push_back(static_cast<int>(i));
    desired.push_back(s.arms[i].q);
  }
  r.series_system = analyzeComponents(s, all, desired);
  r.series = seriesBounds(r.series_system.probabilities);
  r.series_methods = methodsOf(r.series_system, /*series=*/true);

  if (s.system && !s.system->followers) r.general_system = analyzeGeneralSystem(s, r.series_system);
  if (!g.leader || g.followers.empty()) return r;
  std::vector<int> followers;
  std::vector<Eigen::VectorXd> adjusted;
  for (const FollowerSolution& f : g.followers) {
    followers.push_back(s.armIndex(f.name));
    adjusted.push_back(f.ik.best().q);
  }
  r.parallel_system = analyzeComponents(s, followers, adjusted);
  r.parallel = parallelBounds(r.parallel_system->probabilities);
  r.parallel_methods = methodsOf(*r.parallel_system, /*series=*/false);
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
  const SystemSpec& spec = *scenario.system;
  GeneralSystemAnalysis g;
  g.name = spec.name;
  g.structure = spec.structure;
  g.followers = spec.followers;
  for (const ComponentRef& component : spec.components) {
    const std::string name = scenario.componentName(component);
    g.component_names.push_back(name);
    int index = -1;
    for (std::size_t c = 0; c < host.components.size(); ++c) {
      if (host.components[c].name == scenario.arms[static_cast<std::size_t>(component.arm)].name)
        index = static_cast<int>(c);
    }
    if (index < 0) throw InputError("system: component \"" + name + "\" is not part of the analysed system");
    g.components.push_back(index);
  }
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
  return g;
}

}  // namespace mmrel
