#pragma once
// Helpers shared by the probability tests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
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

// The rows of a committed numeric reference table (tests/data/<name>): checks the header, skips empty
// lines; strtod reads values below the subnormals as 0.
inline std::vector<std::vector<double>> readReferenceCsv(const std::string& name, const std::string& header,
                                                         const std::string& generator) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/tests/data/" + name);
  EXPECT_TRUE(in.good()) << "run tests/data/" << generator;
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, header);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream fields(line);
    std::string cell;
    std::vector<double> row;
    while (std::getline(fields, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace mmrel::test
