// How the threads of one Simulation::advance() wait for each other: at a barrier once per step
// (StepBarrier), and within a step for the pair passes of the threads before them
// (PassProgress).
//
// A step's phases take a few hundred microseconds on the paper's scene, and a thread waits for
// its partner from a few up to some tens of them (the host's noise, the split's slack). A
// futex sleep and wake costs about as much on this VM (tens of microseconds, mostly in the
// kernel), so a thread should spin through such waits; but a partner descheduled by a loaded
// host is away for milliseconds, and spinning through that burns a CPU that the partner may
// need. OpenMP's barriers spin for up to GOMP_SPINCOUNT iterations whatever happens; std::barrier
// (libstdc++) spins a few dozen iterations and then sleeps.
//
// So each thread's spin adapts (SpinBudget): a wait that outlasts the spin sleeps, and if the
// sleep turns out short (below kWorthSpinning) the next spin is twice as long, up to about 180
// microseconds; if long, half as long, down to about 11. On free cores the spin settles at
// the length of the usual wait, and on a loaded host at the short end. Only sleepers that exist
// are woken. Measured in docs/performance.md.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

namespace chuteflow::dem {

/// One thread's spin length before it sleeps at a StepBarrier, adapted to its recent waits.
class SpinBudget {
 public:
  // PAUSE takes about 22 ns on the current hosts' cores: 512 of them about 11 us.
  static constexpr int kMinSpins = 512;
  static constexpr int kMaxSpins = 8192;
  /// A sleep shorter than this would have been cheaper spun through.
  static constexpr std::chrono::microseconds kWorthSpinning{200};

  int spins() const { return spins_; }

  /// After a wait that outlasted the spin and slept for `slept`.
  void after_sleep(std::chrono::steady_clock::duration slept) {
    spins_ = slept < kWorthSpinning ? std::min(2 * spins_, kMaxSpins)
                                    : std::max(spins_ / 2, kMinSpins);
  }

 private:
  int spins_ = kMinSpins;
};

/// The wait both StepBarrier and PassProgress make: spin while the budget lasts, checking
/// ready(); then sleep(), which returns once ready, counted in `sleepers` (so that whoever makes
/// it ready wakes only sleepers that exist), and adapt the budget to how long that took.
template <class Ready, class Sleep>
void spin_then_sleep(SpinBudget& budget, std::atomic<int>& sleepers, Ready ready, Sleep sleep) {
  for (int spin = 0; spin < budget.spins(); ++spin) {
    if (ready()) return;
    __builtin_ia32_pause();
  }
  const auto asleep = std::chrono::steady_clock::now();
  sleepers.fetch_add(1);
  sleep();
  sleepers.fetch_sub(1);
  budget.after_sleep(std::chrono::steady_clock::now() - asleep);
}

class StepBarrier {
 public:
  explicit StepBarrier(int team) : team_(team) {}
  StepBarrier(const StepBarrier&) = delete;
  StepBarrier& operator=(const StepBarrier&) = delete;

  void arrive_and_wait(SpinBudget& budget) {
    const std::uint32_t phase = phase_.load();
    if (arrived_.fetch_add(1) + 1 == team_) {
      arrived_.store(0);
      phase_.store(phase + 1);  // seq_cst: a waiter that registers after this sees the new phase
      if (sleepers_.load() > 0) phase_.notify_all();
      return;
    }
    spin_then_sleep(
        budget, sleepers_, [&] { return phase_.load(std::memory_order_acquire) != phase; },
        [&] {
          while (phase_.load() == phase) phase_.wait(phase);
        });
  }

 private:
  const int team_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> phase_{0};
  alignas(64) std::atomic<int> sleepers_{0};
};

/// Each thread's count of pair passes that are done with the rows listing later blocks'
/// particles (kernels::rows_listing_later_blocks, the first rows of a pass). A thread's gather
/// needs only those rows of the threads before it (they read its particles and leave it their
/// cross pairs), so it waits for them alone, and the first thread never waits mid-step.
class PassProgress {
 public:
  explicit PassProgress(int team) : done_(static_cast<std::size_t>(team)) {}
  PassProgress(const PassProgress&) = delete;
  PassProgress& operator=(const PassProgress&) = delete;

  /// Thread `thread`'s pass number `passes` is done with the rows listing later blocks
  /// (release: its records are visible).
  void publish(int thread, std::uint64_t passes) {
    done_[thread].passes.store(passes);  // seq_cst: against a waiter registering as sleeper
    if (sleepers_.load() > 0) done_[thread].passes.notify_all();
  }

  /// Waits until every thread before `thread` has published `passes`.
  void wait_for_earlier(int thread, std::uint64_t passes, SpinBudget& budget) {
    for (int earlier = 0; earlier < thread; ++earlier) {
      std::atomic<std::uint64_t>& done = done_[earlier].passes;
      spin_then_sleep(
          budget, sleepers_, [&] { return done.load(std::memory_order_acquire) >= passes; },
          [&] {
            for (std::uint64_t seen = done.load(); seen < passes; seen = done.load()) {
              done.wait(seen);
            }
          });
    }
  }

 private:
  struct alignas(64) Count {
    std::atomic<std::uint64_t> passes{0};
  };
  std::vector<Count> done_;
  alignas(64) std::atomic<int> sleepers_{0};
};

}  // namespace chuteflow::dem
