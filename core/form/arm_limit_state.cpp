#include "mmrel/core/form/arm_limit_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <Eigen/SVD>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"

namespace mmrel {

namespace {

// A singular value of J diag(sigma) at most this fraction of the largest counts as zero: its first-order
// stationary point (delta / s_k) v_k lies beyond any region of non-negligible probability.
constexpr double kSingularValueCutoff = 1e-12;

void checkDelta(double delta) {
  if (!std::isfinite(delta) || !(delta > 0.0))
    throw InputError("delta: must be finite and > 0, got " + formatValue(delta));
}

void checkConfiguration(const ArmModel& model, const Eigen::VectorXd& q) {
  if (q.size() != model.dof()) {
    throw InputError("q: expected " + std::to_string(model.dof()) + " joint angles, got " +
                     std::to_string(q.size()));
  }
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i]))
      throw InputError("q[" + std::to_string(i) + "]: must be finite, got " + formatValue(q[i]));
  }
}

}  // namespace

ArmLimitState::ArmLimitState(const ArmModel& model, const RandomModel& random, const Eigen::VectorXd& q,
                             double delta)
    : model_(model), random_(random), q_(q), delta_(delta) {
  random_.validate(model_.dof());
  checkConfiguration(model_, q_);
  checkDelta(delta_);
  const Eigen::VectorXd sigma = random_.stackedSigma();
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (sigma[i] > 0.0) active_inputs_.push_back(static_cast<int>(i));
  }
  if (active_inputs_.empty()) {
    throw InputError("random: no input has a standard deviation > 0 (got " + std::to_string(sigma.size()) +
                     " zeros), so the arm never fails");
  }
  active_sigma_.resize(dimension());
  for (int k = 0; k < dimension(); ++k) active_sigma_[k] = sigma[active_inputs_[static_cast<std::size_t>(k)]];
  ArmData data(model_);
  forwardKinematics(model_, data, q_);
  nominal_position_ = data.tool_pose.translation();
}

void ArmLimitState::checkSize(const Eigen::VectorXd& u) const {
  if (u.size() != dimension()) {
    throw InputError("u: expected " + std::to_string(dimension()) +
                     " standard coordinates (one per active input), got " + std::to_string(u.size()));
  }
}

ArmDeviation ArmLimitState::deviation(const Eigen::VectorXd& u) const {
  checkSize(u);
  const int n = model_.dof();
  ArmDeviation dev{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  for (int k = 0; k < dimension(); ++k) {
    dev.setStacked(active_inputs_[static_cast<std::size_t>(k)], active_sigma_[k] * u[k]);  // X - mu = sigma u
  }
  return dev;
}

Eigen::Vector3d ArmLimitState::positionError(const Eigen::VectorXd& u, ArmData& data) const {
  const ArmDeviation dev = deviation(u);
  forwardKinematics(model_, data, q_, &dev);
  return data.tool_pose.translation() - nominal_position_;
}

double ArmLimitState::value(const Eigen::VectorXd& u, ArmData& data) const {
  return delta_ - positionError(u, data).norm();  // Eq. 5 with the exact position error
}

Eigen::VectorXd ArmLimitState::gradient(const Eigen::VectorXd& u, ArmData& data) const {
  const Eigen::Vector3d e = positionError(u, data);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian = randomInputJacobian(model_, data);
  Eigen::Matrix<double, 3, Eigen::Dynamic> scaled(3, dimension());
  for (int k = 0; k < dimension(); ++k) {
    scaled.col(k) = jacobian.col(active_inputs_[static_cast<std::size_t>(k)]) * active_sigma_[k];
  }
  const double error_norm = e.norm();
  if (error_norm > 0.0) return -(scaled.transpose() * (e / error_norm));
  // |e| has a cone point here: take the steepest of its directional derivatives, s_1 along v_1.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(scaled), Eigen::ComputeThinV);
  return -svd.singularValues()[0] * svd.matrixV().col(0);
}

namespace {

struct ArmWorkspace final : LimitStateWorkspace {
  explicit ArmWorkspace(const ArmModel& model, int n) : data(model), u(n) {}
  ArmData data;
  Eigen::VectorXd u;
};

ArmWorkspace& load(std::span<const double> u, LimitStateWorkspace& workspace) {
  auto& w = static_cast<ArmWorkspace&>(workspace);
  std::copy(u.begin(), u.end(), w.u.data());
  return w;
}

}  // namespace

std::unique_ptr<LimitStateWorkspace> ArmLimitState::makeWorkspace() const {
  return std::make_unique<ArmWorkspace>(model_, dimension());
}

double ArmLimitState::value(std::span<const double> u, LimitStateWorkspace& workspace) const {
  ArmWorkspace& w = load(u, workspace);
  return value(w.u, w.data);
}

void ArmLimitState::gradient(std::span<const double> u, LimitStateWorkspace& workspace,
                             std::span<double> out) const {
  ArmWorkspace& w = load(u, workspace);
  const Eigen::VectorXd g = gradient(w.u, w.data);
  std::copy(g.data(), g.data() + g.size(), out.begin());
}

namespace {

// The note of a FORM analysis without a converged design point, from the first-order distance of the
// nearest one, |u| = delta / (the largest singular value of J diag(sigma)).
std::string whyNoDesignPoint(double first_order_distance) {
  char value[32];
  std::snprintf(value, sizeof value, "%.3g", first_order_distance);
  const std::string distance = std::string("the first-order design point lies at |u| = ") + value;
  // Phi(-37.5) = 4.6e-308, the smallest normal double.
  if (first_order_distance > 37.5)
    return distance + ", where Phi(-|u|) underflows: Pf is 0 to double precision";
  if (first_order_distance < 1e-3) {
    return distance + ": delta is far below the error's spread, Pf is 1 to within about " + value +
           " and FORM does not apply";
  }
  return distance + "; the exact limit state could not be followed there (check the scale of the inputs)";
}

}  // namespace

ArmFormAnalysis analyzeArmForm(const ArmModel& model, const RandomModel& random, const Eigen::VectorXd& q,
                               double delta, const FormOptions& options) {
  throwIfInvalid(options.validationError());
  const ArmLimitState limit_state(model, random, q, delta);
  ArmFormAnalysis analysis;
  analysis.active_inputs = limit_state.activeInputs();

  // Under the first-order model e = J diag(sigma) u the limit surface |e| = delta is an elliptic
  // cylinder whose stationary points of |u| are +-(delta / s_k) v_k: near those of the exact surface.
  const FirstOrderError first_order = firstOrderError(model, random, q);
  Eigen::MatrixXd scaled(3, limit_state.dimension());
  for (int k = 0; k < limit_state.dimension(); ++k) {
    scaled.col(k) = first_order.scaled_jacobian.col(analysis.active_inputs[static_cast<std::size_t>(k)]);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
  analysis.singular_values = svd.singularValues();
  const double largest = analysis.singular_values.size() > 0 ? analysis.singular_values[0] : 0.0;
  for (Eigen::Index k = 0; k < analysis.singular_values.size(); ++k) {
    const double s = analysis.singular_values[k];
    if (!(s > kSingularValueCutoff * largest)) continue;
    const Eigen::VectorXd point = (delta / s) * svd.matrixV().col(k);
    analysis.starts.push_back(point);
    analysis.starts.push_back(-point);
  }
  if (analysis.starts.empty()) {
    throw InputError("random: the position error has no first-order variance at q (largest singular value " +
                     formatValue(largest) + ")");
  }
  analysis.form = form(limit_state, analysis.starts, options);
  if (analysis.form.design_points.empty()) analysis.form.note += "; " + whyNoDesignPoint(delta / largest);
  return analysis;
}

}  // namespace mmrel
