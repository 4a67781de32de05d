#pragma once
// A limit state in a standard-normal space, as the rare-event estimators (importance sampling,
// subset simulation) see it: g(u) for u ~ N(0, I_n), failure when g(u) <= 0. Evaluation is
// const and thread-safe given a workspace per thread (model / data split): nothing allocates in
// value().
#include <memory>
#include <span>

namespace mmrel::mc {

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
};

}  // namespace mmrel::mc
