// chuteflow's half of bench/vs-liggghts: the paper's chute scene, settled once, then a timed
// number of flow steps, so that run.sh can set its speed beside LIGGGHTS 3.8 and LAMMPS.
//
//   chuteflow_flow_bench settle --particles 8000 --box 20 --state bed.state --liggghts-data
//   bed.data
//     settles the bed (chuteflow's settle driver), keeps the State and writes the same bed as a
//     LIGGGHTS/LAMMPS data file (SI; atom_style granular/sphere) for the reference codes.
//   chuteflow_flow_bench flow --state bed.state --theta 26 --steps 9360 --threads 1
//     tilts the bed and times Simulation::advance(steps), the step loop alone, as LIGGGHTS'
//     "Loop time" does; with --dump-every K it writes LIGGGHTS-format snapshots instead (for
//     validate.sh; the loop time then includes the writing). With --data FILE instead of --state
//     it starts from a LIGGGHTS/LAMMPS data file (dem/io/state_files.h), as the reference codes
//     do: the same positions, velocities and spins, no contact history.
//   chuteflow_flow_bench export --state S --data F --dump F --vtk F
//     writes a State as a data file, a `dump custom` frame and VTK (base spheres and ids).
// The scene is that of bench/reference, dem::liggghts_comparison_scene (E = 1e7 Pa, nu = 0.3,
// e_n = 0.5 with the LIGGGHTS damping law, mu = 0.5, dt = tau/3120, skin 0.5 d, square base of
// 2 d spheres).
// Output lines are `key: value`; run.sh reads loop_seconds.
#include <sys/resource.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/drivers/settle.h"
#include "dem/errors.h"
#include "dem/io/lammps_data.h"
#include "dem/io/state_files.h"
#include "dem/presets.h"
#include "dem/scene.h"
#include "dem/serialization.h"
#include "dem/simulation.h"
#include "dem/state.h"
#include "dem/units.h"

namespace {

using chuteflow::dem::State;

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

void write_state(const State& state, const std::string& path) {
  const std::vector<std::byte> bytes = chuteflow::dem::serialize(state);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

State read_state(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  const std::vector<char> raw{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return chuteflow::dem::deserialize(std::as_bytes(std::span(raw)));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const std::string& text, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

void write_liggghts_data(const State& state, const std::string& path) {
  write_text(chuteflow::dem::io::format_lammps_data(chuteflow::dem::io::to_lammps_data(state)),
             path);
}

/// A bed from a LIGGGHTS/LAMMPS data file (SI), in the benchmark's scene: what every code of a
/// regime starts from (run.sh), so that none starts with contact history the others lack.
State import_liggghts_data(const std::string& path, std::uint64_t seed) {
  const chuteflow::dem::io::LammpsData data =
      chuteflow::dem::io::parse_lammps_data(read_text(path));
  std::int64_t flowing = 0;
  for (const auto& atom : data.atoms) flowing += atom.type == chuteflow::dem::io::kFlowingType;
  // The box and the particles come from the file (state_from_lammps_data); the rest is the scene's.
  return chuteflow::dem::io::state_from_lammps_data(
      data, chuteflow::dem::liggghts_comparison_scene(20.0, flowing, seed));
}

/// One snapshot of the flowing particles in LIGGGHTS `dump custom` form (SI), for
/// bench/vs-liggghts/observe.py. TIMESTEP counts steps since the tilt (a settled State's own
/// step count includes the settling).
void append_dump(const State& state, std::int64_t flow_step, std::ofstream& out) {
  chuteflow::dem::io::LammpsData data = chuteflow::dem::io::to_lammps_data(state);
  std::erase_if(data.atoms, [](const chuteflow::dem::io::DataAtom& atom) {
    return atom.type != chuteflow::dem::io::kFlowingType;
  });
  out << chuteflow::dem::io::format_dump_custom(data, flow_step);
}

struct SettleArgs {
  std::int64_t particles = 8000;
  double box = 20.0;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string state_path;
  std::string data_path;
};

void run_settle(const SettleArgs& args) {
  chuteflow::dem::SettleOptions options;
  options.threads = args.threads;
  const auto start = std::chrono::steady_clock::now();
  const chuteflow::dem::SettleResult result = chuteflow::dem::settle(
      chuteflow::dem::liggghts_comparison_scene(args.box, args.particles, args.seed), options);
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - start;
  write_state(result.state, args.state_path);
  if (!args.data_path.empty()) write_liggghts_data(result.state, args.data_path);
  std::cout << "settle_time_tau: " << result.settle_time << "\nsettle_steps: " << result.steps
            << "\nsettle_wall_seconds: " << wall.count()
            << "\nlayer_height: " << result.layer_height
            << "\nbulk_solids_fraction: " << result.bulk_solids_fraction << '\n';
}

struct FlowArgs {
  std::string state_path;
  std::string data_path;
  std::uint64_t seed = 1;
  double theta_deg = 26.0;
  std::int64_t steps = 9360;
  int threads = 1;
  std::int64_t dump_every = 0;
  std::string dump_path;
  std::string state_out_path;
};

void run_flow(const FlowArgs& args) {
  State state = args.data_path.empty() ? read_state(args.state_path)
                                       : import_liggghts_data(args.data_path, args.seed);
  const std::size_t particles = state.particles.size();
  chuteflow::dem::Simulation simulation(std::move(state), args.threads, {});
  simulation.set_theta(args.theta_deg * std::numbers::pi / 180.0);
  const std::int64_t rebuilds_before = simulation.neighbor_rebuilds();
  std::ofstream dump;
  if (args.dump_every > 0) dump.open(args.dump_path);
  const auto start = std::chrono::steady_clock::now();
  if (args.dump_every > 0) {
    append_dump(simulation.state(), 0, dump);
    for (std::int64_t done = 0; done < args.steps;) {
      const std::int64_t chunk = std::min(args.dump_every, args.steps - done);
      simulation.advance(chunk);
      done += chunk;
      append_dump(simulation.state(), done, dump);
    }
  } else {
    simulation.advance(args.steps);
  }
  const std::chrono::duration<double> loop = std::chrono::steady_clock::now() - start;
  if (dump.is_open() && !dump) throw std::runtime_error("cannot write " + args.dump_path);
  const chuteflow::dem::KineticEnergy ke =
      chuteflow::dem::kinetic_energy_per_particle(simulation.particles());
  std::cout << "particles: " << particles << "\nsteps: " << args.steps
            << "\nthreads: " << args.threads << "\nloop_seconds: " << loop.count()
            << "\nparticle_steps_per_second: "
            << static_cast<double>(particles) * static_cast<double>(args.steps) / loop.count()
            << "\nneighbor_rebuilds: " << simulation.neighbor_rebuilds() - rebuilds_before
            << "\nneighbor_pairs_per_particle: "
            << static_cast<double>(simulation.neighbor_pairs()) / static_cast<double>(particles)
            << "\nkinetic_energy_per_particle: " << ke.translational
            << "\nrotational_energy_per_particle: " << ke.rotational
            << "\npeak_rss_kb: " << peak_rss_kb() << '\n';
  if (!args.state_out_path.empty()) write_state(simulation.state(), args.state_out_path);
}

struct ExportArgs {
  std::string state_path;
  std::string data_path;
  std::string dump_path;
  std::string vtk_path;
};

void run_export(const ExportArgs& args) {
  const State state = read_state(args.state_path);
  const chuteflow::dem::io::LammpsData data = chuteflow::dem::io::to_lammps_data(state);
  if (!args.data_path.empty()) {
    write_text(chuteflow::dem::io::format_lammps_data(data), args.data_path);
  }
  if (!args.dump_path.empty()) {
    write_text(chuteflow::dem::io::format_dump_custom(data, state.step), args.dump_path);
  }
  if (!args.vtk_path.empty()) write_text(chuteflow::dem::io::format_state_vtk(state), args.vtk_path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"chuteflow on the paper's chute scene, for bench/vs-liggghts/run.sh"};
  app.require_subcommand(1);

  SettleArgs settle_args;
  CLI::App* settle = app.add_subcommand("settle", "settle the bed, keep it as State and data file");
  settle->add_option("--particles", settle_args.particles, "flowing particles")
      ->capture_default_str();
  settle->add_option("--box", settle_args.box, "base side L_x = L_z, in d")->capture_default_str();
  settle->add_option("--seed", settle_args.seed)->capture_default_str();
  settle->add_option("--threads", settle_args.threads)->capture_default_str();
  settle->add_option("--state", settle_args.state_path, "serialized State to write")->required();
  settle->add_option("--liggghts-data", settle_args.data_path,
                     "LIGGGHTS/LAMMPS data file to write");

  FlowArgs flow_args;
  CLI::App* flow = app.add_subcommand("flow", "tilt the settled bed and time the flow steps");
  CLI::Option* flow_state =
      flow->add_option("--state", flow_args.state_path, "serialized settled State");
  CLI::Option* flow_data = flow->add_option(
      "--data", flow_args.data_path, "start from a LIGGGHTS/LAMMPS data file (SI) instead");
  flow_state->excludes(flow_data);
  flow->add_option("--seed", flow_args.seed, "the scene's seed for --data")->capture_default_str();
  flow->add_option("--theta", flow_args.theta_deg, "inclination, degrees")->capture_default_str();
  flow->add_option("--steps", flow_args.steps)->capture_default_str()->check(CLI::PositiveNumber);
  flow->add_option("--threads", flow_args.threads)
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  flow->add_option("--dump-every", flow_args.dump_every, "steps between snapshots (0: none)")
      ->check(CLI::NonNegativeNumber);
  flow->add_option("--dump", flow_args.dump_path, "snapshot file (LIGGGHTS dump format)");
  flow->add_option("--state-out", flow_args.state_out_path,
                   "the final State, serialized (compare two engines' bits with cmp)");

  ExportArgs export_args;
  CLI::App* exporter =
      app.add_subcommand("export", "write a serialized State as a data file, dump and VTK");
  exporter->add_option("--state", export_args.state_path, "serialized State")->required();
  exporter->add_option("--data", export_args.data_path, "LIGGGHTS/LAMMPS data file to write");
  exporter->add_option("--dump", export_args.dump_path, "`dump custom` file to write");
  exporter->add_option("--vtk", export_args.vtk_path, "legacy VTK file to write");

  CLI11_PARSE(app, argc, argv);
  try {
    if (flow->parsed() && flow_args.state_path.empty() && flow_args.data_path.empty()) {
      throw std::invalid_argument("flow needs --state FILE or --data FILE");
    }
    if (flow_args.dump_every > 0 && flow_args.dump_path.empty()) {
      throw std::invalid_argument("flow --dump-every > 0 needs --dump FILE");
    }
    if (settle->parsed()) run_settle(settle_args);
    if (flow->parsed()) run_flow(flow_args);
    if (exporter->parsed()) run_export(export_args);
  } catch (const std::exception& error) {
    std::cerr << "chuteflow_flow_bench: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
