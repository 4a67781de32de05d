// `mpirun -np N mmrel run`: the JSON report of N ranks is one process's, bit for bit (timing and
// spread fields aside), for crude sampling with and without a target and for importance sampling; a
// run stopped by SIGTERM on 3 ranks resumes on 1 to the uninterrupted run's report; an output that
// cannot be written is refused before sampling on every rank, never a hang. Skipped where mmrel is built
// without MPI.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "mmrel/mc/io/checkpoint.hpp"
#include "test_support.hpp"

namespace {

using nlohmann::json;

#ifdef MMREL_MPIEXEC
const std::string kMpirun = std::string(MMREL_MPIEXEC) + " --allow-run-as-root --oversubscribe ";
#define SKIP_WITHOUT_MPI()
#else
const std::string kMpirun;
#define SKIP_WITHOUT_MPI() GTEST_SKIP() << "mmrel is built without MPI (install libopenmpi-dev openmpi-bin)"
#endif

std::string readAll(const std::string& path) {
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  return text.str();
}

int shellStatus(const std::string& command) {
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

void dropTiming(json& j) {
  if (j.is_object()) {
    for (const char* key : {"seconds", "samples_per_second", "arm_samples_per_second"}) j.erase(key);
    for (auto& item : j.items()) dropTiming(item.value());
  } else if (j.is_array()) {
    for (json& element : j) dropTiming(element);
  }
}

// The report without what depends on the machine's speed or on how the run was spread.
json comparable(const std::string& path) {
  json j = json::parse(readAll(path));
  dropTiming(j);
  for (const char* key : {"threads_given", "threads_used", "ranks", "exchange"}) j["run"].erase(key);
  return j;
}

const std::string kDir = ::testing::TempDir();

// mmrel run with `args`, on `ranks` MPI ranks (0: without mpirun), its JSON report written to `name`.
std::string runOn(int ranks, const std::string& args, const std::string& name) {
  const std::string path = kDir + name;
  std::filesystem::remove(path);
  const std::string launcher = ranks > 0 ? kMpirun + "-np " + std::to_string(ranks) + " " : "";
  const int status = shellStatus(launcher + MMREL_CLI + " run --quiet " + args + " --json " + path +
                                 " > /dev/null 2> " + path + ".err");
  EXPECT_EQ(status, 0) << args << " on " << ranks << " ranks: " << readAll(path + ".err");
  return path;
}

void expectSameReportOnAnyRankCount(const std::string& args, const std::string& tag) {
  const json one = comparable(runOn(0, args + " --threads 2", tag + "-one.json"));
  ASSERT_TRUE(one.contains("run"));
  for (int ranks : {1, 2, 3}) {
    const std::string path = runOn(ranks, args + " --threads 1", tag + "-" + std::to_string(ranks) + ".json");
    const json spread = json::parse(readAll(path));
    EXPECT_EQ(spread["run"]["ranks"], ranks) << tag;
    EXPECT_EQ(comparable(path).dump(), one.dump()) << tag << ", " << ranks << " ranks";
  }
  // Threads per rank do not matter either.
  EXPECT_EQ(comparable(runOn(2, args + " --threads 2", tag + "-2x2.json")).dump(), one.dump()) << tag;
}

TEST(Mpi, CrudeOnAnyRankCountIsOneProcessBitForBit) {
  SKIP_WITHOUT_MPI();
  expectSameReportOnAnyRankCount("--estimator crude --samples 3000000 --seed 7", "crude");
}

TEST(Mpi, ATargetStopsEveryRankAtTheOneProcessBlock) {
  SKIP_WITHOUT_MPI();
  expectSameReportOnAnyRankCount("--estimator crude --samples 40000000 --seed 8 --target-rel-halfwidth 0.05",
                                 "target");
  const json j = json::parse(readAll(kDir + "target-3.json"));
  EXPECT_EQ(j["run"]["stop_reason"], "target");
  EXPECT_LT(j["run"]["samples"].get<double>(), 40000000.0);
}

TEST(Mpi, ImportanceSamplingOnAnyRankCountIsOneProcessBitForBit) {
  SKIP_WITHOUT_MPI();
  expectSameReportOnAnyRankCount("--estimator is --samples 40000 --seed 9", "is");
}

// A rank of the mpirun process `launcher`: its first child.
pid_t aRankOf(pid_t launcher) {
  FILE* pipe = popen(("pgrep -P " + std::to_string(launcher)).c_str(), "r");
  if (pipe == nullptr) return -1;
  long pid = -1;
  if (std::fscanf(pipe, "%ld", &pid) != 1) pid = -1;
  pclose(pipe);
  return static_cast<pid_t>(pid);
}

TEST(Mpi, ARunStoppedOnThreeRanksResumesOnOneToTheUninterruptedReport) {
  SKIP_WITHOUT_MPI();
  // 8 waves of 3 x 64 blocks; SIGINT to one rank once the first checkpoint exists stops every rank
  // a wave or two later, and every rank exits 130 (the others used to exit 143, so mpirun's status
  // depended on which rank ended first). (Not to mpirun: it forwards the signal, then kills its ranks
  // 1 s later, odls_base_sigkill_timeout, before a slow build's wave ends.)
  const std::string run = " run --estimator crude --samples 100663296 --seed 4 --quiet ";
  const std::string checkpoint = kDir + "mpi-sigterm.ckpt";
  std::filesystem::remove(checkpoint);
  const std::string command = "exec " + kMpirun + "-np 3 " + MMREL_CLI + run + "--threads 1 --checkpoint " +
                              checkpoint + " --checkpoint-every 0 > /dev/null 2> " + kDir + "mpi-sigterm.err";
  bool appeared = false;
  const int status =
      mmrel::test::terminatedWhenFileAppears(command, checkpoint, 60, appeared, &aRankOf, SIGINT);
  EXPECT_TRUE(appeared);
  EXPECT_EQ(status, 130);  // mpirun's status: every rank exited 128 + SIGINT
  const std::string message = readAll(kDir + "mpi-sigterm.err");
  EXPECT_NE(message.find("(SIGINT); the checkpoint " + checkpoint + " holds them"), std::string::npos)
      << message;
  EXPECT_EQ(message.find("error"), std::string::npos) << message;
  EXPECT_LT(mmrel::mc::readCheckpointFile(checkpoint).state.next_block, 1536u)
      << "the run ended before the signal";

  const std::string resumed = kDir + "mpi-resumed.json", whole = kDir + "mpi-whole.json";
  ASSERT_EQ(shellStatus(std::string(MMREL_CLI) + run + "--threads 2 --resume " + checkpoint + " --json " +
                        resumed + " > /dev/null"),
            0);
  ASSERT_EQ(shellStatus(std::string(MMREL_CLI) + run + "--threads 2 --json " + whole + " > /dev/null"), 0);
  EXPECT_EQ(comparable(resumed).dump(), comparable(whole).dump());
}

TEST(Mpi, AnOutputThatCannotBeWrittenStopsEveryRankBeforeSampling) {
  SKIP_WITHOUT_MPI();
  // The directory of --json is checked at set-up, so the run stops before its samples, on every rank
  // alike and without MPI_Abort. (It used to fail on rank 0 alone after the samples, which then
  // aborted the others while they finalized: a race that Open MPI can lose by hanging.)
  const std::string err = kDir + "mpi-fail.err";
  const int status =
      shellStatus(kMpirun + "-np 3 " + MMREL_CLI +
                  " run --samples 2000000 --quiet --json /nonexistent-dir/r.json > /dev/null 2> " + err);
  EXPECT_EQ(status, 1);
  const std::string message = readAll(err);
  EXPECT_EQ(message.find("MPI_ABORT"), std::string::npos) << message;
  EXPECT_NE(message.find("--json /nonexistent-dir/r.json: the directory /nonexistent-dir does not exist"),
            std::string::npos)
      << message;
}

TEST(Mpi, ACheckpointThatFailsMidRunEndsEveryRankAlike) {
  SKIP_WITHOUT_MPI();
  // The checkpoints' directory is removed once the first is written: rank 0's next write fails, and
  // every rank ends with its error at that wave (RankFailed), printed once, without MPI_Abort.
  const std::string dir = kDir + "mpi-vanishing/", err = kDir + "mpi-vanishing.err";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directory(dir);
  const std::string run =
      kMpirun + "-np 3 " + MMREL_CLI +
      " run --estimator crude --samples 100663296 --seed 4 --quiet --threads 1 --checkpoint " + dir +
      "x.ckpt --checkpoint-every 0 > /dev/null 2> " + err;
  const int status = shellStatus("(" + run + ") & for i in $(seq 6000); do [ -e " + dir +
                                 "x.ckpt ] && break; sleep 0.01; done; rm -rf " + dir + "; wait $!");
  EXPECT_EQ(status, 1);
  const std::string message = readAll(err);
  EXPECT_EQ(message.find("MPI_ABORT"), std::string::npos) << message;
  EXPECT_NE(message.find("mmrel: error: rank 0 failed: "), std::string::npos) << message;
  EXPECT_NE(message.find("mpi-vanishing does not exist"), std::string::npos) << message;
  EXPECT_EQ(message.find("(rank"), std::string::npos) << message;  // once, by rank 0
}

// How many times `part` occurs in `text`.
std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++n;
  return n;
}

TEST(Mpi, HelpVersionAndUsageErrorsArePrintedOnce) {
  SKIP_WITHOUT_MPI();
  const std::string out = kDir + "mpi-once.out", err = kDir + "mpi-once.err";
  EXPECT_EQ(shellStatus(kMpirun + "-np 3 " + MMREL_CLI + " --version > " + out + " 2> " + err), 0);
  EXPECT_EQ(occurrences(readAll(out), "mmrel "), 1u) << readAll(out);
  EXPECT_EQ(shellStatus(kMpirun + "-np 3 " + MMREL_CLI + " run --help > " + out + " 2> " + err), 0);
  EXPECT_EQ(occurrences(readAll(out), "--samples"), 1u) << readAll(out);
  EXPECT_EQ(shellStatus(kMpirun + "-np 3 " + MMREL_CLI + " run --samples lots > " + out + " 2> " + err), 2);
  EXPECT_EQ(occurrences(readAll(err), "--samples"), 1u) << readAll(err);
}

TEST(Mpi, AnErrorEveryRankHasIsPrintedOnceAndEndsEveryRankAlike) {
  SKIP_WITHOUT_MPI();
  const std::string scenario = kDir + "mpi-bad.json", err = kDir + "mpi-bad.err";
  std::ofstream(scenario) << R"({"delta": -1})";
  const int status =
      shellStatus(kMpirun + "-np 3 " + MMREL_CLI + " run " + scenario + " --quiet > /dev/null 2> " + err);
  EXPECT_EQ(status, 1);
  const std::string message = readAll(err);
  EXPECT_EQ(occurrences(message, "mmrel: error:"), 1u) << message;
  EXPECT_EQ(message.find("(rank"), std::string::npos) << message;
  EXPECT_EQ(message.find("MPI_ABORT"), std::string::npos) << message;  // no rank aborted the others
}

TEST(Mpi, AnAnalysisErrorEveryRankHasIsPrintedOnceWithoutAnAbort) {
  SKIP_WITHOUT_MPI();
  // The follower R2's contact 50 m away: its pose is unreachable, found by the analysis before the
  // samples, on every rank alike (each used to print it and abort the others).
  nlohmann::json j = json::parse(readAll(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json"));
  j["contacts"]["R2"][0] = 50000.0;
  const std::string scenario = kDir + "mpi-unreachable.json", err = kDir + "mpi-unreachable.err";
  std::ofstream(scenario) << j.dump();
  const int status =
      shellStatus(kMpirun + "-np 3 " + MMREL_CLI + " run " + scenario + " --quiet > /dev/null 2> " + err);
  EXPECT_EQ(status, 1);
  const std::string message = readAll(err);
  EXPECT_EQ(occurrences(message, "mmrel: error: follower \"R2\": unreachable pose"), 1u) << message;
  EXPECT_EQ(message.find("(rank"), std::string::npos) << message;
  EXPECT_EQ(message.find("MPI_ABORT"), std::string::npos) << message;
}

TEST(Mpi, RanksThatReadDifferentCheckpointsStopBeforeSampling) {
  SKIP_WITHOUT_MPI();
  // A checkpoint of the run stopped after its first wave (rank 0's), and one of the finished run
  // (rank 1's): rank 1 would have skipped the block loop that rank 0 waits in.
  const std::string run =
      std::string(MMREL_CLI) + " run --estimator crude --samples 33554432 --seed 5 --quiet ";
  const std::string partial = kDir + "mpi-ckpt0", finished = kDir + "mpi-ckpt1";
  std::filesystem::remove(partial);
  bool appeared = false;
  mmrel::test::terminatedWhenFileAppears(
      "exec " + run + "--threads 1 --checkpoint " + partial + " --checkpoint-every 0 > /dev/null 2>&1",
      partial, 60, appeared);
  ASSERT_TRUE(appeared);
  ASSERT_EQ(
      shellStatus(run + "--threads 2 --resume " + partial + " --checkpoint " + finished + " > /dev/null"), 0);
  const std::string err = kDir + "mpi-ckpt.err";
  const int status =
      shellStatus("timeout 120 " + kMpirun + "-np 2 sh -c 'exec " + run + "--threads 1 --resume " + kDir +
                  "mpi-ckpt$OMPI_COMM_WORLD_RANK' > /dev/null 2> " + err);
  EXPECT_EQ(status, 1) << readAll(err);  // 124: the ranks hung
  EXPECT_NE(readAll(err).find("rank 1 read other inputs than rank 0"), std::string::npos) << readAll(err);
  EXPECT_EQ(occurrences(readAll(err), "mmrel: error:"), 1u) << readAll(err);
}

}  // namespace
