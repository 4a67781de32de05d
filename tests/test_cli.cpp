// The `mmrel` executable end to end: exit codes, report contents, JSON keys.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct Outcome {
  int status = -1;
  std::string out;  // stdout and stderr together when merge_stderr
};

Outcome run(const std::string& args, bool merge_stderr = true) {
  const std::string command = std::string(MMREL_CLI) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  Outcome o;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return o;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) o.out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return o;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Cli, VersionAndHelp) {
  const Outcome v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("mmrel "), std::string::npos);
  for (const char* sub : {"run", "calibrate"}) {
    const Outcome h = run(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.out.find("--json"), std::string::npos) << sub;
  }
}

TEST(Cli, RunDefaultPrintsTheKinematicReport) {
  const Outcome o = run("run");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("paper-section-4"), std::string::npos);
  EXPECT_NE(o.out.find("[610.32, 99.99, 2.92"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("target [168.95, -150.3"), std::string::npos) << o.out;
}

TEST(Cli, RunJsonHasTheContractKeys) {
  const Outcome o = run("run --json -", /*merge_stderr=*/false);
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["scenario"]["name"], "paper-section-4");
  ASSERT_EQ(j["arms"].size(), 3u);
  EXPECT_EQ(j["arms"][0]["name"], "R1");
  EXPECT_EQ(j["arms"][0]["tool_pose"].size(), 6u);
  EXPECT_EQ(j["calibration"][0]["frames"], nlohmann::json({"R1", "R2"}));
  EXPECT_NEAR(j["calibration"][0]["pose"][5].get<double>(), -128.0, 0.01);
  EXPECT_NEAR(j["leader"]["pose"][0].get<double>(), 371.36, 0.01);
  ASSERT_EQ(j["followers"].size(), 2u);
  EXPECT_EQ(j["followers"][1]["name"], "R3");
  EXPECT_NEAR(j["followers"][1]["target_pose"][1].get<double>(), 377.37, 0.03);
  EXPECT_EQ(j["followers"][0]["q"].size(), 6u);
}

TEST(Cli, JsonToAFileKeepsTheTextReport) {
  const std::string path = ::testing::TempDir() + "mmrel_report.json";
  const Outcome o =
      run("calibrate " + std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json --json " + path);
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("Table 6"), std::string::npos);
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["calibration"][0]["table6"]["O1O2"].get<double>(), 618.468, 0.01);
}

TEST(Cli, BadScenarioExitsOneNamingTheField) {
  const std::string path = writeTemp("bad.json", R"({"delta": -1, "robots": {}, "arms": []})");
  const Outcome o = run("run " + path);
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.out.find("/delta"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("-1"), std::string::npos) << o.out;
  const Outcome malformed = run("run " + writeTemp("broken.json", "{\"delta\": "));
  EXPECT_EQ(malformed.status, 1);
  EXPECT_NE(malformed.out.find("malformed JSON"), std::string::npos) << malformed.out;
}

TEST(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("calibrate").status, 2);
  EXPECT_EQ(run("run /nonexistent.json").status, 2);
  EXPECT_EQ(run("run --no-such-flag").status, 2);
}

}  // namespace
