#include "mmrel/core/base/error.hpp"

#include <cstdio>

namespace mmrel {

std::string ValidationError::message() const {
  return field + ": " + constraint + (value.empty() ? std::string() : ", got " + value);
}

ValidationError ValidationError::within(const std::string& prefix) const {
  return {prefix + "." + field, constraint, value};
}

std::string formatValue(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace mmrel
