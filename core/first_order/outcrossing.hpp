#pragma once
// Rice's outcrossing rate of an arm's first-order position error along a task, and the first-passage
// estimate it gives. With the clearances fixed in time the error e(t) = S(t) u (u ~ N(0, I) the arm's
// standardized inputs, S the scaled Jacobian along the path) is a smooth Gaussian vector process, and
// the rate at which it leaves the ball |e| <= delta is Rice's surface integral
//   nu(t) = int_{|e| = delta} E[(n'de/dt)^+ | e] f_e(e) dA,
// with n = e / delta the outward normal. Every sample that fails at some time in [t_0, T] either fails
// at t_0 or crosses out at least once, so P_fp <= P(t_0) + int nu dt (equality when no sample crosses
// out twice, as in the tail). The assumptions, stated in the report: the first-order error model, a
// differentiable path (dS/dt = dS/dq q', the joint velocity q' by central differences of the steps), and
// clearances fixed in time (with fresh or AR(1) clearances the process is not differentiable and has no
// outcrossing rate).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/kinematics/trajectory.hpp"

namespace mmrel {

/// nu at one instant for e ~ N(0, covariance) (positive definite), Cov(de/dt, e) = cross and
/// Cov(de/dt) = velocity_covariance: conditioned on e = delta n, n'de/dt is normal with mean
/// delta n'K C^-1 n and variance n'(V - K C^-1 K')n, whose positive part has mean m Phi(m/s) + s phi(m/s);
/// integrated over the sphere by nested adaptive Gauss-Kronrod (the largest eigenvector of C at the pole,
/// the azimuth inside). Throws InputError for delta <= 0 or a covariance that is not positive definite.
double ballOutcrossingRate(const Eigen::Matrix3d& covariance, const Eigen::Matrix3d& cross,
                           const Eigen::Matrix3d& velocity_covariance, double delta);

struct Outcrossing {
  bool applies = false;
  std::string reason;            ///< why not, when !applies
  double pf = 0.0;               ///< min(1, P(t_0) + integrated_rate)
  double integrated_rate = 0.0;  ///< int nu dt over the task (trapezoid on the steps)
  std::vector<double> rate;      ///< nu(t_k), 1/s
};

/// int nu dt by the trapezoid rule on the steps.
double integrateRate(const std::vector<double>& rate, const std::vector<double>& t);

/// Rice's estimate for one component's path: S(t_k) = scaled_jacobians[k] and dS/dt(t_k) =
/// velocities[k], p0 = P(t_0). Does not apply (with the reason) to clearances that change in time or to
/// a step whose error covariance is singular.
Outcrossing pathOutcrossing(const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& scaled_jacobians,
                            const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& velocities,
                            const std::vector<double>& t, double delta, double p0, ClearanceInTime clearance);

}  // namespace mmrel
