#pragma once
// Errors mmrel raises for bad input. Every message names the offending field and its value.
#include <functional>
#include <stdexcept>
#include <string>

namespace mmrel {

/// Bad input: a scenario field, an option, a matrix, a pose. `what()` names the field and the value.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A target pose that no joint configuration of the arm reaches.
class UnreachablePoseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run stopped by its caller's interrupt check (VerifyOptions::interrupted) at a block boundary; no
/// worker thread is left running when it is thrown.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The caller's interrupt check, polled from the calling thread at block boundaries; true stops the
/// run there with Interrupted. Empty: never.
using InterruptCheck = std::function<bool()>;

/// Formats a double with full round-trip precision for error messages.
std::string formatValue(double value);

}  // namespace mmrel
