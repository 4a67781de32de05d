#include "mmrel/core/kinematics/ik.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/Dense>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

constexpr double kStructureTol = 1e-12;

bool isZero(double v) {
  return std::abs(v) < kStructureTol;
}
bool isQuarterTurn(double alpha) {
  return std::abs(std::abs(alpha) - kPi / 2.0) < kStructureTol;
}
double sign(double v) {
  return v < 0.0 ? -1.0 : 1.0;
}

Eigen::Matrix3d rotZ(double t) {
  return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d rotX(double t) {
  return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

bool accepted(const PoseDifference& r, const IkOptions& o) {
  return r.position_mm <= o.position_tolerance_mm && r.rotation_rad <= o.orientation_tolerance_rad;
}

// Levenberg-Marquardt on the weighted pose error. Returns the final residual; q is updated in place.
PoseDifference levenbergMarquardt(const ArmModel& model, ArmData& data, const Transform& target,
                                  Eigen::VectorXd& q, const IkOptions& options, int iterations) {
  const int n = model.dof();
  Eigen::Matrix<double, 6, 1> weight;
  weight << 1, 1, 1, options.orientation_weight_mm, options.orientation_weight_mm,
      options.orientation_weight_mm;
  double lambda = options.damping_mm;
  forwardKinematics(model, data, q);
  Eigen::Matrix<double, 6, 1> err = weight.asDiagonal() * poseError(target, data.tool_pose);
  for (int it = 0; it < iterations; ++it) {
    const PoseDifference r = poseDifference(target, data.tool_pose);
    if (accepted(r, options)) break;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> jac = weight.asDiagonal() * geometricJacobian(model, data);
    const Eigen::MatrixXd jjt = jac * jac.transpose();
    const Eigen::MatrixXd damped = jjt + lambda * lambda * Eigen::MatrixXd::Identity(6, 6);
    const Eigen::VectorXd step = jac.transpose() * damped.ldlt().solve(err);
    Eigen::VectorXd trial = q + step;
    forwardKinematics(model, data, trial);
    const Eigen::Matrix<double, 6, 1> trial_err = weight.asDiagonal() * poseError(target, data.tool_pose);
    if (trial_err.norm() < err.norm()) {
      q = trial;
      err = trial_err;
      lambda = std::max(lambda * 0.3, 1e-9);  // near the solution this becomes Gauss-Newton
    } else {
      lambda *= 4.0;
      forwardKinematics(model, data, q);
      if (lambda > 1e9) break;
    }
    (void)n;
  }
  forwardKinematics(model, data, q);
  return poseDifference(target, data.tool_pose);
}

void wrapAll(Eigen::VectorXd& q) {
  for (int i = 0; i < q.size(); ++i) q[i] = wrapAngle(q[i]);
}

// Adds s to the list unless an equal configuration (mod 2 pi) is already there.
void addDistinct(std::vector<IkSolution>& list, IkSolution s) {
  for (const IkSolution& other : list) {
    if (jointDistance(other.q, s.q) < 1e-7) return;
  }
  list.push_back(std::move(s));
}

// splitmix64: deterministic start configurations for the numerical solver, no global RNG.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

double jointDistance(const Eigen::VectorXd& lhs, const Eigen::VectorXd& rhs) {
  double sum = 0.0;
  for (int i = 0; i < lhs.size(); ++i) {
    const double d = wrapAngle(lhs[i] - rhs[i]);
    sum += d * d;
  }
  return std::sqrt(sum);
}

bool hasClosedFormIk(const ArmModel& model) {
  if (model.dof() != 6) return false;
  const auto& l = model.links();
  return isQuarterTurn(l[0].alpha) && isZero(l[1].alpha) && isQuarterTurn(l[2].alpha) && !isZero(l[1].a) &&
         isZero(l[3].a) && isZero(l[4].a) && isZero(l[4].d) && isZero(l[5].a) && isQuarterTurn(l[3].alpha) &&
         isQuarterTurn(l[4].alpha);
}

IkBranch ikBranchOf(const ArmModel& model, const Eigen::VectorXd& q) {
  if (!hasClosedFormIk(model)) throw InputError("ikBranchOf: the arm has no spherical-wrist closed form");
  const auto& l = model.links();
  ArmData data(model);
  forwardKinematics(model, data, q);
  const Eigen::Vector3d w = data.frames[4].translation();  // the wrist centre, o_4 = o_5
  const double theta1 = q[0] + l[0].offset, theta3 = q[2] + l[2].offset, theta5 = q[4] + l[4].offset;
  const double phi3 = std::atan2(sign(l[2].alpha) * l[3].d, l[2].a);  // closedFormIk's straight arm
  auto signOf = [](double v) { return v >= 0.0 ? 1 : -1; };
  return {signOf(std::cos(theta1) * w.x() + std::sin(theta1) * w.y()), signOf(wrapAngle(theta3 - phi3)),
          signOf(std::sin(theta5))};
}

std::vector<IkSolution> closedFormIk(const ArmModel& model, const Transform& target,
                                     const Eigen::VectorXd* q_hint, const IkOptions& options) {
  if (!hasClosedFormIk(model)) throw InputError("closedFormIk: the arm has no spherical-wrist closed form");
  const auto& l = model.links();
  ArmData data(model);
  std::vector<IkSolution> solutions;

  // Flange pose and wrist centre: the flange origin is o_5 + d_6 z_5 with z_5 = R_06 Rx(-alpha_6) e_z.
  const Transform flange = target * model.tool().inverse();
  const Eigen::Matrix3d r06 = flange.linear();
  const Eigen::Matrix3d r06_no_alpha6 = r06 * rotX(-l[5].alpha);
  const Eigen::Vector3d w = flange.translation() - l[5].d * r06_no_alpha6.col(2);

  const double s1 = sign(l[0].alpha), s3 = sign(l[2].alpha);
  const double shoulder_offset = l[1].d + l[2].d;  // z of the wrist centre in frame 1
  const double rho = std::hypot(w.x(), w.y());
  std::vector<double> theta1s;
  if (rho < 1e-9) {
    // Wrist centre on axis 1: theta_1 is free; take the hint (or 0) and its opposite.
    const double t = q_hint != nullptr ? (*q_hint)[0] + l[0].offset : 0.0;
    theta1s = {t, t + kPi};
  } else {
    const double ratio = -s1 * shoulder_offset / rho;  // sin(phi - theta_1)
    if (std::abs(ratio) > 1.0 + 1e-12) return solutions;
    const double phi = std::atan2(w.y(), w.x());
    const double asn = std::asin(std::clamp(ratio, -1.0, 1.0));
    theta1s = {phi - asn, phi - kPi + asn};
  }

  const double a2 = l[1].a, a3 = l[2].a, d4 = l[3].d;
  const double r3 = std::hypot(a3, d4);
  const double phi3 = std::atan2(s3 * d4, a3);
  for (double theta1 : theta1s) {
    const double c1 = std::cos(theta1), sn1 = std::sin(theta1);
    const double x = c1 * w.x() + sn1 * w.y() - l[0].a;
    const double y = s1 * (w.z() - l[0].d);
    const double k = (x * x + y * y - a2 * a2 - a3 * a3 - d4 * d4) / (2.0 * a2);
    if (std::abs(k) > r3 * (1.0 + 1e-12)) continue;
    const double ac = std::acos(std::clamp(k / r3, -1.0, 1.0));
    for (double theta3 : {phi3 + ac, phi3 - ac}) {
      const double c3 = std::cos(theta3), sn3 = std::sin(theta3);
      const double vx = a2 + a3 * c3 + s3 * d4 * sn3;
      const double vy = a3 * sn3 - s3 * d4 * c3;
      const double theta2 = std::atan2(y, x) - std::atan2(vy, vx);

      // Orientation of frame 3, then the wrist: M = R_03^T R_06 Rx(-alpha_6) = Rz(t4) Rx(a4) Rz(t5) Rx(a5)
      // Rz(t6).
      Eigen::Matrix3d r03 = Eigen::Matrix3d::Identity();
      const double thetas[3] = {theta1, theta2, theta3};
      for (int i = 0; i < 3; ++i) r03 = r03 * rotZ(thetas[i]) * rotX(l[static_cast<std::size_t>(i)].alpha);
      const Eigen::Matrix3d m = r03.transpose() * r06_no_alpha6;
      const double sa4 = sign(l[3].alpha), sa5 = sign(l[4].alpha);
      const double c5 = std::clamp(-sa4 * sa5 * m(2, 2), -1.0, 1.0);
      const double s5_abs = std::hypot(m(0, 2), m(1, 2));
      for (double flip : {1.0, -1.0}) {
        const double s5 = flip * s5_abs;
        const double theta5 = std::atan2(s5, c5);
        double theta4, theta6;
        if (s5_abs > 1e-10) {
          const double g45 = sign(sa5 * s5), g46 = sign(sa4 * s5);
          theta4 = std::atan2(g45 * m(1, 2), g45 * m(0, 2));
          theta6 = std::atan2(-g46 * m(2, 1), g46 * m(2, 0));
        } else {
          // Wrist singularity: only theta_4 +- theta_6 is determined; keep theta_4 at the hint.
          theta4 = q_hint != nullptr ? (*q_hint)[3] + l[3].offset : 0.0;
          const Eigen::Matrix3d b = rotZ(theta4) * rotX(l[3].alpha) * rotZ(theta5) * rotX(l[4].alpha);
          const Eigen::Matrix3d rest = b.transpose() * m;
          theta6 = std::atan2(rest(1, 0), rest(0, 0));
        }
        Eigen::VectorXd q(6);
        const double all[6] = {theta1, theta2, theta3, theta4, theta5, theta6};
        for (int i = 0; i < 6; ++i) q[i] = all[i] - l[static_cast<std::size_t>(i)].offset;
        wrapAll(q);
        // Polish to the last bits (the closed form loses a few near acos(+-1)).
        const PoseDifference residual = levenbergMarquardt(model, data, target, q, options, 8);
        wrapAll(q);
        if (residual.position_mm <= std::max(options.position_tolerance_mm, 1e-6) &&
            residual.rotation_rad <= std::max(options.orientation_tolerance_rad, 1e-9)) {
          addDistinct(solutions, IkSolution{q, residual});
        }
      }
    }
  }
  return solutions;
}

std::optional<IkSolution> numericalIk(const ArmModel& model, const Transform& target,
                                      const Eigen::VectorXd& q_start, const IkOptions& options) {
  ArmData data(model);
  Eigen::VectorXd q = q_start;
  const PoseDifference r = levenbergMarquardt(model, data, target, q, options, options.max_iterations);
  wrapAll(q);
  if (!accepted(r, options)) return std::nullopt;
  return IkSolution{q, r};
}

Validation IkOptions::validationError() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(position_tolerance_mm))
    return ValidationError{"position_tolerance_mm", "must be finite and > 0",
                           formatValue(position_tolerance_mm)};
  if (!positive(orientation_tolerance_rad))
    return ValidationError{"orientation_tolerance_rad", "must be finite and > 0",
                           formatValue(orientation_tolerance_rad)};
  if (max_iterations < 1)
    return ValidationError{"max_iterations", "must be >= 1", std::to_string(max_iterations)};
  if (!positive(damping_mm))
    return ValidationError{"damping_mm", "must be finite and > 0", formatValue(damping_mm)};
  if (extra_starts < 0) return ValidationError{"extra_starts", "must be >= 0", std::to_string(extra_starts)};
  if (!positive(orientation_weight_mm))
    return ValidationError{"orientation_weight_mm", "must be finite and > 0",
                           formatValue(orientation_weight_mm)};
  return std::nullopt;
}

IkResult inverseKinematics(const ArmModel& model, const Transform& target, const Eigen::VectorXd& q_reference,
                           const IkOptions& options) {
  if (Validation e = options.validationError()) throw InputError(e->within("ik"));
  if (q_reference.size() != model.dof()) {
    throw InputError("inverseKinematics: reference configuration has " + std::to_string(q_reference.size()) +
                     " angles, the arm " + std::to_string(model.dof()));
  }
  if (!target.matrix().allFinite()) throw InputError("inverseKinematics: the target pose is not finite");
  IkResult result;
  if (hasClosedFormIk(model)) {
    result.method = IkMethod::kClosedForm;
    result.solutions = closedFormIk(model, target, &q_reference, options);
  } else {
    result.method = IkMethod::kNumerical;
    if (auto s = numericalIk(model, target, q_reference, options)) addDistinct(result.solutions, *s);
    for (int k = 0; k < options.extra_starts; ++k) {
      Eigen::VectorXd start(model.dof());
      for (int i = 0; i < model.dof(); ++i) {
        const std::uint64_t bits =
            splitmix64((static_cast<std::uint64_t>(k) << 8) ^ static_cast<std::uint64_t>(i));
        start[i] = (static_cast<double>(bits >> 11) * 0x1.0p-53 * 2.0 - 1.0) * kPi;
      }
      if (auto s = numericalIk(model, target, start, options)) addDistinct(result.solutions, *s);
    }
  }
  if (result.solutions.empty()) {
    const Pose6 p = poseFromTransform(target);
    std::string text = "unreachable pose [";
    for (int i = 0; i < 6; ++i) text += (i ? ", " : "") + formatValue(p[static_cast<std::size_t>(i)]);
    throw UnreachablePoseError(text + "]: no joint configuration of the arm reaches it");
  }
  double best = 1e300;
  for (std::size_t i = 0; i < result.solutions.size(); ++i) {
    Eigen::VectorXd& q = result.solutions[i].q;
    for (int j = 0; j < q.size(); ++j) q[j] = q_reference[j] + wrapAngle(q[j] - q_reference[j]);
    const double dist = jointDistance(q, q_reference);
    if (dist < best) {
      best = dist;
      result.chosen = static_cast<int>(i);
    }
  }
  return result;
}

}  // namespace mmrel
