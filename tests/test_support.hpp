#pragma once
// Helpers shared by the probability tests.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mmrel/core/error.hpp"

namespace mmrel::test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

inline double relativeError(double value, double reference) {
  return std::fabs(value - reference) / std::fabs(reference);
}

// Expects `call` to throw InputError whose message contains every one of `parts`.
template <class F>
void expectInputError(F call, const std::vector<std::string>& parts) {
  try {
    call();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what() << " lacks " << part;
    }
  }
}

}  // namespace mmrel::test
