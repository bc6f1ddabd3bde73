// flow: tilt the settled bed and run it. Outputs: the time series "flow", the measured profile
// frames (artifact "profile_frames", pipeline/sample's codec) and the final state. Every
// checkpoint_interval a checkpoint artifact holds the engine state and everything accumulated so
// far; a rerun after a kill resumes from the last one, and since the engine continues bit for
// bit, the outputs equal those of an uninterrupted run.
#include "pipeline/accuracy/convergence.h"
#include "pipeline/accuracy/overlap_check.h"
#include "pipeline/cli_checks.h"
#include "pipeline/errors.h"
#include "pipeline/progress.h"
#include "pipeline/report/vtk_writer.h"
#include "pipeline/sample/profile_codec.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stages/flow_checkpoint.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stages.h"

#include "dem/drivers/flow.h"
#include "dem/errors.h"
#include "dem/measure/profile_kernel.h"
#include "dem/serialization.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

namespace chuteflow::pipeline {

namespace {

db::TimeSeries to_time_series(const std::vector<dem::TimeSeriesSample>& samples) {
  db::TimeSeries series{"flow", {}};
  auto column = [&](const std::string& name, auto member) {
    db::SeriesColumn c{name, {}};
    for (const dem::TimeSeriesSample& s : samples)
      c.values.push_back(static_cast<double>(s.*member));
    series.columns.push_back(std::move(c));
  };
  column("t", &dem::TimeSeriesSample::time);
  column("ke", &dem::TimeSeriesSample::kinetic_energy);
  column("ke_translational", &dem::TimeSeriesSample::kinetic_energy_translational);
  column("ke_rotational", &dem::TimeSeriesSample::kinetic_energy_rotational);
  column("y_com", &dem::TimeSeriesSample::y_com);
  column("surface_height", &dem::TimeSeriesSample::surface_height);
  column("particle_count", &dem::TimeSeriesSample::particle_count);
  column("max_overlap", &dem::TimeSeriesSample::max_overlap);
  return series;
}

/// The stop rule of "target_error_I", with the sample stage's default rules and the settled bed,
/// so that a later `sample` with the default config finds the same steady window.
accuracy::ConvergenceMonitor stop_monitor(const StopSettings& stop, const FoundExecution& settled) {
  sample::SampleConfig config;
  const SettledBed bed = settled_bed(settled);
  config.settled_height = bed.height;
  config.settled_phi = bed.phi;
  accuracy::ConvergenceTarget target;
  target.relative_error = stop.target_error_I;
  return accuracy::ConvergenceMonitor(target, config);
}

/// The state and record of the best intact checkpoint of an interrupted run with this key, or
/// nullopt (start from t = 0). A damaged checkpoint (its bytes fail their hash, its file is gone,
/// or it does not decode) is set aside, said so, and the previous one tried.
std::optional<std::pair<dem::State, FlowRecord>> resume(db::Catalog& catalog,
                                                        const StageWork& work) {
  const std::vector<db::Checkpoint> candidates = catalog.resume_points(work.resolution.key_hash);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const db::Checkpoint& checkpoint = candidates[i];
    std::string damage;
    try {
      auto resumed = decode_checkpoint(catalog.read_artifact(checkpoint.artifact.hash));
      work.context.log << work.request.title() << ": resuming from the checkpoint at t = "
                       << checkpoint.time << "\n";
      return resumed;
    } catch (const db::CorruptArtifactError& error) {
      damage = error.what();
    } catch (const db::ArtifactNotFoundError& error) {
      damage = error.what();
    } catch (const dem::SerializationError& error) {
      damage = error.what();
    }
    catalog.set_aside_checkpoint(checkpoint);
    work.context.log << work.request.title() << ": the checkpoint at t = " << checkpoint.time
                     << " (execution " << checkpoint.execution.value << ") is damaged, set aside: "
                     << damage << "; "
                     << (i + 1 < candidates.size() ? "trying the previous checkpoint"
                                                    : "starting from t = 0")
                     << "\n";
  }
  return std::nullopt;
}

}  // namespace

void flow_options(CLI::App& app, StageFlags& flags) {
  app.add_option("--settled", flags.settled, "the settle execution: id or key hash");
  app.add_option("--config", flags.config_file, "flow JSON (dem/scene.h FlowConfig)");
  app.add_option("--theta", flags.theta_deg, "inclination in degrees (overrides the config)")
      ->check(finite_between(0.0, dem::kMaxThetaDeg));
  app.add_option("--duration", flags.duration, "simulated time in sqrt(d/g)")
      ->check(finite_above(0.0, dem::kMaxDuration));
  app.add_option("--checkpoint-interval", flags.checkpoint_interval,
                 "simulated time between checkpoints (0: none)")
      ->check(finite_within(0.0, dem::kMaxDuration));
}

void flow_request(const StageDeclaration& self, const StageFlags& flags,
                  const CatalogStack& catalogs, StageRequest& request) {
  if (flags.theta_deg) request.config["theta_deg"] = *flags.theta_deg;
  if (flags.duration) request.config["duration"] = *flags.duration;
  if (flags.checkpoint_interval) request.config["checkpoint_interval"] = *flags.checkpoint_interval;
  request.upstream() = {
      request_of(catalogs, require_input(self, catalogs, flags.settled, "--settled"))};
}

db::StageOutputs flow_stage(const StageWork& work) {
  const FlowStageConfig& stage_config = work.config<FlowStageConfig>();
  dem::FlowConfig config = stage_config.engine;
  config.threads = work.context.threads;
  const MeasureSettings& measure = stage_config.measure;
  const VtkSettings& vtk = stage_config.vtk;
  const StopSettings& stop = stage_config.stop;
  if (vtk.interval > 0.0) {
    // Snapshot times are whole steps, round(interval / dt) apart, so the k-th one lies up to
    // k dt / 2 after k interval: half an interval of slack keeps the one at `end`.
    const double end = vtk.end > 0.0 ? vtk.end : config.duration;
    config.snapshot = {vtk.start, end + 0.5 * vtk.interval, vtk.interval};
  }
  db::Catalog& catalog = work.context.catalogs.primary();

  const FoundExecution& settled = work.resolution.inputs.at(0).found;
  dem::State state = dem::deserialize(read_input_artifact(settled, "settled_state"));
  const double height = measure.height > 0.0 ? measure.height : 2.5 * state.layer_height + 10.0;
  // Bins start half a diameter below the base spheres' centres: grains sink into the gaps
  // between base spheres, and their volume must not fall outside the bins.
  const dem::measure::BinSpec bins =
      dem::measure::BinSpec::covering(-0.5, height, measure.bin_width);

  FlowRecord record;
  if (auto resumed = resume(catalog, work)) std::tie(state, record) = std::move(*resumed);
  const double start_time = state.phase == dem::Phase::kFlowing ? state.time() : 0.0;
  std::unique_ptr<report::VtkSnapshotSeries> snapshots;
  if (vtk.interval > 0.0) {
    snapshots = std::make_unique<report::VtkSnapshotSeries>(
        vtk.run_folder(catalog.path(), work.resolution.key_hash), "flow", report::VtkSnapshotOptions{},
        report::VtkBase{state.base_position, state.base_radius});
    if (start_time > 0.0) snapshots->keep_until(start_time);
    work.context.log << work.request.title() << ": VTK snapshots every " << vtk.interval << " in "
                     << snapshots->index_path().parent_path().string() << "\n";
  }
  // The stop rule watches the time series as the sample stage reads it.
  std::optional<accuracy::ConvergenceMonitor> monitor;
  accuracy::FlowRecording watched;
  if (stop.target_error_I > 0.0) {
    monitor.emplace(stop_monitor(stop, settled));
    for (const dem::TimeSeriesSample& sample : record.samples) watched.add(sample);
  }
  const std::int64_t start_step = state.phase == dem::Phase::kFlowing ? state.step : 0;

  ProgressOptions progress_options;
  progress_options.label = work.request.title();
  progress_options.end_time = config.duration;
  progress_options.particle_count = static_cast<std::int64_t>(state.particles.size());
  progress_options.terminal = work.context.terminal;
  ProgressReporter progress(work.context.log, progress_options, start_time, start_step);

  // A checkpoint is saved at the first callback after it, so that whatever the engine emits at
  // the checkpoint's own step is part of it (the resumed run emits only later steps).
  std::optional<dem::State> pending;
  auto flush_checkpoint = [&](double now) {
    if (!pending || now <= pending->time()) return;
    const db::ArtifactRef artifact =
        catalog.store_artifact("checkpoint", encode_checkpoint(*pending, record));
    catalog.record_checkpoint(work.execution, pending->time(), artifact);
    catalog.heartbeat(work.execution);
    pending.reset();
  };
  dem::FlowCallbacks callbacks;
  callbacks.on_sample = [&](const dem::TimeSeriesSample& sample) {
    flush_checkpoint(sample.time);
    record.samples.push_back(sample);
    if (monitor) watched.add(sample);
  };
  callbacks.on_frame = [&](const dem::ParticleFrame& frame) {
    flush_checkpoint(frame.time);
    record.frames.push_back(dem::measure::measure_profile(frame, bins));
    if (monitor) monitor->check(watched.series, record.frames, frame.time);
  };
  if (snapshots) {
    callbacks.on_snapshot = [&](const dem::ParticleFrame& frame) { snapshots->write(frame); };
  }
  if (monitor) callbacks.stop_requested = [&] { return monitor->reached(); };
  callbacks.on_checkpoint = [&](const dem::State& checkpoint) { pending = checkpoint; };
  callbacks.on_progress = [&](const dem::Progress& p) { progress.update(p.time, p.step); };

  const auto start = std::chrono::steady_clock::now();
  const dem::SceneConfig scene = state.scene;
  const double dt = state.dt;
  const dem::State final_state = [&] {
    try {
      return dem::flow(std::move(state), config, callbacks);
    } catch (const dem::UnstableError& error) {
      throw dem::UnstableError(accuracy::explain_instability(error.what(), scene, dt));
    }
  }();
  progress.finish(final_state.time(), final_state.step);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  db::StageOutputs outputs;
  outputs.wall_time = wall;
  if (wall > 0.0) {
    outputs.particle_steps_per_second = static_cast<double>(final_state.particles.size()) *
                                        static_cast<double>(final_state.step - start_step) / wall;
  }
  outputs.artifacts.push_back(
      {"final_state", catalog.store_artifact("state", dem::serialize(final_state))});
  outputs.artifacts.push_back(
      {"profile_frames",
       catalog.store_artifact("profile_frames",
                              to_std_bytes(sample::encode_profile_frames(record.frames)))});
  outputs.time_series.push_back(to_time_series(record.samples));
  outputs.scalars = {
      {"steps", {static_cast<double>(final_state.step), 0.0}},
      {"large_overlap_warnings", {static_cast<double>(final_state.large_overlap_warnings), 0.0}},
      {"neighbor_rebuilds", {static_cast<double>(final_state.neighbor_rebuilds), 0.0}},
  };
  // The accuracy figures of the run's contacts (large overlaps are not a failure).
  const dem::ContactStatistics& contacts = final_state.contact_statistics;
  outputs.scalars.push_back({"max_overlap", {contacts.max_overlap, 0.0}});
  outputs.scalars.push_back(
      {"overlap_above_5_percent", {contacts.fraction_above_5_percent(), 0.0}});
  outputs.scalars.push_back(
      {"overlap_above_10_percent", {contacts.fraction_above_10_percent(), 0.0}});
  outputs.scalars.push_back({"max_impact_speed", {contacts.max_impact_speed, 0.0}});
  outputs.scalars.push_back({"contact_steps", {static_cast<double>(contacts.contact_steps), 0.0}});
  outputs.scalars.push_back({"dt", {final_state.dt, 0.0}});
  if (!final_state.time_steps.empty()) {  // an adaptive dt: its range and every change
    const auto [fine, coarse] = std::minmax_element(
        final_state.time_steps.begin(), final_state.time_steps.end(),
        [](const dem::TimeStepChange& a, const dem::TimeStepChange& b) { return a.dt < b.dt; });
    outputs.scalars.push_back({"dt_min", {fine->dt, 0.0}});
    outputs.scalars.push_back({"dt_max", {coarse->dt, 0.0}});
    outputs.scalars.push_back(
        {"dt_changes", {static_cast<double>(final_state.time_steps.size() - 1), 0.0}});
    db::TimeSeries history{"time_steps", {{"t", {}}, {"step", {}}, {"dt", {}}, {"impact_speed", {}}}};
    for (const dem::TimeStepChange& change : final_state.time_steps) {
      work.context.log << work.request.title() << ": dt = " << change.dt << " from t = "
                       << change.time << " (step " << change.step << ", impacts up to "
                       << change.impact_speed << " sqrt(g d))\n";
      history.columns[0].values.push_back(change.time);
      history.columns[1].values.push_back(static_cast<double>(change.step));
      history.columns[2].values.push_back(change.dt);
      history.columns[3].values.push_back(change.impact_speed);
    }
    outputs.time_series.push_back(std::move(history));
  }
  if (monitor) {
    outputs.scalars.push_back({"target_error_I", {stop.target_error_I, 0.0}});
    outputs.scalars.push_back({"stopped_at_target", {monitor->reached() ? 1.0 : 0.0, 0.0}});
    outputs.scalars.push_back({"stop_time", {final_state.time(), 0.0}});
    work.context.log << work.request.title()
                     << (monitor->reached() ? ": target error of I reached at t = "
                                            : ": target error of I not reached by t = ")
                     << final_state.time() << "\n";
  }
  if (snapshots) {
    std::ifstream index(snapshots->index_path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(index)),
                           std::istreambuf_iterator<char>());
    std::vector<std::byte> bytes(text.size());
    if (!text.empty()) std::memcpy(bytes.data(), text.data(), text.size());
    outputs.artifacts.push_back({"vtk_series", catalog.store_artifact("vtk_series", bytes)});
  }
  return outputs;
}

}  // namespace chuteflow::pipeline
