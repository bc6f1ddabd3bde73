// How the rows of the half list are split among the threads of a step.
//
// The split changes no result, only the balance (dem/force_kernel.h: every particle's sum runs
// in the same order for any split). A step's work per row is not known in advance: the early
// exit skips a varying share of each row, the lower layers hold more contacts than the upper
// ones, and only the bottom particles have base contacts. So the split is by measured speed:
// each thread's share of a cost (particles plus listed entries) is set in proportion to the
// cost it got through per second over the last interval of steps, half way at a time, so
// that timing noise does not make the split oscillate.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "dem/force_kernel.h"

namespace chuteflow::dem {

class RowBalance {
 public:
  /// Steps between two updates of the split: long enough to time (tens of milliseconds on the
  /// paper's scene), short enough to follow a flow that changes over hundreds of steps.
  static constexpr int kInterval = 50;

  /// Equal shares of the cost.
  explicit RowBalance(int team = 1);

  int team() const { return static_cast<int>(share_.size()); }

  /// Thread `thread`'s rows for the list with these row starts (N + 1 entries).
  kernels::RowBlock block(std::span<const std::int32_t> row_start, int thread) const;

  /// Moves the split half way towards the one that would have equalized these per-thread
  /// times of the last interval (seconds, one per thread). A pure function of its inputs, so
  /// that every thread, holding its own copy, computes the same split.
  void update(std::span<const double> seconds);

  /// Each thread's share of the cost, summing to 1.
  std::span<const double> shares() const { return share_; }

 private:
  std::vector<double> share_;
};

}  // namespace chuteflow::dem
