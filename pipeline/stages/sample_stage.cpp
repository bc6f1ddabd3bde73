// sample: the time analysis of one flow (pipeline/sample). Every run gets a bulk row with its
// verdict; a steady run's row has the rheology and comes with the averaged profiles, the momentum
// balance and the spectra; an accelerating, arrested or unstable one is recorded as such with
// NULL rheology. The whole analysis is also kept as the artifact "sample_result" (JSON).
#include "pipeline/errors.h"
#include "pipeline/sample/analyze.h"
#include "pipeline/sample/profile_codec.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stages/stages.h"

#include "dem/scene.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstring>
#include <sstream>

namespace chuteflow::pipeline {

namespace {

sample::TimeSeries read_series(const FoundExecution& flow) {
  const std::optional<db::TimeSeries> stored = flow.catalog->time_series(flow.execution.id, "flow");
  if (!stored)
    throw InputError("flow execution " + std::to_string(flow.execution.id.value) +
                     " has no time series \"flow\"");
  sample::TimeSeries series;
  for (const db::SeriesColumn& column : stored->columns) {
    if (column.name == "t") series.time = column.values;
    if (column.name == "ke") series.kinetic_energy_per_particle = column.values;
    if (column.name == "y_com") series.y_com = column.values;
    if (column.name == "surface_height") series.surface_height = column.values;
    if (column.name == "particle_count") series.particle_count = column.values;
    if (column.name == "max_overlap") series.max_overlap = column.values;
  }
  return series;
}

db::Measured measured(const sample::Estimate& estimate) {
  return {estimate.value, estimate.error};
}

db::Profile to_profile(const std::string& name, const sample::ProfileColumns& values,
                       const sample::ProfileColumns& errors) {
  db::Profile profile{name, values.y, {}};
  std::vector<std::pair<std::string, const std::vector<double>*>> error_columns;
  sample::ProfileColumns::for_each(errors, [&](const char* field, const std::vector<double>& c) {
    error_columns.emplace_back(field, &c);
  });
  std::size_t index = 0;
  sample::ProfileColumns::for_each(values, [&](const char* field, const std::vector<double>& c) {
    const std::vector<double>& error = *error_columns[index++].second;
    if (std::string(field) == "y") return;
    profile.fields.push_back(
        {field, c, error.size() == c.size() ? error : std::vector<double>(c.size(), 0.0)});
  });
  return profile;
}

void add_spectrum(std::vector<db::Spectrum>& out, const std::string& signal,
                  const std::optional<sample::Spectrum>& spectrum) {
  if (!spectrum) return;
  out.push_back({signal, spectrum->frequency, spectrum->amplitude, spectrum->peak.frequency,
                 spectrum->resolution,
                 spectrum->peak.dominant ? "oscillating" : "no dominant peak"});
}

// The scene's columns of the bulk row; rheology NaN (NULL) until a steady analysis fills it.
db::BulkResult scene_row(double theta_deg, double settled_height, const dem::SceneConfig& scene,
                         std::string verdict) {
  db::BulkResult bulk;
  const db::Measured missing{std::nan(""), std::nan("")};
  bulk.theta_deg = {theta_deg, 0.0};
  bulk.layer_height = {settled_height, 0.0};
  bulk.e_n = {scene.contact.restitution, 0.0};
  bulk.inertial_number = bulk.phi = bulk.mu = bulk.n1_over_p = bulk.n2_over_p = missing;
  bulk.box_x = scene.box_x;
  bulk.box_z = scene.box_z;
  bulk.particle_count = scene.particle_count;
  bulk.verdict = std::move(verdict);
  return bulk;
}

void set_status(const sample::SampleResult& result, db::StageOutputs& outputs) {
  switch (result.steady.verdict) {
    case sample::FlowVerdict::accelerating:
      outputs.status = db::Status::kAccelerating;
      // Either test may have found the rise: say which.
      outputs.message =
          result.steady.relative_growth_rate.value > 0.0
              ? "kinetic energy still growing at a relative rate of " +
                    std::to_string(result.steady.relative_growth_rate.value) + " per t0"
              : "kinetic energy of the last third of the run " +
                    std::to_string(100.0 * result.steady.rise_over_previous_window.value) +
                    " % above the third before it (its own slope " +
                    std::to_string(result.steady.relative_growth_rate.value) +
                    " per t0): not yet steady";
      break;
    case sample::FlowVerdict::arrested:
      outputs.status = db::Status::kArrested;
      outputs.message = "the flow came to rest";
      break;
    case sample::FlowVerdict::decelerating:
      outputs.message = "decelerating: no steady window";
      break;
    case sample::FlowVerdict::steady:
      if (!result.rheology_valid) outputs.message = "steady, but no bulk region: no rheology";
      break;
  }
}

// The momentum balance's relative errors, stored with the run; a failure is flagged in the
// execution's message (the run still counts: the flag says how far to trust it).
void add_balance(const sample::MomentumBalance& balance, db::StageOutputs& outputs) {
  outputs.scalars.push_back({"balance_error_normal", {balance.relative_error_normal, 0.0}});
  outputs.scalars.push_back({"balance_error_shear", {balance.relative_error_shear, 0.0}});
  outputs.scalars.push_back({"balance_passed", {balance.passed ? 1.0 : 0.0, 0.0}});
  if (balance.passed) return;
  std::ostringstream flag;
  flag << "momentum balance off: sigma_yy " << 100.0 * balance.relative_error_normal
       << " %, tau_yx " << 100.0 * balance.relative_error_shear << " % from the weight (tolerance "
       << 100.0 * balance.tolerance << " %)";
  outputs.message = flag.str();
}

db::TimeSeries h_bulk_series(const sample::SampledSeries& series) {
  return {"sample", {{"t", series.time}, {"h_bulk", series.value}}};
}

}  // namespace

void sample_options(CLI::App& app, StageFlags& flags) {
  app.add_option("--flow", flags.flow, "the flow execution: id or key hash");
  app.add_option("--config", flags.config_file, "sample JSON (pipeline/sample/sample_config.h)");
}

void sample_request(const StageDeclaration& self, const StageFlags& flags,
                    const CatalogStack& catalogs, StageRequest& request) {
  request.upstream() = {request_of(catalogs, require_input(self, catalogs, flags.flow, "--flow"))};
}

db::StageOutputs sample_stage(const StageWork& work) {
  sample::SampleConfig config = work.config<sample::SampleConfig>();
  const FoundExecution& flow = work.resolution.inputs.at(0).found;

  // The settled bed this flow started from: its height and bulk phi give h_bulk.
  const StageRequest& flow_request = work.request.upstream().at(0);
  const StageRequest& settle_request = flow_request.upstream().at(0);
  const Resolution& settled = work.resolver.resolve(settle_request);
  if (!settled.existing) throw InputError(work.request.title() + ": settled bed not found");
  // Where the bed's height or phi is unknown, h_bulk is unknown, not wrong.
  const SettledBed bed = settled_bed(*settled.existing);
  config.settled_height = bed.height;
  config.settled_phi = bed.phi;
  config.validate();
  const dem::SceneConfig scene =
      dem::SceneConfig::from_json(settled.existing->execution.key.config);

  // The angle as the workflow wrote it (26, not 26.000000000000004 back from radians), so that
  // `theta_deg = 26` finds the row.
  const double theta_deg = flow.execution.key.config.value("theta_deg", std::nan(""));
  db::StageOutputs outputs;
  if (flow.execution.status == db::Status::kUnstable) {
    // Nothing to analyse: the angle is listed in the bulk view as unstable, without rheology.
    outputs.status = db::Status::kUnstable;
    outputs.message = "flow unstable: " + flow.execution.message;
    outputs.bulk = scene_row(theta_deg, config.settled_height, scene, "unstable");
    return outputs;
  }

  const sample::TimeSeries series = read_series(flow);
  const std::vector<std::byte> frame_bytes = read_input_artifact(flow, "profile_frames");
  std::vector<std::uint8_t> raw(frame_bytes.size());
  if (!raw.empty()) std::memcpy(raw.data(), frame_bytes.data(), raw.size());
  const std::vector<dem::measure::ProfileFrame> frames = sample::decode_profile_frames(raw);

  const sample::SampleResult result = sample::analyze(series, frames, config);
  const nlohmann::json document = result;
  const std::string text = document.dump();

  db::Catalog& catalog = work.context.catalogs.primary();
  outputs.artifacts.push_back(
      {"sample_result", store_text_artifact(catalog, "sample_result", text)});
  set_status(result, outputs);
  outputs.scalars.push_back({"onset_time", {result.steady.onset_time, 0.0}});
  outputs.scalars.push_back({"t95", {result.steady.t95, 0.0}});
  outputs.scalars.push_back(
      {"steady_kinetic_energy", measured(result.steady.steady_kinetic_energy)});
  outputs.scalars.push_back({"relative_growth_rate", measured(result.steady.relative_growth_rate)});
  const std::string verdict =
      result.steady.verdict == sample::FlowVerdict::steady && !result.rheology_valid
          ? "no bulk region"
          : std::string(sample::to_string(result.steady.verdict));
  outputs.bulk = scene_row(theta_deg, config.settled_height, scene, verdict);
  if (!result.rheology_valid) return outputs;

  db::BulkResult& bulk = *outputs.bulk;
  bulk.inertial_number = measured(result.bulk_averages.inertial_number);
  bulk.phi = measured(result.bulk_averages.phi);
  bulk.mu = measured(result.bulk_averages.friction);
  bulk.n1_over_p = measured(result.bulk_averages.n1_over_p);
  bulk.n2_over_p = measured(result.bulk_averages.n2_over_p);
  outputs.profiles.push_back(to_profile("steady", result.profiles, result.profile_errors));
  outputs.scalars.push_back({"slip_velocity", measured(result.slip_velocity)});
  outputs.scalars.push_back({"h_bulk", measured(result.h_bulk)});
  outputs.scalars.push_back({"free_surface_height", measured(result.free_surface_height)});
  add_balance(result.balance, outputs);
  if (!result.h_bulk_series.time.empty()) {
    outputs.time_series.push_back(h_bulk_series(result.h_bulk_series));
  }
  add_spectrum(outputs.spectra, "y_com", result.spectra.y_com);
  add_spectrum(outputs.spectra, "h_bulk", result.spectra.h_bulk);
  add_spectrum(outputs.spectra, "ke", result.spectra.kinetic_energy);
  return outputs;
}

}  // namespace chuteflow::pipeline
