#pragma once
// The errors mmrel raises, under one base: bad input (naming the field and its value), an unreachable
// pose, a computation that could not deliver (an LP without a confirmed optimum), a run its caller
// stopped. Options report a violated constraint as a ValidationError, which an InputError carries.
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

namespace mmrel {

/// Every error mmrel raises.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A violated constraint: which field (an option's name, "analysis.model.relative_tolerance", or a
/// JSON path), what it must satisfy, and the value it was given (empty when there is none to show).
struct ValidationError {
  std::string field;
  std::string constraint;
  std::string value;

  /// "field: constraint, got value" (", got value" only with a value).
  std::string message() const;
  /// The same constraint of a nested option: field "prefix.field".
  ValidationError within(const std::string& prefix) const;
};

/// What an options struct's validationError() returns: nothing when every option is valid.
using Validation = std::optional<ValidationError>;

/// Bad input: a scenario field, an option, a matrix, a pose. what() names the field and the value.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(what) {}
  /// With the violated constraint, so that a front end can name its own flag for the field.
  explicit InputError(ValidationError violation)
      : Error(violation.message()), violation_(std::move(violation)) {}
  /// The violated constraint, where the thrower knew the field; nullptr for a message alone.
  const ValidationError* violation() const { return violation_ ? &*violation_ : nullptr; }

 private:
  std::optional<ValidationError> violation_;
};

/// Throws InputError with the violation, if there is one.
inline void throwIfInvalid(const Validation& validation) {
  if (validation) throw InputError(*validation);
}

/// A target pose that no joint configuration of the arm reaches.
class UnreachablePoseError : public Error {
 public:
  using Error::Error;
};

/// A computation that could not deliver a trustworthy number (a solver without an optimum).
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// The LP bounds' solver (GLPK) found no optimum, or none it could confirm.
class LpError : public NumericalError {
 public:
  using NumericalError::NumericalError;
};

/// A run stopped by its caller's interrupt check (RunControl::interrupted) at a block boundary; no
/// worker thread is left running when it is thrown.
class Interrupted : public Error {
 public:
  using Error::Error;
};

/// The caller's interrupt check, polled from the calling thread at block boundaries; true stops the
/// run there with Interrupted. Empty: never.
using InterruptCheck = std::function<bool()>;

/// Formats a double with full round-trip precision for error messages.
std::string formatValue(double value);

}  // namespace mmrel
