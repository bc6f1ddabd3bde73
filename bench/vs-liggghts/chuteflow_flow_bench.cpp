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
//     validate.sh; the loop time then includes the writing).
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
#include "dem/presets.h"
#include "dem/scene.h"
#include "dem/serialization.h"
#include "dem/simulation.h"
#include "dem/state.h"
#include "dem/units.h"

namespace {

using chuteflow::dem::State;

constexpr double kBaseDensityFactor = 1.0e6;  // base spheres of (near) infinite mass, m* = m_i

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

double wrap(double x, double period) {
  return x - period * std::floor(x / period);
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

/// The bed as a LIGGGHTS/LAMMPS data file in SI, in the layout of bench/reference/make_scene.py:
/// type 1 the flowing spheres (in id order), type 2 the fixed base spheres.
void write_liggghts_data(const State& state, const std::string& path) {
  const chuteflow::units::ReferenceScales& ref = state.scene.reference;
  const double d = ref.diameter_m;
  const double speed = std::sqrt(ref.gravity_m_s2 * d);
  const double box_x = state.scene.box_x;
  const double box_z = state.scene.box_z;
  const chuteflow::dem::Particles& p = state.particles;
  std::vector<std::size_t> by_id(p.size());
  double top = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    by_id[static_cast<std::size_t>(p.id[k])] = k;
    top = std::fmax(top, p.position[k].y());
  }
  std::ofstream out(path);
  out.precision(10);
  out << "chuteflow settled bed (" << p.size() << " particles, " << box_x << " d x " << box_z
      << " d, seed " << state.scene.seed << ")\n\n"
      << p.size() + state.base_position.size() << " atoms\n2 atom types\n\n"
      << "0 " << box_x * d << " xlo xhi\n"
      << -(state.base_radius + 0.5) * d << ' ' << (top + 40.0) * d << " ylo yhi\n"
      << "0 " << box_z * d << " zlo zhi\n\nAtoms\n\n";
  std::size_t atom = 1;
  for (const std::size_t k : by_id) {
    const Eigen::Vector3d& x = p.position[k];
    out << atom++ << " 1 " << 2.0 * p.radius[k] * d << ' ' << ref.density_kg_m3 << ' '
        << wrap(x.x(), box_x) * d << ' ' << x.y() * d << ' ' << wrap(x.z(), box_z) * d << '\n';
  }
  for (const Eigen::Vector3d& b : state.base_position) {
    out << atom++ << " 2 " << 2.0 * state.base_radius * d << ' '
        << ref.density_kg_m3 * kBaseDensityFactor << ' ' << b.x() * d << ' ' << b.y() * d << ' '
        << b.z() * d << '\n';
  }
  out << "\nVelocities\n\n";
  atom = 1;
  for (const std::size_t k : by_id) {
    const Eigen::Vector3d v = p.velocity[k] * speed;
    const Eigen::Vector3d w = p.angular_velocity[k] / ref.time_s();
    out << atom++ << ' ' << v.x() << ' ' << v.y() << ' ' << v.z() << ' ' << w.x() << ' ' << w.y()
        << ' ' << w.z() << '\n';
  }
  for (std::size_t b = 0; b < state.base_position.size(); ++b) out << atom++ << " 0 0 0 0 0 0\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

/// One snapshot of the flowing particles in LIGGGHTS `dump custom` form (SI), the columns of
/// bench/reference/*/flow.in, for bench/vs-liggghts/observe.py. TIMESTEP counts steps since the
/// tilt (a settled State's own step count includes the settling).
void append_dump(const State& state, std::int64_t flow_step, std::ofstream& out) {
  const chuteflow::units::ReferenceScales& ref = state.scene.reference;
  const double d = ref.diameter_m;
  const double speed = std::sqrt(ref.gravity_m_s2 * d);
  const chuteflow::dem::Particles& p = state.particles;
  double top = 0.0;
  for (const Eigen::Vector3d& x : p.position) top = std::fmax(top, x.y());
  out << "ITEM: TIMESTEP\n"
      << flow_step << "\nITEM: NUMBER OF ATOMS\n"
      << p.size() << "\nITEM: BOX BOUNDS pp fm pp\n0 " << state.scene.box_x * d << '\n'
      << -(state.base_radius + 0.5) * d << ' ' << (top + 1.0) * d << "\n0 " << state.scene.box_z * d
      << "\nITEM: ATOMS id diameter mass x y z vx vy vz omegax omegay omegaz\n";
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Eigen::Vector3d x = p.position[k] * d;
    const Eigen::Vector3d v = p.velocity[k] * speed;
    const Eigen::Vector3d w = p.angular_velocity[k] / ref.time_s();
    out << p.id[k] + 1 << ' ' << 2.0 * p.radius[k] * d << ' ' << p.mass[k] * ref.mass_kg() << ' '
        << x.x() << ' ' << x.y() << ' ' << x.z() << ' ' << v.x() << ' ' << v.y() << ' ' << v.z()
        << ' ' << w.x() << ' ' << w.y() << ' ' << w.z() << '\n';
  }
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
  double theta_deg = 26.0;
  std::int64_t steps = 9360;
  int threads = 1;
  std::int64_t dump_every = 0;
  std::string dump_path;
  std::string state_out_path;
};

void run_flow(const FlowArgs& args) {
  State state = read_state(args.state_path);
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
  flow->add_option("--state", flow_args.state_path, "serialized settled State")->required();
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

  CLI11_PARSE(app, argc, argv);
  try {
    if (flow_args.dump_every > 0 && flow_args.dump_path.empty()) {
      throw std::invalid_argument("flow --dump-every > 0 needs --dump FILE");
    }
    if (settle->parsed()) run_settle(settle_args);
    if (flow->parsed()) run_flow(flow_args);
  } catch (const std::exception& error) {
    std::cerr << "chuteflow_flow_bench: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
