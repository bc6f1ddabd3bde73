// Writes a small catalog shaped as a workflow leaves it, through the Catalog API: one settle (with
// its scene), flows at 26, 28 and 30 degrees whose inputs are the settle's key hash and artifact,
// their samples (bulk rows, steady profiles with the sample's field names, spectra, scalars, the
// h_bulk series), a killed flow at 32, one MK fit of the three samples and steady predictions at
// the same angles. The example queries of docs/catalog.md and the Python reader's tests run on it.
//
// The bulk rows store the angle back from radians (30 -> 29.999999999999996), as samples written
// before schema 4 did, so that the tests see the `bulk` view give the workflow's value.
//
// Usage: example_catalog_writer CATALOG (the file must not exist yet)
#include "db/catalog.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <span>
#include <string>

namespace chuteflow::db {
namespace {

constexpr const char* kEngine = "example";

ArtifactRef text_artifact(Catalog& catalog, const std::string& kind, const std::string& text) {
  return catalog.store_artifact(kind, std::as_bytes(std::span(text)));
}

ExecutionId commit(Catalog& catalog, const ExecutionKey& key, const StageOutputs& outputs,
                   std::optional<std::string> scene_hash = std::nullopt) {
  BeginOptions begin;
  begin.scene_hash = std::move(scene_hash);
  const ExecutionId id = catalog.begin_execution(key, begin);
  catalog.commit_stage(id, outputs);
  return id;
}

TimeSeries flow_series(double theta_deg) {
  TimeSeries series{"flow", {{"t", {}}, {"ke", {}}, {"y_com", {}}, {"surface_height", {}}}};
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.5 * i;
    const double plateau = 0.02 * (theta_deg - 24.0);
    series.columns[0].values.push_back(t);
    series.columns[1].values.push_back(plateau * (1.0 - std::exp(-t / 10.0)) *
                                       (1.0 + 0.02 * std::sin(0.8 * t)));
    series.columns[2].values.push_back(5.2 + 0.01 * std::cos(0.8 * t));
    series.columns[3].values.push_back(10.3 + 0.02 * std::cos(0.8 * t));
  }
  return series;
}

Profile steady_profile(double theta_deg) {
  Profile profile{"steady", {}, {{"phi", {}, {}}, {"vx", {}, {}}, {"inertial_number", {}, {}},
                                 {"friction", {}, {}}, {"pressure", {}, {}}}};
  const double mu = std::tan(theta_deg * std::numbers::pi / 180.0);
  for (int b = 0; b < 20; ++b) {
    const double y = 0.5 * b + 0.25;
    const double depth = 10.0 - y;
    const double values[] = {0.58 - 0.002 * theta_deg, 0.8 * std::pow(y, 1.5),
                             0.1 * (theta_deg - 22.0), mu, 0.55 * depth};
    for (std::size_t f = 0; f < profile.fields.size(); ++f) {
      profile.fields[f].values.push_back(values[f]);
      profile.fields[f].errors.push_back(0.01 * std::abs(values[f]));
    }
    profile.y.push_back(y);
  }
  return profile;
}

Spectrum spectrum(const std::string& signal, double peak, const std::string& verdict) {
  Spectrum s{signal, {}, {}, peak, 0.01, verdict};
  for (int i = 0; i < 50; ++i) {
    const double f = 0.01 * i;
    s.frequency.push_back(f);
    s.amplitude.push_back(1.0 / (1.0 + 400.0 * (f - peak) * (f - peak)));
  }
  return s;
}

BulkResult bulk_row(double theta_deg) {
  BulkResult bulk;
  const double back_from_radians = theta_deg * std::numbers::pi / 180.0 * 180.0 / std::numbers::pi;
  bulk.theta_deg = {back_from_radians, 0.0};
  bulk.layer_height = {10.1, 0.0};
  bulk.e_n = {0.5, 0.0};
  bulk.inertial_number = {0.1 * (theta_deg - 22.0), 0.004};
  bulk.phi = {0.58 - 0.002 * theta_deg, 0.001};
  bulk.mu = {std::tan(theta_deg * std::numbers::pi / 180.0), 0.002};
  bulk.n1_over_p = {0.01, 0.005};
  bulk.n2_over_p = {0.05 + 0.005 * (theta_deg - 26.0), 0.002};
  bulk.box_x = bulk.box_z = 10.0;
  bulk.particle_count = 1000;
  bulk.verdict = "steady";
  return bulk;
}

StageOutputs sample_outputs(Catalog& catalog, double theta_deg) {
  StageOutputs outputs;
  outputs.wall_time = 0.4;
  outputs.artifacts.push_back(
      {"sample_result", text_artifact(catalog, "sample_result", "{\"theta\": " +
                                                                     std::to_string(theta_deg) +
                                                                     "}")});
  outputs.bulk = bulk_row(theta_deg);
  outputs.profiles.push_back(steady_profile(theta_deg));
  outputs.spectra = {spectrum("y_com", 0.13, "oscillating"), spectrum("h_bulk", 0.09, "no dominant peak"),
                     spectrum("ke", 0.05, "oscillating")};
  outputs.scalars = {{"onset_time", {20.0, 0.0}},
                     {"t95", {30.0, 0.0}},
                     {"slip_velocity", {0.02, 0.001}},
                     {"h_bulk", {8.4, 0.05}},
                     {"balance_error_normal", {0.004, 0.0}},
                     {"balance_error_shear", {0.006, 0.0}},
                     {"balance_passed", {1.0, 0.0}}};
  outputs.time_series.push_back({"sample", {{"t", {40.0, 40.5, 41.0}}, {"h_bulk", {8.4, 8.5, 8.3}}}});
  return outputs;
}

FitResult mk_fit(const std::vector<ExecutionId>& samples) {
  FitResult fit;
  fit.laws = {{"mu", "mk", {{"mu_s", 0.38, 0.01, true}, {"mu_m", 0.62, 0.03, true},
                            {"I_0", 0.4, 0.05, true}}, {1.2, 3, 0, 0.0, -2.0, -4.7}}};
  fit.covariance = {1e-4, 1e-5, 2e-5, 1e-5, 9e-4, 3e-5, 2e-5, 3e-5, 2.5e-3};
  fit.total = {1.2, 3, 0, 0.0, -2.0, -4.7};
  fit.runs = samples;
  fit.solver_report = "Ceres Solver Report: Iterations: 9, Termination: CONVERGENCE";
  return fit;
}

void write(const std::filesystem::path& file) {
  Catalog catalog = Catalog::open(file);
  const nlohmann::json scene = {{"box_x", 10}, {"box_z", 10}, {"particle_count", 1000},
                                {"seed", 1}};
  const std::string scene_hash = catalog.put_scene(scene);

  const ExecutionKey settle{"settle", scene, {}, kEngine};
  StageOutputs settled;
  const ArtifactRef bed = text_artifact(catalog, "state", "settled bed");
  settled.artifacts.push_back({"settled_state", bed});
  settled.scalars = {{"layer_height", {10.1, 0.02}}, {"bulk_solids_fraction", {0.58, 0.002}}};
  commit(catalog, settle, settled, scene_hash);

  std::vector<ExecutionId> samples;
  std::vector<std::string> sample_hashes;
  for (const double theta : {26.0, 28.0, 30.0}) {
    const ExecutionKey flow{
        "flow", {{"theta_deg", theta}, {"duration", 100}}, {settle.key_hash(), bed.hash}, kEngine};
    StageOutputs flowed;
    flowed.wall_time = 30.0;
    flowed.particle_steps_per_second = 2.0e6;
    const ArtifactRef frames =
        text_artifact(catalog, "profile_frames", "frames at " + std::to_string(theta));
    flowed.artifacts.push_back({"profile_frames", frames});
    flowed.time_series.push_back(flow_series(theta));
    commit(catalog, flow, flowed);

    const ExecutionKey sample{"sample", {{"steady", {{"relative_tolerance", 0.1}}}},
                              {flow.key_hash(), frames.hash}, kEngine};
    samples.push_back(commit(catalog, sample, sample_outputs(catalog, theta)));
    sample_hashes.push_back(sample.key_hash());
  }

  // A flow that was killed: the runs view lists it as failed with the reason.
  const ExecutionKey killed{
      "flow", {{"theta_deg", 32.0}, {"duration", 100}}, {settle.key_hash(), bed.hash}, kEngine};
  catalog.mark_failed(catalog.begin_execution(killed), Status::kFailed,
                      "interrupted: the process is gone");

  const ExecutionKey fit{"fit", {{"where", "theta_deg <= 38"}, {"models", {"mk"}}}, sample_hashes,
                         kEngine};
  StageOutputs fitted;
  fitted.fit = mk_fit(samples);
  fitted.artifacts.push_back({"fit_result", text_artifact(catalog, "fit_result", "{}")});
  const ExecutionId fit_execution = commit(catalog, fit, fitted);
  const FitId fit_id = catalog.fit_of(fit_execution)->id;

  for (const double theta : {26.0, 28.0, 30.0}) {
    const ExecutionKey predict{"predict", {{"laws", "all/mk"}, {"theta_deg", theta}},
                               {fit.key_hash()}, kEngine};
    StageOutputs predicted;
    Prediction row;
    row.theta_deg = theta;
    row.inputs = {{"laws", "all/mk"}, {"settled_height", 10}};
    row.outcome = "steady";
    row.inertial_number = 0.105 * (theta - 22.0);
    row.phi = 0.58 - 0.0021 * theta;
    row.flowing_height = 10.0;
    row.mu = 1.01 * std::tan(theta * std::numbers::pi / 180.0);
    row.fit = fit_id;
    predicted.predictions.push_back(row);
    commit(catalog, predict, predicted);
  }
}

}  // namespace
}  // namespace chuteflow::db

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: example_catalog_writer CATALOG\n";
    return 2;
  }
  if (std::filesystem::exists(argv[1])) {
    std::cerr << "example_catalog_writer: " << argv[1] << " exists; it writes a new catalog only\n";
    return 2;
  }
  try {
    chuteflow::db::write(argv[1]);
  } catch (const std::exception& error) {
    std::cerr << "example_catalog_writer: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
