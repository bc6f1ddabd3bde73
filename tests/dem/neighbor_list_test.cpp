// The Verlet list against brute force on random periodic configurations.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <tuple>

#include "dem/base.h"
#include "dem/neighbor_list.h"
#include "dem/rng.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using PairSet = std::set<std::tuple<int, int, int>>;

struct Configuration {
  std::vector<Eigen::Vector3d> position;
  std::vector<double> radius;
};

/// n spheres placed uniformly in [-margin, box + margin) x [0, height) x [-margin, box + margin):
/// periodic coordinates may lie slightly outside the box, as between two rebuilds.
Configuration random_configuration(std::uint64_t seed, int n, PeriodicBox box, double height,
                                   double margin) {
  PortableRng rng(seed);
  Configuration c;
  for (int k = 0; k < n; ++k) {
    c.position.emplace_back(rng.uniform(-margin, box.x + margin), rng.uniform(0.0, height),
                            rng.uniform(-margin, box.z + margin));
    c.radius.push_back(rng.uniform(0.475, 0.525));
  }
  return c;
}

int image_code(double& delta, double length) {
  if (delta > 0.5 * length) {
    delta -= length;
    return -1;
  }
  if (delta < -0.5 * length) {
    delta += length;
    return 1;
  }
  return 0;
}

PairSet brute_force_pairs(const Configuration& c, PeriodicBox box, double skin) {
  PairSet pairs;
  for (std::size_t i = 0; i < c.position.size(); ++i) {
    for (std::size_t j = i + 1; j < c.position.size(); ++j) {
      Eigen::Vector3d delta = c.position[i] - c.position[j];
      const int s_x = image_code(delta.x(), box.x);
      const int s_z = image_code(delta.z(), box.z);
      const double reach = c.radius[i] + c.radius[j] + skin;
      if (delta.squaredNorm() < reach * reach) {
        pairs.emplace(static_cast<int>(i), static_cast<int>(j), ImageShifts::code(s_x, s_z));
      }
    }
  }
  return pairs;
}

PairSet brute_force_base_pairs(const Configuration& c, const std::vector<Eigen::Vector3d>& base,
                               double base_radius, PeriodicBox box, double skin) {
  PairSet pairs;
  for (std::size_t i = 0; i < c.position.size(); ++i) {
    for (std::size_t b = 0; b < base.size(); ++b) {
      Eigen::Vector3d delta = c.position[i] - base[b];
      const int s_x = image_code(delta.x(), box.x);
      const int s_z = image_code(delta.z(), box.z);
      const double reach = c.radius[i] + base_radius + skin;
      if (delta.squaredNorm() < reach * reach) {
        pairs.emplace(static_cast<int>(i), static_cast<int>(b), ImageShifts::code(s_x, s_z));
      }
    }
  }
  return pairs;
}

struct Case {
  double box_x, box_z, height, skin;
  int n;
};

class NeighborListTest : public ::testing::TestWithParam<Case> {};

TEST_P(NeighborListTest, EqualsBruteForce) {
  const Case param = GetParam();
  const PeriodicBox box{param.box_x, param.box_z};
  SceneConfig scene = paper_scene(param.box_x, 1);
  scene.box_z = param.box_z;
  const std::vector<Eigen::Vector3d> base = make_base(scene);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Configuration c =
        random_configuration(seed, param.n, box, param.height, param.skin / 4.0);
    const NeighborList list =
        build_neighbor_list(c.position, c.radius, NeighborGeometry{box, param.skin, base, 1.0});

    PairSet listed;
    for (std::size_t i = 0; i < c.position.size(); ++i) {
      for (int k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
        EXPECT_TRUE(listed.emplace(static_cast<int>(i), list.partner[k], list.image[k]).second)
            << "pair listed twice";
      }
    }
    EXPECT_EQ(listed, brute_force_pairs(c, box, param.skin)) << "seed " << seed;

    // Each slot's gap is the surface gap at these positions, rounded down to a float (a float
    // holds 24 bits: below 1.2e-7 from a gap under 1.5 d), and rows descend in gap.
    const ImageShifts shifts(box);
    for (std::size_t i = 0; i < c.position.size(); ++i) {
      for (int k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
        const int j = list.partner[k];
        const double exact = (c.position[i] - c.position[j] + shifts[list.image[k]]).norm() -
                             (c.radius[i] + c.radius[j]);
        EXPECT_LE(static_cast<double>(list.gap[k]), exact);
        EXPECT_LT(exact - static_cast<double>(list.gap[k]), 1.2e-7);
        if (k > list.row_start[i]) {
          EXPECT_LE(list.gap[k], list.gap[k - 1]);
        }
      }
    }

    // The bounds at each row boundary b, by brute force over the slots: the lowest slot whose
    // partner is b or later, and the highest partner of the rows before b.
    const int pairs = static_cast<int>(list.pair_count());
    for (std::size_t b = 0; b <= c.position.size(); ++b) {
      int lowest = pairs;
      int highest = -1;
      for (int k = 0; k < pairs; ++k) {
        if (list.partner[k] >= static_cast<int>(b)) lowest = std::min(lowest, k);
        if (k < list.row_start[b]) highest = std::max(highest, list.partner[k]);
      }
      ASSERT_EQ(list.lowest_slot_from[b], lowest) << "row boundary " << b;
      ASSERT_EQ(list.highest_partner_before[b], highest) << "row boundary " << b;
    }

    PairSet listed_base;
    for (std::size_t i = 0; i < c.position.size(); ++i) {
      for (int k = list.base_start[i]; k < list.base_start[i + 1]; ++k) {
        listed_base.emplace(static_cast<int>(i), list.base_partner[k], list.base_image[k]);
      }
    }
    EXPECT_EQ(listed_base, brute_force_base_pairs(c, base, 1.0, box, param.skin));
  }
}

INSTANTIATE_TEST_SUITE_P(
    PeriodicBoxes, NeighborListTest,
    // Periods are whole numbers of the 2d base spheres (SceneConfig refuses others).
    ::testing::Values(Case{20.0, 20.0, 10.0, 0.5, 1500},   // many cells
                      Case{8.0, 10.0, 6.0, 0.5, 300},      // few cells per axis, x != z
                      Case{4.0, 4.0, 4.0, 0.4, 60},        // two cells: no double counting
                      Case{10.0, 6.0, 30.0, 1.0, 500}));   // dilute, tall, wide skin

TEST(NeighborListBuilder, AnyRangesOfRowsGiveTheSameListBitForBit) {
  // The rows are built in ranges by the threads of a rebuild: however the particles are cut,
  // the joined list must be the one-piece list, entry for entry and bit for bit.
  const PeriodicBox box{10.0, 8.0};
  const Configuration c = random_configuration(11, 800, box, 12.0, 0.1);
  const std::vector<Eigen::Vector3d> base = {{1.0, 0.0, 1.0}, {5.0, 0.0, 3.0}};
  const NeighborGeometry geometry{box, 0.4, base, 1.0};
  const NeighborList whole = build_neighbor_list(c.position, c.radius, geometry);
  const NeighborListBuilder builder(c.position, c.radius, geometry);
  for (const std::vector<std::int64_t>& cuts :
       {std::vector<std::int64_t>{0, 400, 800}, {0, 1, 2, 799, 800}, {0, 0, 333, 800, 800}}) {
    std::vector<ListRows> pieces(cuts.size() - 1);
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      builder.build_rows(cuts[k], cuts[k + 1], pieces[k]);
    }
    const NeighborList joined = builder.assemble(pieces);
    EXPECT_EQ(joined.row_start, whole.row_start);
    EXPECT_EQ(joined.partner, whole.partner);
    EXPECT_EQ(joined.image, whole.image);
    EXPECT_EQ(joined.gap, whole.gap);
    EXPECT_EQ(joined.lowest_slot_from, whole.lowest_slot_from);
    EXPECT_EQ(joined.highest_partner_before, whole.highest_partner_before);
    EXPECT_EQ(joined.base_partner, whole.base_partner);
  }
  std::vector<ListRows> gap(2);  // rows 300..400 missing
  builder.build_rows(0, 300, gap[0]);
  builder.build_rows(400, 800, gap[1]);
  EXPECT_THROW(builder.assemble(gap), std::logic_error);
}

TEST(LayeredMortonOrder, IsAPermutationOfLayersBottomFirstThatGroupsNeighbours) {
  const PeriodicBox box{20.0, 20.0};
  const double cell = 1.55;
  const Configuration c = random_configuration(7, 2000, box, 20.0, 0.0);
  std::vector<std::int32_t> id(c.position.size());
  for (std::size_t k = 0; k < id.size(); ++k) id[k] = static_cast<std::int32_t>(k);
  std::vector<std::int32_t> order = layered_morton_order(c.position, id, box, cell);
  // Layers: the cell row in y (counted from the lowest particle) never decreases along the
  // order, so that a contiguous block of particles is a horizontal slab.
  double y_low = c.position[0].y();
  for (const auto& x : c.position) y_low = std::min(y_low, x.y());
  const auto layer = [&](std::int32_t k) { return std::floor((c.position[k].y() - y_low) / cell); };
  for (std::size_t k = 1; k < order.size(); ++k) {
    ASSERT_LE(layer(order[k - 1]), layer(order[k])) << "at " << k;
  }
  // Locality: consecutive particles along the curve are much closer on average than random
  // pairs (mean separation ~ box / 2); 4 d is far above the curve's typical step of a cell.
  double step_sum = 0.0;
  for (std::size_t k = 1; k < order.size(); ++k) {
    step_sum += (c.position[order[k]] - c.position[order[k - 1]]).norm();
  }
  EXPECT_LT(step_sum / static_cast<double>(order.size() - 1), 4.0);
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < order.size(); ++k) EXPECT_EQ(order[k], static_cast<int>(k));
}

}  // namespace
}  // namespace chuteflow::dem
