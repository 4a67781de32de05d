#pragma once
// The bivariate standard normal CDF, accurate in relative terms wherever the result is a normal double.
//
// Where the probability is at least 1e-3, Genz's version of the Drezner-Wesolowsky formula (A. Genz,
// "Numerical computation of rectangular bivariate and trivariate normal and t probabilities",
// Statistics and Computing 14, 2004) gives it to ~1e-16 absolute. Below, the result comes from the
// one-dimensional conditional form
//   Phi2(h, k; rho) = int_{-inf}^{min(h,k)} phi(x) Phi((max(h,k) - rho x) / sqrt(1 - rho^2)) dx,
// whose integrand is positive and log-concave: the integral is taken around the integrand's peak by
// adaptive Gauss-Kronrod quadrature, relative to the peak value, so the relative accuracy (~1e-14) holds
// down to results of 1e-300 (both limits at -37) for |rho| up to 1 - 1e-3 and beyond.

namespace mmrel {

/// Phi2(h, k; rho) = P(X <= h, Y <= k) for standard normals X, Y with correlation rho (Eq. 28 of the
/// paper is Phi2(-beta_i, -beta_j; rho)).
///
/// rho = 0 gives Phi(h) Phi(k), rho = 1 gives Phi(min(h, k)) and rho = -1 gives P(-k <= X <= h), computed
/// without cancellation; h or k = -inf gives 0, +inf gives Phi of the other. Throws InputError, naming
/// the argument and its value, for NaN h, k or rho and for |rho| > 1.
double bivariateNormalCdf(double h, double k, double rho);

}  // namespace mmrel
