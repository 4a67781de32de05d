// Checkpoint files of crude runs: the round trip is exact, a damaged or foreign file is a clear error,
// and `mmrel run` stopped by SIGTERM and resumed gives the uninterrupted run's report.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <boost/crc.hpp>
#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/io/checkpoint.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "one_joint_arm.hpp"
#include "test_support.hpp"

namespace mmrel::mc {
namespace {

using nlohmann::json;

CheckpointFile someCheckpoint() {
  CheckpointFile c;
  SamplerOptions o;
  o.samples = 1 << 22;
  c.run = runIdentityOf(defaultScenarioText(), o, 9);
  c.state.next_block = 3;
  c.state.tally.samples = 3 << 16;
  c.state.tally.component_failures = {5, 7};
  c.state.tally.pair_failures = {1};
  c.state.tally.system_failures = {11, 2};
  c.state.tally.sum_g = {0.1, -3.0e-300};
  c.state.tally.sum_g2 = {1.0 / 3.0, 4.9e-324};
  c.state.tally.sum_gg = {-0.0};
  c.state.tally.score_sum = {2.5, -1.0 / 7.0};
  c.state.tally.score_sum2 = {6.25, 1e-310};
  return c;
}

std::string readAll(const std::string& path) {
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  return text.str();
}

TEST(Checkpoint, TheFileRoundTripsToTheLastBit) {
  const CheckpointFile c = someCheckpoint();
  const std::string path = ::testing::TempDir() + "roundtrip.ckpt";
  writeCheckpointFile(path, c);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));  // renamed into place
  const CheckpointFile back = readCheckpointFile(path);
  EXPECT_EQ(back.run.differenceFrom(c.run), "");
  EXPECT_EQ(back.state.next_block, 3u);
  EXPECT_EQ(back.state.tally.component_failures, c.state.tally.component_failures);
  EXPECT_EQ(back.state.tally.system_failures, c.state.tally.system_failures);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.state.tally.sum_g[i]),
              std::bit_cast<std::uint64_t>(c.state.tally.sum_g[i]));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.state.tally.sum_g2[i]),
              std::bit_cast<std::uint64_t>(c.state.tally.sum_g2[i]));
  }
  EXPECT_TRUE(std::signbit(back.state.tally.sum_gg[0]));
  EXPECT_EQ(back.state.tally.score_sum, c.state.tally.score_sum);  // == on doubles: every bit here
  EXPECT_EQ(back.state.tally.score_sum2, c.state.tally.score_sum2);
  // A place that cannot take the file is an error naming it and the reason, not a lost checkpoint.
  test::expectInputError([&] { writeCheckpointFile(::testing::TempDir() + "no-such-dir/x.ckpt", c); },
                         {"no-such-dir/x.ckpt", "the directory", "no-such-dir does not exist"});
}

TEST(Checkpoint, ATruncatedOrAlteredFileIsRefused) {
  const std::string text = checkpointText(someCheckpoint());
  test::expectInputError([&] { parseCheckpoint(text.substr(0, text.size() / 2), "half"); },
                         {"checkpoint half", "truncated or corrupted"});
  test::expectInputError([&] { parseCheckpoint("", "empty"); },
                         {"checkpoint empty", "truncated or corrupted"});
  // Every single changed digit of the content is caught by the CRC (or by the parser).
  int refused = 0, digits = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9') continue;
    ++digits;
    std::string altered = text;
    altered[i] = text[i] == '9' ? '0' : static_cast<char>(text[i] + 1);
    try {
      parseCheckpoint(altered, "altered");
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_GT(digits, 50);
  EXPECT_EQ(refused, digits);
  json j = json::parse(text);
  j["format"] = 128;  // found by fuzz_checkpoint: a crash before the fix
  test::expectInputError([&] { parseCheckpoint(j.dump(), "number"); },
                         {"checkpoint number", "mmrel-checkpoint-1"});
  j["format"] = "something-else";
  test::expectInputError([&] { parseCheckpoint(j.dump(), "other"); },
                         {"checkpoint other", "mmrel-checkpoint-1"});
  test::expectInputError([&] { readCheckpointFile(::testing::TempDir() + "no-such.ckpt"); },
                         {"no-such.ckpt"});
}

// A forged file: its content changed and its CRC-32 computed again, as the writer does.
std::string resigned(json j) {
  j.erase("crc32");
  boost::crc_32_type crc;
  const std::string content = j.dump();
  crc.process_bytes(content.data(), content.size());
  j["crc32"] = crc.checksum();
  return j.dump();
}

// Found by the second hardening campaign: a checkpoint with a correct CRC but an unknown key, or
// with more failures than samples, was accepted; an inconsistent one was refused naming the internal
// option resume_from. Each is now refused naming the file and the field.
TEST(Checkpoint, ForgedContentIsRefusedFieldByField) {
  const json good = json::parse(checkpointText(someCheckpoint()));
  EXPECT_NO_THROW(parseCheckpoint(resigned(good), "good"));
  struct Case {
    std::function<void(json&)> forge;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j["extra"] = 1; }, "checkpoint forged: extra: not a key of an mmrel checkpoint"},
      {[](json& j) { j["run"]["seeds"] = 1; }, "run.seeds: not a key of an mmrel checkpoint"},
      {[](json& j) { j["tally"]["sum_g_bits"] = {0u}; }, "tally.sum_g_bits / sum_g2_bits: 1 / 2 sums for 2"},
      {[](json& j) { j["tally"]["component_failures"][1] = 3u << 17; },
       "tally.component_failures[1]: 393216 failures in 196608 samples (tally.samples)"},
      {[](json& j) { j["tally"]["samples"] = (3u << 16) - 1; },
       "tally.samples: 196607, but next_block 3 blocks of run.block_size 65536 hold 196608"},
      {[](json& j) { j["next_block"] = 1000; }, "next_block: 1000 is beyond the run's 64 blocks"},
      {[](json& j) { j["tally"]["sum_g_bits"][0] = std::bit_cast<std::uint64_t>(std::nan("")); },
       "tally.sum_g_bits[0]: not a finite number (nan)"},
      {[](json& j) { j["tally"]["sum_g2_bits"][0] = std::bit_cast<std::uint64_t>(-1.0); },
       "tally.sum_g2_bits[0]: a sum of squares below 0"},
      {[](json& j) { j["run"]["seed"] = -1; }, "run.seed: expected an unsigned integer, got -1"},
      {[](json& j) { j["tally"].erase("pair_failures"); }, "tally.pair_failures: missing"},
  };
  for (const Case& c : cases) {
    json j = good;
    c.forge(j);
    test::expectInputError([&] { parseCheckpoint(resigned(j), "forged"); },
                           {"checkpoint forged: ", c.message});
  }
}

// Pair failures above their components' cannot come from any run of this system.
TEST(Checkpoint, ResumingPairFailuresAboveTheirComponentsIsRefused) {
  const VerificationSystem system = test::twoOneJointArms(0.004, 0.007);
  SamplerOptions o;
  o.samples = 1 << 18;
  o.block_size = 1 << 14;
  RunControl run = RunControl::of(3, 1);
  std::optional<SamplerCheckpoint> saved;
  run.checkpoint = [&](const SamplerCheckpoint& state) {
    if (!saved) saved = state;
  };
  runSampler(system, o, run);
  ASSERT_TRUE(saved);
  SamplerCheckpoint forged = *saved;
  forged.tally.pair_failures[0] =
      std::min(forged.tally.component_failures[0], forged.tally.component_failures[1]) + 1;
  RunControl resumed = RunControl::of(3, 1);
  resumed.resume = forged;
  test::expectInputError([&] { runSampler(system, o, resumed); },
                         {"resume: the checkpoint counts", "failures of pair 0 (tally.pair_failures)"});
  resumed.resume = *saved;
  EXPECT_NO_THROW(runSampler(system, o, resumed));
}

TEST(Checkpoint, TheFirstDifferingFieldOfTheRunIsNamed) {
  const RunIdentity a = someCheckpoint().run;
  RunIdentity b = a;
  b.seed = 10;
  EXPECT_EQ(a.differenceFrom(b), "seed: the checkpoint's 9, this run's 10");
  b = a;
  b.block_size = 1 << 12;
  EXPECT_EQ(a.differenceFrom(b), "block_size: the checkpoint's 65536, this run's 4096");
  b = a;
  b.sampled_model = SampledModel::kLinear;  // the counts of the two models must not be mixed
  EXPECT_EQ(a.differenceFrom(b), "sampled_model: the checkpoint's \"exact\", this run's \"linear\"");
  EXPECT_EQ(parseCheckpoint(checkpointText({b, someCheckpoint().state}), "f").run.sampled_model,
            SampledModel::kLinear);
  SamplerOptions o;
  o.samples = 1 << 22;
  EXPECT_NE(a.differenceFrom(runIdentityOf(std::string(defaultScenarioText()) + " ", o, 9)).find("scenario"),
            std::string::npos);
  o.target_rel_halfwidth = 0.1;
  o.target = "series";
  EXPECT_NE(a.differenceFrom(runIdentityOf(defaultScenarioText(), o, 9)).find("target"), std::string::npos);
}

TEST(Checkpoint, VerifyRefusesACheckpointForAnotherEstimator) {
  VerifyOptions o;
  RunControl run;
  o.estimator = Estimator::kImportanceSampling;
  run.resume = SamplerCheckpoint{};
  test::expectInputError([&] { verify(defaultScenario(), o, run); },
                         {"checkpoints continue crude sampling", "is"});
}

// The CLI end to end.

int shellStatus(const std::string& command) {
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

json reportWithoutTiming(const std::string& path) {
  json j = json::parse(readAll(path));
  j["run"].erase("seconds");
  j["run"].erase("samples_per_second");
  j["run"].erase("arm_samples_per_second");
  j["run"].erase("threads_given");  // the resumed run uses another thread count
  j["run"].erase("threads_used");
  return j;
}

TEST(Checkpoint, ARunStoppedBySigtermAndResumedEqualsTheUninterruptedRun) {
  // 4 waves of 64 blocks; SIGTERM as soon as the first checkpoint exists (after wave 1) stops the run
  // a wave or two later, long before its end on any machine this test runs on.
  const std::string dir = ::testing::TempDir();
  const std::string cli =
      std::string(MMREL_CLI) + " run --estimator crude --samples 16777216 --seed 4 --quiet ";
  const std::string checkpoint = dir + "sigterm.ckpt";
  std::filesystem::remove(checkpoint);
  // The run as a child of this test (sh execs mmrel), so that its exit status can be waited for.
  const std::string command = "exec " + cli + "--checkpoint " + checkpoint + " --checkpoint-every 0 --json " +
                              dir + "partial.json > /dev/null 2> " + dir + "sigterm.err";
  bool appeared = false;
  EXPECT_EQ(test::terminatedWhenFileAppears(command, checkpoint, 30, appeared), 128 + SIGTERM);  // 143
  EXPECT_TRUE(appeared);
  const std::string message = readAll(dir + "sigterm.err");
  EXPECT_NE(message.find("(SIGTERM); the checkpoint " + checkpoint + " holds them: continue with --resume"),
            std::string::npos)
      << message;
  const CheckpointFile stopped = readCheckpointFile(checkpoint);
  EXPECT_GE(stopped.state.next_block, 64u);
  EXPECT_LT(stopped.state.next_block, 256u) << "the run ended before the signal";

  ASSERT_EQ(
      shellStatus(cli + "--threads 1 --resume " + checkpoint + " --json " + dir + "resumed.json > /dev/null"),
      0);
  ASSERT_EQ(shellStatus(cli + "--json " + dir + "uninterrupted.json > /dev/null"), 0);
  EXPECT_EQ(reportWithoutTiming(dir + "resumed.json").dump(),
            reportWithoutTiming(dir + "uninterrupted.json").dump());

  // The interrupted run printed the partial report of the checkpoint's samples, with honest
  // intervals: its estimate lies within 5 of its standard errors of the whole run's.
  const json partial = json::parse(readAll(dir + "partial.json"));
  const json whole = json::parse(readAll(dir + "uninterrupted.json"));
  EXPECT_EQ(partial["run"]["stop_reason"], "interrupted");
  EXPECT_EQ(partial["run"]["samples"], stopped.state.tally.samples);
  EXPECT_EQ(whole["run"]["stop_reason"], "samples");
  for (const char* figure : {"series", "parallel"}) {
    const json& p = partial[figure]["mc"];
    EXPECT_LT(std::abs(p["p"].get<double>() - whole[figure]["mc"]["p"].get<double>()),
              5.0 * p["standard_error"].get<double>())
        << figure;
    EXPECT_LE(p["ci"][0].get<double>(), p["p"].get<double>());
    EXPECT_GE(p["ci"][1].get<double>(), p["p"].get<double>());
  }

  // The checkpoint of this run does not continue another.
  const std::string other = std::string(MMREL_CLI) + " run --estimator crude --samples 16777216 --quiet ";
  std::string err = dir + "other.err";
  EXPECT_EQ(shellStatus(other + "--seed 5 --resume " + checkpoint + " > /dev/null 2> " + err), 1);
  EXPECT_NE(readAll(err).find("seed: the checkpoint's 4, this run's 5"), std::string::npos) << readAll(err);
  EXPECT_EQ(shellStatus(std::string(MMREL_CLI) +
                        " run --estimator is --samples 16777216 --seed 4 --quiet --resume " + checkpoint +
                        " > /dev/null 2> " + err),
            1);
  EXPECT_NE(readAll(err).find("estimator"), std::string::npos) << readAll(err);
  const std::string text = readAll(checkpoint);
  std::ofstream(dir + "truncated.ckpt") << text.substr(0, text.size() - 20);
  EXPECT_EQ(shellStatus(other + "--seed 4 --resume " + dir + "truncated.ckpt > /dev/null 2> " + err), 1);
  EXPECT_NE(readAll(err).find("truncated or corrupted"), std::string::npos) << readAll(err);
}

}  // namespace
}  // namespace mmrel::mc
