// The force kernels of one step (internal to the engine; see dem/simulation.h for the scheme).
//
// pair_rows evaluates the contacts of a range of rows of the half list (particle i against
// partners j > i) into per-pair slots and each row's own sums: a first pass over the entries
// drops the pairs that do not touch (clearing the history of those that just parted) and
// gathers the touching ones into a ContactBatch; the contact law then runs over the batch as
// one branch-free loop in SIMD lanes (evaluate_batch), and a last pass scatters the results into
// the slots and the row sums in list order. pair_row_rolling does the same row by row with
// rolling resistance. gather_particle adds, for one particle, its own sums, minus the slots
// where it is the partner (in the fixed order of the incoming list), its base contacts and
// gravity, then applies the closing half kick. Each slot and each particle is written by one
// thread only, and every sum runs in an order fixed by the list, so the results do not depend
// on the thread count or on how the rows are split among threads.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/contact/hertz_mindlin.h"
#include "dem/neighbor_list.h"

namespace chuteflow::dem::kernels {

/// What a pair leaves for its partner's gather, stored at the pair's position in the partner's
/// incoming list: the force on i and n x force (the lever arm of
/// each side is -r n, so the torques are -r_i (n x F) on i and -r_j (n x F) on j).
struct SlotForce {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();
};

/// Each particle's sums over its own row of the half list.
struct PerParticleSums {
  std::vector<Eigen::Vector3d> force;
  std::vector<Eigen::Vector3d> lever;
  std::vector<Eigen::Vector3d> rolling;  // only with rolling friction

  void resize(std::size_t n, bool with_rolling) {
    force.resize(n);
    lever.resize(n);
    rolling.resize(with_rolling ? n : 0);
  }
};

/// Touching pairs gathered for the contact law, one array per component so that the law runs in
/// SIMD lanes. Filled by pair_rows, evaluated by evaluate_batch, scattered by pair_rows.
struct ContactBatch {
  static constexpr int kCapacity = 128;
  int count = 0;
  // in: the branch x_i - x_j (+ shift), its squared length, R_i + R_j, R_i R_j, the masses,
  // v_i - v_j, R_i w_i + R_j w_j and the tangential spring (updated in place)
  alignas(64) double branch_x[kCapacity], branch_y[kCapacity], branch_z[kCapacity];
  alignas(64) double distance_sq[kCapacity], radius_sum[kCapacity], radius_product[kCapacity];
  alignas(64) double mass_i[kCapacity], mass_j[kCapacity];
  alignas(64) double dv_x[kCapacity], dv_y[kCapacity], dv_z[kCapacity];
  alignas(64) double spin_x[kCapacity], spin_y[kCapacity], spin_z[kCapacity];
  alignas(64) double spring_x[kCapacity], spring_y[kCapacity], spring_z[kCapacity];
  // out: force on i, n x force, overlap
  alignas(64) double force_x[kCapacity], force_y[kCapacity], force_z[kCapacity];
  alignas(64) double lever_x[kCapacity], lever_y[kCapacity], lever_z[kCapacity];
  alignas(64) double overlap[kCapacity];
  // where each contact goes: its slot k, its row i; its partner j
  std::int32_t slot[kCapacity];
  std::int32_t row[kCapacity];
  std::int32_t partner[kCapacity];
};

/// Runs the contact law (no rolling resistance) over the batch's contacts. Compiled for AVX2
/// and for baseline x86-64, picked at load time; both give the same bits (no fused multiply-add,
/// and +, -, *, / and sqrt are correctly rounded in any width).
void evaluate_batch(const contact::HertzMindlin& law, double dt, ContactBatch& batch);

/// One thread's share of a step's diagnostics; shares combine in any order (max, sum, or).
struct StepTally {
  double max_overlap = 0.0;
  std::int64_t large_overlaps = 0;   // contact evaluations above the warning overlap
  double max_kinetic_energy = 0.0;   // of one particle, translational
  double max_displacement_sq = 0.0;  // from the list's reference positions, after the drift
  bool non_finite = false;

  void combine(const StepTally& other) {
    max_overlap = std::max(max_overlap, other.max_overlap);
    large_overlaps += other.large_overlaps;
    max_kinetic_energy = std::max(max_kinetic_energy, other.max_kinetic_energy);
    max_displacement_sq = std::max(max_displacement_sq, other.max_displacement_sq);
    non_finite = non_finite || other.non_finite;
  }
};

struct PairKernel {
  const Eigen::Vector3d* x;
  const Eigen::Vector3d* v;
  const Eigen::Vector3d* w;
  const double* radius;
  const double* mass;
  const std::int32_t* row_start;
  const std::int32_t* partner;
  const std::uint8_t* image;
  const std::int32_t* incoming_index;
  Eigen::Vector3d* spring;
  SlotForce* slot;           // indexed by incoming position
  Eigen::Vector3d* rolling;  // indexed by incoming position
  std::uint8_t* touching;
  const contact::HertzMindlin* law;
  const ImageShifts* shifts;
  double dt;
  double warn_overlap;
};

struct GatherKernel {
  Eigen::Vector3d* x;
  const Eigen::Vector3d* reference;  // positions the list was built at
  Eigen::Vector3d* v;
  Eigen::Vector3d* w;
  Eigen::Vector3d* f;
  Eigen::Vector3d* t;
  const double* radius;
  const double* mass;
  const double* inverse_mass;
  const double* inverse_inertia;
  const PerParticleSums* row_sums;
  const std::int32_t* incoming_start;
  const SlotForce* slot;           // indexed by incoming position
  const Eigen::Vector3d* rolling;  // indexed by incoming position
  const std::int32_t* base_start;
  const std::int32_t* base_partner;
  const std::uint8_t* base_image;
  const Eigen::Vector3d* base_position;
  Eigen::Vector3d* base_spring;
  Eigen::Vector3d* base_force;
  std::uint8_t* base_touching;
  const contact::HertzMindlin* law;
  const ImageShifts* shifts;
  Eigen::Vector3d gravity;
  double base_radius;
  double dt;
  double warn_overlap;
};

using Law = contact::HertzMindlin;

/// A pair that does not touch: if it just parted, its history goes with it.
inline void end_contact(const PairKernel& kernel, std::int32_t k, bool with_rolling) {
  if (!kernel.touching[k]) return;
  kernel.touching[k] = 0;
  kernel.spring[k].setZero();
  kernel.slot[kernel.incoming_index[k]] = SlotForce{};
  if (with_rolling) kernel.rolling[kernel.incoming_index[k]].setZero();
}

/// Writes the batch's results to the slots and adds them to their rows' sums, in list order.
inline void scatter_batch(const PairKernel& kernel, const ContactBatch& batch,
                          PerParticleSums& row_sums, StepTally& tally) {
  for (int c = 0; c < batch.count; ++c) {
    const std::int32_t k = batch.slot[c];
    const std::int32_t i = batch.row[c];
    const Eigen::Vector3d force(batch.force_x[c], batch.force_y[c], batch.force_z[c]);
    const Eigen::Vector3d lever(batch.lever_x[c], batch.lever_y[c], batch.lever_z[c]);
    kernel.spring[k] = Eigen::Vector3d(batch.spring_x[c], batch.spring_y[c], batch.spring_z[c]);
    SlotForce& slot = kernel.slot[kernel.incoming_index[k]];
    slot.force = force;
    slot.lever = lever;
    row_sums.force[i] += force;
    row_sums.lever[i] += lever;
    kernel.touching[k] = 1;
    tally.max_overlap = std::max(tally.max_overlap, batch.overlap[c]);
    tally.large_overlaps += batch.overlap[c] > kernel.warn_overlap ? 1 : 0;
  }
}

/// Evaluates and scatters the batch, then empties it.
inline void flush_batch(const PairKernel& kernel, ContactBatch& batch, PerParticleSums& row_sums,
                        StepTally& tally) {
  evaluate_batch(*kernel.law, kernel.dt, batch);
  scatter_batch(kernel, batch, row_sums, tally);
  batch.count = 0;
}

/// Rows [begin, end) without rolling resistance; `batch` is scratch space. Whether a listed
/// pair touches is close to a coin toss, so the entries are compacted without a branch: each
/// is written at the batch's end, which advances only for a touching pair. The touching ones
/// then get the rest of their data.
[[gnu::flatten]] inline void pair_rows(const PairKernel& kernel, std::int64_t begin,
                                       std::int64_t end, PerParticleSums& row_sums,
                                       ContactBatch& batch, StepTally& tally) {
  batch.count = 0;
  for (std::int64_t i = begin; i < end; ++i) {
    const Eigen::Vector3d x_i = kernel.x[i];
    const Eigen::Vector3d v_i = kernel.v[i];
    const Eigen::Vector3d w_i = kernel.w[i];
    const double r_i = kernel.radius[i];
    const double m_i = kernel.mass[i];
    row_sums.force[i].setZero();
    row_sums.lever[i].setZero();
    const std::int32_t row_end = kernel.row_start[i + 1];
    for (std::int32_t chunk = kernel.row_start[i]; chunk < row_end;
         chunk += ContactBatch::kCapacity) {
      const std::int32_t chunk_end = std::min(row_end, chunk + ContactBatch::kCapacity);
      if (batch.count + (chunk_end - chunk) > ContactBatch::kCapacity) {
        flush_batch(kernel, batch, row_sums, tally);
      }
      const int first = batch.count;
      int count = first;
      for (std::int32_t k = chunk; k < chunk_end; ++k) {
        const std::int32_t j = kernel.partner[k];
        const Eigen::Vector3d branch = x_i - kernel.x[j] + (*kernel.shifts)[kernel.image[k]];
        const double distance_sq = branch.squaredNorm();
        const double r_j = kernel.radius[j];
        const double r_sum = r_i + r_j;
        const bool touch = distance_sq < r_sum * r_sum;
        // A contact that just ended (rare, so predictable): its history goes with it.
        if (!touch & (kernel.touching[k] != 0)) end_contact(kernel, k, false);
        batch.branch_x[count] = branch.x();
        batch.branch_y[count] = branch.y();
        batch.branch_z[count] = branch.z();
        batch.distance_sq[count] = distance_sq;
        batch.radius_sum[count] = r_sum;
        batch.radius_product[count] = r_i * r_j;
        batch.slot[count] = k;
        batch.partner[count] = j;
        count += touch ? 1 : 0;
      }
      for (int c = first; c < count; ++c) {
        const std::int32_t j = batch.partner[c];
        const std::int32_t k = batch.slot[c];
        const double r_j = kernel.radius[j];
        batch.mass_i[c] = m_i;
        batch.mass_j[c] = kernel.mass[j];
        const Eigen::Vector3d dv = v_i - kernel.v[j];
        const Eigen::Vector3d spin = r_i * w_i + r_j * kernel.w[j];
        batch.dv_x[c] = dv.x();
        batch.dv_y[c] = dv.y();
        batch.dv_z[c] = dv.z();
        batch.spin_x[c] = spin.x();
        batch.spin_y[c] = spin.y();
        batch.spin_z[c] = spin.z();
        const Eigen::Vector3d& spring = kernel.spring[k];
        batch.spring_x[c] = spring.x();
        batch.spring_y[c] = spring.y();
        batch.spring_z[c] = spring.z();
        batch.row[c] = static_cast<std::int32_t>(i);
      }
      batch.count = count;
    }
  }
  flush_batch(kernel, batch, row_sums, tally);
}

/// Row i with rolling resistance, one contact at a time.
[[gnu::flatten]] inline void pair_row_rolling(const PairKernel& kernel, std::int64_t i,
                                              PerParticleSums& row_sums, StepTally& tally) {
  const Eigen::Vector3d x_i = kernel.x[i];
  const Eigen::Vector3d v_i = kernel.v[i];
  const Eigen::Vector3d w_i = kernel.w[i];
  const double r_i = kernel.radius[i];
  const double m_i = kernel.mass[i];
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();
  Eigen::Vector3d rolling = Eigen::Vector3d::Zero();
  for (std::int32_t k = kernel.row_start[i]; k < kernel.row_start[i + 1]; ++k) {
    const std::int32_t j = kernel.partner[k];
    const Eigen::Vector3d branch = x_i - kernel.x[j] + (*kernel.shifts)[kernel.image[k]];
    const double distance_sq = branch.squaredNorm();
    const double r_j = kernel.radius[j];
    const double r_sum = r_i + r_j;
    if (distance_sq >= r_sum * r_sum) {
      end_contact(kernel, k, true);
      continue;
    }
    const double distance = std::sqrt(distance_sq);
    const double overlap = r_sum - distance;
    const Eigen::Vector3d normal = branch * (1.0 / distance);
    const Eigen::Vector3d relative_velocity =
        v_i - kernel.v[j] - (r_i * w_i + r_j * kernel.w[j]).cross(normal);
    const Law::Pair pair{r_i * r_j / r_sum, m_i * kernel.mass[j] / (m_i + kernel.mass[j])};
    const Law::Result result = kernel.law->evaluate(
        pair, Law::Geometry{overlap, normal}, Law::Motion{relative_velocity, w_i - kernel.w[j]},
        kernel.dt, kernel.spring[k]);
    const Eigen::Vector3d pair_lever = normal.cross(result.force_on_i);
    const std::int32_t incoming = kernel.incoming_index[k];
    kernel.slot[incoming].force = result.force_on_i;
    kernel.slot[incoming].lever = pair_lever;
    kernel.rolling[incoming] = result.rolling_torque_on_i;
    force += result.force_on_i;
    lever += pair_lever;
    rolling += result.rolling_torque_on_i;
    kernel.touching[k] = 1;
    tally.max_overlap = std::max(tally.max_overlap, overlap);
    tally.large_overlaps += overlap > kernel.warn_overlap ? 1 : 0;
  }
  row_sums.force[i] = force;
  row_sums.lever[i] = lever;
  row_sums.rolling[i] = rolling;
}

/// The opening half kick and the drift of a step, v += dt/2 F/m, w += dt/2 T/I, x += dt v, and
/// the displacement since the list was built.
inline void kick_drift(const GatherKernel& kernel, std::int64_t i, StepTally& tally) {
  const double half_dt = 0.5 * kernel.dt;
  kernel.v[i] += (half_dt * kernel.inverse_mass[i]) * kernel.f[i];
  kernel.w[i] += (half_dt * kernel.inverse_inertia[i]) * kernel.t[i];
  kernel.x[i] += kernel.dt * kernel.v[i];
  tally.max_displacement_sq =
      std::max(tally.max_displacement_sq, (kernel.x[i] - kernel.reference[i]).squaredNorm());
}

template <bool kRolling>
[[gnu::flatten]] inline void gather_particle(const GatherKernel& kernel, std::int64_t i,
                                             bool open_next_step, StepTally& tally) {
  const double r_i = kernel.radius[i];
  const double m_i = kernel.mass[i];
  Eigen::Vector3d force = m_i * kernel.gravity + kernel.row_sums->force[i];
  Eigen::Vector3d lever_sum = kernel.row_sums->lever[i];
  Eigen::Vector3d rolling_sum = Eigen::Vector3d::Zero();
  if constexpr (kRolling) rolling_sum = kernel.row_sums->rolling[i];
  // Slots are zero while not touching, so every incoming slot is added: no branch. They are
  // stored in incoming order, so this reads them sequentially.
  for (std::int32_t s = kernel.incoming_start[i]; s < kernel.incoming_start[i + 1]; ++s) {
    force -= kernel.slot[s].force;
    lever_sum += kernel.slot[s].lever;  // (r_j n) x (-F) = -r_j (n x F): same sign as for i
    if constexpr (kRolling) rolling_sum -= kernel.rolling[s];
  }
  const Eigen::Vector3d x_i = kernel.x[i];
  const Eigen::Vector3d v_i = kernel.v[i];
  const Eigen::Vector3d w_i = kernel.w[i];
  const double base_radius = kernel.base_radius;
  for (std::int32_t k = kernel.base_start[i]; k < kernel.base_start[i + 1]; ++k) {
    const Eigen::Vector3d branch =
        x_i - kernel.base_position[kernel.base_partner[k]] + (*kernel.shifts)[kernel.base_image[k]];
    const double distance_sq = branch.squaredNorm();
    const double r_sum = r_i + base_radius;
    if (distance_sq >= r_sum * r_sum) {
      if (kernel.base_touching[k]) {
        kernel.base_touching[k] = 0;
        kernel.base_spring[k].setZero();
        kernel.base_force[k].setZero();
      }
      continue;
    }
    const double distance = std::sqrt(distance_sq);
    const double overlap = r_sum - distance;
    const Eigen::Vector3d normal = branch * (1.0 / distance);
    const Eigen::Vector3d relative_velocity = v_i - (r_i * w_i).cross(normal);
    const Law::Pair pair{r_i * base_radius / r_sum, m_i};
    const Law::Result result =
        kernel.law->evaluate(pair, Law::Geometry{overlap, normal},
                             Law::Motion{relative_velocity, w_i}, kernel.dt, kernel.base_spring[k]);
    kernel.base_force[k] = result.force_on_i;
    kernel.base_touching[k] = 1;
    force += result.force_on_i;
    lever_sum += normal.cross(result.force_on_i);
    if constexpr (kRolling) rolling_sum += result.rolling_torque_on_i;
    tally.max_overlap = std::max(tally.max_overlap, overlap);
    tally.large_overlaps += overlap > kernel.warn_overlap ? 1 : 0;
  }
  Eigen::Vector3d torque = -r_i * lever_sum;
  if constexpr (kRolling) torque += rolling_sum;
  kernel.f[i] = force;
  kernel.t[i] = torque;
  const double half_dt = 0.5 * kernel.dt;
  const Eigen::Vector3d v_new = v_i + (half_dt * kernel.inverse_mass[i]) * force;
  const Eigen::Vector3d w_new = w_i + (half_dt * kernel.inverse_inertia[i]) * torque;
  kernel.v[i] = v_new;
  kernel.w[i] = w_new;
  const double speed_sq = v_new.squaredNorm();
  tally.non_finite = tally.non_finite || !std::isfinite(speed_sq + w_new.squaredNorm());
  tally.max_kinetic_energy = std::max(tally.max_kinetic_energy, 0.5 * m_i * speed_sq);
  // The next step's opening kick and drift, the same operations as kick_drift's: the particle
  // is not read by any other gather, and the next pair pass waits for all of them.
  if (open_next_step) kick_drift(kernel, i, tally);
}

}  // namespace chuteflow::dem::kernels
