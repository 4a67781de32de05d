#pragma once
// The trivariate standard normal CDF, accurate in relative terms on small values too.
//
// The result is the one-dimensional conditional form
//   Phi3 = int_{-inf}^{h1} phi(x) Phi2((h2 - r12 x) / s2, (h3 - r13 x) / s3; rho_23|1) dx,
//   s2 = sqrt(1 - r12^2), s3 = sqrt(1 - r13^2), rho_23|1 = (r23 - r12 r13) / (s2 s3),
// conditioned on the variable most correlated with the other two (the roles of 1, 2 and 3 are
// relabelled). That keeps |rho_23|1| the smallest: near a singular matrix a rho near +-1, whose rounding
// 1 / sqrt(1 - rho^2) would amplify over the whole range, becomes a short step in x instead.
//
// The integrand is positive and log-concave (Prekopa) with curvature at most -1: its peak is found by a
// bracketed secant search on the slope of its logarithm, and the integral is taken, relative to the
// peak value, by adaptive Gauss-Kronrod quadrature over the region where the integrand is within
// exp(-46) of its peak, split at the peak and around the steps of the integrand (where the arguments of
// Phi2 and of its conditional factors change sign). Phi2 is bivariateNormalCdf (1e-15 absolute, 1e-10
// relative), taken through the quadrant around the origin where absolute accuracy is enough. The result
// is accurate to ~1e-15 absolute and, down to ~1e-300, to ~1e-13 relative; results below the normal
// range (2.2e-308) are returned as 0. Degenerate cases are reduced exactly: |r| = 1 to a bivariate or to
// a one-dimensional integral over an interval, a variable independent of the others to a product.

namespace mmrel {

/// Phi3(h1, h2, h3; r12, r13, r23) = P(X1 <= h1, X2 <= h2, X3 <= h3) for standard normals with those
/// correlations.
///
/// The correlation matrix [[1, r12, r13], [r12, 1, r23], [r13, r23, 1]] may be singular (e.g. r12 = 1,
/// which needs r13 = r23, reduces to Phi2(min(h1, h2), h3; r13)); it must be positive semi-definite to
/// within 1e-10 on its smallest eigenvalue (the tolerance of the system bounds' matrix check). An h of
/// -inf gives 0, +inf the bivariate CDF of the other two. The value is symmetric under any permutation
/// of the variables (with their correlations), exactly: the computation depends only on the unordered
/// problem. Throws InputError, naming the argument and its value, for a NaN argument, a correlation
/// outside [-1, 1], or a matrix that is not positive semi-definite.
double trivariateNormalCdf(double h1, double h2, double h3, double r12, double r13, double r23);

}  // namespace mmrel
