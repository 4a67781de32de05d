#include "mmrel/core/form/detail/form_evaluator.hpp"

#include <cmath>

#include "mmrel/core/base/error.hpp"

namespace mmrel::form_detail {

namespace {

Eigen::VectorXd centralDifferenceGradient(const FormEvaluator& limit_state, const Eigen::VectorXd& u,
                                          double step) {
  Eigen::VectorXd gradient(u.size());
  Eigen::VectorXd shifted = u;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    shifted[i] = u[i] + step;
    const double up = limit_state.value(shifted);
    shifted[i] = u[i] - step;
    const double down = limit_state.value(shifted);
    shifted[i] = u[i];
    gradient[i] = (up - down) / (2.0 * step);
  }
  return gradient;
}

}  // namespace

std::string indexed(const std::string& name, Eigen::Index i) {
  return name + "[" + std::to_string(i) + "]";
}

void checkLimitState(const FormEvaluator& limit_state) {
  if (limit_state.dimension < 1) {
    throw InputError("limit_state.dimension: must be >= 1, got " + std::to_string(limit_state.dimension));
  }
}

void checkOptions(const FormOptions& options) {
  throwIfInvalid(options.validationError());
}

void checkPoint(const FormEvaluator& limit_state, const Eigen::VectorXd& u, const std::string& name) {
  if (u.size() != limit_state.dimension) {
    throw InputError(name + ": expected " + std::to_string(limit_state.dimension) + " coordinates, got " +
                     std::to_string(u.size()));
  }
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (!std::isfinite(u[i]))
      throw InputError(indexed(name, i) + ": must be finite, got " + formatValue(u[i]));
  }
}

Eigen::VectorXd evaluateGradient(const FormEvaluator& limit_state, const Eigen::VectorXd& u,
                                 const FormOptions& options) {
  if (!limit_state.hasGradient()) return centralDifferenceGradient(limit_state, u, options.difference_step);
  return limit_state.gradient(u);
}

}  // namespace mmrel::form_detail
