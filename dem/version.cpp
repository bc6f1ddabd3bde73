#include "dem/version.h"

namespace chuteflow::dem {

// The suffix counts changes of the engine's trajectories, or of what a flow records of them,
// within one project version.
// dem.2: DampingModel::kLiggghts follows LIGGGHTS 3.8's tangential update and Coulomb rule.
// dem.3: contact forces summed in another order (Newton's third law into per-particle sums):
//        the same physics, other rounding.
// dem.4: neighbour rows in descending build-time gap (the pair pass stops at the first entry
//        that cannot touch): contact forces summed in another order, other rounding.
// dem.5: particles ordered in horizontal layers (each along a Morton curve in x and z) instead
//        of one 3D Morton curve: other list order, other rounding.
// dem.6: the list is rebuilt by the particles' relative motion (dem/relative_motion.h), not
//        at every skin / 2 of absolute motion: other rebuild steps, other rounding.
// dem.7: the relative bound only where the fastest grain crosses skin / 2 within 100 steps:
//        slow flows rebuild as in dem.5.
// dem.8: the same trajectories; the flow's profile frames carry the offset moments
//        (dem/measure/profile_frame.h), so its artifacts differ from dem.7's.
std::string_view engine_version() {
  return CHUTEFLOW_VERSION "+dem.8";
}

}  // namespace chuteflow::dem
