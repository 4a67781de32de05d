#include "mmrel/core/form/limit_state.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

// The Eigen vector the functions take, allocated once per worker.
struct VectorWorkspace final : LimitStateWorkspace {
  explicit VectorWorkspace(int n) : u(n) {}
  Eigen::VectorXd u;
};

const Eigen::VectorXd& load(std::span<const double> u, LimitStateWorkspace& workspace) {
  auto& w = static_cast<VectorWorkspace&>(workspace);
  std::copy(u.begin(), u.end(), w.u.data());
  return w.u;
}

}  // namespace

void LimitState::gradient(std::span<const double>, LimitStateWorkspace&, std::span<double>) const {
  throw std::logic_error("LimitState::gradient: this limit state has no gradient (hasGradient() is false)");
}

FunctionLimitState::FunctionLimitState(int dimension, Value value, Gradient gradient)
    : dimension_(dimension), value_(std::move(value)), gradient_(std::move(gradient)) {
  if (dimension_ < 1)
    throw InputError("limit_state.dimension: must be >= 1, got " + std::to_string(dimension_));
  if (!value_) throw InputError("limit_state.value: no value function given");
}

std::unique_ptr<LimitStateWorkspace> FunctionLimitState::makeWorkspace() const {
  return std::make_unique<VectorWorkspace>(dimension_);
}

double FunctionLimitState::value(std::span<const double> u, LimitStateWorkspace& workspace) const {
  return value_(load(u, workspace));
}

void FunctionLimitState::gradient(std::span<const double> u, LimitStateWorkspace& workspace,
                                  std::span<double> out) const {
  const Eigen::VectorXd g = gradient_(load(u, workspace));
  if (g.size() != dimension_) {
    throw InputError("limit_state.gradient: expected " + std::to_string(dimension_) + " components, got " +
                     std::to_string(g.size()));
  }
  std::copy(g.data(), g.data() + g.size(), out.begin());
}

}  // namespace mmrel
