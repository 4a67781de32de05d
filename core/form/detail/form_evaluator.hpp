#pragma once
// The FORM and SORM code's common ground: a limit state with one workspace on Eigen vectors, the checks
// of its inputs, its gradient (the limit state's own, or central differences) and the principal
// curvatures at a design point (sorm.cpp), which the design-point search (form.cpp) asks for.
#include <memory>
#include <span>
#include <string>

#include <Eigen/Core>

#include "mmrel/core/form/form.hpp"
#include "mmrel/core/form/limit_state.hpp"

namespace mmrel::form_detail {

/// A limit state with one workspace, on Eigen vectors: what the FORM iterations evaluate.
class FormEvaluator {
 public:
  explicit FormEvaluator(const LimitState& g)
      : dimension(g.dimension()), g_(g), workspace_(dimension >= 1 ? g.makeWorkspace() : nullptr) {}
  double value(const Eigen::VectorXd& u) const { return g_.value(span(u), *workspace_); }
  bool hasGradient() const { return g_.hasGradient(); }
  Eigen::VectorXd gradient(const Eigen::VectorXd& u) const {
    Eigen::VectorXd out(dimension);
    g_.gradient(span(u), *workspace_, std::span<double>(out.data(), static_cast<std::size_t>(dimension)));
    return out;
  }
  const int dimension;

 private:
  static std::span<const double> span(const Eigen::VectorXd& u) {
    return {u.data(), static_cast<std::size_t>(u.size())};
  }
  const LimitState& g_;
  std::unique_ptr<LimitStateWorkspace> workspace_;
};

std::string indexed(const std::string& name, Eigen::Index i);
void checkLimitState(const FormEvaluator& limit_state);
void checkOptions(const FormOptions& options);
void checkPoint(const FormEvaluator& limit_state, const Eigen::VectorXd& u, const std::string& name);
/// The limit state's gradient at u, or central differences of its value (options.difference_step).
Eigen::VectorXd evaluateGradient(const FormEvaluator& limit_state, const Eigen::VectorXd& u,
                                 const FormOptions& options);
/// principalCurvatures (form.hpp) of an evaluator.
Eigen::VectorXd principalCurvaturesOn(const FormEvaluator& limit_state, const Eigen::VectorXd& u,
                                      const Eigen::VectorXd& gradient, const FormOptions& options);

}  // namespace mmrel::form_detail
