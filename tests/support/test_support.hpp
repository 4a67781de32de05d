#pragma once
// Helpers shared by the probability tests.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "mmrel/core/base/error.hpp"

namespace mmrel::test {

/// Runs `command` with /bin/sh as a child of this test (use `exec` so that the signal reaches the
/// program), sends SIGTERM (or `signal_number`) once `file` exists (after at most `seconds`) to the child, or
/// to the process `signalled(child)` names, and returns the child's exit status (-1 if it did not exit
/// normally). `appeared` says whether the file was there in time.
inline int terminatedWhenFileAppears(const std::string& command, const std::string& file, double seconds,
                                     bool& appeared, pid_t (*signalled)(pid_t child) = nullptr,
                                     int signal_number = SIGTERM) {
  const pid_t child = fork();
  if (child < 0) return -1;
  if (child == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < static_cast<int>(seconds * 100) && !std::filesystem::exists(file); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  appeared = std::filesystem::exists(file);
  const pid_t target = signalled != nullptr ? signalled(child) : child;
  if (target <= 0 || kill(target, signal_number) != 0) kill(child, SIGKILL);
  int raw = 0;
  if (waitpid(child, &raw, 0) != child) return -1;
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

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
