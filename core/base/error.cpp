#include "mmrel/core/base/error.hpp"

#include <cstdio>

namespace mmrel {

std::string formatValue(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace mmrel
