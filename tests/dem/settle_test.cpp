// Settling: insertion without overlap, and a settled bed with the packing of a random bed.
#include <gtest/gtest.h>

#include "dem/drivers/settle.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

TEST(Insertion, PlacesPolydisperseSpheresWithoutOverlapAboveTheBase) {
  const SceneConfig scene = paper_scene(10.0, 2000);
  const State state = insert_particles(scene);
  const Particles& p = state.particles;
  ASSERT_EQ(p.size(), 2000u);
  double min_gap = 1e9, min_d = 2, max_d = 0, mean_d = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    min_d = std::min(min_d, 2 * p.radius[i]);
    max_d = std::max(max_d, 2 * p.radius[i]);
    mean_d += 2 * p.radius[i] / static_cast<double>(p.size());
    EXPECT_GT(p.position[i].y() - p.radius[i], state.base_radius);  // above the base tops
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      Eigen::Vector3d d = p.position[i] - p.position[j];
      d.x() -= scene.box_x * std::round(d.x() / scene.box_x);
      d.z() -= scene.box_z * std::round(d.z() / scene.box_z);
      min_gap = std::min(min_gap, d.norm() - p.radius[i] - p.radius[j]);
    }
  }
  EXPECT_GT(min_gap, 0.0);
  // Uniform in [0.95, 1.05]: 2000 draws reach within 1e-3 of both ends (probability of
  // missing one is (1 - 0.01)^2000 ~ 2e-9) and the mean is 1 +- 3 sigma = 3 * 0.029 / sqrt(2000).
  EXPECT_GE(min_d, 0.95);
  EXPECT_LT(min_d, 0.951);
  EXPECT_LE(max_d, 1.05);
  EXPECT_GT(max_d, 1.049);
  EXPECT_NEAR(mean_d, 1.0, 0.002);
  EXPECT_EQ(state.base_position.size(), 25u);  // 10 d / 2 d = 5 by 5 base spheres
}

TEST(Settle, SmallBedReachesRandomPackingFraction) {
  // 2000 particles on a 10 d x 10 d base: the default suite's version of the paper's bed.
  const SceneConfig scene = paper_scene(10.0, 2000);
  SettleOptions options;  // one thread: two spin-waiting threads crawl on a busy host
  const SettleResult result = settle(scene, options);
  // A poured bed of frictional (mu = 0.5) spheres packs loosely: random loose packing lies at
  // 0.55-0.60; the reference LIGGGHTS bed has phi 0.59-0.61 in its bulk. [0.57, 0.61] is the
  // acceptance band of the spec.
  EXPECT_GE(result.bulk_solids_fraction, 0.57);
  EXPECT_LE(result.bulk_solids_fraction, 0.61);
  // 2000 spheres of volume ~0.525 at phi ~0.59 over 100 d^2, plus the base roughness: ~19 d.
  EXPECT_NEAR(result.layer_height, 19.0, 1.5);
  EXPECT_LT(kinetic_energy_per_particle(result.state.particles).total(),
            scene.settle.kinetic_energy_threshold);
}

}  // namespace
}  // namespace chuteflow::dem
