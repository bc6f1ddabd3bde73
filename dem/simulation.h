// The integrator: velocity Verlet for translation and rotation, Hertz–Mindlin contacts on a
// Verlet half list, OpenMP over particles and pairs, bitwise deterministic for any thread count.
//
// One step (forces F(t), torques T(t) known):
//   v += dt/2 F/m,  w += dt/2 T/I,  x += dt v            (kick, drift; w needs no orientation)
//   rebuild the list if some particle moved more than skin/2 since the last build
//   each listed pair once, each thread over its block of rows: the force to both particles'
//   sums (Newton's third law), except for partners in a later block, which their own thread
//   adds after the pass from the block's outbox ("cross" pairs);
//   per particle: F = its sum + its cross pairs + base contacts + m g; T = -r_i sum n x F (lever
//   arm -r_i n: the contact point is taken at distance r from each centre along the normal),
//   then v += dt/2 F/m, w += dt/2 T/I.
// The damping force sees the half-step velocities (as in LIGGGHTS). Every particle's sum runs
// over its pairs in one fixed order for any split into blocks (dem/force_kernel.h), so the
// trajectory is independent of the thread count. A rebuild wraps positions into the box,
// reorders particles in layers along a Morton curve and carries the tangential springs over
// from the old list by the particles' old indices. The threads' blocks of rows follow their
// measured speed (dem/row_balance.h).
//
// advance() runs all its steps in one parallel region with one barrier per step, after the
// gather (which also does the next step's kick and drift with the same operations, so that
// chunking advance() changes no bit). Between pass and gather a thread waits only for the
// blocks before it, and only until their passes are done with the rows that list its
// particles (those rows come first in a pass); the first block never waits. The waits
// (dem/step_barrier.h) spin for a time adapted to the recent ones and then sleep: a thread
// whose partner is descheduled on a loaded host does not burn its CPU waiting.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "dem/contact/hertz_mindlin.h"
#include "dem/force_kernel.h"
#include "dem/list_validity.h"
#include "dem/neighbor_list.h"
#include "dem/relative_motion.h"
#include "dem/row_balance.h"
#include "dem/scene.h"
#include "dem/stability.h"
#include "dem/state.h"

namespace chuteflow::dem {

class Simulation {
 public:
  /// Takes a state from insert_particles(), settle() or a checkpoint. When the state holds the
  /// positions its neighbour list was built at, the list is rebuilt from them unchanged, so a
  /// restored run continues exactly as the original.
  Simulation(State state, int threads, const InstabilityLimits& limits);

  /// Advances `steps` time steps. Throws UnstableError on a numerical failure or a hard stop
  /// (dem/stability.h); the simulation is then unusable.
  void advance(std::int64_t steps);

  /// Changes the inclination of gravity, g = (sin theta, -cos theta, 0), for the current forces
  /// too.
  void set_theta(double theta_rad);
  /// Takes dt from the current step on, set for this normal impact speed (recorded in
  /// State::time_steps); the recent impact speed starts again from zero.
  void set_time_step(double dt, double impact_speed);
  /// The fastest normal impact since the last set_time_step() or forget_recent_impacts().
  double recent_impact_speed() const { return state_.recent_impact_speed; }
  void forget_recent_impacts() { state_.recent_impact_speed = 0.0; }

  /// A complete copy of the current state, contacts included.
  State state() const;

  const Particles& particles() const { return state_.particles; }
  std::int64_t step_count() const { return state_.step; }
  double time() const { return state_.time(); }
  double dt() const { return state_.dt; }
  /// The largest overlap of the last force evaluation, in d.
  double max_overlap() const { return max_overlap_; }
  /// The contact figures since the start of the state's phase.
  const ContactStatistics& contact_statistics() const { return state_.contact_statistics; }
  std::int64_t neighbor_rebuilds() const { return state_.neighbor_rebuilds; }
  std::size_t neighbor_pairs() const { return list_.pair_count(); }
  std::size_t touching_pairs() const;

 private:
  /// Copies the particles into the kernels' packed records, and back (advance() works on those).
  void pack();
  void unpack();
  /// The contact records of a list, by list position: what a rebuild carries over.
  struct ContactHistory {
    NeighborList list;
    std::vector<kernels::PairRecord> pair;
    std::vector<float> impact_speed;
    std::vector<std::uint8_t> touching;
    std::vector<Eigen::Vector3d> base_spring;
    std::vector<Eigen::Vector3d> base_force;
    std::vector<float> base_impact_speed;
    std::vector<std::uint8_t> base_touching;
  };

  NeighborGeometry list_geometry() const;
  /// Builds the list from the reference positions, in one thread (construction).
  void build_list();
  /// Takes a new list for the particles as they are: per-particle records for its life.
  void adopt_list(NeighborList list);
  /// A rebuild in three parts, so that the team shares the list's rows: thread 0 wraps,
  /// reorders and bins (begin), every thread builds its range of rows (build_rows), thread 0
  /// joins them and carries the contacts over (finish); barriers between the parts.
  void begin_rebuild(int team);
  void build_rows(int thread, int team);
  void finish_rebuild();
  /// Each particle's height bin and base clearance at the build (dem/relative_motion.h).
  void bin_by_height();
  /// Wraps and reorders the particles; returns the permutation (new k holds old order[k]).
  std::vector<std::int32_t> reorder();
  /// Sizes the per-pair records to the current list, all without contact.
  void clear_contacts();
  /// The touching pairs of the list before a rebuild into the current one, matched by the
  /// particles' old indices (a pair's old record sits in the row of its lower old index): no
  /// search over all contacts, the same records as going through Contact by id.
  void carry_contacts(const ContactHistory& before, std::span<const std::int32_t> order);
  /// What a rebuild holds between its parts.
  struct PendingRebuild {
    ContactHistory before;
    std::vector<std::int32_t> order;
    std::optional<NeighborListBuilder> builder;
    std::vector<ListRows> rows;  // per thread
  };
  void adopt_pair_contact(std::size_t i, std::int32_t k, const Eigen::Vector3d& spring,
                          const Eigen::Vector3d& force, float impact_speed);
  void adopt_base_contact(std::size_t i, std::int32_t k, const Eigen::Vector3d& spring,
                          const Eigen::Vector3d& force, float impact_speed);
  /// Contacts by particle id, for a State (checkpoints), and back into the current list.
  std::vector<Contact> export_contacts() const;
  void import_contacts(const std::vector<Contact>& contacts);
  /// advance()'s steps in one OpenMP region: StepWorker is a thread's part, StepTeam what the
  /// threads share (dem/simulation.cpp), ListValidity the list's policy.
  void run(std::int64_t steps);
  struct StepTeam;
  class StepWorker;
  kernels::PairKernel pair_kernel();
  kernels::GatherKernel gather_kernel();
  /// sqrt(2 (KE + U) / M), the speed of the mechanical energy (dem/stability.h).
  double energy_speed() const;
  /// The run's contact figures gain the step's (thread 0, after each step).
  void tally_contacts(const kernels::StepTally& step);
  [[noreturn]] void throw_unstable(const std::string& cause) const;

  State state_;
  int threads_;
  InstabilityLimits limits_;
  contact::HertzMindlin law_;
  StabilityCheck stability_;
  double energy_speed_ = 0.0;  // energy_speed() at the end of the last advance()
  ImageShifts shifts_;
  Eigen::Vector3d gravity_;
  double max_overlap_ = 0.0;

  std::vector<kernels::SphereRecord> sphere_;
  std::vector<kernels::MotionRecord> motion_;
  std::vector<double> inverse_mass_;
  NeighborList list_;
  std::vector<kernels::PairRecord> pair_;     // per pair: spring, force
  std::vector<float> impact_speed_;           // per pair, its normal speed at first touch
  std::vector<Eigen::Vector3d> rolling_;      // per pair, rolling torque on i (with rolling friction only)
  std::vector<std::uint8_t> touching_;        // per pair
  // The early exit of the pair pass (dem/force_kernel.h): per particle, the largest squared
  // displacement since the list's build; and the list policy's running maxima since the last
  // pass over every entry (infinite until that pass has happened for the current list).
  std::vector<double> moved_sq_;
  ListValidity::Reach list_reach_;
  // What the relative bound (dem/relative_motion.h) needs per particle from the build: the
  // height bin and the squared displacement at which an unlisted base sphere may be met; 2 r_max.
  std::vector<std::int32_t> height_bin_;
  std::vector<double> base_clearance_sq_;
  double base_low_ = 0.0;   // the lowest and highest base sphere centre
  double base_high_ = 0.0;
  std::size_t height_bins_ = 1;
  double height_bin_width_ = 1.0;
  double max_contact_ = 0.0;
  kernels::ContactSums sums_;
  RowBalance balance_;  // the threads' split of the rows, kept across advance() calls
  std::unique_ptr<PendingRebuild> rebuild_;  // only during a rebuild
  std::vector<Eigen::Vector3d> base_spring_;
  std::vector<Eigen::Vector3d> base_force_;
  std::vector<float> base_impact_speed_;
  std::vector<std::uint8_t> base_touching_;
};

/// The gravity vector for the inclination theta: (sin theta, -cos theta, 0), g = 1.
Eigen::Vector3d gravity_vector(double theta_rad);

}  // namespace chuteflow::dem
