// The `mmrel` executable end to end: exit codes, report contents, JSON keys.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

struct Outcome {
  int status = -1;
  std::string out;  // stdout and stderr together when merge_stderr
};

// Runs a shell command line, collecting its stdout.
Outcome runShell(const std::string& command) {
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

Outcome run(const std::string& args, bool merge_stderr = true) {
  return runShell(std::string(MMREL_CLI) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null"));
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
  for (const char* sub : {"run", "calibrate", "bounds", "paper", "sensitivity"}) {
    const Outcome h = run(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.out.find("--json"), std::string::npos) << sub;
  }
}

TEST(Cli, RunDefaultPrintsTheKinematicReport) {
  const Outcome o = run("run --samples 200000");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("paper-section-4"), std::string::npos);
  EXPECT_NE(o.out.find("[610.32, 99.99, 2.92"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("target [168.95, -150.3"), std::string::npos) << o.out;
}

TEST(Cli, RunJsonHasTheContractKeys) {
  const Outcome o = run("run --samples 200000 --json -", /*merge_stderr=*/false);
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

// `mmrel run examples/cell-paper.json` prints the cell as built: every follower, the pair and the
// parallel figure beside the paper's interval, and the shares; its JSON has the `cell` object.
TEST(Cli, ACellPrintsTheCellAsBuilt) {
  const std::string json = ::testing::TempDir() + "cell.json";
  const Outcome o =
      run("run " + std::string(MMREL_SOURCE_DIR) +
          "/examples/cell-paper.json --quiet --samples 20000 --set cell.samples=2000 --json " + json);
  ASSERT_EQ(o.status, 0) << o.out;
  for (const char* part : {"Cell as built", "R2'  ", "R3'  ", "P(R2' R3')", "parallel",
                           "the paper's parallel interval", "touches R1-R2", "2000 cell samples"})
    EXPECT_NE(o.out.find(part), std::string::npos) << part << "\n" << o.out;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("cell"));
  EXPECT_EQ(j["cell"]["followers"].size(), 2u);
  EXPECT_EQ(j["cell"]["followers"][0]["mc"]["samples"], 2000);
  EXPECT_TRUE(j["cell"]["parallel"].contains("paper_bounds"));
  EXPECT_TRUE(j["cell"]["followers"][1]["variance_share"]["touches"].contains("R1-R3"));
}

// --set reaches every setting by its path; --list-settings shows what a run would use.
TEST(Cli, SetReachesAnySettingAndListSettingsShowsIt) {
  const Outcome listed = run("run --samples 5000 --set form.max_design_points=3 --list-settings");
  EXPECT_EQ(listed.status, 0) << listed.out;
  EXPECT_NE(listed.out.find("crude.samples"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("5000"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("form.max_design_points"), std::string::npos) << listed.out;
  EXPECT_EQ(listed.out.find("Nominal tool poses"), std::string::npos);  // it does not run
  const Outcome one = run("run --analytic-only --set form.max_design_points=1 --json -", false);
  ASSERT_EQ(one.status, 0);
  const nlohmann::json j = nlohmann::json::parse(one.out);
  ASSERT_FALSE(j["arms"].empty());
  for (const nlohmann::json& arm : j["arms"])
    EXPECT_LE(arm["form"]["design_points"].size(), 1u) << arm["name"];
  const Outcome bad = run("run --set rare.importance.defensive_weight=2");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("--set rare.importance.defensive_weight: must lie in (0, 1], got 2"),
            std::string::npos)
      << bad.out;
  const Outcome unknown = run("run --set ik.dampng_mm=2");
  EXPECT_EQ(unknown.status, 1);
  EXPECT_NE(unknown.out.find("--set ik.dampng_mm: no such setting; the settings are estimator,"),
            std::string::npos)
      << unknown.out;
}

// Found by the second hardening campaign: --checkpoint renamed a regular file over a FIFO, a device or
// a link (as root over /dev/full), and over the run's own scenario; a FIFO as --resume or as the
// scenario blocked for ever. Each is now refused before the run, naming the path and the reason.
TEST(Cli, SpecialFilesAreRefusedAndNeverReplaced) {
  const std::string dir = ::testing::TempDir() + "cli_special_files/";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string fifo = dir + "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Outcome to_fifo = run("run --estimator crude --samples 70000 --quiet --checkpoint " + fifo);
  EXPECT_EQ(to_fifo.status, 1);
  EXPECT_NE(to_fifo.out.find("--checkpoint " + fifo + ": a FIFO"), std::string::npos) << to_fifo.out;
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));  // not replaced
  const std::string scenario = writeTemp("own-scenario.json", "");
  std::filesystem::copy_file(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json", scenario,
                             std::filesystem::copy_options::overwrite_existing);
  const auto size = std::filesystem::file_size(scenario);
  const Outcome over_scenario = run("run " + scenario + " --samples 70000 --quiet --checkpoint " + scenario);
  EXPECT_EQ(over_scenario.status, 1);
  EXPECT_NE(over_scenario.out.find("the same file as the run's input"), std::string::npos)
      << over_scenario.out;
  EXPECT_EQ(std::filesystem::file_size(scenario), size);
  const Outcome json_over_scenario = run("run " + scenario + " --analytic-only --json " + scenario);
  EXPECT_EQ(json_over_scenario.status, 1);
  EXPECT_EQ(std::filesystem::file_size(scenario), size);
  // A FIFO to read: refused at once (the timeout only keeps a regression from hanging the suite).
  for (const std::string& args : {"run " + fifo, "run --estimator crude --quiet --resume " + fifo}) {
    const Outcome o = runShell("timeout 20 " + std::string(MMREL_CLI) + " " + args + " 2>&1");
    EXPECT_EQ(o.status, 1) << args << "\n" << o.out;
    EXPECT_NE(o.out.find(fifo + ": a FIFO, not a file mmrel reads"), std::string::npos) << o.out;
  }
  std::filesystem::create_symlink(scenario, dir + "link.json");
  const Outcome json_link = run("run --analytic-only --json " + dir + "link.json");
  EXPECT_EQ(json_link.status, 1);
  EXPECT_NE(json_link.out.find("a symbolic link"), std::string::npos) << json_link.out;
}

// Found by the second hardening campaign: --figure and --no-verify without --target-pf were ignored.
TEST(Cli, SensitivityFlagsOfAQuestionNotAskedAreUsageErrors) {
  for (const auto& [args, needed] :
       std::vector<std::pair<std::string, std::string>>{{"--figure parallel --no-verify", "--target-pf"},
                                                        {"--no-verify", "--target-pf"},
                                                        {"--tolerances all", "--target-pf"},
                                                        {"--estimator is", "--sample"}}) {
    const Outcome o = run("sensitivity " + args);
    EXPECT_EQ(o.status, 2) << args << "\n" << o.out;
    EXPECT_NE(o.out.find("requires " + needed), std::string::npos) << args << "\n" << o.out;
  }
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

TEST(Cli, RunJsonHasTheReliabilityKeys) {
  const Outcome o = run("run --samples 200000 --json -", /*merge_stderr=*/false);
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  for (const auto& arm : j["arms"]) {
    EXPECT_TRUE(arm["fosm"]["beta"].is_number());
    EXPECT_TRUE(arm["fosm"]["pf"].is_number());
    EXPECT_TRUE(arm["linear_exact"]["pf"].is_number());
  }
  ASSERT_EQ(j["pairs"].size(), 3u);
  EXPECT_EQ(j["pairs"][0]["arms"], nlohmann::json({"R1", "R2"}));
  EXPECT_TRUE(j["pairs"][0]["pf"].is_number());
  for (const char* key : {"wide", "narrow", "narrow_best_order"})
    EXPECT_EQ(j["series"][key].size(), 2u) << key;
  EXPECT_TRUE(j["followers"][0]["fosm"]["beta"].is_number());
  EXPECT_TRUE(j["followers"][1]["fosm"]["pf"].is_number());
  EXPECT_EQ(j["parallel"]["wide"].size(), 2u);
  EXPECT_EQ(j["parallel"]["narrow"].size(), 2u);
  EXPECT_TRUE(j["metrics"]["eta"]["series"].is_number());
  EXPECT_TRUE(j["metrics"]["lambda"]["narrow"].is_number());
  EXPECT_LE(j["series"]["wide"][0].get<double>(), j["series"]["wide"][1].get<double>());
}

TEST(Cli, SensitivityRanksEveryComponentsInputs) {
  const Outcome o = run("sensitivity --json -", /*merge_stderr=*/false);
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  ASSERT_EQ(j["arms"].size(), 3u);
  ASSERT_EQ(j["followers"].size(), 2u);
  for (const auto* list : {&j["arms"], &j["followers"]}) {
    for (const auto& c : *list) {
      const auto& inputs = c["sensitivity"];
      ASSERT_EQ(inputs.size(), 12u) << c["name"];  // the six-axis robot's inputs with sigma > 0
      double importance = 0.0, previous = 1e300;
      for (const auto& k : inputs) {
        const double e = k["elasticity"].get<double>();
        EXPECT_LE(std::abs(e), previous) << c["name"] << " " << k["input"];  // ranked
        previous = std::abs(e);
        EXPECT_TRUE(k["sigma_unit"] == "mm" || k["sigma_unit"] == "deg");
        importance += k["form_importance"].get<double>();
      }
      EXPECT_NEAR(importance, 1.0, 1e-9) << c["name"];  // alpha is a unit vector
    }
  }
  // The same numbers as the run report's arms[].sensitivity[] (one library, two front ends).
  const Outcome r = run("run --samples 1000 --json -", false);
  ASSERT_EQ(r.status, 0);
  const nlohmann::json report = nlohmann::json::parse(r.out);
  for (const auto& k : report["arms"][0]["sensitivity"]) {
    bool found = false;
    for (const auto& m : j["arms"][0]["sensitivity"]) {
      if (m["input"] != k["input"]) continue;
      found = true;
      EXPECT_EQ(m["dpf_dsigma"].get<double>(), k["dpf_dsigma"].get<double>()) << k["input"];
      EXPECT_EQ(m["form_importance"].get<double>(), k["form_importance"].get<double>()) << k["input"];
    }
    EXPECT_TRUE(found) << k["input"];
  }
  const Outcome text = run("sensitivity " + std::string(MMREL_SOURCE_DIR) + "/examples/clearance-0.05.json");
  ASSERT_EQ(text.status, 0) << text.out;
  for (const char* piece : {"R1  Pf ", "R2 (follower)", "clearance2   0.05 deg", " /mm ", "FORM alpha^2"})
    EXPECT_NE(text.out.find(piece), std::string::npos) << piece << "\n" << text.out;
  const Outcome bad = run("sensitivity " + writeTemp("bad-delta.json", R"({"delta": -1})"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("/delta"), std::string::npos) << bad.out;
}

// The design question: --target-pf on a component of the 0.05 deg scenario, then sampled at the scale.
TEST(Cli, SensitivityTargetPfFindsAndVerifiesTheToleranceScale) {
  const Outcome o = run("sensitivity " + std::string(MMREL_SOURCE_DIR) +
                            "/examples/clearance-0.05.json --target-pf 1e-4 --figure R2 --samples 20000 "
                            "--threads 2 --json -",
                        /*merge_stderr=*/false);
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json d = nlohmann::json::parse(o.out)["design"];
  EXPECT_EQ(d["figure"], "R2");
  EXPECT_EQ(d["tolerances"], "clearance");
  EXPECT_NEAR(d["pf_linear_exact"].get<double>() / 1e-4, 1.0, 1e-6);
  EXPECT_GT(d["scale"].get<double>(), 0.5);
  EXPECT_LT(d["scale"].get<double>(), 1.0);  // R2 is at 4.4e-4 as given: the clearances must shrink
  EXPECT_EQ(d["mc"]["estimator"], "is");
  EXPECT_NE(d["mc"]["verdict"], "outside");
  const Outcome bad = run("sensitivity --target-pf 1e-6");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("out of reach"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("--tolerances all"), std::string::npos) << bad.out;
}

// --sample: the run's own score-function estimates beside the analytic ones, for every figure; the same
// numbers as `run --sampled-sensitivities` (one library, two front ends).
TEST(Cli, SensitivitySampleShowsTheSampledDerivativesBesideTheAnalyticOnes) {
  const std::string args =
      std::string(MMREL_SOURCE_DIR) +
      "/examples/clearance-0.05.json --estimator crude --samples 1048576 --seed 3 --threads 2";
  const Outcome o = run("sensitivity " + args + " --sample --json -", /*merge_stderr=*/false);
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["estimator"], "crude");
  const Outcome r = run("run " + args + " --sampled-sensitivities --quiet --json -", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  for (const auto& k : j["arms"][1]["sensitivity"]) {
    ASSERT_TRUE(k.contains("sampled")) << k["input"];
    for (const auto& m : report["arms"][1]["sensitivity"]) {
      if (m["input"] == k["input"]) {
        EXPECT_EQ(m["sampled"], k["sampled"]) << k["input"];
      }
    }
  }
  bool series = false;
  for (const auto& f : j["figures"]) {
    if (f["name"] != "series") continue;
    series = true;
    EXPECT_EQ(f["sensitivity"].size(), 36u);  // three arms' 12 inputs
    EXPECT_EQ(f["mc"]["pf"], report["series"]["mc"]["pf"]);
  }
  EXPECT_TRUE(series);
  const Outcome text = run("sensitivity " + args + " --sample");
  ASSERT_EQ(text.status, 0) << text.out;
  for (const char* piece :
       {"Sampled (crude)", "sampled dPf/dsigma [interval]", "series  sampled Pf", "inside"})
    EXPECT_NE(text.out.find(piece), std::string::npos) << piece << "\n" << text.out;
  // Without --sample nothing is sampled, and run gives no sampled sensitivities unless asked.
  EXPECT_FALSE(nlohmann::json::parse(run("sensitivity --json -", false).out).contains("figures"));
  const nlohmann::json plain = nlohmann::json::parse(run("run " + args + " --quiet --json -", false).out);
  EXPECT_FALSE(plain["arms"][1]["sensitivity"][0].contains("sampled"));
}

TEST(Cli, BoundsReproducesSection41) {
  const Outcome o = run("bounds --beta 3.0564,3.1241,3.0124 --rho 0.8 --json -", false);
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_NEAR(j["pf"][2].get<double>(), 1.2959e-3, 1.3e-7);
  EXPECT_NEAR(j["pf_pair"][0][1].get<double>(), 2.6255e-4, 2.7e-8);
  EXPECT_NEAR(j["series"]["wide"][1].get<double>(), 3.3042e-3, 3.4e-7);
  EXPECT_NEAR(j["series"]["narrow"][0].get<double>(), 2.4350e-3, 2.5e-7);
  EXPECT_NEAR(j["parallel"]["wide"][0].get<double>(), 1.120e-3 * 0.8917e-3 * 1.2959e-3, 1e-12);
  EXPECT_EQ(j["parallel"]["narrow"].size(), 2u);
  const std::string matrix = writeTemp("rho.json", "[[1, 0.8], [0.8, 1]]");
  const Outcome m = run("bounds --beta 3.1534,3.0426 --rho-matrix " + matrix + " --json -", false);
  ASSERT_EQ(m.status, 0);
  EXPECT_NEAR(nlohmann::json::parse(m.out)["parallel"]["narrow"][1].get<double>(), 2.5329e-4, 2.6e-8);
}

TEST(Cli, BoundsMethodAllGivesEveryMethodWithEta) {
  const Outcome o = run("bounds --beta 3.0564,3.1241,3.0124 --rho 0.8 --method all --json -", false);
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  for (const char* system : {"series", "parallel"}) {
    for (const char* method : {"wide", "narrow", "narrow_best_order", "kounias", "hunter", "lp"}) {
      ASSERT_EQ(j[system][method].size(), 2u) << system << " " << method;
      EXPECT_LE(j[system][method][0].get<double>(), j[system][method][1].get<double>())
          << system << " " << method;
      EXPECT_TRUE(j[system]["eta"][method].is_number()) << system << " " << method;
    }
    EXPECT_TRUE(j[system]["tightest"].is_string());
  }
  // The LP is the narrowest series interval of this information.
  const double lp_length = j["series"]["lp"][1].get<double>() - j["series"]["lp"][0].get<double>();
  for (const char* method : {"wide", "narrow", "narrow_best_order", "kounias", "hunter"}) {
    EXPECT_LE(lp_length, j["series"][method][1].get<double>() - j["series"][method][0].get<double>() + 1e-15);
  }
  const Outcome text = run("bounds --beta 3.0564,3.1241,3.0124 --rho 0.8 --method all");
  EXPECT_NE(text.out.find("Every method"), std::string::npos);
  EXPECT_EQ(run("bounds --beta 3,3 --rho 0.5 --method best").status, 2);
}

TEST(Cli, BoundsRejectsBadInput) {
  EXPECT_EQ(run("bounds --beta 3,3 --rho 1.5").status, 1);
  const Outcome nan = run("bounds --beta 3,nan --rho 0.5");
  EXPECT_NE(nan.status, 0);
  const std::string bad = writeTemp("indefinite.json", "[[1, 0.9, -0.9], [0.9, 1, 0.9], [-0.9, 0.9, 1]]");
  const Outcome o = run("bounds --beta 3,3,3 --rho-matrix " + bad);
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.out.find("positive semi-definite"), std::string::npos) << o.out;
  EXPECT_EQ(run("bounds --beta 3,3").status, 2);  // neither --rho nor --rho-matrix
}

TEST(Cli, PaperExitsZeroWhenEverythingReproduces) {
  const Outcome o = run("paper");
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("All reproducible values match."), std::string::npos);
  EXPECT_NE(o.out.find("Misprints"), std::string::npos);
}

TEST(Cli, RunJsonHasTheMonteCarloKeys) {
  const Outcome o = run("run --samples 100000 --seed 3 --threads 1 --json -", false);
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  for (const auto& arm : j["arms"]) {
    EXPECT_TRUE(arm["mc"]["pf"].is_number());
    EXPECT_EQ(arm["mc"]["ci"].size(), 2u);
    EXPECT_TRUE(arm["verdict"]["linear_exact"].is_string());
  }
  EXPECT_TRUE(j["pairs"][0]["mc"]["pf"].is_number());
  EXPECT_TRUE(j["pairs"][0]["mc"].contains("rho_implied"));
  EXPECT_TRUE(j["series"]["mc"]["p"].is_number());
  EXPECT_EQ(j["series"]["mc"]["ci"].size(), 2u);
  EXPECT_EQ(j["series"]["mc"]["estimator"], "crude");
  EXPECT_NEAR(j["series"]["mc"]["cov"].get<double>(),
              j["series"]["mc"]["standard_error"].get<double>() / j["series"]["mc"]["p"].get<double>(),
              1e-15);
  for (const char* s : {"wide", "narrow", "narrow_best_order", "kounias", "hunter", "lp"}) {
    const std::string v = j["series"]["verdict"][s];
    EXPECT_TRUE(v == "inside" || v == "outside" || v == "undecided") << v;
    EXPECT_TRUE(j["parallel"]["verdict"][s].is_string());
  }
  EXPECT_TRUE(j["parallel"]["mc"]["p"].is_number());
  EXPECT_EQ(j["parallel"]["mc"]["ci"].size(), 2u);
  EXPECT_EQ(j["run"]["samples"], 100000);
  EXPECT_EQ(j["run"]["seed"], 3);
  EXPECT_EQ(j["run"]["threads_used"], 1);
  EXPECT_TRUE(j["run"]["seconds"].is_number());
  EXPECT_TRUE(j["run"]["samples_per_second"].is_number());
  // Same seed, other thread count: the same numbers.
  const Outcome again = run("run --samples 100000 --seed 3 --threads 2 --json -", false);
  const nlohmann::json k = nlohmann::json::parse(again.out);
  EXPECT_EQ(j["series"]["mc"], k["series"]["mc"]);
  EXPECT_EQ(j["pairs"], k["pairs"]);
}

TEST(Cli, BadSamplerOptionsAreUsageErrors) {
  for (const char* bad : {"--samples 0", "--confidence 1", "--confidence 0", "--confidence nan",
                          "--threads -1", "--target-rel-halfwidth -0.1"}) {
    const Outcome o = run(std::string("run ") + bad);
    EXPECT_EQ(o.status, 2) << bad << ": " << o.out;
    EXPECT_NE(o.out.find(std::string(bad).substr(2, std::string(bad).find(' ') - 2)), std::string::npos)
        << o.out;
  }
  // Errors raised inside the library name the command line's flags.
  const Outcome few =
      run(std::string("run ") + MMREL_SOURCE_DIR + "/examples/clearance-0.05.json --samples 50");
  EXPECT_EQ(few.status, 1) << few.out;
  EXPECT_NE(few.out.find("--samples"), std::string::npos) << few.out;
  const Outcome target = run("run --samples 1000 --target-rel-halfwidth 0.1 --target R9");
  EXPECT_EQ(target.status, 1);
  EXPECT_NE(target.out.find("R9"), std::string::npos) << target.out;
  EXPECT_NE(target.out.find("--target"), std::string::npos) << target.out;
}

TEST(Cli, ScenarioWithAnIndefiniteRhoMatrixIsRejected) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["correlation"]["rho"] = {{1, 0.9, -0.9}, {0.9, 1, 0.9}, {-0.9, 0.9, 1}};
  const Outcome o = run("run --analytic-only " + writeTemp("indefinite-scenario.json", j.dump()));
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.out.find("/correlation/rho"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("positive semi-definite"), std::string::npos) << o.out;
}

TEST(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("calibrate").status, 2);
  EXPECT_EQ(run("run /nonexistent.json").status, 2);
  EXPECT_EQ(run("run --no-such-flag").status, 2);
}

}  // namespace

TEST(Cli, GeneralSystemFromTheScenarioFile) {
  const Outcome o =
      run(std::string("run ") + MMREL_SOURCE_DIR + "/examples/two-out-of-three.json --samples 65536 --json -",
          false);
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  const nlohmann::json& s = j["system"];
  EXPECT_EQ(s["kind"], "k_out_of_n");
  EXPECT_EQ(s["k"], 2);
  EXPECT_EQ(s["components"], nlohmann::json::array({"R1", "R2", "R3"}));
  for (const char* method : {"first_order", "lp", "lp3"}) {
    ASSERT_EQ(s[method].size(), 2u) << method;
    EXPECT_LE(s[method][0].get<double>(), s[method][1].get<double>());
    EXPECT_TRUE(s["verdict"][method].is_string());
  }
  EXPECT_EQ(s["mc"]["samples"], 65536);
  EXPECT_GT(s["eta"]["lp"].get<double>(), 0.0);
  const Outcome targeted = run(std::string("run ") + MMREL_SOURCE_DIR +
                                   "/examples/two-out-of-three.json --target system --target-rel-halfwidth "
                                   "0.1 --samples 65536 --json -",
                               false);
  EXPECT_EQ(targeted.status, 0);
  const Outcome none = run("run --target system --target-rel-halfwidth 0.1 --samples 65536");
  EXPECT_EQ(none.status, 1) << none.out;
  EXPECT_NE(none.out.find("no general system"), std::string::npos) << none.out;
}

TEST(Cli, RareEventEstimatorsReportEstimatorCovAndEss) {
  const std::string scenario = std::string(MMREL_SOURCE_DIR) + "/examples/clearance-0.05.json";
  const Outcome o = run("run " + scenario + " --estimator is --threads 2 --json -", false);
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["run"]["estimator"], "is");
  for (const auto& arm : j["arms"]) {
    EXPECT_EQ(arm["mc"]["estimator"], "is");
    EXPECT_LE(arm["mc"]["cov"].get<double>(), 0.02);
    EXPECT_GT(arm["mc"]["ess"].get<double>(), 100.0);
    EXPECT_TRUE(arm["verdict"]["linear_exact"].is_string());
    EXPECT_TRUE(arm["verdict"]["form_multi"].is_string());
    EXPECT_GT(arm["form"]["pf_multi"].get<double>(), arm["form"]["pf_single"].get<double>());
    EXPECT_GE(arm["form"]["design_points"].size(), 2u);
  }
  const nlohmann::json& parallel = j["parallel"]["mc"];
  EXPECT_LT(parallel["pf"].get<double>(), 1e-8);
  EXPECT_LE(parallel["cov"].get<double>(), 0.02);
  // The verdicts never say inside unless the estimate's interval lies in the analytic one.
  const double lower = parallel["ci"][0], upper = parallel["ci"][1];
  for (const auto& [method, verdict] : j["parallel"]["verdict"].items()) {
    if (verdict != "inside" || method == "first_order") continue;
    EXPECT_LE(j["parallel"][method][0].get<double>(), lower) << method;
    EXPECT_GE(j["parallel"][method][1].get<double>(), upper) << method;
  }
  const Outcome subset = run("run " + scenario + " --estimator subset --target-cov 0.3 --json -", false);
  ASSERT_EQ(subset.status, 0) << subset.out;
  const nlohmann::json k = nlohmann::json::parse(subset.out);
  EXPECT_EQ(k["parallel"]["mc"]["estimator"], "subset");
  EXPECT_LE(k["parallel"]["mc"]["cov"].get<double>(), 0.3);
  EXPECT_TRUE(k["parallel"]["mc"]["ess"].is_null());
}

TEST(Cli, AutoPicksCrudeOrImportanceSamplingByTheSmallestProbability) {
  const Outcome crude = run("run --samples 65536 --json -", false);
  ASSERT_EQ(crude.status, 0);
  EXPECT_EQ(nlohmann::json::parse(crude.out)["run"]["estimator"], "crude");
  const Outcome is =
      run(std::string("run ") + MMREL_SOURCE_DIR + "/examples/clearance-0.05.json --target-cov 0.1 --json -",
          false);
  ASSERT_EQ(is.status, 0);
  EXPECT_EQ(nlohmann::json::parse(is.out)["run"]["estimator"], "is");
  EXPECT_EQ(run("run --estimator magic").status, 2);
  EXPECT_EQ(run("run --target-cov -1").status, 2);
}

// Hardening: numbers the option parser took leniently are errors naming the option and the text.
TEST(Cli, LenientNumbersAreErrors) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c :
       {Case{"bounds --beta '' --rho 0.5", "--beta: element 1: expected a number, got an empty value"},
        Case{"bounds --beta 1,,2 --rho 0.5", "--beta: element 2: expected a number"},
        Case{"bounds --beta 1,2, --rho 0.5", "--beta: element 3: expected a number"},
        Case{"bounds --beta 1,nan --rho 0.5", "--beta: element 2: expected a finite number, got \"nan\""},
        Case{"bounds --beta 1,2 --rho ''", "--rho: expected a number, got an empty value"},
        Case{"bounds --beta 1,2 --rho 0.5x", "--rho: expected a finite number, got \"0.5x\""},
        Case{"run --analytic-only --seed -1", "--seed: expected an integer in [0, 18446744073709551615]"},
        Case{"run --analytic-only --seed 18446744073709551616", "got \"18446744073709551616\""},
        Case{"run --samples -1", "--samples: expected an integer"},
        // One message for both ways a count is wrong (there were two), and no 300-digit bound.
        Case{"run --samples 0", "--samples: expected an integer in [1, 18014398509481983], got \"0\""},
        Case{"run --samples 18014398509481984", "--samples: expected an integer in [1, 18014398509481983]"},
        Case{"run --threads -1",
             "--threads: expected a thread count, an integer >= 0 (0: all cores), got \"-1\""},
        Case{"sensitivity --threads 1.5", "--threads: expected a thread count"},
        Case{"run --analytic-only --checkpoint c --checkpoint-every nan",
             "--checkpoint-every: expected a finite number, got \"nan\""}}) {
    const Outcome o = run(c.args);
    EXPECT_NE(o.status, 0) << c.args;
    EXPECT_NE(o.out.find(c.message), std::string::npos) << c.args << ": " << o.out;
  }
  EXPECT_EQ(run("run --analytic-only --quiet --seed 18446744073709551615 --json -", false).status, 0);
  const Outcome signed_beta = run("bounds --beta +1,2 --rho 0.5 --json -", false);
  ASSERT_EQ(signed_beta.status, 0);
  EXPECT_EQ(nlohmann::json::parse(signed_beta.out)["pf"].size(), 2u) << signed_beta.out;
}

// A report that cannot be written is an error, not exit 0 with the report lost.
TEST(Cli, AReportThatCannotBeWrittenFails) {
  for (const char* redirect : {"> /dev/full", ">&-"}) {
    for (const char* args : {"run --analytic-only --quiet", "run --analytic-only --quiet --json -",
                             "bounds --beta 1,2 --rho 0.5", "paper"}) {
      // stderr into the pipe first, so that the redirect of stdout does not take it along.
      const Outcome o = runShell(std::string(MMREL_CLI) + " " + args + " 2>&1 " + redirect);
      EXPECT_EQ(o.status, 1) << args << " " << redirect;
      EXPECT_NE(o.out.find("mmrel: error: "), std::string::npos) << args << " " << redirect << ": " << o.out;
    }
  }
  EXPECT_EQ(run("run --analytic-only --quiet > /dev/null").status, 0);
}

// A scenario path that is not UTF-8 (legal on Linux): the JSON report names it with U+FFFD.
TEST(Cli, AScenarioPathThatIsNotUtf8GivesAReport) {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string path = writeTemp("scenario-\xff\xfe.json", text.str());
  const Outcome o = run("run --analytic-only --quiet --json - '" + path + "'", false);
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_NE(j["scenario"]["source"].get<std::string>().find("scenario-\xef\xbf\xbd\xef\xbf\xbd.json"),
            std::string::npos)
      << j["scenario"]["source"];
}
