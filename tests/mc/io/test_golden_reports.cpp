// The reports are a contract: for fixed seeds and options, every number of the JSON of `mmrel run`,
// `mmrel bounds --method all` and `mmrel paper` equals the golden file in tests/data/golden/ bit for
// bit. Only timing fields (seconds, samples per second) and the version string are excepted.
//
// To regenerate after a change that must move a number (say why in that commit):
//   MMREL_UPDATE_GOLDEN=1 build/release/tests/test_golden_reports
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

// Keys whose values depend on the machine's speed or the build, not on the computation.
const std::set<std::string>& timingKeys() {
  static const std::set<std::string> keys = {"seconds", "samples_per_second", "arm_samples_per_second",
                                             "step_evaluations_per_second", "mmrel_version"};
  return keys;
}

void dropTiming(json& j) {
  if (j.is_object()) {
    for (const std::string& key : timingKeys()) j.erase(key);
    for (auto& item : j.items()) dropTiming(item.value());
  } else if (j.is_array()) {
    for (json& element : j) dropTiming(element);
  }
}

// Runs the CLI from the source folder (so that scenario paths in the report are relative) and
// returns its JSON on stdout.
json runCli(const std::string& args, int expected_status = 0) {
  const std::string command =
      std::string("cd '") + MMREL_SOURCE_DIR + "' && " + MMREL_CLI + " " + args + " --json - 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return json();
  std::string out;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == expected_status) << command;
  json j = json::parse(out);
  dropTiming(j);
  return j;
}

std::string goldenPath(const std::string& name) {
  return std::string(MMREL_SOURCE_DIR) + "/tests/data/golden/" + name + ".json";
}

// The first path where two documents differ, for a readable failure.
std::string firstDifference(const json& expected, const json& actual) {
  const json patch = json::diff(expected, actual);
  return patch.empty() ? std::string() : patch[0].dump().substr(0, 400);
}

void expectGolden(const std::string& name, const std::string& args, int expected_status = 0) {
  const json actual = runCli(args, expected_status);
  const std::string path = goldenPath(name);
  if (std::getenv("MMREL_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(path) << actual.dump(1) << "\n";
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing golden report " << path;
  const json expected = json::parse(in);
  // json's == compares numbers exactly, and dump() writes doubles with round-trip precision.
  EXPECT_TRUE(expected == actual) << name << ": first difference " << firstDifference(expected, actual);
}

TEST(GoldenReports, RunDefaultCrude) {
  expectGolden("run-default-crude", "run --estimator crude --samples 4194304 --seed 7 --threads 1 --quiet");
}

TEST(GoldenReports, RunClearanceImportanceSampling) {
  expectGolden("run-clearance-is",
               "run examples/clearance-0.05.json --estimator is --samples 20000 --seed 11 --threads 1");
}

TEST(GoldenReports, RunClearanceSubset) {
  expectGolden("run-clearance-subset",
               "run examples/clearance-0.05.json --estimator subset --samples 1000 --seed 13 --threads 1");
}

TEST(GoldenReports, RunTwoOutOfThreeCrude) {
  expectGolden("run-two-out-of-three-crude",
               "run examples/two-out-of-three.json --estimator crude --samples 1048576 --seed 5 --threads 1 "
               "--quiet");
}

TEST(GoldenReports, BoundsEveryMethod) {
  expectGolden("bounds-all", "bounds --beta 2.8,2.9,3.0,3.1,3.2 --rho 0.8 --method all");
}

TEST(GoldenReports, Paper) {
  expectGolden("paper", "paper");
}

}  // namespace
