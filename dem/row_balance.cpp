#include "dem/row_balance.h"

#include <algorithm>
#include <numeric>

namespace chuteflow::dem {
namespace {

/// No thread's share drops below this fraction of an equal one: a thread that was descheduled
/// for a whole interval on a loaded host gets work again at the next.
constexpr double kMinShareOfEqual = 0.1;

}  // namespace

RowBalance::RowBalance(int team)
    : share_(static_cast<std::size_t>(std::max(1, team)), 1.0 / std::max(1, team)) {}

kernels::RowBlock RowBalance::block(std::span<const std::int32_t> row_start, int thread) const {
  const auto n = static_cast<std::int64_t>(row_start.size()) - 1;
  const auto cost = [&](std::int64_t i) { return row_start[i] + i; };
  const auto first_at = [&](int t) -> std::int64_t {
    if (t <= 0) return 0;
    if (t >= team()) return n;
    const double before = std::accumulate(share_.begin(), share_.begin() + t, 0.0);
    const auto target = static_cast<std::int64_t>(before * static_cast<double>(cost(n)));
    std::int64_t lo = 0, hi = n;  // the first i with cost(i) >= target
    while (lo < hi) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      if (cost(mid) < target) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo;
  };
  return {first_at(thread), first_at(thread + 1)};
}

void RowBalance::update(std::span<const double> seconds) {
  if (seconds.size() != share_.size() || share_.size() < 2) return;
  if (std::any_of(seconds.begin(), seconds.end(), [](double s) { return !(s > 0.0); })) return;
  std::vector<double> speed(share_.size());
  for (std::size_t t = 0; t < share_.size(); ++t) speed[t] = share_[t] / seconds[t];
  const double total_speed = std::accumulate(speed.begin(), speed.end(), 0.0);
  for (std::size_t t = 0; t < share_.size(); ++t) {
    share_[t] = 0.5 * share_[t] + 0.5 * speed[t] / total_speed;  // still sums to 1
  }
  // Shares below the floor are raised to it, the others scaled down to make room.
  const double floor = kMinShareOfEqual / static_cast<double>(share_.size());
  double above = 0.0;
  std::size_t below = 0;
  for (const double share : share_) {
    if (share < floor) {
      ++below;
    } else {
      above += share;
    }
  }
  if (below == 0) return;
  const double scale = (1.0 - floor * static_cast<double>(below)) / above;
  for (double& share : share_) share = share < floor ? floor : share * scale;
}

}  // namespace chuteflow::dem
