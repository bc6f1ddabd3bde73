// When the neighbour list must be rebuilt and how far each pair pass must look: the bounds of
// dem/force_kernel.h (absolute displacements) and dem/relative_motion.h (relative motion), as
// a pure policy fed with the figures of the last drift. It holds no particle and no thread:
// Simulation::run gives every thread a copy and the same figures, so all take the same branches.
//
// Per step, in order:
//   relative(drift)          whether the relative bound pays (the fastest grain crosses skin / 2
//                            within kRelativeFrom steps); otherwise the absolute bound alone;
//   must_bin_positions(...)  the drift jumped past skin / 2 unbinned: bin the positions first;
//   motion_bound(...)        the relative motion: the bins', or 2 max |dx| unbinned;
//   may_be_incomplete(...)   rebuild: some particle moved skin / 2 and, with the relative
//                            bound, an unlisted base sphere or pair may have been reached;
//   rebuilt()                after a rebuild: the next pass sees every entry;
//   pass(...)                the pass's bounds, D and the relative reach (running maxima since
//                            the last full pass); passed(...) after it;
//   bin_drift(...)           whether the gather bins its drift (near the absolute bound only).
#pragma once

#include <cmath>
#include <limits>

#include "dem/relative_motion.h"

namespace chuteflow::dem {

/// Added to the pass's bounds: covers the rounding of the gaps, the displacements and the touch
/// test, all below 1e-12 d at coordinates of order 100 d; far below the skin.
inline constexpr double kReachMargin = 1e-6;

class ListValidity {
 public:
  /// The largest squared displacement and relative motion since the last pass over every
  /// entry; an infinite `sq` makes the next pass such a pass.
  struct Reach {
    double sq = std::numeric_limits<double>::infinity();
    RelativeMotion motion;
  };
  /// What a drift left (kernels::StepTally).
  struct Drift {
    double max_displacement_sq = 0.0;  // from the list's reference positions
    double max_drift_speed_sq = 0.0;   // the fastest particle's |v|^2
    bool base_clearance_used = false;  // a particle moved as far as an unlisted base sphere was
  };
  struct PassBounds {
    bool full = true;       // over every entry (the touching flags are then exact)
    double reach = 0.0;     // D + margin: the pair pass's absolute bound
    double relative = 0.0;  // the relative bound's gap + margin
  };

  ListValidity(double skin, double max_contact, double dt, Reach opening)
      : skin_(skin), half_skin_(0.5 * skin), max_contact_(max_contact), dt_(dt), reach_(opening) {}

  bool relative(const Drift& drift) const {
    return drift.max_drift_speed_sq * kRelativeFrom * kRelativeFrom * dt_ * dt_ >
           half_skin_ * half_skin_;
  }
  bool must_bin_positions(const Drift& drift, bool relative, bool binned) const {
    return relative && !binned && beyond_half_skin(drift.max_displacement_sq);
  }
  RelativeMotion motion_bound(const Drift& drift, bool binned, const RelativeMotion& bins) const {
    return binned ? bins
                  : RelativeMotion{2.0 * std::sqrt(drift.max_displacement_sq) + kReachMargin, 0.0};
  }
  bool may_be_incomplete(const Drift& drift, bool relative, const RelativeMotion& motion) const {
    return beyond_half_skin(drift.max_displacement_sq) &&
           (!relative || drift.base_clearance_used ||
            motion.may_have_missed_a_pair(skin_, max_contact_));
  }
  void rebuilt() { reach_.sq = std::numeric_limits<double>::infinity(); }

  PassBounds pass(double now_sq, const RelativeMotion& now_motion) {
    PassBounds bounds;
    bounds.full = std::isinf(reach_.sq);
    if (!bounds.full) {
      reach_.sq = std::max(reach_.sq, now_sq);
      reach_.motion = {std::max(reach_.motion.spread, now_motion.spread),
                       std::max(reach_.motion.strain, now_motion.strain)};
    }
    bounds.reach = std::sqrt(reach_.sq) + kReachMargin;
    bounds.relative = bounds.full ? std::numeric_limits<double>::infinity()
                                  : reach_.motion.reach(max_contact_) + kReachMargin;
    return bounds;
  }
  /// After a full pass the touching flags are exact: the maxima count from its drift.
  void passed(const PassBounds& bounds, double now_sq, const RelativeMotion& now_motion) {
    if (bounds.full) reach_ = {now_sq, now_motion};
  }
  bool bin_drift(bool relative, double now_sq) const {
    return relative && now_sq > kBinFrom * kBinFrom * half_skin_ * half_skin_;
  }
  const Reach& reach() const { return reach_; }

  /// The relative bound is used where the fastest grain crosses skin / 2 within this many steps
  /// (dense, slow flows rebuild every hundreds of steps, and binning every drift would cost more
  /// than the rebuilds it saves: measured on the bench bed, docs/performance.md).
  static constexpr double kRelativeFrom = 100.0;
  /// A drift bins the displacements once the largest of the last drift is beyond this fraction
  /// of skin / 2: the bins matter only beyond it, and cost about 40 instructions per particle.
  static constexpr double kBinFrom = 0.8;

 private:
  bool beyond_half_skin(double now_sq) const { return now_sq > half_skin_ * half_skin_; }

  double skin_;
  double half_skin_;
  double max_contact_;
  double dt_;
  Reach reach_;
};

}  // namespace chuteflow::dem
