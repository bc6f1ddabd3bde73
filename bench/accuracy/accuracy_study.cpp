// The speed-accuracy study and the stability scans (docs/accuracy.md, docs/stability.md).
//
//   accuracy_study --list                          the variants of the study
//   accuracy_study --variant dt-0.04 --out DIR     one run: DIR/dt-0.04.json
//   accuracy_study --scan dt-fail --out DIR        largest stable dt per stiffness
//   accuracy_study --scan angle|soft --out DIR     steep angles, very soft grains
//   --full                                         the paper's scene instead of the reduced one
//   --duration 300                                 the reference's flow length
//   --target 0.03 --cap 400                        the variants' stop rule (see below)
//   --seed 2                                       a repeat on another bed: DIR/VARIANT-s2.json
//
// Each variant changes one setting of a reference scene. Results are steady-state comparisons:
// the reference runs for its whole duration and is analysed by the sample stage's own rule
// (steady window from the KE onset, block errors); every variant runs with that same rule as a
// stop (pipeline::accuracy::run_flow_to_target): it ends once it is steady with error(I) <=
// target I, or at the cap. The cost of a variant is therefore the cost of a steady result with a
// given error bar. Variants that change only the
// numerics of the flow (dt, skin, damping formula) reuse the reference's settled bed, cached in
// DIR/reference-bed.bin, so that they differ from the reference in that setting alone. Costs are
// the process CPU seconds of the flow (the machine is shared, so wall time measures the load as
// much as the run) and the wall seconds beside them.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "dem/drivers/flow.h"
#include "dem/drivers/settle.h"
#include "dem/errors.h"
#include "dem/serialization.h"
#include "dem/time_step.h"
#include "pipeline/accuracy/convergence.h"
#include "pipeline/accuracy/flow_recorder.h"
#include "pipeline/sample/analyze.h"
#include "pipeline/sample/bulk.h"
#include "pipeline/sample/errors.h"
#include "pipeline/sample/profiles.h"

namespace {

namespace dem = chuteflow::dem;
namespace sample = chuteflow::pipeline::sample;
namespace accuracy = chuteflow::pipeline::accuracy;
using nlohmann::json;

/// The reference of the study: the reduced scene on this 2-core machine, or the paper's.
struct Reference {
  double box = 6.0;
  double particles_per_area = 10.0;  // 360 particles on 6d x 6d: a layer of about 10d
  double young_modulus_pa = 1.0e6;
  double theta_deg = 25.0;
  double duration = 300.0;  // the reference's: it reached steady state at 157 t0 (docs/accuracy.md)
  double insertion_height = 40.0;  // low: soft grains falling from 100d overlap > 0.1d on impact
};

Reference reference_for(bool full) {
  if (!full) return {};
  return {20.0, 20.0, 1.0e7, 25.0, 500.0, 80.0};
}

json scene_json(const Reference& ref) {
  return {{"box_x", ref.box},
          {"box_z", ref.box},
          {"particle_count", std::llround(ref.particles_per_area * ref.box * ref.box)},
          {"polydispersity", 0.05},
          {"seed", 1u},
          {"base", {{"diameter", 2}, {"layout", "square"}}},
          {"contact",
           {{"young_modulus_pa", ref.young_modulus_pa},
            {"poisson_ratio", 0.3},
            {"restitution", 0.5},
            {"friction", 0.5},
            {"damping", "calibrated"}}},
          {"time_step", {{"dt_fraction", 0.02}}},
          {"neighbor", {{"skin", 0.5}}},
          {"insertion", {{"height", ref.insertion_height}}},
          {"settle", {{"kinetic_energy_threshold", 1.0e-4}, {"max_time", 400}}}};
}

json flow_json(const Reference& ref) {
  return {{"theta_deg", ref.theta_deg},
          {"duration", ref.duration},
          {"output_interval", 0.1},
          {"profile_interval", 0.5}};
}

/// One setting changed from the reference: scene and flow JSON edited in place.
struct Variant {
  std::string name;
  std::string axis;  // which setting is varied ("dt_fraction", "young_modulus_pa", ...)
  json value;        // its value in this variant
  bool reuses_bed;   // numerics of the flow only: start from the reference's settled bed
  std::function<void(json& scene, json& flow)> apply;
};

std::vector<Variant> study_variants(const Reference& ref, bool full) {
  std::vector<Variant> v;
  v.push_back({"reference", "reference", nullptr, false, [](json&, json&) {}});
  for (double f : {0.01, 0.04, 0.08}) {
    v.push_back({"dt-" + json(f).dump(), "dt_fraction", f, true,
                 [f](json& s, json&) { s["time_step"]["dt_fraction"] = f; }});
  }
  std::vector<double> moduli = {1.0e5, 3.0e5, 3.0e6, 1.0e7, 1.0e8};
  if (full) moduli = {1.0e5, 1.0e6, 1.0e8};
  for (double e : moduli) {
    v.push_back({"E-" + json(e).dump(), "young_modulus_pa", e, false,
                 [e](json& s, json&) { s["contact"]["young_modulus_pa"] = e; }});
  }
  for (double skin : {0.2, 1.0}) {
    v.push_back({"skin-" + json(skin).dump(), "skin", skin, true,
                 [skin](json& s, json&) { s["neighbor"]["skin"] = skin; }});
  }
  v.push_back(
      {"poly-0", "polydispersity", 0.0, false, [](json& s, json&) { s["polydispersity"] = 0.0; }});
  const std::vector<double> boxes = full ? std::vector<double>{10.0, 16.0, 30.0}
                                         : std::vector<double>{8.0, 10.0, 16.0, 20.0, 30.0};
  for (double box : boxes) {
    v.push_back({"box-" + json(box).dump(), "box", box, false, [box, ref](json& s, json&) {
                   s["box_x"] = box;
                   s["box_z"] = box;
                   s["particle_count"] = std::llround(ref.particles_per_area * box * box);
                 }});
  }
  v.push_back({"damping-liggghts", "damping", "liggghts", true,
               [](json& s, json&) { s["contact"]["damping"] = "liggghts"; }});
  // Another realisation of the reference (a new bed): the spread that no setting explains.
  for (unsigned seed : {2u, 3u}) {
    v.push_back({"seed-" + std::to_string(seed), "seed", seed, false,
                 [seed](json& s, json&) { s["seed"] = seed; }});
  }
  return v;
}

double cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

/// Wall and CPU seconds of a callable.
struct Cost {
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

template <class F>
Cost timed(F&& f) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds();
  f();
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(),
          cpu_seconds() - cpu0};
}

json estimate_json(const sample::Estimate& e) {
  return {{"value", e.value}, {"error", e.error}};
}

/// Bulk averages over a given window [t0, t1] with the sample stage's own profile and bulk rules
/// (the sampling-window axis: shorter windows inside the reference's steady window). Errors are
/// the standard error of kWindowBlocks consecutive blocks.
constexpr std::size_t kWindowBlocks = 5;

json fixed_window_json(const std::vector<dem::measure::ProfileFrame>& all, double t0, double t1) {
  std::vector<dem::measure::ProfileFrame> frames;
  for (const auto& f : all) {
    if (f.time >= t0 - 1e-9 && f.time <= t1 + 1e-9) frames.push_back(f);
  }
  if (frames.size() < 2 * kWindowBlocks) return {{"error", "too few frames"}};
  const sample::SampleConfig config;
  const sample::ProfileColumns whole =
      sample::derive_profiles(sample::sum_frames(frames), config.shear_rate_half_window);
  const sample::BulkRegion bulk =
      sample::find_bulk_region(whole, frames.front().bins.width, config.bulk);
  if (!bulk.found) return {{"error", "no bulk region"}};
  using Column = std::vector<double> sample::ProfileColumns::*;
  const std::vector<std::pair<std::string, Column>> quantities = {
      {"I", &sample::ProfileColumns::inertial_number}, {"phi", &sample::ProfileColumns::phi},
      {"mu", &sample::ProfileColumns::friction},       {"N1/P", &sample::ProfileColumns::n1_over_p},
      {"N2/P", &sample::ProfileColumns::n2_over_p},    {"P", &sample::ProfileColumns::pressure}};
  std::vector<sample::ProfileColumns> blocks;
  const std::size_t b = frames.size() / kWindowBlocks;
  for (std::size_t k = 0; k < kWindowBlocks; ++k) {
    blocks.push_back(sample::derive_profiles(
        sample::sum_frames(std::span(frames).subspan(k * b, b)), config.shear_rate_half_window));
  }
  json out = {{"window_start", t0}, {"window_end", t1}, {"y_lo", bulk.y_lo}, {"y_hi", bulk.y_hi}};
  for (const auto& [name, column] : quantities) {
    std::vector<double> per_block;
    for (const auto& block : blocks) per_block.push_back(sample::bulk_mean(block.*column, bulk));
    out[name] = {{"value", sample::bulk_mean(whole.*column, bulk)},
                 {"error", sample::standard_error_of_blocks(per_block)}};
  }
  return out;
}

json result_json(const sample::SampleResult& r) {
  const sample::BulkAverages& b = r.bulk_averages;
  return {{"verdict", std::string(sample::to_string(r.steady.verdict))},
          {"rheology_valid", r.rheology_valid},
          {"onset_time", r.steady.onset_time},
          {"window_start", r.window_start},
          {"window_end", r.window_end},
          {"block_count", r.block_count},
          {"relative_growth_rate", estimate_json(r.steady.relative_growth_rate)},
          {"I", estimate_json(b.inertial_number)},
          {"phi", estimate_json(b.phi)},
          {"mu", estimate_json(b.friction)},
          {"N1/P", estimate_json(b.n1_over_p)},
          {"N2/P", estimate_json(b.n2_over_p)},
          {"P", estimate_json(b.pressure)},
          {"balance_error_normal", r.balance.relative_error_normal},
          {"balance_error_shear", r.balance.relative_error_shear},
          {"warnings", r.warnings}};
}

void write_json(const std::filesystem::path& file, const json& document) {
  std::ofstream out(file);
  out << document.dump(1) << "\n";
  std::cout << "wrote " << file.string() << "\n";
}

struct Bed {
  dem::SettleResult settled;
  Cost cost;
};

Bed settle_bed(const dem::SceneConfig& scene, int threads) {
  dem::SettleOptions options;
  options.threads = threads;
  Bed bed;
  bed.cost = timed([&] { bed.settled = dem::settle(scene, options); });
  return bed;
}

/// The reference's settled bed (of one realisation: `suffix`), from the cache or settled now (and
/// cached).
Bed reference_bed(const dem::SceneConfig& scene, const std::filesystem::path& dir,
                  const std::string& suffix, int threads) {
  const std::filesystem::path cache = dir / ("reference-bed" + suffix + ".bin");
  const std::filesystem::path meta = dir / ("reference-bed" + suffix + ".json");
  if (std::filesystem::exists(cache) && std::filesystem::exists(meta)) {
    std::ifstream in(cache, std::ios::binary);
    std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::byte> bytes(raw.size());
    std::transform(raw.begin(), raw.end(), bytes.begin(), [](char c) { return std::byte(c); });
    Bed bed;
    bed.settled.state = dem::deserialize(bytes);
    const json m = json::parse(std::ifstream(meta));
    bed.settled.layer_height = m.at("layer_height");
    bed.settled.bulk_solids_fraction = m.at("bulk_solids_fraction");
    bed.cost = {m.at("settle_wall_s"), m.at("settle_cpu_s")};
    return bed;
  }
  Bed bed = settle_bed(scene, threads);
  const std::vector<std::byte> bytes = dem::serialize(bed.settled.state);
  std::ofstream(cache, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  write_json(meta, {{"layer_height", bed.settled.layer_height},
                    {"bulk_solids_fraction", bed.settled.bulk_solids_fraction},
                    {"settle_wall_s", bed.cost.wall_s},
                    {"settle_cpu_s", bed.cost.cpu_s}});
  return bed;
}

/// The reference bed given another flow numerics (dt, skin, damping) of `scene`.
dem::State with_numerics(dem::State state, const dem::SceneConfig& scene) {
  state.scene = scene;
  state.dt = dem::resolve_time_step(scene);
  return state;
}

sample::SampleConfig sample_config_for(const dem::SettleResult& settled) {
  sample::SampleConfig config;
  config.settled_height = settled.layer_height;
  config.settled_phi = settled.bulk_solids_fraction;
  return config;
}

/// How the variants stop: at the target error of bulk I once steady, or at the cap.
struct StopRule {
  accuracy::ConvergenceTarget target{.relative_error = 0.03};
  double cap = 400.0;
};

/// A repeat of a variant on another bed: the seed of the scene and the name of its result file.
struct Realisation {
  unsigned seed = 0;  ///< 0: the scene's own seed (the study's first realisation)
  std::string suffix() const { return seed == 0 ? "" : "-s" + std::to_string(seed); }
  void apply(json& scene) const {
    if (seed != 0) scene["seed"] = seed;
  }
};

json run_variant(const Variant& variant, const Realisation& realisation, const Reference& ref,
                 const StopRule& stop, const std::filesystem::path& dir, int threads) {
  json scene_j = scene_json(ref);
  json flow_j = flow_json(ref);
  variant.apply(scene_j, flow_j);
  realisation.apply(scene_j);
  const dem::SceneConfig scene = dem::SceneConfig::from_json(scene_j);
  dem::FlowConfig flow = dem::FlowConfig::from_json(flow_j);
  flow.threads = threads;

  json reference_j = scene_json(ref);
  realisation.apply(reference_j);
  const dem::SceneConfig reference_scene = dem::SceneConfig::from_json(reference_j);
  Bed bed = variant.reuses_bed || variant.name == "reference"
                ? reference_bed(reference_scene, dir, realisation.suffix(), threads)
                : settle_bed(scene, threads);
  if (variant.reuses_bed) bed.settled.state = with_numerics(bed.settled.state, scene);

  const std::int64_t particles = scene.particle_count;
  const double dt = bed.settled.state.dt;
  json run = {{"variant", variant.name + realisation.suffix()},
              {"base_variant", variant.name},
              {"seed", scene.seed},
              {"axis", variant.axis},
              {"value", variant.value},
              {"scene", scene.to_json()},
              {"flow", flow.to_json()},
              {"dt", dt},
              {"t_c", dem::characteristic_contact_time(scene.contact)},
              {"layer_height", bed.settled.layer_height},
              {"settled_phi", bed.settled.bulk_solids_fraction},
              {"settle_wall_s", bed.cost.wall_s},
              {"settle_cpu_s", bed.cost.cpu_s}};
  const sample::SampleConfig config = sample_config_for(bed.settled);
  const dem::measure::BinSpec bins = accuracy::default_bins(bed.settled.layer_height);
  const bool reference = variant.name == "reference";
  accuracy::FlowRecording recording;
  sample::SampleResult result;
  std::int64_t warnings = 0;
  double stop_time = flow.duration;
  Cost cost;
  try {
    if (reference) {
      cost = timed([&] {
        warnings = dem::flow(bed.settled.state, flow, recording_callbacks(recording, bins))
                       .large_overlap_warnings;
      });
      result = sample::analyze(recording.series, recording.frames, config);
    } else {
      flow.duration = stop.cap;
      run["cap"] = stop.cap;
      run["target_relative_error"] = stop.target.relative_error;
      accuracy::ConvergedFlow converged;
      cost = timed([&] {
        converged =
            accuracy::run_flow_to_target(bed.settled.state, flow, stop.target, config, bins);
      });
      run["reached_target"] = converged.reached;
      stop_time = converged.stop_time;
      recording = std::move(converged.recording);
      result = std::move(converged.result);
    }
  } catch (const dem::UnstableError& error) {
    run["status"] = "unstable";
    run["message"] = error.what();
    return run;
  }
  const double steps = std::round(stop_time / dt);
  run["status"] = "done";
  run["stop_time"] = stop_time;
  run["flow_wall_s"] = cost.wall_s;
  run["flow_cpu_s"] = cost.cpu_s;
  run["particle_steps_per_cpu_s"] = static_cast<double>(particles) * steps / cost.cpu_s;
  run["particle_steps_per_wall_s"] = static_cast<double>(particles) * steps / cost.wall_s;
  run["large_overlap_warnings"] = warnings;
  run["max_overlap"] =
      *std::max_element(recording.series.max_overlap.begin(), recording.series.max_overlap.end());
  run["result"] = result_json(result);
  if (reference) {
    // When the stop rule would have ended the reference: the first check time at which the
    // recording so far meets the target (the same analyses run_flow_to_target makes).
    for (double t = stop.target.first_check; t <= flow.duration + 1e-9;
         t += stop.target.check_interval) {
      const accuracy::FlowRecording head = recording.truncated(t);
      try {
        if (accuracy::meets_target(sample::analyze(head.series, head.frames, config),
                                   stop.target.relative_error, stop.target.min_blocks)) {
          run["target_time"] = t;
          run["target_cpu_s"] = cost.cpu_s * t / flow.duration;
          break;
        }
      } catch (const sample::DataError&) {
      }
    }
    // The sampling-window axis: steady windows of length L from the reference's own onset; the
    // cost of a run that stops at the end of such a window is its share of the reference's.
    if (result.steady.verdict == sample::FlowVerdict::steady) {
      json windows = json::array();
      for (double length : {20.0, 50.0, 100.0}) {
        const double t_end = result.window_start + length;
        if (t_end > flow.duration) continue;
        windows.push_back(
            {{"window_length", length},
             {"flow_cpu_s", cost.cpu_s * t_end / flow.duration},
             {"steady_window", fixed_window_json(recording.frames, result.window_start, t_end)}});
      }
      run["windows"] = windows;
    }
  }
  return run;
}

/// dt_fraction raised until the flow at theta breaks, for each modulus: small beds, short runs.
json scan_dt_fail(const Reference& ref, int threads) {
  json rows = json::array();
  for (double e : {1.0e5, 1.0e6, 1.0e7, 1.0e8}) {
    json scene_j = scene_json(ref);
    scene_j["box_x"] = 6;
    scene_j["box_z"] = 6;
    scene_j["particle_count"] = 360;
    scene_j["insertion"]["height"] = 60;
    scene_j["contact"]["young_modulus_pa"] = e;
    const Bed bed = settle_bed(dem::SceneConfig::from_json(scene_j), threads);
    double last_stable = 0.0;
    const double t_c = bed.settled.state.dt / 0.02;
    for (double f : {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0}) {
      // An explicit dt: dt_fraction itself is validated <= 1.
      scene_j["time_step"] = {{"dt", f * t_c}};
      dem::FlowConfig flow = dem::FlowConfig::from_json({{"theta_deg", ref.theta_deg},
                                                         {"duration", 20.0},
                                                         {"output_interval", 1.0},
                                                         {"profile_interval", 10.0}});
      flow.threads = threads;
      json row = {{"young_modulus_pa", e}, {"dt_fraction", f}};
      try {
        const dem::State end =
            dem::flow(with_numerics(bed.settled.state, dem::SceneConfig::from_json(scene_j)), flow);
        row["status"] = "done";
        row["large_overlap_warnings"] = end.large_overlap_warnings;
        last_stable = f;
      } catch (const dem::UnstableError& error) {
        row["status"] = "unstable";
        row["message"] = error.what();
      }
      std::cout << row.dump() << std::endl;
      rows.push_back(row);
      if (row["status"] == "unstable") break;
    }
    rows.push_back({{"young_modulus_pa", e}, {"largest_stable_dt_fraction", last_stable}});
  }
  return rows;
}

/// Steep angles from the reference bed: is there a steady state?
json scan_angle(const Reference& ref, const std::filesystem::path& dir, int threads) {
  const dem::SceneConfig scene = dem::SceneConfig::from_json(scene_json(ref));
  const Bed bed = reference_bed(scene, dir, "", threads);
  json rows = json::array();
  for (double theta : {32.0, 36.0, 40.0, 44.0}) {
    json flow_j = flow_json(ref);
    flow_j["theta_deg"] = theta;
    flow_j["duration"] = 50.0;  // long enough to tell acceleration from a slow approach
    dem::FlowConfig flow = dem::FlowConfig::from_json(flow_j);
    flow.threads = threads;
    accuracy::FlowRecording recording;
    json row = {{"theta_deg", theta}};
    try {
      dem::flow(bed.settled.state, flow,
                recording_callbacks(recording, accuracy::default_bins(bed.settled.layer_height)));
      row["result"] = result_json(
          sample::analyze(recording.series, recording.frames, sample_config_for(bed.settled)));
      row["final_ke"] = recording.series.kinetic_energy_per_particle.back();
    } catch (const dem::UnstableError& error) {
      row["status"] = "unstable";
      row["message"] = error.what();
    }
    std::cout << row.dump() << std::endl;
    rows.push_back(row);
  }
  return rows;
}

/// Very soft grains: how large do the overlaps get?
json scan_soft(const Reference& ref, int threads) {
  json rows = json::array();
  for (double e : {1.0e3, 3.0e3, 1.0e4, 3.0e4, 1.0e5}) {
    json scene_j = scene_json(ref);
    scene_j["contact"]["young_modulus_pa"] = e;
    json row = {{"young_modulus_pa", e}};
    try {
      const Bed bed = settle_bed(dem::SceneConfig::from_json(scene_j), threads);
      dem::FlowConfig flow = dem::FlowConfig::from_json({{"theta_deg", ref.theta_deg},
                                                         {"duration", 30.0},
                                                         {"output_interval", 0.5},
                                                         {"profile_interval", 10.0}});
      flow.threads = threads;
      accuracy::FlowRecording recording;
      const dem::State end = dem::flow(
          bed.settled.state, flow,
          recording_callbacks(recording, accuracy::default_bins(bed.settled.layer_height)));
      row["status"] = "done";
      row["max_overlap"] = *std::max_element(recording.series.max_overlap.begin(),
                                             recording.series.max_overlap.end());
      row["large_overlap_warnings"] = end.large_overlap_warnings;
      row["layer_height"] = bed.settled.layer_height;
    } catch (const std::exception& error) {
      row["status"] = "failed";
      row["message"] = error.what();
    }
    std::cout << row.dump() << std::endl;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"chuteflow speed-accuracy study and stability scans"};
  std::string variant_name;
  std::string scan;
  std::string out_dir = "accuracy-results";
  bool full = false;
  bool list = false;
  int threads = 1;
  double duration = 0.0;
  StopRule stop;
  Realisation realisation;
  app.add_option("--duration", duration, "the reference's flow duration in sqrt(d/g)");
  app.add_option("--target", stop.target.relative_error,
                 "variants stop when steady with error(I) <= target I");
  app.add_option("--cap", stop.cap, "the variants' longest flow in sqrt(d/g)");
  app.add_option("--variant", variant_name, "run one variant of the study");
  app.add_option("--seed", realisation.seed,
                 "a repeat on another bed: the scene's seed (result file VARIANT-sSEED.json)")
      ->check(CLI::PositiveNumber);
  app.add_option("--scan", scan, "dt-fail | angle | soft")
      ->check(CLI::IsMember({"dt-fail", "angle", "soft"}));
  app.add_option("--out", out_dir, "folder of the result files");
  app.add_flag("--full", full, "the paper's scene (20d x 20d, 8000 particles, E = 1e7 Pa, 500 t0)");
  app.add_flag("--list", list, "print the variants");
  app.add_option("--threads", threads, "engine threads (results do not depend on it)");
  CLI11_PARSE(app, argc, argv);

  Reference ref = reference_for(full);
  if (duration > 0.0) ref.duration = duration;
  const std::vector<Variant> variants = study_variants(ref, full);
  try {
    std::filesystem::create_directories(out_dir);
    if (list) {
      for (const Variant& v : variants) std::cout << v.name << "\n";
      return 0;
    }
    if (!scan.empty()) {
      json rows = scan == "dt-fail" ? scan_dt_fail(ref, threads)
                  : scan == "angle" ? scan_angle(ref, out_dir, threads)
                                    : scan_soft(ref, threads);
      write_json(std::filesystem::path(out_dir) / ("scan-" + scan + ".json"), rows);
      return 0;
    }
    const auto found = std::find_if(variants.begin(), variants.end(),
                                    [&](const Variant& v) { return v.name == variant_name; });
    if (found == variants.end()) {
      std::cerr << "unknown variant '" << variant_name << "' (see --list)\n";
      return 2;
    }
    write_json(std::filesystem::path(out_dir) / (found->name + realisation.suffix() + ".json"),
               run_variant(*found, realisation, ref, stop, out_dir, threads));
  } catch (const std::exception& error) {
    std::cerr << "accuracy_study: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
