#pragma once
// P(|e_1| > delta, |e_2| > delta) for a correlated pair of 3-D Gaussian errors, by block polar
// coordinates: each block whitened (e_b = F_b y_b, F_b F_b' = Sigma_bb) and written y_b = rho_b v_b with
// v_b on the unit sphere. For fixed directions (v_1, v_2) the event is the quadrant rho_b > d_b(v_b) =
// delta / |F_b v_b| of a bivariate Gaussian in (rho_1, rho_2), whose rho_1^2 rho_2^2-weighted mass is a
// one-dimensional integral of closed-form rays. What is left is a smooth (analytic) integral over the
// two spheres, done by product rules: Gauss-Legendre in cos(theta) and the trapezoid rule in phi, with the
// poles on the integrand's peak (for the second sphere, the peak given each node of the first) and the
// nodes drawn toward it by a conformal dilation of the sphere when the peak is sharp (far tails). The
// outer sphere is a hemisphere: the integrand is even under (v_1, v_2) -> (-v_1, -v_2).
#include <array>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace mmrel::detail {

class BlockPolarPair {
 public:
  /// nullopt when the pair's whitened correlation is singular (a canonical correlation of 1): there is
  /// no joint density, and the caller integrates otherwise.
  static std::optional<BlockPolarPair> make(const Eigen::MatrixXd& covariance, double delta);

  /// The probability by the product rules with `nodes` Gauss-Legendre nodes in cos(theta) on each
  /// sphere, and the integrand evaluations it took.
  std::pair<double, std::size_t> integrate(int nodes) const;

  /// The rule levels integrate() accepts, ascending.
  static const std::vector<int>& levels();

  /// About the integrand evaluations integrate(level) takes: two hemispheres of level x 2 level nodes
  /// inside each of the outer hemisphere's level x 2 level nodes.
  static double evaluationsAt(int level);

  struct Peak;  ///< a local maximum of the integrand on a sphere (block_polar_pair.cpp)

 private:
  BlockPolarPair() = default;
  double profile(const Eigen::Vector3d& v1) const;
  double integrand(const Eigen::Vector3d& v1, const Eigen::Vector3d& v2) const;
  Peak innerPeak(const Eigen::Vector3d& v1) const;
  void placeOuterRule();
  double innerIntegral(const Eigen::Vector3d& v1, int nodes, std::size_t& evaluations) const;

  Eigen::Matrix3d f1_, f2_;          // whitening factors of the blocks
  Eigen::Matrix3d o11_, o12_, o22_;  // blocks of the inverse whitened correlation
  Eigen::Matrix3d r_;                // the whitened cross-correlation R = F1^-1 Sigma_12 F2^-T
  Eigen::Vector3d axis1_, axis2_;    // each block's whitened direction of largest error
  double delta_ = 0.0, prefactor_ = 0.0;
  // The outer hemisphere's pole, principal axes and stretches: the same at every level.
  Eigen::Vector3d outer_pole_;
  std::array<Eigen::Vector3d, 2> outer_axes_;
  Eigen::Vector2d outer_stretch_;
};

}  // namespace mmrel::detail
