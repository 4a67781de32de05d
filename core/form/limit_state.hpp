#pragma once
// The one limit-state interface: g(u) in a standard-normal space, failure when g(u) <= 0, as FORM/SORM
// (form.hpp), importance sampling and subset simulation see it. Evaluation is const and thread-safe
// given a workspace per thread (model / data split): nothing allocates in value() or gradient().
#include <functional>
#include <memory>
#include <span>

#include <Eigen/Core>

namespace mmrel {

/// Per-thread scratch space of a limit state; created once per worker by makeWorkspace().
struct LimitStateWorkspace {
  virtual ~LimitStateWorkspace() = default;
};

class LimitState {
 public:
  virtual ~LimitState() = default;
  /// n, the dimension of the standard-normal space.
  virtual int dimension() const = 0;
  virtual std::unique_ptr<LimitStateWorkspace> makeWorkspace() const = 0;
  /// g(u); u has dimension() entries. Failure when the value is <= 0.
  virtual double value(std::span<const double> u, LimitStateWorkspace& workspace) const = 0;
  /// Whether gradient() is available; without it FORM differentiates value() numerically.
  virtual bool hasGradient() const { return false; }
  /// dg/du at u, into `out` (dimension() entries). Only called when hasGradient().
  virtual void gradient(std::span<const double> u, LimitStateWorkspace& workspace,
                        std::span<double> out) const;
};

/// A limit state from functions of Eigen vectors, for tests and research code. Thread-safe when the
/// functions are.
class FunctionLimitState final : public LimitState {
 public:
  using Value = std::function<double(const Eigen::VectorXd&)>;
  using Gradient = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
  /// Throws InputError for dimension < 1 or no value function (naming limit_state.dimension /
  /// limit_state.value).
  FunctionLimitState(int dimension, Value value, Gradient gradient = {});

  int dimension() const override { return dimension_; }
  std::unique_ptr<LimitStateWorkspace> makeWorkspace() const override;
  double value(std::span<const double> u, LimitStateWorkspace& workspace) const override;
  bool hasGradient() const override { return static_cast<bool>(gradient_); }
  /// Throws InputError when the gradient function returns the wrong number of components.
  void gradient(std::span<const double> u, LimitStateWorkspace& workspace,
                std::span<double> out) const override;

 private:
  int dimension_;
  Value value_;
  Gradient gradient_;
};

}  // namespace mmrel
