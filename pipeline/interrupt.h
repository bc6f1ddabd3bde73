// Ctrl-C, `kill` and a lost terminal while a workflow runs. Without this the runner would die at
// once and leave its stage processes running unsupervised; with it the runner stops submitting,
// its executor stops and reaps what it started (flows resume from their checkpoints on the next
// run) and the runner exits with 128 + the signal.
#pragma once

namespace chuteflow::pipeline {

/// Catches SIGINT, SIGTERM and SIGHUP for its lifetime and restores the previous handlers after.
/// One scope at a time per process (a signal handler can only reach process-wide state).
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  /// The first signal received since construction, or 0.
  int received() const;
};

}  // namespace chuteflow::pipeline
