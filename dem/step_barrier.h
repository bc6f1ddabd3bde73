// The barrier the threads of one Simulation::advance() meet at, twice per step.
//
// A step's phases take a few hundred microseconds on the paper's scene, and a thread usually
// waits for its partner a few tens of them. std::barrier (libstdc++) spins only a few dozen
// iterations before it sleeps on a futex, and a futex sleep and wake costs about as much as the
// wait itself; OpenMP's barriers spin for up to GOMP_SPINCOUNT iterations, which burns a whole
// CPU while a partner is descheduled on a loaded host. This one spins for a bounded time (about
// 10 microseconds, the usual wait of a balanced step on free cores) and then sleeps
// (std::atomic::wait), and only wakes sleepers that exist. Measured (docs/performance.md): 500
// grains, 2 threads, 36 us per step against 58-65 us with std::barrier; on a host whose other
// load leaves the team one core, a 100 us spin cost 20-30 % against std::barrier, 10 us about 5 %.
#pragma once

#include <atomic>
#include <cstdint>

namespace chuteflow::dem {

class StepBarrier {
 public:
  explicit StepBarrier(int team) : team_(team) {}
  StepBarrier(const StepBarrier&) = delete;
  StepBarrier& operator=(const StepBarrier&) = delete;

  void arrive_and_wait() {
    const std::uint32_t phase = phase_.load();
    if (arrived_.fetch_add(1) + 1 == team_) {
      arrived_.store(0);
      phase_.store(phase + 1);  // seq_cst: a waiter that registers after this sees the new phase
      if (sleepers_.load() > 0) phase_.notify_all();
      return;
    }
    for (int spin = 0; spin < kSpins; ++spin) {
      if (phase_.load(std::memory_order_acquire) != phase) return;
      __builtin_ia32_pause();
    }
    sleepers_.fetch_add(1);
    while (phase_.load() == phase) phase_.wait(phase);
    sleepers_.fetch_sub(1);
  }

 private:
  // About 10 microseconds of PAUSE on current x86 cores (tens of cycles each).
  static constexpr int kSpins = 512;

  const int team_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> phase_{0};
  alignas(64) std::atomic<int> sleepers_{0};
};

}  // namespace chuteflow::dem
