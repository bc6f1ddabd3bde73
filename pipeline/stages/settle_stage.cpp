// settle: insert the scene's particles and let them come to rest; the settled state is the
// artifact "settled_state", the layer height and bulk solids fraction are scalars.
#include "pipeline/accuracy/overlap_check.h"
#include "pipeline/errors.h"
#include "pipeline/progress.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stages/stages.h"

#include "dem/drivers/settle.h"
#include "dem/errors.h"
#include "dem/serialization.h"
#include "dem/time_step.h"

#include <CLI/CLI.hpp>

#include <chrono>

namespace chuteflow::pipeline {

void settle_options(CLI::App& app, StageFlags& flags) {
  app.add_option("--config", flags.config_file, "scene JSON (dem/scene.h)");
}

void settle_request(const StageDeclaration&, const StageFlags& flags, const CatalogStack&,
                    StageRequest&) {
  if (flags.config_file.empty()) throw InputError("--config scene.json is required");
}

db::StageOutputs settle_stage(const StageWork& work) {
  const dem::SceneConfig& scene = work.config<dem::SceneConfig>();
  dem::SettleOptions options;
  options.threads = work.context.threads;
  options.validate();

  ProgressOptions progress_options;
  progress_options.label = work.request.title();
  progress_options.end_time = scene.settle.max_time;
  progress_options.particle_count = scene.particle_count;
  progress_options.terminal = work.context.terminal;
  ProgressReporter progress(work.context.log, progress_options);
  db::Catalog& catalog = work.context.catalogs.primary();
  auto last_heartbeat = std::chrono::steady_clock::now();

  const auto start = std::chrono::steady_clock::now();
  const dem::SettleResult result = [&] {
    try {
      return dem::settle(scene, options, [&](const dem::Progress& p) {
        progress.update(p.time, p.step);
        if (std::chrono::steady_clock::now() - last_heartbeat > std::chrono::minutes(2)) {
          catalog.heartbeat(work.execution);
          last_heartbeat = std::chrono::steady_clock::now();
        }
      });
    } catch (const dem::UnstableError& error) {
      // Most soft-grain failures happen here, where grains fall onto the bed: name the cause.
      throw dem::UnstableError(
          accuracy::explain_instability(error.what(), scene, dem::resolve_time_step(scene)));
    }
  }();
  progress.finish(result.settle_time, result.steps);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::vector<std::byte> bytes = dem::serialize(result.state);
  db::StageOutputs outputs;
  outputs.wall_time = wall;
  if (wall > 0.0) {
    outputs.particle_steps_per_second =
        static_cast<double>(scene.particle_count) * static_cast<double>(result.steps) / wall;
  }
  outputs.artifacts.push_back({"settled_state", catalog.store_artifact("state", bytes)});
  outputs.scalars = {
      {"layer_height", {result.layer_height, 0.0}},
      {"bulk_solids_fraction", {result.bulk_solids_fraction, 0.0}},
      {"settle_time", {result.settle_time, 0.0}},
      {"steps", {static_cast<double>(result.steps), 0.0}},
  };
  return outputs;
}

}  // namespace chuteflow::pipeline
