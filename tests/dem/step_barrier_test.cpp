// The waits of the step loop (dem/step_barrier.h): a thread leaves PassProgress only once every
// thread before it has published the pass, whether it spun or slept meanwhile.
#include "dem/step_barrier.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace chuteflow::dem {
namespace {

TEST(PassProgress, AThreadWaitsForEveryEarlierThreadAndNoLaterOne) {
  // Thread 2 must not leave before threads 0 and 1 have published pass 1; thread 3 is never
  // published and must not hold anyone up. Thread 1 publishes 30 ms late, far beyond the
  // longest spin (about 0.2 ms), so the waiter sleeps and must be woken.
  PassProgress progress(4);
  std::atomic<int> published{0};
  std::atomic<int> seen_when_released{-1};
  std::thread waiter([&] {
    SpinBudget budget;
    progress.wait_for_earlier(2, 1, budget);
    seen_when_released = published.load();
  });
  progress.publish(0, 1);
  published = 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(seen_when_released.load(), -1);  // still waiting for thread 1
  published = 2;
  progress.publish(1, 1);
  waiter.join();
  EXPECT_EQ(seen_when_released.load(), 2);
  SpinBudget budget;
  progress.wait_for_earlier(0, 5, budget);  // the first thread never waits
}

TEST(SpinBudget, GrowsAfterShortSleepsAndShrinksAfterLongOnes) {
  SpinBudget budget;
  EXPECT_EQ(budget.spins(), SpinBudget::kMinSpins);
  for (int k = 0; k < 10; ++k) budget.after_sleep(std::chrono::microseconds(50));
  EXPECT_EQ(budget.spins(), SpinBudget::kMaxSpins);  // short sleeps: spinning would have paid
  budget.after_sleep(std::chrono::milliseconds(5));  // a descheduled partner: spin less
  EXPECT_EQ(budget.spins(), SpinBudget::kMaxSpins / 2);
  for (int k = 0; k < 10; ++k) budget.after_sleep(std::chrono::milliseconds(5));
  EXPECT_EQ(budget.spins(), SpinBudget::kMinSpins);
}

}  // namespace
}  // namespace chuteflow::dem
