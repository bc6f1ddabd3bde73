#include "pipeline/cost_model.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "dem/time_step.h"
#include "pipeline/progress.h"
#include "pipeline/stages/stage_configs.h"

namespace chuteflow::pipeline {

namespace {

// bench/vs-liggghts/run.sh --regimes all --procs 1: the median particle-steps per CPU-second of
// chuteflow on one thread, per regime, on the AMD EPYC host of docs/performance.md.
constexpr double kEarlyRate = 14.86e6;
constexpr double kSteady26Rate = 14.10e6;
constexpr double kRapid34Rate = 14.10e6;
constexpr double kRapid38Rate = 14.02e6;

}  // namespace

ThroughputModel ThroughputModel::measured() {
  ThroughputModel model;
  model.settle_particle_steps_per_cpu_second = kEarlyRate;
  model.flow = {{26.0, kSteady26Rate}, {34.0, kRapid34Rate}, {38.0, kRapid38Rate}};
  model.settle_relaxation = 5.0;
  return model;
}

double ThroughputModel::flow_rate(double theta_deg) const {
  if (theta_deg <= flow.front().theta_deg) return flow.front().particle_steps_per_cpu_second;
  for (std::size_t k = 1; k < flow.size(); ++k) {
    if (theta_deg <= flow[k].theta_deg) {
      const double w = (theta_deg - flow[k - 1].theta_deg) /
                       (flow[k].theta_deg - flow[k - 1].theta_deg);
      return (1.0 - w) * flow[k - 1].particle_steps_per_cpu_second +
             w * flow[k].particle_steps_per_cpu_second;
    }
  }
  return flow.back().particle_steps_per_cpu_second;
}

double ThroughputModel::settle_time(const dem::SceneConfig& scene) const {
  // The insertion lattice as dem/drivers/settle.cpp fills it: layers from one spacing above the
  // base tops.
  const double spacing = scene.insertion.spacing * scene.max_diameter();
  const double per_layer = std::max(1.0, std::floor(scene.box_x / spacing)) *
                           std::max(1.0, std::floor(scene.box_z / spacing));
  const double layers = std::ceil(static_cast<double>(scene.particle_count) / per_layer);
  const double top = scene.base.diameter / 2.0 + spacing * layers;
  return std::min(scene.settle.max_time, std::sqrt(2.0 * top) + settle_relaxation);
}

std::optional<StageCost> stage_cost(const StageRequest& request, const ThroughputModel& model) {
  const bool settle = request.stage == StageKind::settle;
  if (!settle && request.stage != StageKind::flow) return std::nullopt;
  const dem::SceneConfig scene = dem::SceneConfig::from_json(
      settle ? request.config : request.upstream().front().config);
  StageCost cost;
  cost.title = request.title();
  cost.particles = scene.particle_count;
  double rate = model.settle_particle_steps_per_cpu_second;
  if (settle) {
    cost.simulated_time = model.settle_time(scene);
  } else {
    const dem::FlowConfig flow = FlowStageConfig::from_json(request.config).engine;
    cost.simulated_time = flow.duration;
    rate = model.flow_rate(flow.theta_deg);
  }
  cost.steps = static_cast<std::int64_t>(std::ceil(cost.simulated_time / dem::resolve_time_step(scene)));
  cost.cpu_seconds = static_cast<double>(cost.particles) * static_cast<double>(cost.steps) / rate;
  return cost;
}

void print_cost_estimate(std::ostream& out, const Plan& plan,
                         const std::vector<Resolution>& resolutions, int cores,
                         const ThroughputModel& model) {
  double total = 0.0;
  double longest = 0.0;
  int simulations = 0;
  out << "estimated CPU time (one thread per stage, the benchmark's rates; see "
         "docs/performance.md):\n";
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const ResolutionState state = resolutions[i].state;
    if (state != ResolutionState::kToRun && state != ResolutionState::kWaiting) continue;
    const std::optional<StageCost> cost = stage_cost(plan.nodes[i].request, model);
    if (!cost) continue;
    out << "  " << cost->title << ": " << cost->particles << " grains x " << cost->steps
        << " steps (" << cost->simulated_time << " t0) = " << format_duration(cost->cpu_seconds)
        << "\n";
    total += cost->cpu_seconds;
    longest = std::max(longest, cost->cpu_seconds);
    ++simulations;
  }
  if (simulations == 0) {
    out << "  nothing to simulate\n";
    return;
  }
  // Jobs side by side: no shorter than the longest stage, nor than the total over the cores.
  const double wall = cores > 0 ? std::max(longest, total / cores) : longest;
  out << "  total: " << format_duration(total) << " CPU for " << simulations
      << " simulation(s); at least " << format_duration(wall) << " wall "
      << (cores > 0 ? "on " + std::to_string(cores) + " core(s)" : "with every job on its own core")
      << "\n";
}

}  // namespace chuteflow::pipeline
