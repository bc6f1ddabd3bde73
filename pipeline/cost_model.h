// What a workflow's simulations will cost before they run (`chuteflow run --dry-run`): CPU
// seconds per settle and flow stage from a throughput model, and the total.
//
// Throughput: particle-steps per CPU-second of one thread, by regime, as bench/vs-liggghts
// measures it (docs/performance.md): the settled bed and early flow, steady flow at 26 deg,
// rapid flow at 34 and 38 deg. A flow at theta takes the rate interpolated linearly in theta
// between 26, 34 and 38 deg (held below 26 and above 38); a settle takes the early-flow rate.
// The rate per particle-step is taken as independent of N (the cost is linear in N within the
// benchmark's 8000-36000 grains) and of the contact stiffness (a softer grain changes dt, which
// the step count carries).
// Steps: a flow runs duration / dt steps (with a target error, duration is the cap: an upper
// bound). A settle runs until the bed is at rest: about the fall time sqrt(2 h) of the top of
// the insertion lattice h, plus kSettleRelaxation t0, capped at settle.max_time.
// Two threads do a step with more CPU seconds than one (docs/performance.md): the CPU time is
// that of one thread, the wall time on T threads is at least CPU / T.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "dem/scene.h"
#include "pipeline/plan.h"
#include "pipeline/resolve.h"

namespace chuteflow::pipeline {

struct RegimeThroughput {
  double theta_deg = 0.0;
  double particle_steps_per_cpu_second = 0.0;
};

struct ThroughputModel {
  double settle_particle_steps_per_cpu_second = 0.0;
  std::vector<RegimeThroughput> flow;  // ascending theta
  double settle_relaxation = 0.0;      // t0 after the fall of the top layer

  /// The benchmark's figures (one thread; see the table in docs/performance.md).
  static ThroughputModel measured();
  double flow_rate(double theta_deg) const;
  /// Settle time estimate in t0 (see above).
  double settle_time(const dem::SceneConfig& scene) const;
};

struct StageCost {
  std::string title;
  std::int64_t particles = 0;
  double simulated_time = 0.0;  // t0
  std::int64_t steps = 0;
  double cpu_seconds = 0.0;
};

/// The cost of one settle or flow request; nullopt for the other stages (seconds at most).
std::optional<StageCost> stage_cost(const StageRequest& request, const ThroughputModel& model);

/// One line per settle and flow that must run, and the total CPU time and the least wall time
/// on `cores` (jobs side by side, each one thread; 0: every job on its own core, a cluster).
void print_cost_estimate(std::ostream& out, const Plan& plan,
                         const std::vector<Resolution>& resolutions, int cores,
                         const ThroughputModel& model = ThroughputModel::measured());

}  // namespace chuteflow::pipeline
