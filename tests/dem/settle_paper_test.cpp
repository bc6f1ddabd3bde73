// The paper's bed (slow): 8000 particles on a 20 d x 20 d base of 2 d spheres.
#include <gtest/gtest.h>

#include "dem/drivers/settle.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

TEST(SettlePaperScene, BedMatchesTheReferenceBed) {
  const SceneConfig scene = paper_scene(20.0, 8000);
  SettleOptions options;  // one thread: two spin-waiting threads crawl on a busy host
  const SettleResult result = settle(scene, options);
  // The reference LIGGGHTS bed: ~19.2 d thick, bulk phi 0.59-0.61; the spec's band is
  // [0.57, 0.61] for phi and the thickness is checked to +-1.5 d (the surface definitions of
  // the two codes differ by up to a particle radius).
  EXPECT_GE(result.bulk_solids_fraction, 0.57);
  EXPECT_LE(result.bulk_solids_fraction, 0.61);
  EXPECT_NEAR(result.layer_height, 19.2, 1.5);
}

}  // namespace
}  // namespace chuteflow::dem
