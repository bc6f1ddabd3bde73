#include "dem/force_kernel.h"

#include <cmath>

namespace chuteflow::dem::kernels {

namespace {

using Rule = contact::HertzMindlin::TangentialRule;

template <Rule kRule>
[[gnu::always_inline]] inline void evaluate_contacts(const contact::HertzMindlin& law, double dt,
                                                     ContactBatch& b) {
  const int count = b.count;
#pragma omp simd
  for (int c = 0; c < count; ++c) {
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
    contact::HertzMindlin::Lane lane{overlap,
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

}  // namespace chuteflow::dem::kernels
