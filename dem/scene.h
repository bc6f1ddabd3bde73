// The scene and flow configs: value types read from JSON, validated field by field, and written
// back in a canonical form (every default filled in) that the pipeline hashes for run identity.
//
// All values are dimensionless in the units of dem/units.h. A Young's modulus may be given in Pa
// ("young_modulus_pa"); it is converted once, here, with the scene's reference scales, and the
// canonical form holds the dimensionless value.
//
// Scene JSON (required fields marked *; the defaults are those of the paper's scene):
//   { "box_x"*: 20, "box_z"*: 20, "particle_count"*: 8000, "polydispersity": 0.05, "seed": 1,
//     "base": { "diameter": 2, "layout": "square" | "hexagonal" | "disordered" },
//     "contact": { "young_modulus"* | "young_modulus_pa"*, "poisson_ratio": 0.3,
//                  "restitution"*, "friction"*, "damping": "calibrated" | "liggghts",
//                  "rolling_friction": 0 },
//     "reference": { "diameter_m": 1e-3, "density_kg_m3": 2500, "gravity_m_s2": 9.81 },
//     "time_step": { "dt_fraction": 0.02 } | { "dt": 3.2e-4 } |
//                  { "adaptive": { "steps_per_contact": 30, "speed_margin": 1.5, "interval": 5 } },
//     "neighbor": { "skin": 0.3 },
//     "insertion": { "height": 200, "spacing": 1.1 },
//     "settle": { "kinetic_energy_threshold": 1e-4, "max_time": 1000 } }
//
// Flow JSON:
//   { "theta_deg"*: 26, "duration"*: 500, "output_interval": 0.1, "profile_interval": 1,
//     "profile_start": 0, "snapshot": { "start": 0, "end": 0, "interval": 0 },
//     "checkpoint_interval": 0, "instability": { ... }, "threads": 1 }
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "dem/contact/hertz_mindlin.h"
#include "dem/units.h"

namespace chuteflow::dem {

enum class BaseLayout {
  kSquare,     // touching spheres on a square lattice, box_x / diameter by box_z / diameter
  kHexagonal,  // close-packed rows along x, rows stretched in z to fit box_z (see base.h)
  kDisordered, // a relaxed random packing, holes filled, centres sunk by up to a radius
};

struct BaseConfig {
  double diameter = 2.0;  // fixed base spheres, in d
  BaseLayout layout = BaseLayout::kSquare;
};

struct ContactConfig {
  double young_modulus = 0.0;  // E in m g / d^2 (from "young_modulus" or "young_modulus_pa")
  double poisson_ratio = 0.3;
  double restitution = 0.0;    // e_n
  double friction = 0.0;       // mu
  contact::DampingModel damping = contact::DampingModel::kCalibrated;
  double rolling_friction = 0.0;

  contact::HertzMindlin::Params law_params() const;
};

/// A time step that follows the impacts a flow meets (dem/time_step.h, adaptive_time_step): the
/// shortest contact at speed_margin times the fastest normal impact of the recent past (at least
/// sqrt(g d)) spans steps_per_contact steps. dt shrinks at the next output sample after a faster
/// impact, and may grow every `interval` of simulated time.
struct AdaptiveTimeStep {
  double steps_per_contact = 30.0;  // >= 30 keeps e_n within 0.5 % (docs/contact.md)
  double speed_margin = 1.5;        // on the impact speed: room for faster impacts to come
  double interval = 5.0;            // in sqrt(d/g), rounded to whole output intervals
};

/// dt is given, or dt = dt_fraction * t_c with t_c the elastic Hertz contact time of two mean
/// spheres (d = 1, m = 1) meeting at the characteristic impact speed sqrt(g d) = 1, or adaptive.
struct TimeStepConfig {
  std::optional<double> dt;    // explicit time step, in sqrt(d/g)
  double dt_fraction = 0.02;   // dt / t_c when dt is not given (t_c / 50, as LIGGGHTS users do)
  std::optional<AdaptiveTimeStep> adaptive;  // absent: a fixed dt
};

struct NeighborConfig {
  double skin = 0.3;  // Verlet skin, in d; rebuilt when a particle moved skin/2 (docs/dem.md)
};

/// Particles are inserted at the largest diameter on a jittered cubic lattice (spacing in units
/// of the largest diameter) filling layers upward from just above the base, at most `height`
/// above the base plane, then shrunk to their random diameters.
struct InsertionConfig {
  double height = 200.0;  // top of the insertion region above y = 0, in d
  double spacing = 1.1;   // lattice spacing / largest diameter, >= 1 (no overlap at insertion)
};

/// The bed counts as settled when the kinetic energy per particle (translational + rotational,
/// in m g d) falls below the threshold; settling fails after max_time.
struct SettleCriterion {
  double kinetic_energy_threshold = 1.0e-4;
  double max_time = 1000.0;
};

struct SceneConfig {
  double box_x = 0.0;
  double box_z = 0.0;
  std::int64_t particle_count = 0;
  double polydispersity = 0.05;  // diameters uniform in [1 - p, 1 + p]
  std::uint64_t seed = 1;
  BaseConfig base;
  ContactConfig contact;
  units::ReferenceScales reference;
  TimeStepConfig time_step;
  NeighborConfig neighbor;
  InsertionConfig insertion;
  SettleCriterion settle;

  double max_diameter() const { return 1.0 + polydispersity; }
  /// How many particles the insertion lattice holds.
  std::int64_t insertion_capacity() const;

  /// Throws ConfigError naming the field path ("scene.contact.restitution") and the bound.
  void validate() const;
  /// Reads and validates; rejects unknown keys, missing required fields, wrong types.
  static SceneConfig from_json(const nlohmann::json& json);
  /// The canonical form: every field, defaults filled in, E dimensionless.
  nlohmann::json to_json() const;
};

/// What stops a run as unstable besides the engine's own verdicts (dem/simulation.h: a
/// non-finite value, a time step above the stability bound of the impacts met, collisions that
/// gain energy, kinetic energy growing faster than gravity can supply), and the level of the
/// large-overlap count. A large overlap alone is an accuracy figure (State::contact_statistics),
/// not a failure; max_overlap_fraction makes it a hard stop for a study that wants one.
struct InstabilityLimits {
  std::optional<double> max_overlap_fraction;  // overlap / d that stops the run; none by default
  double warn_overlap_fraction = 0.02;  // overlap / d counted as a large-overlap warning
  double max_kinetic_energy = 1.0e6;    // translational KE of one particle, in m g d

  void validate(std::string_view path) const;
  static InstabilityLimits from_json(const nlohmann::json& json, std::string_view path);
  /// Read: "max_overlap_fraction": f stops the run at f, except f = 0.1, the default stop of
  /// former versions, which stops only with "overlap_stop": true. So the canonical form of a
  /// run without a stop stays what it was ("max_overlap_fraction": 0.1) and so do the keys of
  /// every catalogued run; a stop at 0.1 adds "overlap_stop": true. The form reads back as it was.
  nlohmann::json to_json() const;
};

/// Particle snapshots (frames with their contacts, for VTK) every `interval` for start <= t <= end;
/// interval = 0 turns them off.
struct SnapshotWindow {
  double start = 0.0;
  double end = 0.0;
  double interval = 0.0;
};

/// Physical bounds a config shares with every reader of it (the workflow, the stage options,
/// predict). Beyond them a value is a typo, not a study: E = 1e308 Pa would mean some 10^60
/// times the steps of E = 1e7 Pa, an interval of 1e308 no output at all.
inline constexpr double kMaxThetaDeg = 90.0;         // exclusive: 0 < theta < 90
inline constexpr double kMaxDuration = 1.0e6;        // t0: a simulated time or interval
inline constexpr double kMaxYoungModulusPa = 1.0e12;  // diamond is 1.2e12 Pa
inline constexpr double kMaxFriction = 10.0;          // sliding and rolling coefficients
inline constexpr int kMaxThreads = 1024;

/// The flow run. Intervals are in simulated time and are rounded to whole steps.
struct FlowConfig {
  double theta_deg = 0.0;
  double duration = 0.0;
  double output_interval = 0.1;   // time-series samples
  double profile_interval = 1.0;  // ParticleFrames with contacts, for measurement
  double profile_start = 0.0;     // first frame time
  SnapshotWindow snapshot;
  double checkpoint_interval = 0.0;  // 0: no checkpoints
  InstabilityLimits instability;
  int threads = 1;  // does not change results (bitwise identical for any count)

  double theta_rad() const;
  void validate() const;  // paths start with "flow."
  static FlowConfig from_json(const nlohmann::json& json);
  nlohmann::json to_json() const;
};

std::string_view to_string(BaseLayout layout);
std::string_view to_string(contact::DampingModel damping);

}  // namespace chuteflow::dem
