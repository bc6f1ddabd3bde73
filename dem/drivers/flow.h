// flow: tilt a settled bed to theta and integrate it, reporting time series, profile frames,
// snapshots and checkpoints to the caller through callbacks (no files here).
//
// Times are those of the flow phase, from the tilt (State::time()). At a fixed dt a sample,
// frame or checkpoint is emitted at every step that is a multiple of round(interval / dt),
// including t = 0 for samples; checkpoints are not taken at t = 0. At an adaptive dt
// (scene.time_step.adaptive, dem/time_step.h) the run goes from sample to sample, each
// output_interval a whole number of steps, every other interval rounded to whole output
// intervals, the duration too; at each sample dt shrinks when the impacts since the last change
// need it and may grow every rule interval (State::time_steps records each dt). Resuming
// flow() from a checkpoint reproduces the uninterrupted run bit for bit, callbacks included
// (after the checkpoint's step).
#pragma once

#include <cstdint>
#include <functional>

#include "dem/drivers/progress.h"
#include "dem/frame.h"
#include "dem/scene.h"
#include "dem/state.h"

namespace chuteflow::dem {

/// One time-series sample. Energies per particle in m g d; lengths in d above y = 0.
struct TimeSeriesSample {
  double time = 0.0;
  double kinetic_energy_translational = 0.0;  // (1/N) sum m v^2 / 2
  double kinetic_energy_rotational = 0.0;     // (1/N) sum I w^2 / 2
  double kinetic_energy = 0.0;                // the sum of the two (the paper's KE per particle)
  double y_com = 0.0;                         // centre_of_mass_height()
  double surface_height = 0.0;                // surface_height()
  std::int64_t particle_count = 0;
  double max_overlap = 0.0;                   // largest overlap at this step, in d
};

struct FlowCallbacks {
  std::function<void(const TimeSeriesSample&)> on_sample;
  std::function<void(const ParticleFrame&)> on_frame;     // every profile_interval, with contacts
  std::function<void(const ParticleFrame&)> on_snapshot;  // in the snapshot window, with contacts
  std::function<void(const State&)> on_checkpoint;        // serialize() it to keep it
  ProgressCallback on_progress;
  // Polled after every advance (at each event, and at least every 256 steps); true ends the run
  // there and flow() returns that step's state (a flow that stops once its result is known).
  std::function<bool()> stop_requested;
  double progress_interval_s = 1.0;  // wall-clock seconds between progress callbacks
};

/// From a kSettled state: tilts to config.theta_deg and runs from t = 0 to config.duration.
/// From a kFlowing state (a checkpoint): continues to config.duration; theta must match.
/// Returns the final state (phase kFlowing). Throws ConfigError or UnstableError.
State flow(State state, const FlowConfig& config, const FlowCallbacks& callbacks = {});

/// The frame of the current state: particles in id order, contacts with branch vectors and
/// total forces (base contacts with partner = -1). Positions wrapped into the box.
ParticleFrame make_frame(const State& state, bool with_contacts);

}  // namespace chuteflow::dem
