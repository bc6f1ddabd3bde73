// The neighbour list's policy (dem/list_validity.h) on its own: when to bin, when to rebuild,
// and the bounds of each pass, from made-up drifts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dem/list_validity.h"

namespace chuteflow::dem {
namespace {

constexpr double kSkin = 0.4;
constexpr double kContact = 1.1;
constexpr double kDt = 1e-3;

ListValidity fresh() {
  return ListValidity(kSkin, kContact, kDt, ListValidity::Reach{});
}

TEST(ListValidity, RelativeBoundOnlyWhereTheFastestGrainCrossesHalfTheSkinWithin100Steps) {
  const ListValidity policy = fresh();
  // 100 steps at speed v cross skin / 2 = 0.2 when v > 0.2 / (100 dt) = 2.
  EXPECT_FALSE(policy.relative({0.0, 1.99 * 1.99, false}));
  EXPECT_TRUE(policy.relative({0.0, 2.01 * 2.01, false}));
}

TEST(ListValidity, RebuildsOnceHalfTheSkinIsPassedUnlessTheRelativeMotionRulesItOut) {
  const ListValidity policy = fresh();
  const double below = 0.19 * 0.19, beyond = 0.21 * 0.21;
  const RelativeMotion still{0.01, 0.0};
  EXPECT_FALSE(policy.may_be_incomplete({below, 0.0, false}, false, still));
  EXPECT_TRUE(policy.may_be_incomplete({beyond, 0.0, false}, false, still));
  // With the relative bound: a mean flow that closed no gap keeps the list ...
  EXPECT_FALSE(policy.may_be_incomplete({beyond, 9.0, false}, true, still));
  // ... unless an unlisted base sphere may be reached, or the relative motion may close a gap.
  EXPECT_TRUE(policy.may_be_incomplete({beyond, 9.0, true}, true, still));
  EXPECT_TRUE(policy.may_be_incomplete({beyond, 9.0, false}, true, RelativeMotion{kSkin, 0.0}));
  // Unbinned, the relative motion is bounded by twice the largest displacement.
  const RelativeMotion unbinned = policy.motion_bound({beyond, 9.0, false}, false, still);
  EXPECT_DOUBLE_EQ(unbinned.spread, 2.0 * 0.21 + kReachMargin);
  EXPECT_EQ(policy.motion_bound({beyond, 9.0, false}, true, still).spread, still.spread);
  // A drift past skin / 2 that was not binned is binned first, with the relative bound only.
  EXPECT_TRUE(policy.must_bin_positions({beyond, 9.0, false}, true, false));
  EXPECT_FALSE(policy.must_bin_positions({beyond, 9.0, false}, true, true));
  EXPECT_FALSE(policy.must_bin_positions({beyond, 9.0, false}, false, false));
  EXPECT_FALSE(policy.must_bin_positions({below, 9.0, false}, true, false));
}

TEST(ListValidity, FullPassAfterABuildThenRunningMaximaSinceIt) {
  ListValidity policy = fresh();
  const double inf = std::numeric_limits<double>::infinity();
  ListValidity::PassBounds bounds = policy.pass(0.0, {});
  EXPECT_TRUE(bounds.full);
  EXPECT_EQ(bounds.reach, inf);
  EXPECT_EQ(bounds.relative, inf);
  policy.passed(bounds, 0.01, {0.02, 0.0});
  EXPECT_EQ(policy.reach().sq, 0.01);
  bounds = policy.pass(0.04, {0.01, 0.001});
  EXPECT_FALSE(bounds.full);
  EXPECT_DOUBLE_EQ(bounds.reach, 0.2 + kReachMargin);
  EXPECT_DOUBLE_EQ(bounds.relative, (0.02 + 0.001 * kContact) / (1.0 - 0.001) + kReachMargin);
  policy.passed(bounds, 0.04, {0.01, 0.001});
  bounds = policy.pass(0.01, {0.0, 0.0});  // maxima do not fall back
  EXPECT_DOUBLE_EQ(bounds.reach, 0.2 + kReachMargin);
  EXPECT_DOUBLE_EQ(policy.reach().motion.spread, 0.02);
  policy.rebuilt();
  EXPECT_TRUE(policy.pass(0.0, {}).full);
}

TEST(ListValidity, GatherBinsItsDriftOnlyNearHalfTheSkinWithTheRelativeBound) {
  const ListValidity policy = fresh();
  const double level = ListValidity::kBinFrom * 0.2;
  EXPECT_FALSE(policy.bin_drift(true, 0.99 * level * level));
  EXPECT_TRUE(policy.bin_drift(true, 1.01 * level * level));
  EXPECT_FALSE(policy.bin_drift(false, 1.0));
}

}  // namespace
}  // namespace chuteflow::dem
