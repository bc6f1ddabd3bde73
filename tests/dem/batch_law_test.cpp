// The batched contact law (dem/force_kernel.cpp) runs in the widest SIMD clone the CPU has
// (AVX-512, AVX2 or SSE2). Its results must be the bits of the same operations done one contact
// at a time, or a trajectory would depend on the machine: this test runs the same per-contact
// code (kernels::evaluate_contact) compiled at baseline x86-64 and compares every output bit for
// bit, for both tangential rules, over contacts with no history yet and with springs from small
// to past the Coulomb limit.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include "dem/contact/hertz_mindlin.h"
#include "dem/force_kernel.h"

namespace chuteflow::dem {
namespace {

using contact::DampingModel;
using contact::HertzMindlin;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// A batch of random touching contacts; a third start without a spring.
kernels::ContactBatch random_batch(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> radius(0.475, 0.525);
  kernels::ContactBatch b;
  b.count = 101;  // not a multiple of any lane count: the loop's remainder runs too
  for (int c = 0; c < b.count; ++c) {
    const double r_i = radius(rng), r_j = radius(rng);
    Eigen::Vector3d n(unit(rng), unit(rng), unit(rng));
    n.normalize();
    const double overlap = 1e-4 + 5e-3 * (0.5 + 0.5 * unit(rng));
    const Eigen::Vector3d branch = (r_i + r_j - overlap) * n;
    b.branch_x[c] = branch.x();
    b.branch_y[c] = branch.y();
    b.branch_z[c] = branch.z();
    b.distance_sq[c] = branch.squaredNorm();
    b.radius_sum[c] = r_i + r_j;
    b.radius_product[c] = r_i * r_j;
    b.mass_i[c] = std::pow(2.0 * r_i, 3);
    b.mass_j[c] = std::pow(2.0 * r_j, 3);
    b.dv_x[c] = unit(rng);
    b.dv_y[c] = unit(rng);
    b.dv_z[c] = unit(rng);
    b.spin_x[c] = 0.5 * unit(rng);
    b.spin_y[c] = 0.5 * unit(rng);
    b.spin_z[c] = 0.5 * unit(rng);
    const double history = c % 3 == 0 ? 0.0 : 1e-3 * (1 + c % 7);  // large ones slide
    b.spring_x[c] = history * unit(rng);
    b.spring_y[c] = history * unit(rng);
    b.spring_z[c] = history * unit(rng);
  }
  return b;
}

/// The ten outputs of contact c.
std::array<double, 10> outputs(const kernels::ContactBatch& b, int c) {
  return {b.force_x[c],  b.force_y[c], b.force_z[c], b.spring_x[c], b.spring_y[c],
          b.spring_z[c], b.lever_x[c], b.lever_y[c], b.lever_z[c],  b.overlap[c]};
}

template <HertzMindlin::TangentialRule kRule>
void check(DampingModel model) {
  const HertzMindlin law({7.79e5, 0.3, 0.5, 0.5, model, 0.0});
  ASSERT_EQ(law.tangential_rule(), kRule);
  const double dt = 3.2e-4;
  std::mt19937_64 rng(7);
  const kernels::ContactBatch in = random_batch(rng);
  kernels::ContactBatch batched = in;
  kernels::evaluate_batch(law, dt, batched);
  // The same per-contact code, compiled here for baseline x86-64, one contact at a time.
  kernels::ContactBatch scalar = in;
  for (int c = 0; c < in.count; ++c) kernels::evaluate_contact<kRule>(law, dt, scalar, c);
  for (int c = 0; c < in.count; ++c) {
    const std::array<double, 10> expected = outputs(scalar, c);
    const std::array<double, 10> got = outputs(batched, c);
    for (int q = 0; q < 10; ++q) {
      EXPECT_TRUE(same_bits(expected[q], got[q]))
          << "contact " << c << ", output " << q << ": " << expected[q] << " vs " << got[q];
    }
  }
}

TEST(BatchLaw, EveryClonesBitsAreThoseOfTheScalarLawCalibrated) {
  check<HertzMindlin::TangentialRule::kStrictCone>(DampingModel::kCalibrated);
}

TEST(BatchLaw, EveryClonesBitsAreThoseOfTheScalarLawLiggghts) {
  check<HertzMindlin::TangentialRule::kSpringOnly>(DampingModel::kLiggghts);
}

}  // namespace
}  // namespace chuteflow::dem
