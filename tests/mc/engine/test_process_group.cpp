// Runs spread over processes (block_runner.hpp with a ProcessGroup), with threads of this process as
// the ranks: every rank reduces every block in block order, so its numbers are one process's bit for
// bit whoever ran which block; shares follow the ranks' rates; a stopping rule, an interrupt and an
// error on one rank end every rank at the same boundary. The MPI group itself: test_mpi.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/detail/block_runner.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/estimators/sampler.hpp"
#include "mmrel/mc/estimators/subset_simulation.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc {
namespace {

// The ranks' meeting point: allGather returns once every rank has contributed.
class ThreadRanks {
 public:
  explicit ThreadRanks(int size) : slots_(static_cast<std::size_t>(size)) {}
  int size() const { return static_cast<int>(slots_.size()); }
  std::size_t largest() const { return largest_; }  ///< the most bytes one rank gave one gather
  std::vector<std::vector<std::byte>> gather(int rank, std::span<const std::byte> mine) {
    std::unique_lock lock(mutex_);
    const std::uint64_t generation = generation_;
    slots_[static_cast<std::size_t>(rank)].assign(mine.begin(), mine.end());
    largest_ = std::max(largest_, mine.size());
    if (++arrived_ == size()) {
      gathered_ = slots_;
      arrived_ = 0;
      ++generation_;
      changed_.notify_all();
    } else {
      changed_.wait(lock, [&] { return generation_ != generation; });
    }
    return gathered_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::vector<std::byte>> slots_, gathered_;
  std::size_t largest_ = 0;
  int arrived_ = 0;
  std::uint64_t generation_ = 0;
};

class ThreadRank final : public ProcessGroup {
 public:
  ThreadRank(ThreadRanks& ranks, int rank) : ranks_(ranks), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return ranks_.size(); }
  std::vector<std::vector<std::byte>> allGather(std::span<const std::byte> mine) const override {
    return ranks_.gather(rank_, mine);
  }

 private:
  ThreadRanks& ranks_;
  int rank_;
};

// body(group) on `size` ranks at once; each rank's result, in rank order.
template <class Result>
std::vector<Result> onRanks(int size, const std::function<Result(const ProcessGroup&)>& body,
                            std::size_t* largest_gather = nullptr) {
  ThreadRanks ranks(size);
  std::vector<std::optional<Result>> results(static_cast<std::size_t>(size));
  std::vector<std::thread> threads;
  for (int k = 0; k < size; ++k) {
    threads.emplace_back([&, k] {
      const ThreadRank group(ranks, k);
      results[static_cast<std::size_t>(k)] = body(group);
    });
  }
  for (std::thread& t : threads) t.join();
  if (largest_gather != nullptr) *largest_gather = ranks.largest();
  std::vector<Result> out;
  for (auto& r : results) out.push_back(*r);
  return out;
}

struct Span {
  std::uint64_t first = 0, count = 0;
  int rank = -1;  // who evaluated it
};
struct Nothing {};

struct Spread {
  std::vector<Span> reduced;
  BlockRun run;
  std::string error;  // what the run threw
};

constexpr std::uint64_t kNever = 1'000'000;  // items: a stopping rule that never holds

// The blocks in the order a rank reduced them; the rank with slow_rank sleeps in every block.
Spread spreadRun(const ProcessGroup& group, std::uint64_t stop_after_items, int slow_rank = -1,
                 int failing_rank = -1, int interrupted_rank = -1) {
  BlockPlan plan{4000, 50, 8, 1};
  plan.processes = &group;
  Spread out;
  std::uint64_t done = 0, waves = 0;
  try {
    out.run = runBlocks<Span, Nothing>(
        plan, [] { return Nothing{}; },
        [&](std::uint64_t first, std::uint64_t count, Nothing&, Span& s) {
          if (group.rank() == failing_rank && first >= 1000) throw std::runtime_error("a disk went away");
          if (group.rank() == slow_rank) std::this_thread::sleep_for(std::chrono::milliseconds(10));
          s = {first, count, group.rank()};
        },
        [&](const Span& s) {
          out.reduced.push_back(s);
          done += s.count;
          return done >= stop_after_items;
        },
        [&](std::uint64_t) { ++waves; }, [&] { return group.rank() == interrupted_rank && waves == 3; });
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

TEST(ProcessGroup, EveryRankReducesEveryBlockInBlockOrder) {
  for (int size : {1, 2, 3}) {
    const std::vector<Spread> ranks =
        onRanks<Spread>(size, [](const ProcessGroup& g) { return spreadRun(g, kNever); });
    for (int k = 0; k < size; ++k) {
      const Spread& r = ranks[static_cast<std::size_t>(k)];
      ASSERT_EQ(r.reduced.size(), 80u) << size << " ranks, rank " << k;
      for (std::size_t b = 0; b < r.reduced.size(); ++b) {
        EXPECT_EQ(r.reduced[b].first, b * 50);
        EXPECT_EQ(r.reduced[b].rank, ranks[0].reduced[b].rank);  // the same results on every rank
      }
      EXPECT_EQ(r.run.spread.ranks, size);
      EXPECT_EQ(r.run.spread.exchanges, (80u + 8u * size - 1) / (8u * size));  // waves of 8 per rank
      EXPECT_FALSE(r.run.stopped);
    }
  }
}

TEST(ProcessGroup, SharesFollowTheRanksRates) {
  // Rank 1 sleeps 10 ms per block; after the first wave (8 blocks each, of 16) it gets the least
  // share, one block a wave (which keeps its rate measured).
  const std::vector<Spread> ranks =
      onRanks<Spread>(2, [](const ProcessGroup& g) { return spreadRun(g, kNever, /*slow_rank=*/1); });
  int by_slow = 0;
  for (const Span& s : ranks[0].reduced) by_slow += s.rank == 1 ? 1 : 0;
  EXPECT_GE(by_slow, 8 + 4);  // its share of the first wave, then at least one block of each
  EXPECT_LE(by_slow, 20);     // of 80 blocks; an even split would give it 40
  std::printf("the slow rank ran %d of 80 blocks\n", by_slow);
}

TEST(ProcessGroup, TheStoppingRuleStopsEveryRankAtTheSameBlock) {
  const std::vector<Spread> ranks =
      onRanks<Spread>(3, [](const ProcessGroup& g) { return spreadRun(g, 1234); });
  for (const Spread& r : ranks) {
    EXPECT_TRUE(r.run.stopped);
    EXPECT_EQ(r.run.blocks, 25u);  // 25 * 50 >= 1234
    EXPECT_EQ(r.reduced.size(), 25u);
  }
}

TEST(ProcessGroup, OneRanksErrorEndsEveryRankWithIt) {
  const std::vector<Spread> ranks =
      onRanks<Spread>(3, [](const ProcessGroup& g) { return spreadRun(g, kNever, -1, /*failing=*/2); });
  for (const Spread& r : ranks) EXPECT_EQ(r.error, "rank 2 failed: a disk went away");
}

TEST(ProcessGroup, OneRanksInterruptStopsEveryRankAfterTheSameWave) {
  const std::vector<Spread> ranks = onRanks<Spread>(
      3, [](const ProcessGroup& g) { return spreadRun(g, kNever, -1, -1, /*interrupted=*/1); });
  for (const Spread& r : ranks) {
    EXPECT_EQ(r.error, "interrupted after 3600 of 4000");  // three waves of 3 x 8 blocks of 50
    EXPECT_EQ(r.reduced.size(), 72u);
  }
}

TEST(ProcessGroup, OneRanksAfterWaveErrorEndsEveryRankWithIt) {
  // A checkpoint write fails on rank 0 alone: every rank ends with its error, none waits forever.
  const std::vector<std::string> errors = onRanks<std::string>(3, [](const ProcessGroup& g) {
    BlockPlan plan{4000, 50, 8, 1};
    plan.processes = &g;
    try {
      runBlocks<Span, Nothing>(
          plan, [] { return Nothing{}; },
          [](std::uint64_t f, std::uint64_t c, Nothing&, Span& s) {
            s = {f, c};
          },
          [](const Span&) { return false; },
          [&](std::uint64_t done) {
            if (g.rank() == 0 && done >= 2400) throw std::runtime_error("the disk is full");
          });
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("finished");
  });
  for (const std::string& e : errors) EXPECT_EQ(e, "rank 0 failed: the disk is full");
}

// What agreeOnSetup (inputs: the digest) or, without one, agreeOnOutcome threw on each rank.
std::vector<std::string> agreedOn(int size, const std::function<std::exception_ptr(int)>& failure,
                                  const std::function<std::uint32_t(int)>& inputs = nullptr) {
  return onRanks<std::string>(size, [&](const ProcessGroup& g) {
    try {
      if (inputs) {
        agreeOnSetup(&g, inputs(g.rank()), failure(g.rank()));
      } else {
        agreeOnOutcome(&g, failure(g.rank()));
      }
    } catch (const AgreedFailure& e) {
      return std::string(e.what());
    }
    return std::string("agreed");
  });
}

std::exception_ptr failureOf(const std::string& what) {
  return std::make_exception_ptr(std::runtime_error(what));
}

TEST(ProcessGroup, ASetUpErrorEveryRankHasIsOneMessage) {
  for (const std::string& e : agreedOn(
           3, [](int) { return failureOf("delta: must be > 0"); }, [](int) { return 7u; }))
    EXPECT_EQ(e, "delta: must be > 0");
  for (const std::string& e : agreedOn(
           3, [](int) { return std::exception_ptr(); }, [](int) { return 7u; }))
    EXPECT_EQ(e, "agreed");
}

TEST(ProcessGroup, RanksThatReadOtherInputsOrFailedAloneAreNamed) {
  for (const std::string& e : agreedOn(
           3, [](int) { return std::exception_ptr(); }, [](int r) { return r == 2 ? 8u : 7u; }))
    EXPECT_NE(e.find("rank 2 read other inputs than rank 0"), std::string::npos) << e;
  for (const std::string& e : agreedOn(
           3, [](int r) { return r == 1 ? failureOf("no disk") : nullptr; }, [](int) { return 7u; }))
    EXPECT_EQ(e, "rank 1: no disk");
}

TEST(ProcessGroup, AReportRankZeroCannotWriteEndsEveryRankAlike) {
  // Only rank 0 writes the report; the others have finished and must not be left to an abort.
  for (const std::string& e :
       agreedOn(3, [](int r) { return r == 0 ? failureOf("--json: cannot open \"x\"") : nullptr; }))
    EXPECT_EQ(e, "rank 0: --json: cannot open \"x\"");
  for (const std::string& e : agreedOn(3, [](int) { return std::exception_ptr(); })) EXPECT_EQ(e, "agreed");
}

TEST(ProcessGroup, RanksWithDifferentPlansEndWithAnError) {
  // A resumed checkpoint that one rank sees differently: every rank refuses, none hangs.
  const std::vector<std::string> errors = onRanks<std::string>(2, [](const ProcessGroup& g) {
    BlockPlan plan{4000, 50, 8, 1};
    plan.processes = &g;
    plan.first_block = g.rank() == 1 ? 16 : 8;
    try {
      runBlocks<Span, Nothing>(
          plan, [] { return Nothing{}; },
          [](std::uint64_t f, std::uint64_t c, Nothing&, Span& s) {
            s = {f, c};
          },
          [](const Span&) { return false; });
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("finished");
  });
  EXPECT_NE(errors[0].find("rank 1 runs another plan than rank 0"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("rank 0 runs another plan than rank 1"), std::string::npos) << errors[1];
}

TEST(ProcessGroup, RanksResumingDifferentStatesEndWithAnError) {
  // Checkpoints of the same block whose tallies differ, so that only rank 0's already meets the
  // target: every rank refuses, none hangs (rank 0 used to return at once, and rank 1 to wait for it in
  // the first exchange for ever).
  const Scenario scenario = defaultScenario();
  const VerificationSystem system = makeVerificationSystem(scenario, computeSystemGeometry(scenario));
  const BatchedKernel kernel(system, 1);
  const std::vector<std::string> errors = onRanks<std::string>(2, [&](const ProcessGroup& g) {
    SamplerOptions o;
    RunControl run;
    o.samples = 1 << 20;
    run.threads = 1;
    o.target_rel_halfwidth = 0.05;
    run.processes = std::shared_ptr<const ProcessGroup>(&g, [](const ProcessGroup*) {});
    SamplerCheckpoint c;
    c.next_block = 2;
    c.tally.reset(kernel.componentCount(), kernel.pairCount(), kernel.systemCount());
    c.tally.samples = 2 * o.block_size;
    if (g.rank() == 0) {  // half of the samples fail everywhere: the relative half-width is 0.5 %
      for (auto* counts : {&c.tally.component_failures, &c.tally.system_failures})
        std::fill(counts->begin(), counts->end(), c.tally.samples / 2);
      std::fill(c.tally.pair_failures.begin(), c.tally.pair_failures.end(), c.tally.samples / 4);
    }
    run.resume = c;
    try {
      runSampler(system, o, run);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("finished");
  });
  for (int rank = 0; rank < 2; ++rank)
    EXPECT_NE(errors[static_cast<std::size_t>(rank)].find("resumed another state than rank"),
              std::string::npos)
        << "rank " << rank << ": " << errors[static_cast<std::size_t>(rank)];
}

TEST(ProcessGroup, ATallyCrossesAsItsBits) {
  Tally t;
  t.reset(2, 1, 3);
  t.samples = 77;
  t.component_failures = {5, 6};
  t.pair_failures = {1};
  t.system_failures = {7, 0, 9};
  t.sum_g = {0.1, -1e-300};
  t.sum_g2 = {std::numeric_limits<double>::denorm_min(), 3.0};
  t.sum_gg = {-0.0};
  std::vector<std::byte> bytes;
  appendBlockBytes(t, bytes);
  Tally back;
  EXPECT_TRUE(readBlockBytes(bytes, back).empty());
  EXPECT_EQ(back.samples, 77u);
  EXPECT_EQ(back.component_failures, t.component_failures);
  EXPECT_EQ(back.system_failures, t.system_failures);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.sum_g[1]), std::bit_cast<std::uint64_t>(t.sum_g[1]));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.sum_gg[0]), std::bit_cast<std::uint64_t>(-0.0));
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, bytes.size() - 1})
    EXPECT_THROW(readBlockBytes(std::span(bytes).first(cut), back), std::runtime_error) << cut;
}

// What verify() reports that a spread run must reproduce: every figure's counts and estimate.
std::vector<std::uint64_t> reportBits(const VerificationReport& r) {
  std::vector<std::uint64_t> bits;
  for (const FigureVerification& f : r.figures) {
    bits.push_back(f.estimate.failures);
    bits.push_back(f.estimate.samples);
    for (double v : {f.estimate.p, f.estimate.interval.lower, f.estimate.interval.upper})
      bits.push_back(std::bit_cast<std::uint64_t>(v));
    if (const CrudeDetail* d = f.estimate.crude()) {
      for (double v : {d->mean_g, d->sd_g, d->rho_implied, d->g_correlation})
        bits.push_back(std::bit_cast<std::uint64_t>(v));
    }
  }
  return bits;
}

TEST(ProcessGroup, VerifyOnThreeRanksIsOneProcessBitForBit) {
  for (Estimator estimator :
       {Estimator::kCrude, Estimator::kImportanceSampling, Estimator::kSubsetSimulation}) {
    VerifyOptions o;
    RunControl o_run;
    o.estimator = estimator;
    o.setSamples(estimator == Estimator::kCrude ? 3'000'000 : 60'000);
    o_run.seed = 11;
    o_run.threads = 1;
    if (estimator == Estimator::kCrude) o.crude.target_rel_halfwidth = 0.2;  // stops mid-run
    const VerificationReport one = verify(defaultScenario(), o, o_run);
    const auto spread = onRanks<VerificationReport>(3, [&](const ProcessGroup& g) {
      VerifyOptions mine = o;
      RunControl mine_run = o_run;
      mine_run.processes = std::shared_ptr<const ProcessGroup>(&g, [](const ProcessGroup*) {});
      return verify(defaultScenario(), mine, mine_run);
    });
    for (const VerificationReport& r : spread) {
      EXPECT_EQ(reportBits(r), reportBits(one)) << toString(estimator);
      for (std::size_t f = 0; f < r.figures.size(); ++f) {
        const SubsetDetail* mine = r.figures[f].estimate.subset();
        if (mine == nullptr) continue;
        const SubsetDetail& alone = *one.figures[f].estimate.subset();
        EXPECT_EQ(mine->ranks, 3);
        EXPECT_EQ(r.figures[f].estimate.evaluations, one.figures[f].estimate.evaluations);
        ASSERT_EQ(mine->levels.size(), alone.levels.size());
        for (std::size_t l = 0; l < mine->levels.size(); ++l) {
          EXPECT_EQ(std::bit_cast<std::uint64_t>(mine->levels[l].threshold),
                    std::bit_cast<std::uint64_t>(alone.levels[l].threshold));
          EXPECT_EQ(mine->levels[l].acceptance_rate, alone.levels[l].acceptance_rate);
        }
      }
      if (r.crude) {
        EXPECT_EQ(r.crude->spread.ranks, 3);
        EXPECT_EQ(r.crude->stop_reason, StopReason::kTarget);
        EXPECT_EQ(r.crude->samples, one.crude->samples);
        EXPECT_LT(r.crude->samples, 3'000'000u);
      }
    }
  }
}

// Issue 33: level 0 of subset simulation sent every sample's row (8 (n + 1) bytes), which past about 220
// ranks of a 72-input system exceeded MPI's int counts. It sends g alone; the seeds are drawn again.
TEST(ProcessGroup, SubsetLevelZeroExchangesTheLimitStateValuesAlone) {
  const FunctionLimitState g(72, [](const Eigen::VectorXd& u) { return 3.0 - u[0]; });
  SubsetOptions o;
  o.samples_per_level = 2000;
  o.max_levels = 1;  // level 0 alone
  RunControl run = RunControl::of(5, 1);
  const Estimate alone = runSubsetSimulation(g, o, run);
  std::size_t largest = 0;
  const std::vector<Estimate> spread = onRanks<Estimate>(
      2,
      [&](const ProcessGroup& group) {
        RunControl mine = run;
        mine.processes = std::shared_ptr<const ProcessGroup>(&group, [](const ProcessGroup*) {});
        return runSubsetSimulation(g, o, mine);
      },
      &largest);
  for (const Estimate& e : spread)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(e.p), std::bit_cast<std::uint64_t>(alone.p));
  EXPECT_LT(largest, std::size_t{2000} * 16) << "bytes one rank gave one gather";  // rows: 2000 x 73 x 8 / 2
}

}  // namespace
}  // namespace mmrel::mc
