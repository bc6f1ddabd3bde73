#include "dem/force_kernel.h"

#include <algorithm>
#include <cmath>

namespace chuteflow::dem::kernels {

namespace {

using Rule = contact::HertzMindlin::TangentialRule;

template <Rule kRule>
[[gnu::always_inline]] inline void evaluate_contacts(const contact::HertzMindlin& law, double dt,
                                                     ContactBatch& b) {
  const int count = b.count;
#pragma omp simd
  for (int c = 0; c < count; ++c) evaluate_contact<kRule>(law, dt, b, c);
}

}  // namespace

// The loop has no branch and no dependence between iterations, so it runs in SIMD lanes: 2 with
// SSE2, 4 with AVX2, 8 with AVX-512. The widest clone the CPU has is taken. This file is compiled
// without FMA contraction (dem/CMakeLists.txt), so every clone performs the same correctly
// rounded operations and gives the same bits.
[[gnu::target_clones("avx512f", "avx2", "default")]] void evaluate_batch(
    const contact::HertzMindlin& law, double dt, ContactBatch& batch) {
  if (law.tangential_rule() == Rule::kSpringOnly) {
    evaluate_contacts<Rule::kSpringOnly>(law, dt, batch);
  } else {
    evaluate_contacts<Rule::kStrictCone>(law, dt, batch);
  }
}

[[gnu::target_clones("avx512f", "avx2", "default"), gnu::flatten]] void pair_pass(
    const PairKernel& kernel, RowBlock rows, std::int64_t block_last, bool rolling,
    ContactBatch& batch, StepTally& tally) {
  if (rolling) {
    pair_rows_rolling(kernel, rows, block_last, tally);
  } else {
    pair_rows(kernel, rows, block_last, batch, tally);
  }
}

namespace {

/// Particle i's base contacts, added to its sums after its pairs (and cross pairs).
template <bool kRolling>
void add_base_contacts(const GatherKernel& kernel, std::int64_t i, StepTally& tally) {
  ContactSums& sums = *kernel.sums;
  ContactSum& sum = sums.sum[i];
  const double r_i = kernel.sphere[i].radius;
  const Eigen::Vector3d x_i = kernel.sphere[i].position;
  const MotionRecord& motion = kernel.motion[i];
  const double m_i = motion.mass;
  const Eigen::Vector3d v_i = motion.velocity;
  const Eigen::Vector3d w_i = motion.spin;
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
        end_collision(kernel.base_impact_speed[k], v_i.dot(branch) / std::sqrt(distance_sq),
                      tally);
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
    if (!kernel.base_touching[k]) {
      kernel.base_impact_speed[k] = begin_collision(-v_i.dot(normal), tally);
    }
    kernel.base_touching[k] = 1;
    sum.force += result.force_on_i;
    sum.lever += normal.cross(result.force_on_i);
    if constexpr (kRolling) sums.rolling[i] += result.rolling_torque_on_i;
    tally.max_overlap = std::max(tally.max_overlap, overlap);
    tally.large_overlaps += overlap > kernel.warn_overlap ? 1 : 0;
    tally.above_5_percent += overlap > kOverlapLevel5 ? 1 : 0;
    tally.above_10_percent += overlap > kOverlapLevel10 ? 1 : 0;
    ++tally.contact_steps;
  }
}

/// The gather of the block's particles, in ascending order: their sums (emptied for the next
/// step; add_cross_pairs has been) plus base contacts and gravity, then the closing kick and,
/// with open_next_step, the next step's opening kick and drift (kick_drift's operations: the
/// particle is not read by any other gather, and the next pair pass waits for all of them).
/// The kicks and drifts are one loop with no dependence between particles, written on
/// components so that it runs in SIMD lanes across particles; each lane performs a particle's
/// operations in kick_drift's order, so the bits are those of one particle at a time. The
/// scatter into the height bins (particles may share a bin) is a loop of its own.
template <bool kRolling>
[[gnu::flatten]] void gather_block(const GatherKernel& kernel, RowBlock block,
                                          bool open_next_step, StepTally& tally,
                                          DisplacementBins* bins) {
  // Locals, which no pointer of the kernel can alias, so that they stay in registers.
  StepTally block_tally = tally;
  for (std::int64_t i = block.first; i < block.last; ++i) {
    if (kernel.base_start[i] < kernel.base_start[i + 1]) {
      add_base_contacts<kRolling>(kernel, i, block_tally);
    }
  }
  ContactSum* const sum = kernel.sums->sum.data();
  Eigen::Vector3d* const rolling = kernel.sums->rolling.data();
  SphereRecord* const sphere = kernel.sphere;
  MotionRecord* const motion = kernel.motion;
  Eigen::Vector3d* const f = kernel.f;
  Eigen::Vector3d* const t = kernel.t;
  const double* const inverse_mass = kernel.inverse_mass;
  const Eigen::Vector3d* const reference = kernel.reference;
  double* const moved_sq = kernel.moved_sq;
  const double* const base_clearance_sq = kernel.base_clearance_sq;
  const double g_x = kernel.gravity.x(), g_y = kernel.gravity.y(), g_z = kernel.gravity.z();
  const double dt = kernel.dt;
  const double half_dt = 0.5 * dt;
  double max_kinetic_energy = block_tally.max_kinetic_energy;
  double max_drift_speed_sq = block_tally.max_drift_speed_sq;
  double max_displacement_sq = block_tally.max_displacement_sq;
  // 64-bit flags: lanes as wide as the doubles' (the vectorizer has no lanes of bools).
  std::int64_t non_finite = block_tally.non_finite ? 1 : 0;
  std::int64_t base_clearance_used = block_tally.base_clearance_used ? 1 : 0;
#pragma omp simd reduction(max : max_kinetic_energy, max_drift_speed_sq, max_displacement_sq) \
    reduction(| : non_finite, base_clearance_used)
  for (std::int64_t i = block.first; i < block.last; ++i) {
    // Components, not Eigen or ContactSum temporaries, which the vectorizer cannot put in lanes.
    const double c_x = sum[i].force.x(), c_y = sum[i].force.y(), c_z = sum[i].force.z();
    const double l_x = sum[i].lever.x(), l_y = sum[i].lever.y(), l_z = sum[i].lever.z();
    sum[i].force.setZero();
    sum[i].lever.setZero();
    const double r_i = sphere[i].radius;
    const double m_i = motion[i].mass;
    const double inverse_inertia = motion[i].inverse_inertia;
    const double f_x = c_x + m_i * g_x;
    const double f_y = c_y + m_i * g_y;
    const double f_z = c_z + m_i * g_z;
    double t_x = -r_i * l_x;
    double t_y = -r_i * l_y;
    double t_z = -r_i * l_z;
    if constexpr (kRolling) {
      t_x += rolling[i].x();
      t_y += rolling[i].y();
      t_z += rolling[i].z();
      rolling[i].setZero();
    }
    f[i].x() = f_x;
    f[i].y() = f_y;
    f[i].z() = f_z;
    t[i].x() = t_x;
    t[i].y() = t_y;
    t[i].z() = t_z;
    const double kick_v = half_dt * inverse_mass[i];
    const double kick_w = half_dt * inverse_inertia;
    double v_x = motion[i].velocity.x() + kick_v * f_x;
    double v_y = motion[i].velocity.y() + kick_v * f_y;
    double v_z = motion[i].velocity.z() + kick_v * f_z;
    double w_x = motion[i].spin.x() + kick_w * t_x;
    double w_y = motion[i].spin.y() + kick_w * t_y;
    double w_z = motion[i].spin.z() + kick_w * t_z;
    const double speed_sq = v_x * v_x + v_y * v_y + v_z * v_z;
    const double spin_sq = w_x * w_x + w_y * w_y + w_z * w_z;
    const double energy_sum = speed_sq + spin_sq;
    non_finite |= energy_sum - energy_sum == 0.0 ? 0 : 1;  // infinite or NaN, without a branch
    max_kinetic_energy = std::max(max_kinetic_energy, 0.5 * m_i * speed_sq);
    if (open_next_step) {  // the same for every particle: the loop is unswitched
      v_x += kick_v * f_x;
      v_y += kick_v * f_y;
      v_z += kick_v * f_z;
      w_x += kick_w * t_x;
      w_y += kick_w * t_y;
      w_z += kick_w * t_z;
      const double x = sphere[i].position.x() + dt * v_x;
      const double y = sphere[i].position.y() + dt * v_y;
      const double z = sphere[i].position.z() + dt * v_z;
      sphere[i].position.x() = x;
      sphere[i].position.y() = y;
      sphere[i].position.z() = z;
      max_drift_speed_sq = std::max(max_drift_speed_sq, v_x * v_x + v_y * v_y + v_z * v_z);
      const double d_x = x - reference[i].x();
      const double d_y = y - reference[i].y();
      const double d_z = z - reference[i].z();
      const double displacement_sq = d_x * d_x + d_y * d_y + d_z * d_z;
      moved_sq[i] = std::max(moved_sq[i], displacement_sq);
      max_displacement_sq = std::max(max_displacement_sq, displacement_sq);
      base_clearance_used |= displacement_sq >= base_clearance_sq[i] ? 1 : 0;
    }
    motion[i].velocity.x() = v_x;
    motion[i].velocity.y() = v_y;
    motion[i].velocity.z() = v_z;
    motion[i].spin.x() = w_x;
    motion[i].spin.y() = w_y;
    motion[i].spin.z() = w_z;
  }
  block_tally.max_kinetic_energy = max_kinetic_energy;
  block_tally.max_drift_speed_sq = max_drift_speed_sq;
  block_tally.max_displacement_sq = max_displacement_sq;
  block_tally.non_finite = non_finite != 0;
  block_tally.base_clearance_used = base_clearance_used != 0;
  tally = block_tally;
  if (open_next_step) {
    double* const bin_moved_sq = kernel.bin_moved_sq;
    const std::int32_t* const height_bin = kernel.height_bin;
    for (std::int64_t i = block.first; i < block.last; ++i) {
      double& bin = bin_moved_sq[height_bin[i]];
      bin = std::max(bin, moved_sq[i]);
    }
    if (bins != nullptr) bin_displacements(kernel, block.first, block.last, *bins);
  }
}

}  // namespace

[[gnu::target_clones("avx2", "default")]] void cross_pass(const GatherKernel& kernel,
                                                          RowBlock block, bool rolling,
                                                          std::span<const CrossOutbox> earlier) {
  if (rolling) {
    add_cross_pairs<true>(kernel, block, earlier);
  } else {
    add_cross_pairs<false>(kernel, block, earlier);
  }
}

[[gnu::target_clones("avx512f", "avx2", "default"), gnu::flatten]] void gather_sweep(
    const GatherKernel& kernel, RowBlock block, bool rolling, bool open_next_step,
    StepTally& tally, DisplacementBins* bins) {
  if (rolling) {
    gather_block<true>(kernel, block, open_next_step, tally, bins);
  } else {
    gather_block<false>(kernel, block, open_next_step, tally, bins);
  }
}

}  // namespace chuteflow::dem::kernels
