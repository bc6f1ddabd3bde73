// chuteflow's half of bench/vs-liggghts/two_body.py: one sphere of diameter d against one fixed
// base sphere (diameter 2 d, infinite mass) under vertical gravity, with the scene law of
// bench/reference (E = 1e7 Pa, nu = 0.3, e_n = 0.5 with the LIGGGHTS damping law, mu = 0.5,
// dt = tau/3120 unless --steps-per-tau). The sphere starts at (x, y, 0) relative to the base
// sphere's centre with velocity (vx, vy, 0) and spin (0, 0, wz); every `every` steps a line
//   step x y z vx vy vz wx wy wz fx fy fz tx ty tz
// (position relative to the base centre; units of dem/units.h; f and t the total force and
// torque of that step, gravity included) goes to stdout, the layout two_body.py reads from
// LIGGGHTS' dump of bench/reference/liggghts/two_body.in.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "dem/scene.h"
#include "dem/simulation.h"
#include "dem/state.h"

namespace {

using chuteflow::dem::State;

const Eigen::Vector3d kBaseCentre(5.0, 0.0, 5.0);  // inside a 10 d x 10 d periodic box

struct Case {
  double x = 0.0, y = 1.51, vx = 0.0, vy = -1.0, wz = 0.0;
  std::int64_t steps = 3120;
  std::int64_t every = 10;
  double steps_per_tau = 3120.0;  // dt = tau / steps_per_tau
  std::string damping = "liggghts";
};

State two_body_state(const Case& c) {
  State state;
  state.scene =
      chuteflow::dem::SceneConfig::from_json({{"box_x", 10.0},
                                              {"box_z", 10.0},
                                              {"particle_count", 1},
                                              {"polydispersity", 0.0},
                                              {"contact",
                                               {{"young_modulus_pa", 1.0e7},
                                                {"poisson_ratio", 0.3},
                                                {"restitution", 0.5},
                                                {"friction", 0.5},
                                                {"damping", c.damping}}},
                                              {"time_step", {{"dt", 1.0 / c.steps_per_tau}}},
                                              {"neighbor", {{"skin", 0.5}}}});
  state.dt = 1.0 / c.steps_per_tau;
  state.base_radius = 1.0;
  state.base_position = {kBaseCentre};
  chuteflow::dem::Particles& p = state.particles;
  p.id = {0};
  p.position = {kBaseCentre + Eigen::Vector3d(c.x, c.y, 0.0)};
  p.velocity = {Eigen::Vector3d(c.vx, c.vy, 0.0)};
  p.angular_velocity = {Eigen::Vector3d(0.0, 0.0, c.wz)};
  p.radius = {0.5};
  p.mass = {1.0};
  p.force = {Eigen::Vector3d(0.0, -1.0, 0.0)};  // gravity alone: the start is out of contact
  p.torque = {Eigen::Vector3d::Zero()};
  return state;
}

void print_line(std::int64_t step, const chuteflow::dem::Particles& p) {
  const Eigen::Vector3d x = p.position[0] - kBaseCentre;
  const Eigen::Vector3d* columns[] = {&x, &p.velocity[0], &p.angular_velocity[0], &p.force[0],
                                      &p.torque[0]};
  std::printf("%lld", static_cast<long long>(step));
  for (const Eigen::Vector3d* column : columns) {
    std::printf(" %.12e %.12e %.12e", column->x(), column->y(), column->z());
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"one sphere against one fixed base sphere, for bench/vs-liggghts/two_body.py"};
  Case c;
  app.add_option("--x", c.x, "start x - base x, in d")->capture_default_str();
  app.add_option("--y", c.y, "start y - base y, in d")->capture_default_str();
  app.add_option("--vx", c.vx, "start vx, in sqrt(g d)")->capture_default_str();
  app.add_option("--vy", c.vy, "start vy, in sqrt(g d)")->capture_default_str();
  app.add_option("--wz", c.wz, "start spin about z, in 1/tau")->capture_default_str();
  app.add_option("--steps", c.steps)->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--every", c.every, "steps between lines")->check(CLI::PositiveNumber);
  app.add_option("--steps-per-tau", c.steps_per_tau, "dt = tau / this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--damping", c.damping, "calibrated | liggghts")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    chuteflow::dem::Simulation simulation(two_body_state(c), 1, {});
    print_line(0, simulation.particles());
    for (std::int64_t done = 0; done < c.steps; done += c.every) {
      simulation.advance(c.every);
      print_line(done + c.every, simulation.particles());
    }
  } catch (const std::exception& error) {
    std::cerr << "chuteflow_two_body: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
