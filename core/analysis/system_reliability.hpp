#pragma once
// The analytic part of the paper's pipeline on a scenario: each arm's fosm and linear-exact results
// at its desired configuration, the pairwise joint failure probabilities, the series intervals; after
// the leader-follower conversion (the leader's failure probability is 0), the followers at their IK
// configurations and the parallel intervals; eta (Eq. 32) and lambda (Eq. 33).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/first_order/joint_exceedance.hpp"
#include "mmrel/core/first_order/step_exceedance.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/component.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/core/model/system.hpp"

namespace mmrel {

/// One component's reliability at its configuration (Section 2.2): the first-order error, FOSM and the
/// linear-exact Pf, and which tolerance drives the latter.
struct ComponentReliability {
  Component component;  ///< its identity and configuration; the components of one arm share its inputs
  ArmReliability reliability;
  std::vector<InputSensitivity> sensitivities;  ///< of reliability.linear_exact.pf (linearExactSensitivities)
};

/// The paper's joint failure of two components of a system.
struct PairFailure {
  ComponentId first, second;
  double rho = 0.0;
  double pf = 0.0;  ///< P(E_i E_j), Eq. 28
};

/// The joint probabilities the first-order error model itself implies (the sampler's model, linearized),
/// and the bounds they give: the marginals are the linear-exact Pf, the pairs and triples
/// jointErrorNormExceedance of the components' joint error covariance (shared inputs of one arm, the
/// scenario's input_coupling between arms). Matrices are over the positions of the system's components.
struct FirstOrderModel {
  ComponentProbabilities probabilities;  ///< pf: linear-exact; pf_pair: P(|e_i| > delta, |e_j| > delta)
  Eigen::MatrixXd implied_rho;           ///< impliedCorrelation(beta_i, beta_j, P_ij), beta linear-exact
  Eigen::MatrixXd pair_relative_error;   ///< the stated relative error of each P_ij (0 where exact)
  /// P(E_i E_j E_k) of the model, where every triple's relative error is at most kModelTripleTolerance
  /// (and m <= kMaxModelTripleComponents); otherwise none, and lp3 is not reported.
  std::optional<TripleProbabilities> triples;
  double triple_relative_error = 0.0;  ///< the largest, of those computed
  /// The stated numerical error of the pairs and triples the bounds rest on, summed in absolute terms:
  /// Ditlevsen, Hunter and (for three components) lp3 move by at most this much when they move; the
  /// verdicts of the model's intervals widen them by it on each side.
  double absolute_error = 0.0;
  /// The model's intervals: narrow_best_order, hunter, lp, lp3 (series and parallel structures) or lp,
  /// lp3 (general ones) from these probabilities.
  std::vector<NamedInterval> methods;
  std::string note;  ///< why lp3 is missing, where it is
};

/// The methods the model's intervals are reported by, kept from a figure's full list: narrow_best_order,
/// hunter, lp, lp3 (whichever the list has).
std::vector<NamedInterval> modelBoundMethods(const std::vector<NamedInterval>& all);

/// The model's triples are computed for systems of at most this many components (m(m-1)(m-2)/6
/// 9-dimensional integrals) and used by lp3 when each is resolved to this relative error.
inline constexpr int kMaxModelTripleComponents = 6;
inline constexpr double kModelTripleTolerance = 1e-2;

/// One system's analytic reliability: its components at their configurations, the paper's model (FOSM
/// indices, the scenario's rho, Eq. 28) with its bounds by every method, and the first-order model's.
struct SystemAnalysis {
  System system;                                 ///< the definition
  std::vector<ComponentReliability> components;  ///< one per system.components, in its order
  Eigen::MatrixXd rho;                           ///< the paper's rho between the components
  std::vector<PairFailure> pairs;                ///< every pair, Eq. 28
  ComponentProbabilities probabilities;          ///< Phi(-beta_i) of FOSM and the pairs
  /// The paper's intervals by every method that applies (bound_methods.hpp): the series or parallel
  /// methods, or the LP family of a general structure (first_order, lp, lp3).
  std::vector<NamedInterval> methods;
  std::optional<SeriesBounds> series;      ///< kSeries: the wide and narrow bounds with their orderings
  std::optional<ParallelBounds> parallel;  ///< kParallel
  FirstOrderModel model;

  /// The reliability of a component of the system, or nullptr.
  const ComponentReliability* component(const ComponentId& id) const;
};

struct PercentMetric {
  double full = 0.0;     ///< at full precision
  double rounded = 0.0;  ///< from interval lengths rounded to 3 significant digits (Table 5's form)
};

struct ReliabilityMetrics {
  PercentMetric eta_series, eta_parallel;    ///< Eq. 32: narrow vs wide
  PercentMetric lambda_wide, lambda_narrow;  ///< Eq. 33: parallel vs series
};

struct SystemReliability {
  /// Where the paper's rho comes from (the scenario's correlation setting).
  CorrelationSpec::Kind rho_source = CorrelationSpec::Kind::kDerived;
  /// The series system of the arms at their desired configurations; with a leader, the parallel system
  /// of the followers at their IK configurations; the scenario's general system, if any.
  std::vector<SystemAnalysis> systems;
  std::optional<ReliabilityMetrics> metrics;  ///< with a leader

  /// The system of that kind, or nullptr.
  const SystemAnalysis* find(SystemKind kind) const;
  /// The system whose components include this one: the series system for an arm, the parallel system
  /// for a follower (then a general system mixing both), or nullptr.
  const SystemAnalysis* hostOf(const ComponentId& id) const;
};

/// How the analytic part is computed (beyond the scenario itself).
struct AnalysisOptions {
  /// Accuracy and budget of the first-order model's pairs and triples (jointErrorNormExceedance).
  JointExceedanceOptions model;
  /// Accuracy of the joint probabilities of a task's consecutive steps (StepPairIntegrator).
  StepPairOptions step_pairs;
  /// Whether to compute the first-order model's pairs and triples and its bounds. A task's per-step
  /// systems leave them out when the arms are coupled, where each pair is an integral of a second or more.
  bool first_order_model = true;
  /// Whether to compute each component's sensitivities of its linear-exact Pf (three sphere integrals
  /// each, slow at tiny Pf): a task's steps and the design's search, which need probabilities only, leave
  /// them out.
  bool sensitivities = true;
  /// A task's paths of at most this many steps get bounds from every pair of their steps (Ditlevsen,
  /// Kounias, Hunter, LP over 2^K atoms); longer ones the chain of consecutive steps. At most 16.
  std::size_t max_all_pair_steps = 16;
  /// Empty if valid, else the violated constraint, starting with the option's name ("model. ...").
  Validation validationError() const;
};

/// One system of components at their configurations (components: one per system.components, in its
/// order): the paper's intervals by the methods of its kind (series, parallel, or the LP family of a
/// general structure) and the first-order model's. The building block of analyzeSystemReliability,
/// which a task calls at every step. Throws InputError like analyzeSystemReliability.
SystemAnalysis analyzeSystem(const Scenario& scenario, const System& system,
                             const std::vector<Component>& components, const AnalysisOptions& options = {});

/// A general system over some components of `host` (an analysed series or parallel system): their
/// reliability, the paper's rho and the first-order model's pairs and triples taken from the host, and
/// the LP family's intervals on both. Throws InputError for a component the host does not have.
SystemAnalysis analyzeWithin(const Scenario& scenario, const SystemAnalysis& host, const System& system);

/// Throws InputError (bad correlation, invalid options) like the functions it calls.
SystemReliability analyzeSystemReliability(const Scenario& scenario, const SystemGeometry& geometry,
                                           const AnalysisOptions& options = {});

}  // namespace mmrel
