// The threads' split of the rows (dem/row_balance.h): blocks tile the rows, and the split
// follows the measured speeds. That the split changes no result is the determinism tests' part.
#include "dem/row_balance.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <vector>

namespace chuteflow::dem {
namespace {

/// Row starts of n rows of `entries` list entries each.
std::vector<std::int32_t> uniform_rows(int n, int entries) {
  std::vector<std::int32_t> start(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) start[i] = i * entries;
  return start;
}

void expect_tiling(const RowBalance& balance, const std::vector<std::int32_t>& row_start) {
  std::int64_t next = 0;
  for (int t = 0; t < balance.team(); ++t) {
    const kernels::RowBlock block = balance.block(row_start, t);
    EXPECT_EQ(block.first, next) << "thread " << t;
    EXPECT_LE(block.first, block.last) << "thread " << t;
    next = block.last;
  }
  EXPECT_EQ(next, static_cast<std::int64_t>(row_start.size()) - 1);
}

TEST(RowBalance, StartsWithEqualSharesOfParticlesPlusEntries) {
  const std::vector<std::int32_t> rows = uniform_rows(1000, 7);
  const RowBalance balance(4);
  expect_tiling(balance, rows);
  // Equal rows, equal shares: 250 rows each (the cost of a row is 1 + its 7 entries).
  for (int t = 0; t < 4; ++t) EXPECT_EQ(balance.block(rows, t).first, 250 * t);
}

TEST(RowBalance, MovesHalfWayTowardsEqualTimes) {
  RowBalance balance(2);
  // Thread 0 took three times as long for the same share: it is a third as fast, so the split
  // that equalizes the times gives it 1/4, and half way from 1/2 is 3/8.
  const std::vector<double> seconds{3.0, 1.0};
  balance.update(seconds);
  EXPECT_DOUBLE_EQ(balance.shares()[0], 0.375);
  EXPECT_DOUBLE_EQ(balance.shares()[1], 0.625);
  // With the speeds fixed the shares converge to 1/4, 3/4 (the times a thread would take are
  // proportional to its share over its speed).
  for (int k = 0; k < 40; ++k) {
    const std::vector<double> times{balance.shares()[0] / (1.0 / 3.0), balance.shares()[1]};
    balance.update(times);
  }
  EXPECT_NEAR(balance.shares()[0], 0.25, 1e-9);
  expect_tiling(balance, uniform_rows(999, 5));
  EXPECT_EQ(balance.block(uniform_rows(1000, 7), 1).first, 250);
}

TEST(RowBalance, IgnoresMissingTimesAndKeepsEveryThreadWorking) {
  RowBalance balance(2);
  balance.update(std::vector<double>{0.0, 1.0});  // a thread without a time: no update
  EXPECT_DOUBLE_EQ(balance.shares()[0], 0.5);
  balance.update(std::vector<double>{1.0});  // not one time per thread
  EXPECT_DOUBLE_EQ(balance.shares()[0], 0.5);
  // A thread descheduled for whole intervals still keeps a tenth of an equal share.
  for (int k = 0; k < 60; ++k) balance.update(std::vector<double>{1e6, 1e-6});
  EXPECT_NEAR(balance.shares()[0], 0.05, 1e-12);
  EXPECT_GT(balance.block(uniform_rows(1000, 7), 0).last, 0);
  EXPECT_NEAR(std::accumulate(balance.shares().begin(), balance.shares().end(), 0.0), 1.0, 1e-12);
}

TEST(RowBalance, OneThreadTakesEveryRow) {
  RowBalance balance(1);
  balance.update(std::vector<double>{2.0});
  const kernels::RowBlock block = balance.block(uniform_rows(10, 3), 0);
  EXPECT_EQ(block.first, 0);
  EXPECT_EQ(block.last, 10);
}

}  // namespace
}  // namespace chuteflow::dem
