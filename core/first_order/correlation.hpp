#pragma once
// Correlation of two arms' performance functions derived from the common-cause input model of the
// sampler: the k-th standard-normal input of every arm is sqrt(c) Z_k + sqrt(1 - c) Z_ik, Z_k shared.
#include "mmrel/core/first_order/arm_reliability.hpp"

namespace mmrel {

/// Number of quasi-Monte Carlo points of derivedCorrelation.
inline constexpr int kDerivedCorrelationPoints = 1 << 18;

/// corr(g_i, g_j) = corr(|e_i|, |e_j|) under the first-order model, where (e_i, e_j) is Gaussian with
/// Cov(e_i, e_j) = c A_i A_j^T (A = J diag(sigma); inputs with the same index share a factor, extra
/// inputs of a longer chain are private). Computed deterministically by a Sobol quasi-Monte Carlo
/// rule over the 6-D Gaussian with kDerivedCorrelationPoints points (error well below 1e-3; the
/// tests check it against the closed form for rank-one errors). Returns 0 for c = 0 exactly.
double derivedCorrelation(const FirstOrderError& a, const FirstOrderError& b, double coupling);

/// The same for one arm at two configurations, whose errors share every input: Cov(e_a, e_b) = A_a A_b^T.
double sameArmCorrelation(const FirstOrderError& a, const FirstOrderError& b);

/// The normal-copula correlation implied by a pair probability: the rho in [-1, 1] with
/// Phi2(-beta_i, -beta_j; rho) = pair_pf (Phi2 increases with rho; bisection to 1e-15).
/// A pair_pf outside [Phi2(.; -1), Phi2(.; 1)] gives -1 or 1. Throws InputError for a non-finite beta
/// or a pair_pf outside [0, 1].
double impliedCorrelation(double beta_i, double beta_j, double pair_pf);

}  // namespace mmrel
