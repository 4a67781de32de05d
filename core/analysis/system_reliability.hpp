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
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/system_geometry.hpp"

namespace mmrel {

struct ComponentReliability {
  std::string name;
  int arm = 0;        ///< index into Scenario::arms: the components of one arm share its random inputs
  Eigen::VectorXd q;  ///< configuration analysed, radians
  ArmReliability reliability;
  std::vector<InputSensitivity> sensitivities;  ///< of reliability.linear_exact.pf (linearExactSensitivities)
};

struct PairFailure {
  int first = 0, second = 0;  ///< component indices
  double rho = 0.0;
  double pf = 0.0;  ///< P(E_i E_j), Eq. 28
};

/// The joint probabilities the first-order error model itself implies (the sampler's model, linearized),
/// and the bounds they give: the marginals are the linear-exact Pf, the pairs and triples
/// jointErrorNormExceedance of the components' joint error covariance (shared inputs of one arm, the
/// scenario's input_coupling between arms).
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
  /// narrow_best_order, hunter, lp, lp3 (series and parallel structures) or lp, lp3 (general ones) from
  /// these probabilities.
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

/// One system (series of arms, or parallel of followers) with its bounds from the FOSM indices.
struct SystemAnalysis {
  std::vector<ComponentReliability> components;
  Eigen::MatrixXd rho;
  std::vector<PairFailure> pairs;
  ComponentProbabilities probabilities;
  FirstOrderModel model;
};

struct PercentMetric {
  double full = 0.0;     ///< at full precision
  double rounded = 0.0;  ///< from interval lengths rounded to 3 significant digits (Table 5's form)
};

struct ReliabilityMetrics {
  PercentMetric eta_series, eta_parallel;    ///< Eq. 32: narrow vs wide
  PercentMetric lambda_wide, lambda_narrow;  ///< Eq. 33: parallel vs series
};

/// The scenario's general system (cut sets, link sets or k-out-of-n) with its LP bounds: `first_order`
/// (the marginals only, the wide-bounds analogue and eta's reference), `lp` (with the pairs) and `lp3`
/// (with the triples, for 3 or more components; exact for 3).
struct GeneralSystemAnalysis {
  std::string name;
  SystemStructure structure;
  std::vector<std::string> component_names;  ///< for people and JSON (Scenario::componentName)
  std::vector<int> components;  ///< indices into the series (or, for followers, the parallel) system
  bool followers = false;
  ComponentProbabilities probabilities;
  std::vector<NamedInterval> methods;
  std::vector<NamedInterval> model_methods;  ///< lp, lp3 from the host's FirstOrderModel
  /// A system mixing arms and followers (SystemSpec::mixed): its own components at their
  /// configurations, whose first-order model joins one arm's two configurations; `components` index it.
  std::optional<SystemAnalysis> own;
};

struct SystemReliability {
  /// Where the paper's rho comes from (the scenario's correlation setting).
  CorrelationSpec::Kind rho_source = CorrelationSpec::Kind::kDerived;
  SystemAnalysis series_system;
  SeriesBounds series;
  std::vector<NamedInterval> series_methods;  ///< every method's interval (bound_methods.hpp)
  std::optional<SystemAnalysis> parallel_system;
  std::optional<ParallelBounds> parallel;
  std::vector<NamedInterval> parallel_methods;
  std::optional<ReliabilityMetrics> metrics;
  std::optional<GeneralSystemAnalysis> general_system;

  /// The first-order model of the system the general system's components come from (the series
  /// system, or the followers' parallel one).
  const FirstOrderModel& generalSystemModel() const {
    if (general_system && general_system->own) return general_system->own->model;
    return general_system && general_system->followers ? parallel_system->model : series_system.model;
  }
};

/// The LP bounds of the scenario's general system from the probabilities (and FOSM indices, for the
/// triples) of its components in `host` (the series system, or the followers' parallel system).
GeneralSystemAnalysis analyzeGeneralSystem(const Scenario& scenario, const SystemAnalysis& host);
/// The same over the given indices of `host`'s components, one per component of the scenario's system.
GeneralSystemAnalysis generalSystemOver(const Scenario& scenario, const SystemAnalysis& host,
                                        const std::vector<int>& indices);

/// How the analytic part is computed (beyond the scenario itself).
struct AnalysisOptions {
  /// Accuracy and budget of the first-order model's pairs and triples (jointErrorNormExceedance).
  JointExceedanceOptions model;
  /// Accuracy of the joint probabilities of a task's consecutive steps (StepPairIntegrator).
  StepPairOptions step_pairs;
  /// Whether to compute the first-order model's pairs and triples and its bounds. A task's per-step
  /// systems leave them out when the arms are coupled, where each pair is an integral of a second or more.
  bool first_order_model = true;
  /// A task's paths of at most this many steps get bounds from every pair of their steps (Ditlevsen,
  /// Kounias, Hunter, LP over 2^K atoms); longer ones the chain of consecutive steps. At most 16.
  std::size_t max_all_pair_steps = 16;
  /// Empty if valid, else the violated constraint, starting with the option's name ("model. ...").
  Validation validationError() const;
};

/// One system at given configurations: the series system of these arms, or the parallel system of these
/// followers; `methods` are the paper's (FOSM and the scenario's rho, every method), analysis.model.methods
/// the first-order model's. The building block of analyzeSystemReliability, which a task calls at every
/// step. Throws InputError like analyzeSystemReliability.
struct SystemAtConfigurations {
  SystemAnalysis analysis;
  std::vector<NamedInterval> methods;
};
SystemAtConfigurations analyzeSystemAt(const Scenario& scenario, const std::vector<int>& arms,
                                       const std::vector<Eigen::VectorXd>& configurations, bool series,
                                       const AnalysisOptions& options = {});

/// The scenario's general system when it mixes arms and followers (SystemSpec::mixed): analysed as its
/// own system of its components at their configurations (an arm's desired one, a follower's IK one),
/// so that the first-order model joins an arm and its own follower through their shared inputs, and
/// the paper's rho between them is their errors' correlation (sameArmCorrelation).
GeneralSystemAnalysis analyzeMixedSystem(const Scenario& s, const SystemGeometry& geometry,
                                         const AnalysisOptions& options);

/// Throws InputError (bad correlation, invalid options) like the functions it calls.
SystemReliability analyzeSystemReliability(const Scenario& scenario, const SystemGeometry& geometry,
                                           const AnalysisOptions& options = {});

}  // namespace mmrel
