#include "mmrel/core/kinematics/arm.hpp"

#include <cmath>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

// Eq. 1 for one link.
Transform dhTransform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Transform t = Transform::Identity();
  t.matrix() << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,            //
      0.0, sa, ca, d,                           //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

}  // namespace

ArmModel::ArmModel(std::vector<DhLink> links, const Transform& tool) : links_(std::move(links)), tool_(tool) {
  if (links_.empty()) throw InputError("dh: an arm needs at least one link, got 0");
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const DhLink& l = links_[i];
    for (double v : {l.a, l.d, l.alpha, l.offset}) {
      if (!std::isfinite(v)) {
        throw InputError("dh[" + std::to_string(i) + "]: parameters must be finite, got " + formatValue(v));
      }
    }
  }
  if (!tool_.matrix().allFinite()) throw InputError("tool: the tool transform must be finite");
  for (const DhLink& l : links_) {
    cos_alpha_.push_back(std::cos(l.alpha));
    sin_alpha_.push_back(std::sin(l.alpha));
  }
}

ArmData::ArmData(const ArmModel& model)
    : frames(static_cast<std::size_t>(model.dof()) + 1, Transform::Identity()) {}

namespace {

// theta_i = q_i + offset_i (+ clearance), d_i and a_i (+ deviations) of joint i (Eq. 1, Eq. 3).
struct JointParameters {
  double theta, d, a;
};
JointParameters jointParameters(const ArmModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                                const ArmDeviation* deviation, int i) {
  const DhLink& l = model.link(i);
  JointParameters j{q[i] + l.offset, l.d, l.a};
  if (deviation != nullptr) {
    j.a += deviation->delta_a[i];
    j.d += deviation->delta_d[i];
    j.theta += deviation->clearance[i];
  }
  return j;
}

}  // namespace

void forwardKinematics(const ArmModel& model, ArmData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const ArmDeviation* deviation) {
  const int n = model.dof();
  if (q.size() != n) {
    throw InputError("q: expected " + std::to_string(n) + " joint angles, got " + std::to_string(q.size()));
  }
  data.frames[0] = Transform::Identity();
  for (int i = 0; i < n; ++i) {
    const DhLink& l = model.link(i);
    const JointParameters j = jointParameters(model, q, deviation, i);
    const double theta = j.theta, d = j.d, a = j.a;
    data.frames[static_cast<std::size_t>(i) + 1] =
        data.frames[static_cast<std::size_t>(i)] * dhTransform(theta, d, a, l.alpha);
  }
  data.tool_pose = data.frames.back() * model.tool();
}

Eigen::Vector3d toolPoint(const ArmModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const ArmDeviation* deviation) {
  const int n = model.dof();
  if (q.size() != n) {
    throw InputError("q: expected " + std::to_string(n) + " joint angles, got " + std::to_string(q.size()));
  }
  Eigen::Vector3d p = model.tool().translation();
  for (int i = n - 1; i >= 0; --i) {
    const JointParameters j = jointParameters(model, q, deviation, i);
    const double theta = j.theta, d = j.d, a = j.a;
    // Rx(alpha) p + a x
    const double ca = model.cosAlpha(i), sa = model.sinAlpha(i);
    const double x = p.x() + a, y = ca * p.y() - sa * p.z(), z = sa * p.y() + ca * p.z();
    // Rz(theta) (...) + d z
    const double ct = std::cos(theta), st = std::sin(theta);
    p = Eigen::Vector3d(ct * x - st * y, st * x + ct * y, z + d);
  }
  return p;
}

Transform toolPose(const ArmModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  ArmData data(model);
  forwardKinematics(model, data, q);
  return data.tool_pose;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> randomInputJacobian(const ArmModel& model, const ArmData& data) {
  const int n = model.dof();
  Eigen::Matrix<double, 3, Eigen::Dynamic> jac(3, 3 * n);
  const Eigen::Vector3d p = data.tool_pose.translation();
  for (int i = 0; i < n; ++i) {
    const Transform& before = data.frames[static_cast<std::size_t>(i)];
    const Transform& after = data.frames[static_cast<std::size_t>(i) + 1];
    const Eigen::Vector3d z_prev = before.linear().col(2);
    jac.col(i) = after.linear().col(0);  // a_i translates along x_i (Rx(alpha_i) leaves x unchanged)
    jac.col(n + i) = z_prev;             // d_i translates along z_{i-1}
    jac.col(2 * n + i) = z_prev.cross(p - before.translation());  // clearance rotates about z_{i-1}
  }
  return jac;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> geometricJacobian(const ArmModel& model, const ArmData& data) {
  const int n = model.dof();
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, n);
  const Eigen::Vector3d p = data.tool_pose.translation();
  for (int i = 0; i < n; ++i) {
    const Transform& before = data.frames[static_cast<std::size_t>(i)];
    const Eigen::Vector3d z_prev = before.linear().col(2);
    jac.col(i).head<3>() = z_prev.cross(p - before.translation());
    jac.col(i).tail<3>() = z_prev;
  }
  return jac;
}

}  // namespace mmrel
