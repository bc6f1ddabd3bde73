#include "dem/simulation.h"

#include <Eigen/Geometry>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <utility>

#include "dem/errors.h"
#include "dem/force_kernel.h"
#include "dem/relative_motion.h"
#include "dem/row_balance.h"
#include "dem/step_barrier.h"
#include "dem/time_step.h"

namespace chuteflow::dem {
namespace {

template <class T>
void permute(std::vector<T>& values, const std::vector<std::int32_t>& order) {
  std::vector<T> permuted(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) permuted[k] = values[order[k]];
  values = std::move(permuted);
}

bool contact_less(const Contact& a, const Contact& b) {
  return a.id != b.id ? a.id < b.id : a.partner < b.partner;
}

/// The stored contact of (id, partner), or nullptr.
const Contact* find_contact(const std::vector<Contact>& contacts, std::int32_t id,
                            std::int32_t partner) {
  const Contact key{id, partner, {}, {}};
  const auto it = std::lower_bound(contacts.begin(), contacts.end(), key, contact_less);
  return it != contacts.end() && it->id == id && it->partner == partner ? &*it : nullptr;
}

constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

Eigen::Vector3d gravity_vector(double theta_rad) {
  return Eigen::Vector3d(std::sin(theta_rad), -std::cos(theta_rad), 0.0);
}

Simulation::Simulation(State state, int threads, const InstabilityLimits& limits)
    : state_(std::move(state)),
      threads_(std::max(1, threads)),
      limits_(limits),
      law_(state_.scene.contact.law_params()),
      stability_(state_.scene, state_.dt, limits),
      shifts_(PeriodicBox{state_.scene.box_x, state_.scene.box_z}),
      gravity_(gravity_vector(state_.theta_rad)) {
  for (std::size_t b = 0; b < state_.base_position.size(); ++b) {
    const double y = state_.base_position[b].y();
    base_low_ = b == 0 ? y : std::min(base_low_, y);
    base_high_ = b == 0 ? y : std::max(base_high_, y);
  }
  std::vector<Contact> contacts = std::move(state_.contacts);
  state_.contacts.clear();
  const std::size_t n = state_.particles.size();
  if (state_.list_reference_position.size() == n && n > 0) {
    build_list();  // as it was built, from the recorded positions, in the stored order
  } else {
    reorder();
    build_list();
  }
  import_contacts(contacts);
  energy_speed_ = energy_speed();
}

std::vector<std::int32_t> Simulation::reorder() {
  Particles& p = state_.particles;
  const PeriodicBox box{state_.scene.box_x, state_.scene.box_z};
  for (auto& x : p.position) {
    x.x() = wrap_periodic(x.x(), box.x);
    x.z() = wrap_periodic(x.z(), box.z);
  }
  const double cell = state_.scene.max_diameter() + state_.scene.neighbor.skin;
  const std::vector<std::int32_t> order = layered_morton_order(p.position, p.id, box, cell);
  permute(p.id, order);
  permute(p.position, order);
  permute(p.velocity, order);
  permute(p.angular_velocity, order);
  permute(p.force, order);
  permute(p.torque, order);
  permute(p.radius, order);
  permute(p.mass, order);
  state_.list_reference_position = p.position;
  return order;
}

NeighborGeometry Simulation::list_geometry() const {
  return {PeriodicBox{state_.scene.box_x, state_.scene.box_z}, state_.scene.neighbor.skin,
          state_.base_position, state_.base_radius};
}

void Simulation::build_list() {
  adopt_list(build_neighbor_list(state_.list_reference_position, state_.particles.radius,
                                 list_geometry()));
}

void Simulation::adopt_list(NeighborList list) {
  const Particles& p = state_.particles;
  const std::size_t n = p.size();
  inverse_mass_.resize(n);
  for (std::size_t k = 0; k < n; ++k) inverse_mass_[k] = 1.0 / p.mass[k];
  list_ = std::move(list);
  // The touching flags imported next belong to earlier positions: the next pass sees every entry.
  moved_sq_.assign(n, 0.0);
  list_reach_ = ListValidity::Reach{};
  bin_by_height();
}

void Simulation::bin_by_height() {
  const Particles& p = state_.particles;
  const std::vector<Eigen::Vector3d>& at_build = state_.list_reference_position;
  const std::size_t n = p.size();
  double y_low = 0.0, y_high = 0.0, max_radius = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    y_low = i == 0 ? at_build[i].y() : std::min(y_low, at_build[i].y());
    y_high = i == 0 ? at_build[i].y() : std::max(y_high, at_build[i].y());
    max_radius = std::max(max_radius, p.radius[i]);
  }
  max_contact_ = 2.0 * max_radius;
  // The layers of the particles' order (reorder()), so that the particles of a block meet their
  // bins in ascending order. A grain thrown far up must not make the bins many: above the cap
  // all share the top bin, which keeps the bin index 1-Lipschitz in height, as the bound needs.
  constexpr double kMaxBins = 1 << 16;
  const double width = state_.scene.max_diameter() + state_.scene.neighbor.skin;
  height_bin_width_ = width;
  height_bins_ = static_cast<std::size_t>(std::min(kMaxBins, std::floor((y_high - y_low) / width) + 1));
  height_bin_.resize(n);
  base_clearance_sq_.resize(n);
  const double skin = state_.scene.neighbor.skin;
  for (std::size_t i = 0; i < n; ++i) {
    const double bin = std::floor((at_build[i].y() - y_low) / width);
    height_bin_[i] = static_cast<std::int32_t>(std::min(bin, static_cast<double>(height_bins_ - 1)));
    // Every base sphere not listed for i was at least this much farther than contact: the
    // skin, or i's height above (or depth below) the base spheres' centres less the contact
    // distance.
    const double beyond_base =
        std::max(at_build[i].y() - base_high_, base_low_ - at_build[i].y());
    const double clearance =
        state_.base_position.empty()
            ? kInfinity
            : std::max(skin, beyond_base - p.radius[i] - state_.base_radius) - kReachMargin;
    base_clearance_sq_[i] = clearance * clearance;
  }
}

void Simulation::begin_rebuild(int team) {
  unpack();
  rebuild_ = std::make_unique<PendingRebuild>();
  rebuild_->before = ContactHistory{std::move(list_),
                                    std::move(pair_),
                                    std::move(impact_speed_),
                                    std::move(touching_),
                                    std::move(base_spring_),
                                    std::move(base_force_),
                                    std::move(base_impact_speed_),
                                    std::move(base_touching_)};
  rebuild_->rows.resize(static_cast<std::size_t>(team));
  rebuild_->order = reorder();
  rebuild_->builder.emplace(state_.list_reference_position, state_.particles.radius,
                            list_geometry());
}

void Simulation::build_rows(int thread, int team) {
  const auto n = static_cast<std::int64_t>(state_.particles.size());
  rebuild_->builder->build_rows(n * thread / team, n * (thread + 1) / team,
                                rebuild_->rows[thread]);
}

void Simulation::finish_rebuild() {
  adopt_list(rebuild_->builder->assemble(rebuild_->rows));
  clear_contacts();
  carry_contacts(rebuild_->before, rebuild_->order);
  pack();
  rebuild_.reset();
  ++state_.neighbor_rebuilds;
}

void Simulation::carry_contacts(const ContactHistory& before, std::span<const std::int32_t> order) {
  const Particles& p = state_.particles;
  const NeighborList& old = before.list;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::int32_t old_i = order[i];
    for (std::int32_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k) {
      const std::int32_t j = list_.partner[k];
      const std::int32_t old_j = order[j];
      // The pair's old record is in the row of its lower old index, as the force on that one.
      const bool same_side = old_i < old_j;
      const std::int32_t row = same_side ? old_i : old_j;
      const std::int32_t partner = same_side ? old_j : old_i;
      for (std::int32_t o = old.row_start[row]; o < old.row_start[row + 1]; ++o) {
        if (old.partner[o] != partner) continue;
        if (before.touching[o]) {
          const kernels::PairRecord& record = before.pair[o];
          adopt_pair_contact(i, k, same_side ? record.spring : -record.spring,
                             same_side ? record.force : -record.force, before.impact_speed[o]);
        }
        break;
      }
    }
    for (std::int32_t k = list_.base_start[i]; k < list_.base_start[i + 1]; ++k) {
      for (std::int32_t o = old.base_start[old_i]; o < old.base_start[old_i + 1]; ++o) {
        if (old.base_partner[o] != list_.base_partner[k]) continue;
        if (before.base_touching[o]) {
          adopt_base_contact(i, k, before.base_spring[o], before.base_force[o],
                             before.base_impact_speed[o]);
        }
        break;
      }
    }
  }
}

void Simulation::adopt_pair_contact(std::size_t i, std::int32_t k, const Eigen::Vector3d& spring,
                                    const Eigen::Vector3d& force, float impact_speed) {
  const Particles& p = state_.particles;
  const std::int32_t j = list_.partner[k];
  // The lever arm and rolling torque are recomputed at the next step before any use.
  touching_[k] = 1;
  pair_[k] = kernels::PairRecord{spring, force};
  impact_speed_[k] = impact_speed;
  const Eigen::Vector3d branch = p.position[i] - p.position[j] + shifts_[list_.image[k]];
  max_overlap_ = std::max(max_overlap_, p.radius[i] + p.radius[j] - branch.norm());
}

void Simulation::adopt_base_contact(std::size_t i, std::int32_t k, const Eigen::Vector3d& spring,
                                    const Eigen::Vector3d& force, float impact_speed) {
  const Particles& p = state_.particles;
  const std::int32_t b = list_.base_partner[k];
  base_touching_[k] = 1;
  base_spring_[k] = spring;
  base_force_[k] = force;
  base_impact_speed_[k] = impact_speed;
  const Eigen::Vector3d branch =
      p.position[i] - state_.base_position[b] + shifts_[list_.base_image[k]];
  max_overlap_ = std::max(max_overlap_, p.radius[i] + state_.base_radius - branch.norm());
}

void Simulation::pack() {
  const Particles& p = state_.particles;
  sphere_.resize(p.size());
  motion_.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    sphere_[k] = {p.position[k], p.radius[k]};
    motion_[k] = {p.velocity[k], p.mass[k], p.angular_velocity[k], 1.0 / p.inertia(k)};
  }
}

void Simulation::unpack() {
  Particles& p = state_.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.position[k] = sphere_[k].position;
    p.velocity[k] = motion_[k].velocity;
    p.angular_velocity[k] = motion_[k].spin;
  }
}

std::vector<Contact> Simulation::export_contacts() const {
  const Particles& p = state_.particles;
  std::vector<Contact> contacts;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::int32_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k) {
      if (!touching_[k]) continue;
      const std::int32_t id_i = p.id[i];
      const std::int32_t id_j = p.id[list_.partner[k]];
      // Stored for the lower id; the pair is antisymmetric, so the other side is the negative.
      if (id_i < id_j) {
        contacts.push_back({id_i, id_j, pair_[k].spring, pair_[k].force, impact_speed_[k]});
      } else {
        contacts.push_back({id_j, id_i, -pair_[k].spring, -pair_[k].force, impact_speed_[k]});
      }
    }
    for (std::int32_t k = list_.base_start[i]; k < list_.base_start[i + 1]; ++k) {
      if (!base_touching_[k]) continue;
      contacts.push_back({p.id[i], -1 - list_.base_partner[k], base_spring_[k], base_force_[k],
                          base_impact_speed_[k]});
    }
  }
  std::sort(contacts.begin(), contacts.end(), contact_less);
  return contacts;
}

void Simulation::clear_contacts() {
  const std::size_t pairs = list_.pair_count();
  const std::size_t base_pairs = list_.base_pair_count();
  const bool rolling = law_.params().rolling_friction > 0.0;
  pair_.assign(pairs, kernels::PairRecord{});
  impact_speed_.assign(pairs, 0.0F);
  sums_.reset(state_.particles.size(), rolling);
  rolling_.assign(rolling ? pairs : 0, Eigen::Vector3d::Zero());
  touching_.assign(pairs, 0);
  base_spring_.assign(base_pairs, Eigen::Vector3d::Zero());
  base_force_.assign(base_pairs, Eigen::Vector3d::Zero());
  base_impact_speed_.assign(base_pairs, 0.0F);
  base_touching_.assign(base_pairs, 0);
  max_overlap_ = 0.0;
}

void Simulation::import_contacts(const std::vector<Contact>& contacts) {
  const Particles& p = state_.particles;
  clear_contacts();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::int32_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k) {
      const std::int32_t j = list_.partner[k];
      const bool forward = p.id[i] < p.id[j];
      const Contact* stored = forward ? find_contact(contacts, p.id[i], p.id[j])
                                      : find_contact(contacts, p.id[j], p.id[i]);
      if (stored == nullptr) continue;
      adopt_pair_contact(i, k, forward ? stored->spring : -stored->spring,
                         forward ? stored->force : -stored->force, stored->impact_speed);
    }
    for (std::int32_t k = list_.base_start[i]; k < list_.base_start[i + 1]; ++k) {
      const Contact* stored = find_contact(contacts, p.id[i], -1 - list_.base_partner[k]);
      if (stored != nullptr) {
        adopt_base_contact(i, k, stored->spring, stored->force, stored->impact_speed);
      }
    }
  }
}

State Simulation::state() const {
  State copy = state_;
  copy.contacts = export_contacts();
  return copy;
}

std::size_t Simulation::touching_pairs() const {
  return static_cast<std::size_t>(std::count(touching_.begin(), touching_.end(), 1) +
                                  std::count(base_touching_.begin(), base_touching_.end(), 1));
}

void Simulation::set_theta(double theta_rad) {
  const Eigen::Vector3d change = gravity_vector(theta_rad) - gravity_;
  Particles& p = state_.particles;
  for (std::size_t k = 0; k < p.size(); ++k) p.force[k] += p.mass[k] * change;
  gravity_ = gravity_vector(theta_rad);
  state_.theta_rad = theta_rad;
}

void Simulation::set_time_step(double dt, double impact_speed) {
  state_.time_origin = state_.time();
  state_.step_origin = state_.step;
  state_.dt = dt;
  state_.time_steps.push_back({state_.step, state_.time_origin, dt, impact_speed});
  state_.recent_impact_speed = 0.0;
  stability_ = StabilityCheck(state_.scene, dt, limits_);
}

void Simulation::advance(std::int64_t steps) {
  if (steps <= 0) return;
  const ContactStatistics before = state_.contact_statistics;
  const std::int64_t first_step = state_.step;
  run(steps);
  IntervalFigures interval;
  interval.duration = static_cast<double>(state_.step - first_step) * state_.dt;
  interval.energy_speed_start = energy_speed_;
  energy_speed_ = energy_speed();
  interval.energy_speed_end = energy_speed_;
  interval.collisions = state_.contact_statistics.collisions - before.collisions;
  interval.gaining_collisions =
      state_.contact_statistics.gaining_collisions - before.gaining_collisions;
  if (const std::optional<std::string> cause = stability_.interval_cause(interval)) {
    throw_unstable(*cause);
  }
}

double Simulation::energy_speed() const {
  const Particles& p = state_.particles;
  double energy = 0.0;
  double mass = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    energy += 0.5 * p.mass[k] * p.velocity[k].squaredNorm() +
              0.5 * p.inertia(k) * p.angular_velocity[k].squaredNorm();
    mass += p.mass[k];
  }
  // U = (2/5) (4/3) E* sqrt(R*) delta^{5/2} per contact, the integral of the Hertz force.
  const double hertz = (8.0 / 15.0) * law_.effective_young_modulus();
  const auto add_elastic = [&](double overlap, double r_eff) {
    if (overlap > 0.0) energy += hertz * std::sqrt(r_eff) * std::pow(overlap, 2.5);
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::int32_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k) {
      if (!touching_[k]) continue;
      const std::int32_t j = list_.partner[k];
      const double distance = (p.position[i] - p.position[j] + shifts_[list_.image[k]]).norm();
      add_elastic(p.radius[i] + p.radius[j] - distance,
                  p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]));
    }
    for (std::int32_t k = list_.base_start[i]; k < list_.base_start[i + 1]; ++k) {
      if (!base_touching_[k]) continue;
      const double distance =
          (p.position[i] - state_.base_position[list_.base_partner[k]] +
           shifts_[list_.base_image[k]])
              .norm();
      const double r_b = state_.base_radius;
      add_elastic(p.radius[i] + r_b - distance, p.radius[i] * r_b / (p.radius[i] + r_b));
    }
  }
  return mass > 0.0 ? std::sqrt(2.0 * energy / mass) : 0.0;
}

void Simulation::tally_contacts(const kernels::StepTally& step) {
  ContactStatistics& run = state_.contact_statistics;
  run.contact_steps += step.contact_steps;
  run.above_5_percent += step.above_5_percent;
  run.above_10_percent += step.above_10_percent;
  run.max_overlap = std::max(run.max_overlap, step.max_overlap);
  run.max_impact_speed = std::max(run.max_impact_speed, step.max_impact_speed);
  state_.recent_impact_speed = std::max(state_.recent_impact_speed, step.max_impact_speed);
  run.collisions += step.collisions;
  run.gaining_collisions += step.gaining_collisions;
}

kernels::PairKernel Simulation::pair_kernel() {
  return {.sphere = sphere_.data(),
          .motion = motion_.data(),
          .row_start = list_.row_start.data(),
          .partner = list_.partner.data(),
          .image = list_.image.data(),
          .gap = list_.gap.data(),
          .moved_sq = moved_sq_.data(),
          .reach = kInfinity,
          .height_bin = height_bin_.data(),
          .relative_reach = kInfinity,
          .pair = pair_.data(),
          .impact_speed = impact_speed_.data(),
          .rolling = rolling_.data(),
          .touching = touching_.data(),
          .sums = &sums_,
          .law = &law_,
          .shifts = &shifts_,
          .dt = state_.dt,
          .warn_overlap = limits_.warn_overlap_fraction};
}

kernels::GatherKernel Simulation::gather_kernel() {
  Particles& p = state_.particles;
  return {.sphere = sphere_.data(),
          .motion = motion_.data(),
          .reference = state_.list_reference_position.data(),
          .moved_sq = moved_sq_.data(),
          .height_bin = height_bin_.data(),
          .base_clearance_sq = base_clearance_sq_.data(),
          .f = p.force.data(),
          .t = p.torque.data(),
          .inverse_mass = inverse_mass_.data(),
          .sums = &sums_,
          .rolling = rolling_.data(),
          .base_start = list_.base_start.data(),
          .base_partner = list_.base_partner.data(),
          .base_image = list_.base_image.data(),
          .base_position = state_.base_position.data(),
          .base_spring = base_spring_.data(),
          .base_force = base_force_.data(),
          .base_impact_speed = base_impact_speed_.data(),
          .base_touching = base_touching_.data(),
          .law = &law_,
          .shifts = &shifts_,
          .gravity = gravity_,
          .base_radius = state_.base_radius,
          .dt = state_.dt,
          .warn_overlap = limits_.warn_overlap_fraction};
}

namespace {

/// A thread's share of the step, on its own cache line.
struct alignas(64) TallyShare {
  kernels::StepTally tally;
  DisplacementBins bins;      // of the thread's particles at the last drift
  std::vector<double> bin_moved_sq;  // per height bin, the largest moved_sq of its particles
  double busy_seconds = 0.0;  // in the pair passes and gathers since the start of advance()
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The threads' shares of a step, twice: a step's gather writes one while threads that are
/// behind may still read the other, the previous step's (no barrier between a thread's gather
/// and the next step's, see PassProgress).
class TallyShares {
 public:
  explicit TallyShares(int threads) : threads_(threads), share_(2 * static_cast<std::size_t>(threads)) {}
  /// The shares written by the gather of step s (0-based; the opening kick and drift: s = -1).
  TallyShare& of_step(std::int64_t s, int thread) {
    return share_[static_cast<std::size_t>((s + 1) % 2 * threads_ + thread)];
  }

  kernels::StepTally total(std::int64_t s, int team) {
    kernels::StepTally sum;
    for (int t = 0; t < team; ++t) sum.combine(of_step(s, t).tally);
    return sum;
  }
  /// Per height bin b, sqrt of the largest moved_sq in bins b - 1 .. b + 1 after that drift, +
  /// kReachMargin: what a listed partner of a particle in bin b has moved at most.
  void near_reach(std::int64_t s, int team, std::vector<double>& reach) {
    const std::size_t bins = of_step(s, 0).bin_moved_sq.size();
    reach.assign(bins, 0.0);
    for (int t = 0; t < team; ++t) {
      const std::vector<double>& moved = of_step(s, t).bin_moved_sq;
      for (std::size_t b = 0; b < bins; ++b) reach[b] = std::max(reach[b], moved[b]);
    }
    double below = 0.0;
    for (std::size_t b = 0; b < bins; ++b) {
      const double here = reach[b];
      const double above = b + 1 < bins ? reach[b + 1] : 0.0;
      reach[b] = std::sqrt(std::max({below, here, above})) + kReachMargin;
      below = here;
    }
  }
  /// The relative motion of all particles at that drift; `all` is the thread's scratch.
  RelativeMotion relative_motion(std::int64_t s, int team, DisplacementBins& all) {
    all = of_step(s, 0).bins;
    for (int t = 1; t < team; ++t) all.combine(of_step(s, t).bins);
    return all.motion(kReachMargin);
  }

 private:
  std::int64_t threads_;
  std::vector<TallyShare> share_;
};

}  // namespace

/// What the threads of one run() share: the step barrier and the passes' progress, the shares
/// of each step, the outboxes, a rebuild's errors, and what thread 0 reports back.
struct Simulation::StepTeam {
  explicit StepTeam(int threads)
      : shares(threads),
        rebuild_errors(static_cast<std::size_t>(threads)),
        outboxes(static_cast<std::size_t>(threads)) {}
  bool rebuild_failed() const {
    return std::any_of(rebuild_errors.begin(), rebuild_errors.end(),
                       [](const std::exception_ptr& e) { return e != nullptr; });
  }

  TallyShares shares;
  std::optional<StepBarrier> sync;
  std::optional<PassProgress> passes;
  // Per thread, an exception from its part of a rebuild (the simulation is then unusable).
  std::vector<std::exception_ptr> rebuild_errors;
  // Per thread, the touching cross pairs of its last pass, for the later blocks' threads.
  std::vector<kernels::CrossOutbox> outboxes;
  // Written by thread 0 only: the steps done, the last step's tally, the large overlaps, the
  // list policy's running maxima.
  std::int64_t done = 0;
  kernels::StepTally last;
  std::int64_t warnings = 0;
  ListValidity::Reach reach;
};

/// One thread's part of run(): its block of rows, its timing and scratch, its copy of the list
/// policy. Every thread computes the team's totals from the same shares after each barrier and
/// feeds its policy the same figures, so all threads take the same branches.
class Simulation::StepWorker {
 public:
  StepWorker(Simulation& simulation, StepTeam& team, int thread, int size)
      : sim_(simulation),
        team_(team),
        thread_(thread),
        size_(size),
        rolling_(simulation.law_.params().rolling_friction > 0.0),
        balance_(simulation.balance_.team() == size ? simulation.balance_ : RowBalance(size)),
        busy_before_(static_cast<std::size_t>(size), 0.0),
        busy_(static_cast<std::size_t>(size)),
        own_{static_cast<std::int64_t>(simulation.state_.particles.size()) * thread / size,
             static_cast<std::int64_t>(simulation.state_.particles.size()) * (thread + 1) / size},
        validity_(simulation.state_.scene.neighbor.skin, simulation.max_contact_,
                  simulation.state_.dt, simulation.list_reach_) {}

  /// The opening kick and drift of the thread's particles, and the team's figures after it.
  void open() {
    kernels::GatherKernel kernel = sim_.gather_kernel();
    TallyShare& share = team_.shares.of_step(-1, thread_);
    share.bin_moved_sq.assign(sim_.height_bins_, 0.0);
    kernel.bin_moved_sq = share.bin_moved_sq.data();
    kernels::StepTally opening;
    share.bins.reset(sim_.height_bins_, sim_.height_bin_width_);
    DisplacementBins::OpenBox box;
    for (std::int64_t i = own_.first; i < own_.last; ++i) {
      kernels::kick_drift(kernel, i, opening, &share.bins, box);
    }
    share.bins.flush(box);
    share.tally = opening;
    team_.sync->arrive_and_wait(spin_);
    total_ = team_.shares.total(-1, size_);
    team_.shares.near_reach(-1, size_, near_reach_);
    binned_ = true;  // the opening drift always bins
    motion_ = team_.shares.relative_motion(-1, size_, all_bins_);
  }

  /// Step s of `steps`; false when the run stops (a failed rebuild or an unstable step).
  bool step(std::int64_t s, std::int64_t steps) {
    const ListValidity::Drift drift{total_.max_displacement_sq, total_.max_drift_speed_sq,
                                    total_.base_clearance_used};
    const bool relative = validity_.relative(drift);
    if (validity_.must_bin_positions(drift, relative, binned_)) bin_positions(s);
    double now_sq = drift.max_displacement_sq;
    RelativeMotion now_motion = validity_.motion_bound(drift, binned_, motion_);
    if (validity_.may_be_incomplete(drift, relative, now_motion)) {
      if (!rebuild()) return false;
      validity_.rebuilt();  // the imported touching flags are of the positions before
      now_sq = 0.0;
      now_motion = RelativeMotion{};
    }
    const ListValidity::PassBounds bounds = validity_.pass(now_sq, now_motion);
    const kernels::RowBlock block = balance_.block(sim_.list_.row_start, thread_);
    pass(s, bounds, block);
    validity_.passed(bounds, now_sq, now_motion);
    gather(s, steps, block, validity_.bin_drift(relative, now_sq));
    return collect(s);
  }

  void close() {
    if (thread_ == 0) sim_.balance_ = balance_;
  }

 private:
  /// The drift jumped past the absolute bound unbinned: the team bins the positions as they
  /// are, the same boxes the drift would have made.
  void bin_positions(std::int64_t s) {
    DisplacementBins& bins = team_.shares.of_step(s - 1, thread_).bins;
    bins.reset(sim_.height_bins_, sim_.height_bin_width_);
    kernels::bin_displacements(sim_.gather_kernel(), own_.first, own_.last, bins);
    team_.sync->arrive_and_wait(spin_);
    motion_ = team_.shares.relative_motion(s - 1, size_, all_bins_);
    binned_ = true;
  }

  /// Thread 0 reorders the particles and bins them, the team builds the rows, thread 0 joins
  /// them and carries the contacts over; false when a part failed.
  bool rebuild() {
    const auto attempt = [&](auto&& part) {
      try {
        part();
      } catch (...) {
        team_.rebuild_errors[static_cast<std::size_t>(thread_)] = std::current_exception();
      }
    };
    if (thread_ == 0) attempt([&] { sim_.begin_rebuild(size_); });
    team_.sync->arrive_and_wait(spin_);
    if (team_.rebuild_failed()) return false;
    attempt([&] { sim_.build_rows(thread_, size_); });
    team_.sync->arrive_and_wait(spin_);
    if (thread_ == 0 && !team_.rebuild_failed()) attempt([&] { sim_.finish_rebuild(); });
    team_.sync->arrive_and_wait(spin_);
    return !team_.rebuild_failed();
  }

  /// The pair pass over the block: first the rows that list later blocks' particles (then
  /// those threads may go on), with the later records they read fetched beforehand.
  void pass(std::int64_t s, const ListValidity::PassBounds& bounds, kernels::RowBlock block) {
    // A full pass sees every entry: no bound from the partners' bins either (which, after a
    // rebuild, are also of the bins before).
    if (bounds.full) near_reach_.assign(sim_.height_bins_, kInfinity);
    const auto from = std::chrono::steady_clock::now();
    tally_ = kernels::StepTally{};
    kernels::PairKernel pairs = sim_.pair_kernel();
    pairs.reach = bounds.reach;
    pairs.near_reach = near_reach_.data();
    pairs.relative_reach = bounds.relative;
    const kernels::RowBlock listing = kernels::rows_listing_later_blocks(sim_.list_, block);
    kernels::fetch_records_beyond(pairs, sim_.list_, block.last);
    pairs.outbox = &team_.outboxes[static_cast<std::size_t>(thread_)];
    pairs.outbox->contacts.clear();  // the later threads read it before the barrier
    kernels::pair_pass(pairs, listing, block.last, rolling_, batch_, tally_);
    team_.passes->publish(thread_, static_cast<std::uint64_t>(s + 1));
    kernels::pair_pass(pairs, {block.first, listing.first}, block.last, rolling_, batch_, tally_);
    busy_seconds_ += seconds_since(from);
  }

  /// The gather drifts this block's particles and reads the cross pairs left by the blocks
  /// before it (later blocks never read this one): both wait for those blocks' rows that list
  /// this block.
  void gather(std::int64_t s, std::int64_t steps, kernels::RowBlock block, bool bin_now) {
    kernels::GatherKernel gather = sim_.gather_kernel();
    if (block.first > 0) {
      team_.passes->wait_for_earlier(thread_, static_cast<std::uint64_t>(s + 1), spin_);
    }
    const auto from = std::chrono::steady_clock::now();
    if (block.first > 0) {
      kernels::cross_pass(gather, block, rolling_,
                          std::span(team_.outboxes).first(static_cast<std::size_t>(thread_)));
    }
    TallyShare& share = team_.shares.of_step(s, thread_);
    share.bin_moved_sq.assign(sim_.height_bins_, 0.0);
    gather.bin_moved_sq = share.bin_moved_sq.data();
    share.bins.reset(sim_.height_bins_, sim_.height_bin_width_);
    DisplacementBins* bins = bin_now ? &share.bins : nullptr;
    kernels::gather_sweep(gather, block, rolling_, s + 1 < steps, tally_, bins);
    busy_seconds_ += seconds_since(from);
    share.tally = tally_;
    share.busy_seconds = busy_seconds_;
    bin_now_ = bin_now;
  }

  /// After the step's barrier: the team's totals, the balance of the rows, thread 0's records;
  /// false when the step is unstable.
  bool collect(std::int64_t s) {
    team_.sync->arrive_and_wait(spin_);
    total_ = team_.shares.total(s, size_);
    team_.shares.near_reach(s, size_, near_reach_);
    binned_ = bin_now_;
    if (binned_) motion_ = team_.shares.relative_motion(s, size_, all_bins_);
    if ((sim_.state_.step + s + 1) % RowBalance::kInterval == 0) {
      // Every thread updates its own copy from the same times, so all copies agree.
      for (int t = 0; t < size_; ++t) {
        const double seconds = team_.shares.of_step(s, t).busy_seconds;
        busy_[static_cast<std::size_t>(t)] = seconds - busy_before_[static_cast<std::size_t>(t)];
        busy_before_[static_cast<std::size_t>(t)] = seconds;
      }
      balance_.update(busy_);
    }
    large_overlaps_ += total_.large_overlaps;
    if (thread_ == 0) {
      sim_.tally_contacts(total_);
      team_.done = s + 1;
      team_.last = total_;
      team_.warnings = large_overlaps_;
      team_.reach = validity_.reach();
    }
    return !sim_.stability_.failed(total_);
  }

  Simulation& sim_;
  StepTeam& team_;
  int thread_;
  int size_;
  bool rolling_;  // the kernels' rolling-resistance variant
  RowBalance balance_;
  SpinBudget spin_;
  // Every thread's busy time at the last balance update, and over the interval since.
  std::vector<double> busy_before_;
  std::vector<double> busy_;
  double busy_seconds_ = 0.0;  // this thread's
  kernels::RowBlock own_;      // the thread's particles for the kicks and drifts
  ListValidity validity_;
  kernels::ContactBatch batch_;
  kernels::StepTally tally_;    // this thread's, of the current step
  kernels::StepTally total_;    // the team's, of the last step (or the opening drift)
  std::vector<double> near_reach_;  // TallyShares::near_reach of the last drift
  DisplacementBins all_bins_;
  // Whether the last drift binned the displacements, and the relative motion they gave.
  bool binned_ = true;
  bool bin_now_ = false;
  RelativeMotion motion_;
  std::int64_t large_overlaps_ = 0;
};

void Simulation::run(std::int64_t steps) {
  StepTeam team(threads_);
  team.reach = list_reach_;
  pack();
#pragma omp parallel num_threads(threads_)
  {
    const int size = omp_get_num_threads();
#pragma omp single
    {
      team.sync.emplace(size);
      team.passes.emplace(size);
    }
    StepWorker worker(*this, team, omp_get_thread_num(), size);
    worker.open();
    for (std::int64_t s = 0; s < steps; ++s) {
      if (!worker.step(s, steps)) break;
    }
    worker.close();
  }
  for (const std::exception_ptr& error : team.rebuild_errors) {
    if (error) std::rethrow_exception(error);
  }
  list_reach_ = team.reach;
  unpack();
  state_.step += team.done;
  state_.large_overlap_warnings += team.warnings;
  max_overlap_ = team.last.max_overlap;
  if (stability_.failed(team.last)) throw_unstable(stability_.cause(team.last));
}

void Simulation::throw_unstable(const std::string& cause) const {
  const double t_c = characteristic_contact_time(state_.scene.contact);
  throw UnstableError(
      "unstable integration at t = " + format_figure(state_.time()) + " (step " +
      std::to_string(state_.step) + "): " + cause + ". Likely cause: dt = " +
      format_figure(state_.dt) + " is too large for E = " +
      format_figure(state_.scene.contact.young_modulus) +
      ": the Hertz contact time at sqrt(g d) is t_c = " + format_figure(t_c) +
      ", so dt = t_c / " + format_figure(t_c / state_.dt) +
      "; reduce scene.time_step.dt_fraction (default 0.02, dt = t_c / 50) or the explicit "
      "scene.time_step.dt");
}

}  // namespace chuteflow::dem
