// The one block loop: blocks cover the items exactly once, results are reduced in block order for any
// thread count, the stopping rule ends the run at a block boundary, and the worker count is a function
// of the plan alone.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <vector>

#include "mmrel/mc/engine/detail/block_runner.hpp"

namespace mmrel::mc {
namespace {

struct Span {
  std::uint64_t first = 0, count = 0;
};
struct Nothing {};

std::vector<Span> reducedOrder(const BlockPlan& plan, std::uint64_t stop_after_items) {
  std::vector<Span> order;
  std::uint64_t done = 0;
  runBlocks<Span, Nothing>(
      plan, [] { return Nothing{}; },
      [](std::uint64_t first, std::uint64_t count, Nothing&, Span& s) {
        s = {first, count};
      },
      [&](const Span& s) {
        order.push_back(s);
        done += s.count;
        return done >= stop_after_items;
      });
  return order;
}

TEST(BlockRunner, BlocksCoverTheItemsInOrderForAnyThreadCount) {
  for (int threads : {1, 2, 7}) {
    const BlockPlan plan{1000, 64, 4, threads};
    const std::vector<Span> order = reducedOrder(plan, 1000);
    ASSERT_EQ(order.size(), 16u) << threads;
    for (std::size_t b = 0; b < order.size(); ++b) {
      EXPECT_EQ(order[b].first, b * 64) << threads;
      EXPECT_EQ(order[b].count, b + 1 < order.size() ? 64u : 1000u - 15 * 64) << threads;
    }
  }
}

TEST(BlockRunner, StopsAtTheFirstBlockBoundaryWhereTheRuleHolds) {
  const BlockPlan plan{1000, 64, 4, 2};
  EXPECT_EQ(reducedOrder(plan, 130).size(), 3u);  // 64, 128, then 192 >= 130
  std::uint64_t waves = 0;
  const BlockRun run = runBlocks<Span, Nothing>(
      plan, [] { return Nothing{}; },
      [](std::uint64_t f, std::uint64_t c, Nothing&, Span& s) {
        s = {f, c};
      },
      [](const Span& s) { return s.first == 5 * 64; }, [&](std::uint64_t) { ++waves; });
  EXPECT_TRUE(run.stopped);
  EXPECT_EQ(run.blocks, 6u);
  EXPECT_EQ(run.items, 6u * 64);
  EXPECT_EQ(waves, 2u);  // the second wave held block 5
}

TEST(BlockRunner, AnInterruptEndsTheRunAfterTheWaveWithNoWorkerLeft) {
  const BlockPlan plan{1000, 64, 4, 2};
  std::uint64_t polls = 0, reduced = 0;
  std::atomic<std::uint64_t> evaluated{0};
  auto run = [&] {
    runBlocks<Span, Nothing>(
        plan, [] { return Nothing{}; },
        [&](std::uint64_t f, std::uint64_t c, Nothing&, Span& s) {
          s = {f, c};
          ++evaluated;
        },
        [&](const Span&) {
          ++reduced;
          return false;
        },
        {}, [&] { return ++polls == 2; });
  };
  EXPECT_THROW(run(), Interrupted);
  EXPECT_EQ(polls, 2u);
  EXPECT_EQ(reduced, 8u);  // two waves of four blocks, then the interrupt
  EXPECT_EQ(evaluated.load(), 8u);
}

TEST(BlockRunner, AnInterruptCanEndTheRunByReturningIt) {
  BlockPlan plan{1000, 64, 4, 2};
  plan.return_when_interrupted = true;
  std::uint64_t polls = 0, reduced = 0;
  const BlockRun run = runBlocks<Span, Nothing>(
      plan, [] { return Nothing{}; },
      [](std::uint64_t f, std::uint64_t c, Nothing&, Span& s) {
        s = {f, c};
      },
      [&](const Span&) {
        ++reduced;
        return false;
      },
      {}, [&] { return ++polls == 2; });
  EXPECT_TRUE(run.interrupted);
  EXPECT_FALSE(run.stopped);
  EXPECT_EQ(run.blocks, 8u);
  EXPECT_EQ(run.items, 8u * 64);
  EXPECT_EQ(reduced, 8u);
  // An interrupt after the last wave leaves a finished run.
  polls = 0;
  const BlockRun finished = runBlocks<Span, Nothing>(
      plan, [] { return Nothing{}; },
      [](std::uint64_t f, std::uint64_t c, Nothing&, Span& s) {
        s = {f, c};
      },
      [](const Span&) { return false; }, {}, [&] { return ++polls == 4; });
  EXPECT_FALSE(finished.interrupted);
  EXPECT_EQ(finished.items, 1000u);
}

TEST(BlockRunner, WorkersDependOnThePlanOnly) {
  EXPECT_EQ((BlockPlan{1000, 64, 4, 1}.workers()), 1);
  EXPECT_EQ((BlockPlan{100, 64, 4, 2}.workers()), std::min(2, tbb::info::default_concurrency()));
  EXPECT_EQ((BlockPlan{10, 64, 4, 8}.workers()), 1);  // one block: one worker
  EXPECT_EQ((BlockPlan{0, 64, 4, 3}.blockCount()), 0u);
}

}  // namespace
}  // namespace mmrel::mc
