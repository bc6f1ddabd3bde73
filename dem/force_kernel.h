// The force kernels of one step (internal to the engine; see dem/simulation.h for the scheme).
//
// Each thread owns a contiguous block of rows [first, last) of the half list (particle i against
// partners j > i). pair_rows runs over its list entries from the last to the first: a first
// pass over a row's entries drops the pairs that do not touch (clearing the history of those
// that just parted) and gathers the touching ones into a ContactBatch; the contact law then runs
// over the batch as one branch-free loop in SIMD lanes (evaluate_batch); a last pass, in the
// same order, adds each force to the sums of both particles (Newton's third law) when the
// partner is in the block, and stores it in the pair's record in any case. A partner in a later
// block ("cross" pair) is left to its own thread's gather, which adds those records after the
// pass. pair_rows_rolling does the same one contact at a time, with rolling resistance.
//
// The early exit: a row's entries are in descending build-time surface gap g (the list's
// order), so the pass meets them nearest first. Particle i has been at most D_i from where the
// list was built, every particle at most D (running maxima since the last pass over every
// entry), so a pair can touch now, or can have touched at any pass since, only if
// g < D_i + D (triangle inequality). D may be taken over i's possible partners only: those in
// i's height bin at the build and the bins next to it (a listed partner was closer than a bin
// width), which in a chute spares the slow lower rows the displacement of the surface. The
// first entry at or beyond that bound ends the row:
// it and all before it have not touched since that full pass, so their touching flags are 0
// and skipping them changes nothing, not a bit (the sums skip only zero-force pairs that
// contribute no addition). The full pass after each build and at construction makes the
// imported touching flags, which belong to the positions before, exact. A second bound holds
// as well, from the particles' relative motion (dem/relative_motion.h: a pair at build gap g
// has closed at most spread + strain (g + r_i + r_j)), and a row ends at the smaller of the
// two: once a list has lived through much mean flow, D_i + D is large but the relative motion
// is not.
// The rows of a block that list partners in later blocks are the first the pass meets, with
// those partners' records fetched beforehand (fetch_records_beyond). Once they are done
// (rows_listing_later_blocks), the later blocks' threads may go on: each adds the cross pairs
// that the earlier blocks' outboxes hold for its particles (add_cross_pairs, in descending
// list position) and then gathers (gather_block: a particle's sums, its base contacts and
// gravity, then the closing half kick, in SIMD lanes across particles).
//
// Why the results do not depend on the thread count: every particle's sum runs over its pairs
// in descending list position (its own row first, then the rows before it, nearest first). A
// thread's entries come in that order, and the cross pairs of earlier blocks come after them,
// again in descending position: the same sequence of additions for any split into blocks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "dem/contact/hertz_mindlin.h"
#include "dem/neighbor_list.h"
#include "dem/relative_motion.h"

namespace chuteflow::dem::kernels {

/// A listed pair's contact, at its position in the list: the tangential spring (the history,
/// zero while not touching) and the last force on i (the partner gets minus it; valid while
/// touching). Read and written together, so they share a record.
struct PairRecord {
  Eigen::Vector3d spring = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

// The particle data the kernels read for a partner, packed so that a partner costs one cache
// line per pass: what the touch test needs, then what the law needs for a touching pair.
struct alignas(32) SphereRecord {
  Eigen::Vector3d position;
  double radius;
};
struct alignas(64) MotionRecord {
  Eigen::Vector3d velocity;
  double mass;
  Eigen::Vector3d spin;
  double inverse_inertia;
};

/// A touching cross pair, as the pass of the rows' block leaves it for the partner's: the force
/// on i, n x F, the partner j and the pair's list position.
struct CrossContact {
  Eigen::Vector3d force;
  Eigen::Vector3d lever;
  std::int32_t partner;
  std::int32_t slot;
};

/// A block's touching cross pairs of one pass, in the pass's order (descending list position).
/// Written by the block's thread alone, read by the later blocks' threads once it has
/// published its rows listing them; dense, so that they read few cache lines of another core,
/// and none of its pair records (whose lines it would then have to take back to write them).
/// On a cache line of its own: the writer moves the vector's end at every contact it appends.
struct alignas(64) CrossOutbox {
  std::vector<CrossContact> contacts;
};

/// A particle's contact force and sum of n x F over a step, on one cache line.
struct alignas(64) ContactSum {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();
};

/// Each particle's contact sums over a step, filled by the pair pass and emptied by the gather.
struct ContactSums {
  std::vector<ContactSum> sum;
  std::vector<Eigen::Vector3d> rolling;  // only with rolling friction

  void reset(std::size_t n, bool with_rolling) {
    sum.assign(n, ContactSum{});
    rolling.assign(with_rolling ? n : 0, Eigen::Vector3d::Zero());
  }
};

/// A thread's block of rows [first, last).
struct RowBlock {
  std::int64_t first = 0;
  std::int64_t last = 0;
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
  // where each contact goes: its list position k, its row i; its partner j
  std::int32_t slot[kCapacity];
  std::int32_t row[kCapacity];
  std::int32_t partner[kCapacity];
};

/// Contact c of the batch through the law (no rolling resistance): what evaluate_batch does for
/// every contact, in SIMD lanes.
template <contact::HertzMindlin::TangentialRule kRule>
[[gnu::always_inline]] inline void evaluate_contact(const contact::HertzMindlin& law, double dt,
                                                    ContactBatch& b, int c) {
  using Law = contact::HertzMindlin;
  const double distance = std::sqrt(b.distance_sq[c]);
  const double inverse_distance = 1.0 / distance;
  const double n_x = b.branch_x[c] * inverse_distance;
  const double n_y = b.branch_y[c] * inverse_distance;
  const double n_z = b.branch_z[c] * inverse_distance;
  // v_i - v_j - (R_i w_i + R_j w_j) x n: the relative velocity of the surfaces
  const double v_x = b.dv_x[c] - (b.spin_y[c] * n_z - b.spin_z[c] * n_y);
  const double v_y = b.dv_y[c] - (b.spin_z[c] * n_x - b.spin_x[c] * n_z);
  const double v_z = b.dv_z[c] - (b.spin_x[c] * n_y - b.spin_y[c] * n_x);
  const double m_i = b.mass_i[c];
  const double m_j = b.mass_j[c];
  const double overlap = b.radius_sum[c] - distance;
  Law::Lane lane{overlap,
                 n_x,
                 n_y,
                 n_z,
                 v_x,
                 v_y,
                 v_z,
                 b.radius_product[c] / b.radius_sum[c],
                 m_i * m_j / (m_i + m_j),
                 b.spring_x[c],
                 b.spring_y[c],
                 b.spring_z[c],
                 0.0,
                 0.0,
                 0.0,
                 0.0};
  law.evaluate_lane<kRule>(lane, dt);
  b.spring_x[c] = lane.s_x;
  b.spring_y[c] = lane.s_y;
  b.spring_z[c] = lane.s_z;
  b.force_x[c] = lane.f_x;
  b.force_y[c] = lane.f_y;
  b.force_z[c] = lane.f_z;
  // n x F
  b.lever_x[c] = n_y * lane.f_z - n_z * lane.f_y;
  b.lever_y[c] = n_z * lane.f_x - n_x * lane.f_z;
  b.lever_z[c] = n_x * lane.f_y - n_y * lane.f_x;
  b.overlap[c] = overlap;
}

/// Runs the contact law (no rolling resistance) over the batch's contacts. Compiled for AVX2
/// and for baseline x86-64, picked at load time; both give the same bits (no fused multiply-add,
/// and +, -, *, / and sqrt are correctly rounded in any width).
void evaluate_batch(const contact::HertzMindlin& law, double dt, ContactBatch& batch);

/// Contacts that first touch at a normal speed of at least this (sqrt(g d)) are collisions,
/// whose rebound the contact law sets; slower first touches are enduring contacts, whose
/// separation the neighbours' forces set as much as their own.
inline constexpr double kCollisionSpeed = 1.0;
/// A collision gains energy when it separates faster than this times its impact speed (four
/// times the normal kinetic energy; the law rebounds at e_n <= 1 times it).
inline constexpr double kGainFactor = 2.0;
/// The overlaps, in d, above which contact evaluations are counted for the accuracy figures.
inline constexpr double kOverlapLevel5 = 0.05;
inline constexpr double kOverlapLevel10 = 0.10;

/// One thread's share of a step's diagnostics; shares combine in any order (max, sum, or).
struct StepTally {
  double max_overlap = 0.0;
  std::int64_t large_overlaps = 0;   // contact evaluations above the warning overlap
  std::int64_t contact_steps = 0;    // contact evaluations
  std::int64_t above_5_percent = 0;  // contact evaluations above kOverlapLevel5
  std::int64_t above_10_percent = 0;  // contact evaluations above kOverlapLevel10
  double max_impact_speed = 0.0;     // normal relative speed at first touch
  std::int64_t collisions = 0;       // first touches at kCollisionSpeed or faster
  std::int64_t gaining_collisions = 0;  // collisions ended above kGainFactor x impact speed
  double max_kinetic_energy = 0.0;   // of one particle, translational
  double max_displacement_sq = 0.0;  // from the list's reference positions, after the drift
  double max_drift_speed_sq = 0.0;   // |v|^2 of the fastest particle in the drift
  bool base_clearance_used = false;  // a particle moved as far as an unlisted base sphere was
  bool non_finite = false;

  void combine(const StepTally& other) {
    max_overlap = std::max(max_overlap, other.max_overlap);
    large_overlaps += other.large_overlaps;
    contact_steps += other.contact_steps;
    above_5_percent += other.above_5_percent;
    above_10_percent += other.above_10_percent;
    max_impact_speed = std::max(max_impact_speed, other.max_impact_speed);
    collisions += other.collisions;
    gaining_collisions += other.gaining_collisions;
    max_kinetic_energy = std::max(max_kinetic_energy, other.max_kinetic_energy);
    max_displacement_sq = std::max(max_displacement_sq, other.max_displacement_sq);
    max_drift_speed_sq = std::max(max_drift_speed_sq, other.max_drift_speed_sq);
    base_clearance_used = base_clearance_used || other.base_clearance_used;
    non_finite = non_finite || other.non_finite;
  }
};

struct PairKernel {
  const SphereRecord* sphere;
  const MotionRecord* motion;
  const std::int32_t* row_start;
  const std::int32_t* partner;
  const std::uint8_t* image;
  const float* gap;  // per pair, surface gap at the build (descending in each row)
  // per particle, D_i^2: the largest squared displacement since the list's build
  const double* moved_sq;
  double reach;  // D + a rounding margin; infinite for a pass over every entry
  // per particle, its height bin at the build; per bin, the largest D_j of the particles in it
  // and the bins next to it, + a rounding margin (a listed partner is at most one bin away)
  const std::int32_t* height_bin;
  const double* near_reach = nullptr;  // set per pass
  // the gap beyond which no pair can have touched by the relative motion (dem/relative_motion.h)
  // since the last pass over every entry, + a margin; infinite for that pass
  double relative_reach;
  PairRecord* pair;
  float* impact_speed;       // per pair, its normal speed at first touch (0: unknown)
  Eigen::Vector3d* rolling;  // per pair, rolling torque on i (kRolling only)
  CrossOutbox* outbox = nullptr;  // the thread's: the pass appends its touching cross pairs
  std::uint8_t* touching;
  ContactSums* sums;
  const contact::HertzMindlin* law;
  const ImageShifts* shifts;
  double dt;
  double warn_overlap;
};

struct GatherKernel {
  SphereRecord* sphere;
  MotionRecord* motion;
  const Eigen::Vector3d* reference;  // positions the list was built at
  double* moved_sq;                  // per particle, the largest squared displacement from there
  double* bin_moved_sq = nullptr;    // per height bin, the largest moved_sq of this thread's
  const std::int32_t* height_bin;    // per particle, its DisplacementBins bin at the build
  // per particle, the squared displacement at which it may meet a base sphere not listed
  const double* base_clearance_sq;
  Eigen::Vector3d* f;
  Eigen::Vector3d* t;
  const double* inverse_mass;
  ContactSums* sums;
  const Eigen::Vector3d* rolling;  // per pair (kRolling only)
  const std::int32_t* base_start;
  const std::int32_t* base_partner;
  const std::uint8_t* base_image;
  const Eigen::Vector3d* base_position;
  Eigen::Vector3d* base_spring;
  Eigen::Vector3d* base_force;
  float* base_impact_speed;  // per base pair, its normal speed at first touch (0: unknown)
  std::uint8_t* base_touching;
  const contact::HertzMindlin* law;
  const ImageShifts* shifts;
  Eigen::Vector3d gravity;
  double base_radius;
  double dt;
  double warn_overlap;
};

using Law = contact::HertzMindlin;

/// A contact's first touch at normal speed `impact_speed` (of approach, >= 0): kept for the
/// check at its end, and tallied.
inline float begin_collision(double impact_speed, StepTally& tally) {
  tally.max_impact_speed = std::max(tally.max_impact_speed, impact_speed);
  tally.collisions += impact_speed >= kCollisionSpeed ? 1 : 0;
  return static_cast<float>(impact_speed);
}

/// A contact's end at normal speed `separation_speed` after a first touch at `impact_speed`.
inline void end_collision(float impact_speed, double separation_speed, StepTally& tally) {
  const bool collision = impact_speed >= kCollisionSpeed;
  tally.gaining_collisions += collision && separation_speed > kGainFactor * impact_speed ? 1 : 0;
}

/// Pair k of row i, partner j at `branch`, does not touch: if it just parted, its history goes
/// with it, and its separation speed is checked against its impact speed.
inline void end_contact(const PairKernel& kernel, std::int32_t k, std::int64_t i, std::int32_t j,
                        const Eigen::Vector3d& branch, StepTally& tally) {
  if (!kernel.touching[k]) return;
  kernel.touching[k] = 0;
  kernel.pair[k].spring.setZero();
  const Eigen::Vector3d dv = kernel.motion[i].velocity - kernel.motion[j].velocity;
  end_collision(kernel.impact_speed[k], dv.dot(branch) / branch.norm(), tally);
}

/// Adds the batch's results to the sums of its rows and, within the block, of their partners,
/// in the order of the pass, and stores each in its pair's record; a partner beyond the block
/// gets its share through the outbox. Each sum is added to in memory: keeping a row's sum in
/// registers until the row changes gave the same additions but was 10 % slower on one thread
/// (AMD EPYC, docs/performance.md).
inline void scatter_batch(const PairKernel& kernel, const ContactBatch& batch,
                          std::int64_t block_last, StepTally& tally) {
  ContactSum* const sum = kernel.sums->sum.data();
  PairRecord* const pair = kernel.pair;
  std::uint8_t* const touching = kernel.touching;
  double max_overlap = tally.max_overlap;
  std::int64_t large_overlaps = tally.large_overlaps;
  std::int64_t above_5_percent = tally.above_5_percent;
  std::int64_t above_10_percent = tally.above_10_percent;
  const double warn_overlap = kernel.warn_overlap;
  for (int c = 0; c < batch.count; ++c) {
    const std::int32_t k = batch.slot[c];
    const std::int32_t i = batch.row[c];
    const std::int32_t j = batch.partner[c];
    const Eigen::Vector3d force(batch.force_x[c], batch.force_y[c], batch.force_z[c]);
    const Eigen::Vector3d lever(batch.lever_x[c], batch.lever_y[c], batch.lever_z[c]);
    pair[k] = PairRecord{
        Eigen::Vector3d(batch.spring_x[c], batch.spring_y[c], batch.spring_z[c]), force};
    sum[i].force += force;
    sum[i].lever += lever;
    if (j < block_last) {
      sum[j].force -= force;
      sum[j].lever += lever;  // (r_j n) x (-F) = -r_j (n x F): same sign as for i
    } else {
      kernel.outbox->contacts.push_back({force, lever, j, k});
    }
    if (!touching[k]) {  // first touch (rare, so predictable): the approach speed, -dv.n
      const double approach = -(batch.dv_x[c] * batch.branch_x[c] +
                                batch.dv_y[c] * batch.branch_y[c] +
                                batch.dv_z[c] * batch.branch_z[c]) /
                              std::sqrt(batch.distance_sq[c]);
      kernel.impact_speed[k] = begin_collision(approach, tally);
    }
    touching[k] = 1;
    max_overlap = std::max(max_overlap, batch.overlap[c]);
    large_overlaps += batch.overlap[c] > warn_overlap ? 1 : 0;
    above_5_percent += batch.overlap[c] > kOverlapLevel5 ? 1 : 0;
    above_10_percent += batch.overlap[c] > kOverlapLevel10 ? 1 : 0;
  }
  tally.max_overlap = max_overlap;
  tally.large_overlaps = large_overlaps;
  tally.above_5_percent = above_5_percent;
  tally.above_10_percent = above_10_percent;
  tally.contact_steps += batch.count;
}

/// The rest of the touching pairs' data, once per batch: a loop of predictable length (one per
/// row would end at a mispredicted branch in most rows). The records are in the cache by now.
inline void fill_touching(const PairKernel& kernel, ContactBatch& batch) {
  const SphereRecord* const sphere = kernel.sphere;
  const MotionRecord* const motion = kernel.motion;
  const PairRecord* const pair = kernel.pair;
  const int count = batch.count;
  for (int c = 0; c < count; ++c) {
    const std::int32_t i = batch.row[c];
    const std::int32_t j = batch.partner[c];
    const std::int32_t k = batch.slot[c];
    const double r_i = sphere[i].radius;
    const double r_j = sphere[j].radius;
    batch.radius_product[c] = r_i * r_j;
    const MotionRecord& motion_i = motion[i];
    const MotionRecord& motion_j = motion[j];
    batch.mass_i[c] = motion_i.mass;
    batch.mass_j[c] = motion_j.mass;
    const Eigen::Vector3d dv = motion_i.velocity - motion_j.velocity;
    const Eigen::Vector3d spin = r_i * motion_i.spin + r_j * motion_j.spin;
    batch.dv_x[c] = dv.x();
    batch.dv_y[c] = dv.y();
    batch.dv_z[c] = dv.z();
    batch.spin_x[c] = spin.x();
    batch.spin_y[c] = spin.y();
    batch.spin_z[c] = spin.z();
    const Eigen::Vector3d& spring = pair[k].spring;
    batch.spring_x[c] = spring.x();
    batch.spring_y[c] = spring.y();
    batch.spring_z[c] = spring.z();
  }
}

/// Evaluates and scatters the batch, then empties it.
inline void flush_batch(const PairKernel& kernel, ContactBatch& batch, std::int64_t block_last,
                        StepTally& tally) {
  fill_touching(kernel, batch);
  evaluate_batch(*kernel.law, kernel.dt, batch);
  scatter_batch(kernel, batch, block_last, tally);
  batch.count = 0;
}

/// Entries of row i with a build-time gap at or beyond this cannot touch: D_i + D (+ margin)
/// by the absolute displacements, or the bound of the relative motion, whichever is smaller.
inline double row_bound(const PairKernel& kernel, std::int64_t i) {
  const double partner_reach = std::min(kernel.reach, kernel.near_reach[kernel.height_bin[i]]);
  return std::min(std::sqrt(kernel.moved_sq[i]) + partner_reach, kernel.relative_reach);
}

/// The smallest float not below x >= 0 (+infinity beyond the float range). The next float up
/// from a non-negative one is the next bit pattern.
inline float float_no_smaller(double x) {
  const float rounded = static_cast<float>(x);
  const std::uint32_t up = static_cast<double>(rounded) < x ? 1 : 0;
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(rounded) + up);
}

/// How far ahead of the touch test (in list entries) pair_rows prefetches the pair records.
inline constexpr std::int32_t kPrefetchDistance = 24;

/// The entries of rows [rows.first, rows.last) of the block that ends at `block_last`, without
/// rolling resistance, last first, the touching cross pairs appended to the kernel's outbox;
/// `batch` is scratch space.
/// Whether a listed pair touches is close to a coin toss, so the entries are compacted without
/// a branch: each is written at the batch's end (with its branch vector, which the law needs),
/// and the end advances only for a touching pair. The touching ones get the rest of their data
/// when the batch is flushed (fill_touching).
[[gnu::flatten]] inline void pair_rows(const PairKernel& kernel, RowBlock rows,
                                       std::int64_t block_last, ContactBatch& batch,
                                       StepTally& tally) {
  // The arrays in locals: the stores to the batch and the byte-wide touching flags may alias
  // anything, and would make the compiler reload every pointer of the kernel per entry.
  const SphereRecord* const sphere = kernel.sphere;
  const std::int32_t* const row_start = kernel.row_start;
  const std::int32_t* const partner = kernel.partner;
  const std::uint8_t* const image = kernel.image;
  const float* const gap = kernel.gap;
  const PairRecord* const pair = kernel.pair;
  const std::uint8_t* const touching = kernel.touching;
  const ImageShifts& shifts = *kernel.shifts;
  batch.count = 0;
  for (std::int64_t i = rows.last - 1; i >= rows.first; --i) {
    const Eigen::Vector3d x_i = sphere[i].position;
    const double r_i = sphere[i].radius;
    // The bound as a float no smaller, so that the gaps compare without conversion: an entry
    // just beyond the bound may be tested too, which changes nothing.
    const float gap_reach = float_no_smaller(row_bound(kernel, i));
    const std::int32_t row_first = row_start[i];
    for (std::int32_t chunk_end = row_start[i + 1]; chunk_end > row_first;
         chunk_end -= ContactBatch::kCapacity) {
      const std::int32_t chunk = std::max(row_first, chunk_end - ContactBatch::kCapacity);
      if (batch.count + (chunk_end - chunk) > ContactBatch::kCapacity) {
        flush_batch(kernel, batch, block_last, tally);
      }
      int count = batch.count;
      std::int32_t k = chunk_end - 1;
      for (; k >= chunk && gap[k] < gap_reach; --k) {
        // The pair records are read for touching pairs only, a sparse descending stream that
        // the hardware prefetcher misses: fetch them a few rows ahead (an address before the
        // first record, near the list's start, is harmless: a prefetch never faults).
        __builtin_prefetch(reinterpret_cast<const char*>(
                               reinterpret_cast<std::uintptr_t>(pair + k) -
                               kPrefetchDistance * sizeof(PairRecord)),
                           1);
        const std::int32_t j = partner[k];
        const SphereRecord& sphere_j = sphere[j];
        const Eigen::Vector3d branch = x_i - sphere_j.position + shifts[image[k]];
        const double r_sum = r_i + sphere_j.radius;
        const double distance_sq = branch.squaredNorm();
        const bool touch = distance_sq < r_sum * r_sum;
        // A contact that just ended (rare, so predictable): its history goes with it.
        if (!touch & (touching[k] != 0)) end_contact(kernel, k, i, j, branch, tally);
        batch.slot[count] = k;
        batch.row[count] = static_cast<std::int32_t>(i);
        batch.partner[count] = j;
        batch.branch_x[count] = branch.x();
        batch.branch_y[count] = branch.y();
        batch.branch_z[count] = branch.z();
        batch.distance_sq[count] = distance_sq;
        batch.radius_sum[count] = r_sum;
        count += touch ? 1 : 0;
      }
      const bool row_done = k >= chunk;  // stopped at an entry that cannot touch
      batch.count = count;
      if (row_done) break;
    }
  }
  flush_batch(kernel, batch, block_last, tally);
}

/// pair_rows with rolling resistance, one contact at a time.
[[gnu::flatten]] inline void pair_rows_rolling(const PairKernel& kernel, RowBlock rows,
                                               std::int64_t block_last, StepTally& tally) {
  ContactSums& sums = *kernel.sums;
  for (std::int64_t i = rows.last - 1; i >= rows.first; --i) {
    const Eigen::Vector3d x_i = kernel.sphere[i].position;
    const double r_i = kernel.sphere[i].radius;
    const Eigen::Vector3d v_i = kernel.motion[i].velocity;
    const Eigen::Vector3d w_i = kernel.motion[i].spin;
    const double m_i = kernel.motion[i].mass;
    const double row_reach = row_bound(kernel, i);
    for (std::int32_t k = kernel.row_start[i + 1] - 1;
         k >= kernel.row_start[i] && kernel.gap[k] < row_reach; --k) {
      const std::int32_t j = kernel.partner[k];
      const Eigen::Vector3d branch =
          x_i - kernel.sphere[j].position + (*kernel.shifts)[kernel.image[k]];
      const double distance_sq = branch.squaredNorm();
      const double r_j = kernel.sphere[j].radius;
      const double r_sum = r_i + r_j;
      if (distance_sq >= r_sum * r_sum) {
        end_contact(kernel, k, i, j, branch, tally);
        continue;
      }
      const double distance = std::sqrt(distance_sq);
      const double overlap = r_sum - distance;
      const Eigen::Vector3d normal = branch * (1.0 / distance);
      const MotionRecord& motion_j = kernel.motion[j];
      const Eigen::Vector3d relative_velocity =
          v_i - motion_j.velocity - (r_i * w_i + r_j * motion_j.spin).cross(normal);
      const Law::Pair pair{r_i * r_j / r_sum, m_i * motion_j.mass / (m_i + motion_j.mass)};
      const Law::Result result = kernel.law->evaluate(
          pair, Law::Geometry{overlap, normal},
          Law::Motion{relative_velocity, w_i - motion_j.spin}, kernel.dt, kernel.pair[k].spring);
      const Eigen::Vector3d lever = normal.cross(result.force_on_i);
      kernel.pair[k].force = result.force_on_i;
      kernel.rolling[k] = result.rolling_torque_on_i;
      sums.sum[i].force += result.force_on_i;
      sums.sum[i].lever += lever;
      sums.rolling[i] += result.rolling_torque_on_i;
      if (j < block_last) {
        sums.sum[j].force -= result.force_on_i;
        sums.sum[j].lever += lever;
        sums.rolling[j] -= result.rolling_torque_on_i;
      } else {
        kernel.outbox->contacts.push_back({result.force_on_i, lever, j, k});
      }
      if (!kernel.touching[k]) {
        kernel.impact_speed[k] = begin_collision(-relative_velocity.dot(normal), tally);
      }
      kernel.touching[k] = 1;
      tally.max_overlap = std::max(tally.max_overlap, overlap);
      tally.large_overlaps += overlap > kernel.warn_overlap ? 1 : 0;
      tally.above_5_percent += overlap > kOverlapLevel5 ? 1 : 0;
      tally.above_10_percent += overlap > kOverlapLevel10 ? 1 : 0;
      ++tally.contact_steps;
    }
  }
}

/// The opening half kick and the drift of a step, v += dt/2 F/m, w += dt/2 T/I, x += dt v, and
/// the displacement since the list was built (the particle's running maximum, the tally's, the
/// thread's bins of displacements, unless null, through its open box).
inline void kick_drift(const GatherKernel& kernel, std::int64_t i, StepTally& tally,
                       DisplacementBins* bins, DisplacementBins::OpenBox& box) {
  const double half_dt = 0.5 * kernel.dt;
  MotionRecord& motion = kernel.motion[i];
  Eigen::Vector3d& x = kernel.sphere[i].position;
  motion.velocity += (half_dt * kernel.inverse_mass[i]) * kernel.f[i];
  motion.spin += (half_dt * motion.inverse_inertia) * kernel.t[i];
  x += kernel.dt * motion.velocity;
  tally.max_drift_speed_sq = std::max(tally.max_drift_speed_sq, motion.velocity.squaredNorm());
  const Eigen::Vector3d moved = x - kernel.reference[i];
  const double moved_sq = moved.squaredNorm();
  const double moved_max_sq = std::max(kernel.moved_sq[i], moved_sq);
  kernel.moved_sq[i] = moved_max_sq;
  double& bin_moved_sq = kernel.bin_moved_sq[kernel.height_bin[i]];
  bin_moved_sq = std::max(bin_moved_sq, moved_max_sq);
  tally.max_displacement_sq = std::max(tally.max_displacement_sq, moved_sq);
  tally.base_clearance_used |= moved_sq >= kernel.base_clearance_sq[i];  // no branch
  if (bins != nullptr) bins->add(box, kernel.height_bin[i], moved);
}

/// Adds to the sums of the block's particles the cross pairs that the blocks before it left in
/// their outboxes (`earlier`, in block order), each particle's in descending list position: the
/// additions its gather would make if the rows were one block. A later block's outbox holds
/// higher positions, and each is in descending position already.
template <bool kRolling>
inline void add_cross_pairs(const GatherKernel& kernel, RowBlock block,
                            std::span<const CrossOutbox> earlier) {
  ContactSum* const sum = kernel.sums->sum.data();
  for (auto outbox = earlier.rbegin(); outbox != earlier.rend(); ++outbox) {
    for (const CrossContact& contact : outbox->contacts) {
      const std::int32_t j = contact.partner;
      if (j < block.first || j >= block.last) continue;  // another later block's
      sum[j].force -= contact.force;
      sum[j].lever += contact.lever;
      if constexpr (kRolling) kernel.sums->rolling[j] -= kernel.rolling[contact.slot];
    }
  }
}

/// The bins of the displacements of particles [first, last) as they are (their drift is done).
inline void bin_displacements(const GatherKernel& kernel, std::int64_t first, std::int64_t last,
                              DisplacementBins& bins) {
  DisplacementBins::OpenBox box;
  for (std::int64_t i = first; i < last; ++i) {
    bins.add(box, kernel.height_bin[i], kernel.sphere[i].position - kernel.reference[i]);
  }
  bins.flush(box);
}

/// The step's kernels as Simulation runs them: pair_rows (or pair_rows_rolling) over rows of a
/// block, add_cross_pairs and gather_block over a block. Compiled, like evaluate_batch, for
/// AVX-512 (pair_pass and gather_sweep: 32 vector registers, 8 lanes), AVX2 and baseline
/// x86-64, picked at load time (the AVX clones have three-operand instructions and fewer
/// register copies); all give the same bits, as none contracts into FMA.
void pair_pass(const PairKernel& kernel, RowBlock rows, std::int64_t block_last, bool rolling,
               ContactBatch& batch, StepTally& tally);
void cross_pass(const GatherKernel& kernel, RowBlock block, bool rolling,
                std::span<const CrossOutbox> earlier);
void gather_sweep(const GatherKernel& kernel, RowBlock block, bool rolling, bool open_next_step,
                  StepTally& tally, DisplacementBins* bins);

/// Loads into this core's caches the records of the particles beyond the block that rows
/// before block_last list (up to the list's highest_partner_before). Another thread's gather
/// has just written them, so each comes from that core's cache; the pass, which meets them a
/// row at a time, has only a few such loads in flight, while this loop of independent loads
/// has many (two threads, bench bed: the rows listing later blocks take 71 ns each instead of
/// 100, docs/performance.md). The loads are volatile so that they are not dropped as unused.
inline void fetch_records_beyond(const PairKernel& kernel, const NeighborList& list,
                                 std::int64_t block_last) {
  const std::int64_t highest = list.highest_partner_before[static_cast<std::size_t>(block_last)];
  for (std::int64_t j = block_last; j <= highest; ++j) {
    [[maybe_unused]] const double radius =
        *static_cast<const volatile double*>(&kernel.sphere[j].radius);
    [[maybe_unused]] const double mass =
        *static_cast<const volatile double*>(&kernel.motion[j].mass);
  }
}

/// The rows of the block that may list a partner in a later block, [split, block.last): those
/// from the row holding the lowest slot whose partner is block.last or beyond. The pass meets
/// them first (it runs from the last row), so a later block may start its gather once they are
/// done: the rest of the pass reads and writes nothing of a later block's particles.
inline RowBlock rows_listing_later_blocks(const NeighborList& list, RowBlock block) {
  const std::int32_t lowest = list.lowest_slot_from[static_cast<std::size_t>(block.last)];
  // The row whose entries [row_start[i], row_start[i + 1]) hold that slot.
  const auto after = std::upper_bound(list.row_start.begin(), list.row_start.end(), lowest);
  const std::int64_t row = (after - list.row_start.begin()) - 1;
  return {std::clamp(row, block.first, block.last), block.last};
}

}  // namespace chuteflow::dem::kernels
