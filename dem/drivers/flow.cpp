#include "dem/drivers/flow.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "dem/errors.h"
#include "dem/neighbor_list.h"
#include "dem/simulation.h"
#include "dem/time_step.h"
#include "dem/units.h"

namespace chuteflow::dem {
namespace {

/// An event every `period` steps (period 0: never) with time >= start_step.
struct Schedule {
  std::int64_t period = 0;
  std::int64_t start_step = 0;
  std::int64_t end_step = std::numeric_limits<std::int64_t>::max();

  bool due(std::int64_t step) const {
    return period > 0 && step >= start_step && step <= end_step && step % period == 0;
  }
  /// The first due step after `step`, or max() when none.
  std::int64_t next_after(std::int64_t step) const {
    if (period <= 0) return std::numeric_limits<std::int64_t>::max();
    std::int64_t next = std::max(step + 1, start_step);
    next = (next + period - 1) / period * period;
    return next <= end_step ? next : std::numeric_limits<std::int64_t>::max();
  }
};

std::int64_t steps_for(double interval, double dt) {
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
}

std::int64_t first_step_at(double time, double dt) {
  return static_cast<std::int64_t>(std::ceil(time / dt - 1e-9));
}

TimeSeriesSample make_sample(const Simulation& simulation, const SceneConfig& scene) {
  const Particles& p = simulation.particles();
  const KineticEnergy energy = kinetic_energy_per_particle(p);
  TimeSeriesSample sample;
  sample.time = simulation.time();
  sample.kinetic_energy_translational = energy.translational;
  sample.kinetic_energy_rotational = energy.rotational;
  sample.kinetic_energy = energy.total();
  sample.y_com = centre_of_mass_height(p);
  sample.surface_height = surface_height(p, scene.box_x, scene.box_z);
  sample.particle_count = static_cast<std::int64_t>(p.size());
  sample.max_overlap = simulation.max_overlap();
  return sample;
}

double minimum_image(double delta, double length) {
  return delta - length * std::round(delta / length);
}

}  // namespace

ParticleFrame make_frame(const State& state, bool with_contacts) {
  const Particles& p = state.particles;
  const std::size_t n = p.size();
  const double box_x = state.scene.box_x;
  const double box_z = state.scene.box_z;
  ParticleFrame frame;
  frame.time = state.time();
  frame.box_x = box_x;
  frame.box_z = box_z;
  frame.theta_rad = state.theta_rad;
  frame.position.resize(n);
  frame.velocity.resize(n);
  frame.angular_velocity.resize(n);
  frame.radius.resize(n);
  frame.mass.resize(n);
  std::vector<std::size_t> slot_of_id(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto id = static_cast<std::size_t>(p.id[k]);
    slot_of_id[id] = k;
    const Eigen::Vector3d& x = p.position[k];
    frame.position[id] =
        Eigen::Vector3d(wrap_periodic(x.x(), box_x), x.y(), wrap_periodic(x.z(), box_z));
    frame.velocity[id] = p.velocity[k];
    frame.angular_velocity[id] = p.angular_velocity[k];
    frame.radius[id] = p.radius[k];
    frame.mass[id] = p.mass[k];
  }
  if (!with_contacts) return frame;
  frame.contacts.reserve(state.contacts.size());
  for (const Contact& contact : state.contacts) {
    const Eigen::Vector3d& x_i = p.position[slot_of_id[static_cast<std::size_t>(contact.id)]];
    const bool base = contact.partner < 0;
    const Eigen::Vector3d& x_j =
        base ? state.base_position[static_cast<std::size_t>(-1 - contact.partner)]
             : p.position[slot_of_id[static_cast<std::size_t>(contact.partner)]];
    Eigen::Vector3d branch = x_i - x_j;
    branch.x() = minimum_image(branch.x(), box_x);
    branch.z() = minimum_image(branch.z(), box_z);
    frame.contacts.push_back(ContactRecord{contact.id, base ? -1 : contact.partner, branch,
                                           contact.force});
  }
  return frame;
}

namespace {

/// Progress callbacks every progress_interval_s of wall-clock time, and at the end.
class ProgressMeter {
 public:
  ProgressMeter(const FlowCallbacks& callbacks, const Simulation& simulation, double particles)
      : callbacks_(callbacks),
        simulation_(simulation),
        particles_(particles),
        last_report_(Clock::now()),
        last_step_(simulation.step_count()) {}

  void after(std::int64_t step, std::int64_t total) {
    if (!callbacks_.on_progress) return;
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - last_report_).count();
    if (elapsed < callbacks_.progress_interval_s && step != total) return;
    const double rate =
        static_cast<double>(step - last_step_) * particles_ / std::max(elapsed, 1e-9);
    callbacks_.on_progress(
        Progress{simulation_.time(), step, total, rate,
                 kinetic_energy_per_particle(simulation_.particles()).total()});
    last_report_ = now;
    last_step_ = step;
  }

 private:
  using Clock = std::chrono::steady_clock;
  const FlowCallbacks& callbacks_;
  const Simulation& simulation_;
  double particles_;
  Clock::time_point last_report_;
  std::int64_t last_step_;
};

// Progress is checked at least this often, between events.
constexpr std::int64_t kProgressStride = 256;

/// The flow at a fixed dt: events every round(interval / dt) steps.
void run_fixed(Simulation& simulation, const SceneConfig& scene, const FlowConfig& config,
               const FlowCallbacks& callbacks, bool fresh) {
  const double dt = simulation.dt();
  const std::int64_t total = std::llround(config.duration / dt);
  const Schedule samples{steps_for(config.output_interval, dt)};
  const Schedule frames{steps_for(config.profile_interval, dt),
                        first_step_at(config.profile_start, dt)};
  Schedule snapshots{steps_for(config.snapshot.interval, dt),
                     first_step_at(config.snapshot.start, dt),
                     static_cast<std::int64_t>(std::floor(config.snapshot.end / dt + 1e-9))};
  const Schedule checkpoints{steps_for(config.checkpoint_interval, dt), 1};

  const auto emit = [&](std::int64_t step) {
    if (callbacks.on_sample && samples.due(step)) callbacks.on_sample(make_sample(simulation, scene));
    const bool frame_due = callbacks.on_frame && frames.due(step);
    const bool snapshot_due = callbacks.on_snapshot && snapshots.due(step);
    const bool checkpoint_due = callbacks.on_checkpoint && checkpoints.due(step) && step < total;
    if (!frame_due && !snapshot_due && !checkpoint_due) return;
    const State current = simulation.state();
    if (frame_due) callbacks.on_frame(make_frame(current, true));
    if (snapshot_due) callbacks.on_snapshot(make_frame(current, true));
    if (checkpoint_due) callbacks.on_checkpoint(current);
  };

  if (fresh) emit(0);
  ProgressMeter progress(callbacks, simulation, static_cast<double>(scene.particle_count));
  while (simulation.step_count() < total) {
    const std::int64_t step = simulation.step_count();
    std::int64_t next = std::min({total, samples.next_after(step), frames.next_after(step),
                                  snapshots.next_after(step), checkpoints.next_after(step),
                                  step + kProgressStride});
    simulation.advance(next - step);
    emit(next);
    if (callbacks.stop_requested && callbacks.stop_requested()) break;
    progress.after(next, total);
  }
}

/// The flow at the adaptive dt (dem/time_step.h): the run moves from output sample to output
/// sample ("ticks"), each a whole number of steps (dt = output_interval / n), and every other
/// event falls on the ticks, every round(interval / output_interval) of them. At each tick, before
/// its events, dt is shortened when the recent impacts need it, and may grow back at every
/// interval of the rule: a function of the state alone, so a resumed run decides the same.
void run_adaptive(Simulation& simulation, const SceneConfig& scene, const FlowConfig& config,
                  const FlowCallbacks& callbacks, bool fresh) {
  const AdaptiveTimeStep& rule = *scene.time_step.adaptive;
  const double tick = config.output_interval;
  const auto ticks_of = [&](double interval) {
    return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / tick)) : 0;
  };
  const std::int64_t end_tick = std::max<std::int64_t>(1, std::llround(config.duration / tick));
  const std::int64_t frame_ticks = ticks_of(config.profile_interval);
  const std::int64_t first_frame = static_cast<std::int64_t>(std::ceil(config.profile_start / tick - 1e-9));
  const std::int64_t snapshot_ticks = ticks_of(config.snapshot.interval);
  const std::int64_t first_snapshot =
      static_cast<std::int64_t>(std::ceil(config.snapshot.start / tick - 1e-9));
  const std::int64_t last_snapshot =
      static_cast<std::int64_t>(std::floor(config.snapshot.end / tick + 1e-9));
  const std::int64_t checkpoint_ticks = ticks_of(config.checkpoint_interval);
  const std::int64_t growth_ticks = ticks_of(rule.interval);
  const auto every = [](std::int64_t k, std::int64_t period, std::int64_t first) {
    return period > 0 && k >= first && k % period == 0;
  };

  const auto decide = [&](std::int64_t k) {
    const double speed = simulation.recent_impact_speed();
    const double wanted = adaptive_time_step(scene, speed);
    const double dt = tick / std::ceil(tick / wanted);  // whole steps per tick
    if (k == 0 || dt < simulation.dt() || (k % growth_ticks == 0 && dt != simulation.dt())) {
      simulation.set_time_step(dt, speed);
    } else if (k % growth_ticks == 0) {
      simulation.forget_recent_impacts();
    }
  };
  const auto emit = [&](std::int64_t k) {
    if (callbacks.on_sample) callbacks.on_sample(make_sample(simulation, scene));
    const bool frame_due = callbacks.on_frame && every(k, frame_ticks, first_frame);
    const bool snapshot_due = callbacks.on_snapshot && k <= last_snapshot &&
                              every(k, snapshot_ticks, first_snapshot);
    const bool checkpoint_due =
        callbacks.on_checkpoint && k > 0 && k < end_tick && every(k, checkpoint_ticks, 1);
    if (!frame_due && !snapshot_due && !checkpoint_due) return;
    const State current = simulation.state();
    if (frame_due) callbacks.on_frame(make_frame(current, true));
    if (snapshot_due) callbacks.on_snapshot(make_frame(current, true));
    if (checkpoint_due) callbacks.on_checkpoint(current);
  };

  // A resumed run starts at a tick whose decision and events are done (its checkpoint's).
  std::int64_t k = std::llround(simulation.time() / tick);
  if (fresh) {
    decide(0);
    emit(0);
  }
  ProgressMeter progress(callbacks, simulation, static_cast<double>(scene.particle_count));
  while (k < end_tick) {
    const std::int64_t steps = std::llround(tick / simulation.dt());
    const std::int64_t tick_end = simulation.step_count() + steps;
    const std::int64_t total_estimate = tick_end + (end_tick - k - 1) * steps;
    while (simulation.step_count() < tick_end) {
      simulation.advance(std::min(kProgressStride, tick_end - simulation.step_count()));
      if (simulation.step_count() == tick_end) break;
      if (callbacks.stop_requested && callbacks.stop_requested()) return;
      progress.after(simulation.step_count(), total_estimate);
    }
    ++k;
    if (k < end_tick) decide(k);
    emit(k);
    if (callbacks.stop_requested && callbacks.stop_requested()) return;
    progress.after(simulation.step_count(), k == end_tick ? simulation.step_count() : total_estimate);
  }
}

}  // namespace

State flow(State state, const FlowConfig& config, const FlowCallbacks& callbacks) {
  config.validate();
  state.scene.validate();
  const double theta = config.theta_rad();
  const bool fresh = state.phase == Phase::kSettled;
  if (fresh) {
    state.phase = Phase::kFlowing;
    state.step = 0;
    state.time_origin = 0.0;
    state.step_origin = 0;
    state.time_steps.clear();
    state.recent_impact_speed = 0.0;
    state.large_overlap_warnings = 0;
    state.contact_statistics = {};
    state.neighbor_rebuilds = 0;
  } else if (state.theta_rad != theta) {
    throw ConfigError("flow.theta_deg = " + std::to_string(config.theta_deg) +
                      ": does not match the checkpoint's inclination (" +
                      std::to_string(units::degrees_from_radians(state.theta_rad)) + ")");
  }
  const SceneConfig scene = state.scene;
  Simulation simulation(std::move(state), config.threads, config.instability);
  if (fresh) simulation.set_theta(theta);
  if (scene.time_step.adaptive) {
    run_adaptive(simulation, scene, config, callbacks, fresh);
  } else {
    run_fixed(simulation, scene, config, callbacks, fresh);
  }
  return simulation.state();
}

}  // namespace chuteflow::dem
