#pragma once
// First- and second-order reliability methods (FORM / SORM) for a limit state in standard normal space.
//
// A limit state g(u), u ~ N(0, I_n), fails where g(u) <= 0. A design point is a point u* of the limit
// surface g = 0 closest to the origin (locally): u* = beta alpha with alpha = -grad g / |grad g| the unit
// normal pointing into the failure domain. FORM replaces the failure domain by the half-space
// {alpha . u >= beta}, Pf = Phi(-beta); SORM by the osculating paraboloid
//   g / |grad g| ~ beta - u_n + 0.5 sum_i kappa_i u_i^2   (u_n along alpha, u_i in the tangent plane),
// whose principal curvatures kappa_i enter Breitung's, Hohenbichler-Rackwitz's and Tvedt's formulas.
// A positive curvature bends the surface away from the origin: the failure domain is smaller than the
// half-space and the SORM probability below the FORM one.
//
// Several design points (e.g. the two mirror-image points of an arm's position error, Section 2.2) are
// combined by the probability of the union of their half-spaces (multi-point FORM, Der Kiureghian and
// Dakessian, "Multiple design points in first and second-order reliability", Structural Safety 20, 1998).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/form/limit_state.hpp"
#include "mmrel/core/form/sorm.hpp"

namespace mmrel {

// The limit state is the one interface of limit_state.hpp; without a gradient (hasGradient() false)
// FORM takes central differences of the value.

struct FormOptions {
  int max_iterations = 200;  ///< HL-RF iterations per design-point search
  /// Converged when the full HL-RF step |u_next - u| is at most this times max(1, |u|) ...
  double step_tolerance = 1e-9;
  /// ... and |g(u)| is at most this times |g(0)| (times 1 when g(0) = 0). Values of g below it count as
  /// rounding noise: there the line search judges a step by the HL-RF residual, not by the merit function.
  double value_tolerance = 1e-12;
  double difference_step = 1e-6;  ///< central-difference step of the gradient, in standard units
  double hessian_step = 1e-4;     ///< central-difference step of the Hessian, in standard units
  bool compute_sorm = true;       ///< curvatures and SORM at every converged design point
  /// Two converged points are the same design point when their distance is at most this times the
  /// larger |beta|.
  double distinct_tolerance = 1e-3;
  int max_design_points = 16;  ///< form() stops collecting distinct design points at this many

  /// Empty when every option is valid, else a message naming the first bad option and its value.
  Validation validationError() const;
};

struct DesignPoint {
  Eigen::VectorXd u;         ///< the point found (on g = 0 when converged)
  Eigen::VectorXd alpha;     ///< -grad g / |grad g| at u: the unit normal pointing into the failure domain
  Eigen::VectorXd gradient;  ///< grad g at u
  double beta = 0.0;         ///< alpha . u: |u|, negative when the origin fails (g(0) <= 0)
  double g_value = 0.0;      ///< g(u)
  int iterations = 0;
  bool converged = false;
  double pf_form = 0.0;  ///< Phi(-beta)
  SormResult sorm;       ///< computed for converged points only (and with options.compute_sorm)
  /// Second-order condition of min |u| subject to g = 0: every 1 + beta kappa_i > 0. A converged point
  /// that fails it is a saddle or a maximum of the distance (a stationary point, not a design point).
  /// True when SORM was not computed.
  bool local_minimum = true;
  std::string note;  ///< why the search stopped when not converged
};

/// Hasofer-Lind-Rackwitz-Fiessler iteration from `start`, with the step length chosen by Armijo
/// backtracking on the merit function m(u) = |u|^2 / 2 + c |g(u)| (the improved HL-RF of Zhang and Der
/// Kiureghian, 1995); on the surface (|g| within the value tolerance) by the decrease of the HL-RF residual,
/// which the merit function cannot resolve there. Throws InputError for invalid options, a limit state
/// without value function or of dimension < 1, or a start of the wrong size or not finite. A search that does
/// not converge returns converged = false with a note, not an exception.
DesignPoint designPoint(const LimitState& limit_state, const Eigen::VectorXd& start,
                        const FormOptions& options = {});

/// Principal curvatures at a design point u with gradient `gradient` there: the eigenvalues of
/// Q^T H Q / |grad g|, H the Hessian of g by central differences (of the gradient, or of the values when
/// the limit state has none), Q an orthonormal basis of the tangent plane orthogonal to grad g.
/// Ascending; empty for n = 1.
Eigen::VectorXd principalCurvatures(const LimitState& limit_state, const Eigen::VectorXd& u,
                                    const Eigen::VectorXd& gradient, const FormOptions& options = {});

/// P(union of the half-spaces {alpha_k . u >= beta_k}), u ~ N(0, I).
struct HalfSpaceUnion {
  double probability = 0.0;  ///< exact for K <= 3, else Hunter's upper bound
  double lower = 0.0;        ///< equal to probability for K <= 3, else Ditlevsen's lower bound
  bool is_upper_bound = false;
  Eigen::MatrixXd correlation;  ///< R_kl = alpha_k . alpha_l
  Eigen::MatrixXd pair;         ///< P_kl = Phi2(-beta_k, -beta_l; R_kl), diagonal Phi(-beta_k)
};

/// `alphas` holds one unit normal per column (n x K), `betas` the K indices. K <= 3 exactly by
/// inclusion-exclusion on the half-spaces themselves, P = sum P_k - sum P_kl + P_123, which keeps the
/// relative accuracy of tiny probabilities; K > 3 by Hunter's spanning-tree upper bound and Ditlevsen's
/// best-ordering lower bound on the same P_kl. Throws InputError for sizes that disagree, K = 0, a
/// non-finite beta or a column that is not a unit vector (to 1e-8).
HalfSpaceUnion halfSpaceUnionProbability(const Eigen::VectorXd& betas, const Eigen::MatrixXd& alphas);

struct FormResult {
  /// Distinct converged stationary points, ascending beta. Those with local_minimum = false are kept for
  /// inspection but left out of the multi-point estimates.
  std::vector<DesignPoint> design_points;
  std::vector<int> union_points;  ///< indices into design_points of the local minima combined below
  int searches = 0;               ///< designPoint runs, starts and mirror restarts
  int failed_searches = 0;        ///< runs that did not converge

  double pf_single = 0.0;  ///< Phi(-beta) of design_points[0]; NaN without a converged point
  /// Probability of the union of the half-spaces of the union_points: exact for K <= 3, else an upper
  /// bound (multi_is_upper_bound) with pf_multi_lower a lower bound.
  double pf_multi = 0.0;
  double pf_multi_lower = 0.0;
  bool multi_is_upper_bound = false;
  HalfSpaceUnion union_detail;
  /// Multi-point SORM: pf_multi with each point's FORM term Phi(-beta_k) replaced by its SORM value,
  /// pf_multi + sum_k (sorm_k - Phi(-beta_k)); the pairwise overlaps stay at their FORM values (they
  /// vanish for mirror-image points). NaN where a formula is undefined at one of the points; not clamped
  /// to [0, 1], so a value above 1 shows that the asymptotic formulas have broken down.
  double sorm_multi_breitung = 0.0;
  double sorm_multi_hohenbichler = 0.0;
  double sorm_multi_tvedt = 0.0;
  /// Why a value is missing or not to be trusted (no converged search, a SORM value outside [0, 1], a
  /// search stopped at its limit), "; "-separated; empty when there is nothing to say.
  std::string note;

  /// The multi-point SORM methods ("breitung", "hohenbichler", "tvedt") whose value is finite but
  /// outside [0, 1]: there the asymptotic formula has broken down and the value is not a probability.
  std::vector<std::string> sormOutsideUnitInterval() const;
  /// FORM's importance factors alpha_k^2 of the nearest design point (design_points[0]), one per
  /// dimension of the standard space; empty without a converged point. They sum to 1.
  std::vector<double> importanceFactors() const;
};

/// Multi-point FORM / SORM: designPoint from every start and, right after each new distinct design point
/// u, from its mirror image -u (a second design point often lies opposite, e.g. for g = b - |u_1|).
/// Throws InputError for no start or as designPoint.
FormResult form(const LimitState& limit_state, const std::vector<Eigen::VectorXd>& starts,
                const FormOptions& options = {});

}  // namespace mmrel
