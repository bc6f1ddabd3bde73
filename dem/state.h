// The complete state of a scene between two time steps: what settle returns, flow consumes and a
// checkpoint holds. Restoring it reproduces the continuation bit for bit (docs/dem.md).
//
// Particles are stored in the engine's working order, which changes at neighbour-list rebuilds
// (horizontal layers, each along a Morton curve: dem/neighbor_list.h); `id` is each particle's stable identity 0..N-1.
// Geometry: x periodic in [0, box_x), z periodic in [0, box_z), y up, base sphere centres at
// y = 0 (dem/frame.h). Between rebuilds a position may lie up to skin/2 outside the box.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "dem/scene.h"

namespace chuteflow::dem {

struct Particles {
  std::vector<std::int32_t> id;
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Vector3d> velocity;
  std::vector<Eigen::Vector3d> angular_velocity;
  std::vector<Eigen::Vector3d> force;   // total force at the current step (velocity Verlet)
  std::vector<Eigen::Vector3d> torque;  // total torque at the current step
  std::vector<double> radius;
  std::vector<double> mass;  // rho_p (4/3) pi r^3 = (2 r)^3 in units of m

  std::size_t size() const { return id.size(); }
  /// Moment of inertia of a solid sphere, (2/5) m r^2.
  double inertia(std::size_t k) const { return 0.4 * mass[k] * radius[k] * radius[k]; }
};

/// One touching contact in a neighbour-list independent form: particle `id` against `partner`,
/// another particle's id (id < partner) or -1 - b for the fixed base sphere b. The tangential
/// spring and the total contact force are those on `id` (the partner gets minus the force).
struct Contact {
  std::int32_t id = 0;
  std::int32_t partner = 0;
  Eigen::Vector3d spring = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  float impact_speed = 0.0F;  // normal relative speed at first touch (0: unknown)
};

/// A phase's contact figures, for judging its accuracy (large overlaps are not a failure:
/// dem/stability.h). Counts are of contact evaluations, one per touching pair and step.
struct ContactStatistics {
  std::int64_t contact_steps = 0;
  std::int64_t above_5_percent = 0;   // with an overlap above 0.05 d
  std::int64_t above_10_percent = 0;  // above 0.1 d
  double max_overlap = 0.0;           // in d
  double max_impact_speed = 0.0;      // largest normal relative speed at first touch, sqrt(g d)
  std::int64_t collisions = 0;        // first touches at >= 1 sqrt(g d)
  std::int64_t gaining_collisions = 0;  // of them, separated at more than twice that speed

  double fraction_above_5_percent() const { return fraction(above_5_percent); }
  double fraction_above_10_percent() const { return fraction(above_10_percent); }

 private:
  double fraction(std::int64_t count) const {
    return contact_steps > 0 ? static_cast<double>(count) / static_cast<double>(contact_steps)
                             : 0.0;
  }
};

/// A time step taken from `step` (and `time`) on, set for the normal impact speed (the fastest
/// recent one, sqrt(g d)) by the adaptive rule (dem/time_step.h).
struct TimeStepChange {
  std::int64_t step = 0;
  double time = 0.0;
  double dt = 0.0;
  double impact_speed = 0.0;
};

enum class Phase : std::uint8_t {
  kSettled,  // settle's result; flow tilts it and starts its clock at t = 0
  kFlowing,  // a flow checkpoint; flow continues it
};

struct State {
  SceneConfig scene;
  double dt = 0.0;          // the time step in force
  Phase phase = Phase::kSettled;
  double theta_rad = 0.0;   // inclination the forces were computed for
  std::int64_t step = 0;    // steps since the start of this phase; time(): see below
  // The time and step at which dt came into force (0 and 0 for a fixed dt).
  double time_origin = 0.0;
  std::int64_t step_origin = 0;
  double layer_height = 0.0;  // settled layer height (drivers/settle.h), kept through flow
  Particles particles;
  std::vector<Eigen::Vector3d> base_position;  // fixed base sphere centres (y = 0, or below)
  double base_radius = 1.0;
  /// Positions (in working order) at which the current neighbour list was built; restoring the
  /// list from them makes a resumed run take the same rebuild decisions as the original.
  std::vector<Eigen::Vector3d> list_reference_position;
  std::vector<Contact> contacts;  // every touching pair at this step, sorted by (id, partner)
  /// Contact evaluations so far with an overlap above the warn_overlap_fraction of d.
  std::int64_t large_overlap_warnings = 0;
  std::int64_t neighbor_rebuilds = 0;
  ContactStatistics contact_statistics;  // since the start of this phase
  /// The fastest normal impact since the adaptive rule last looked (dem/drivers/flow.h).
  double recent_impact_speed = 0.0;
  /// Every time step an adaptive flow took, the first at t = 0 (empty for a fixed dt).
  std::vector<TimeStepChange> time_steps;

  double time() const { return time_origin + static_cast<double>(step - step_origin) * dt; }
};

/// Kinetic energies per particle, in m g d.
struct KineticEnergy {
  double translational = 0.0;
  double rotational = 0.0;
  double total() const { return translational + rotational; }
};
KineticEnergy kinetic_energy_per_particle(const Particles& particles);

/// Mass-weighted mean height of the flowing particles.
double centre_of_mass_height(const Particles& particles);

/// Height of the free surface: the (x, z) plane is cut into square columns of side about 2 d
/// (commensurate with the box); in each non-empty column take the highest particle top y + r;
/// the surface height is the mean of those tops.
double surface_height(const Particles& particles, double box_x, double box_z);

/// Solids fraction of the slab y_lo <= y <= y_hi: the sphere volume inside the slab (exact
/// sphere-slab intersection) divided by box_x box_z (y_hi - y_lo).
double slab_solids_fraction(const Particles& particles, double box_x, double box_z, double y_lo,
                            double y_hi);

}  // namespace chuteflow::dem
