// The run identity of the quickstart's stages, pinned. Every catalogued run (and a campaign in
// progress) is found again only while the canonical config of its stage hashes to what it did
// when the run was recorded: a refactor of the stage configs, the config reader or the hash that
// changes one of these digests would make every such run stale. The digests are SHA-256 of the
// canonical JSON of each stage's config (db::content_hash), computed with the code that recorded
// the runs; an intended change of identity updates them here and says why in its commit.
//
// The report is left out: its identity includes the report's format version, which changes on
// purpose whenever the page does.
#include "pipeline/plan.h"
#include "pipeline/stage_registry.h"
#include "pipeline/workflow.h"

#include "db/canonical_json.h"
#include "db/records.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace chuteflow::pipeline {
namespace {

// title -> content_hash(canonical config), for every node of workflows/quickstart.json.
const std::map<std::string, std::string> kQuickstartConfigHashes = {
    {"settle base", "b949f5b886fbfe111b7fa917d34cca6d46a9858bbbd567f170417eed5129e49a"},
    {"flow theta_deg=26", "07f8b2a4ff151f4c41c7f1660abcff54d9bbc5d493b5899351e36f8ec0b755c1"},
    {"sample theta_deg=26", "992e068e4a5c6fd46d2c67385f3ea6e7927b7e8362f40d56b72719ed6827874d"},
    {"flow theta_deg=27", "bc9e10fddab2c7248a7f8c888594f44de8f6679e705d73fd13c78a439d1b6b53"},
    {"sample theta_deg=27", "992e068e4a5c6fd46d2c67385f3ea6e7927b7e8362f40d56b72719ed6827874d"},
    {"flow theta_deg=28", "85dcc1ff8700f322a3b1db24fee6f8ceae88b17cb787c1b57d711a6817de0364"},
    {"sample theta_deg=28", "992e068e4a5c6fd46d2c67385f3ea6e7927b7e8362f40d56b72719ed6827874d"},
    {"flow theta_deg=29", "4c16ecb1506c576617b7b7fce4c26912403ec7d73dc055848a692697831ae780"},
    {"sample theta_deg=29", "992e068e4a5c6fd46d2c67385f3ea6e7927b7e8362f40d56b72719ed6827874d"},
    {"flow theta_deg=30", "0492c1a1216ea8c2f8954c143ee64580b67cb233b446a857830f3a46586ce2c3"},
    {"sample theta_deg=30", "992e068e4a5c6fd46d2c67385f3ea6e7927b7e8362f40d56b72719ed6827874d"},
    {"fit all/mk", "b389e855c5139ca757ac99a6e55add1aa9e1be2c1f6ad18ae15d3cb89e9a33c4"},
    {"fit all/jfp", "6078d9fe86cf48f622d69388931d8bf44c073500d8dda5c694979fe923230f31"},
    {"predict all/mk theta_deg=22.0",
     "2bde71cf3451f23a7aec5af1d2d4435fe94b499d47a198b53ab4bd2b92922a89"},
    {"predict all/mk theta_deg=24.0",
     "252017d851dcbbcd58b982429c3b92d183abd08307a22a5a595cbb6d5093c22e"},
    {"predict all/mk theta_deg=26.0",
     "a65faee1359f65cfc28b3cfb2a96f6bbd36177f1fea1f83db049e1528f5f595a"},
    {"predict all/mk theta_deg=28.0",
     "0d8bbb840cb08aaa652655e41b7fd03b5e2f1336d67bcdc81405073182b50b6a"},
    {"predict all/mk theta_deg=30.0",
     "eaa6ef75d5e9f982e1bdf53816faf94535de1dcb81757db076ae77fb8f177bba"},
    {"predict all/mk theta_deg=32.0",
     "99fd4a2b0fba409844b39bfdda0d377202e37be7b515cff545398ed2ead8b52a"},
    {"predict all/mk theta_deg=34.0",
     "715cd0cfd43f5504a0c0409284c33fdc3aa9b00283ad600d1b05b461484d3c1f"},
    {"predict patro2024 theta_deg=22.0",
     "e8a1807d89f517e69a945df2da3be451ed1e31ea92c4710f308d76938a48cbff"},
    {"predict patro2024 theta_deg=24.0",
     "190669314c62f466879fcf01b9f0a84dc9bdc16e63d207ebec88a08131ee1c95"},
    {"predict patro2024 theta_deg=26.0",
     "1278c59f5845cf055a48590f0cdcf3999f7d473ccd3f5f35efbd0c440a4b8500"},
    {"predict patro2024 theta_deg=28.0",
     "a865f11a598d3b9f24c153eecf3841ad03e333a0b038de922d1d3a161e95cec3"},
    {"predict patro2024 theta_deg=30.0",
     "e78bef65bf3e37b60e4fdfd283bb0e9cb6aa6e539c2b5bfb7e870e1fc204c04c"},
    {"predict patro2024 theta_deg=32.0",
     "3add472e1be69189877744e151e028a4a5856db2203881c55d54b40eba115814"},
    {"predict patro2024 theta_deg=34.0",
     "182b57462416883732af3ae644d291708ca896550309cd36a54b2305d509085c"},
};

TEST(StageKeys, QuickstartCanonicalConfigsKeepTheirHashes) {
  const Plan plan = build_plan(load_workflow(CHUTEFLOW_SOURCE_DIR "/workflows/quickstart.json"));
  std::size_t checked = 0;
  for (const PlanNode& node : plan.nodes) {
    if (stage_name(node.request.stage) == "report") continue;
    const std::string title = node.request.title();
    const auto pinned = kQuickstartConfigHashes.find(title);
    ASSERT_NE(pinned, kQuickstartConfigHashes.end()) << title << " is not pinned";
    EXPECT_EQ(db::content_hash(canonical_stage_config(node.request.stage, node.request.config)),
              pinned->second)
        << title;
    ++checked;
  }
  EXPECT_EQ(checked, kQuickstartConfigHashes.size());
}

// The key formula itself (stage, canonical config, input hashes, engine version), on the
// quickstart's settle with a fixed engine version.
TEST(StageKeys, QuickstartSettleKeyKeepsItsHash) {
  const Plan plan = build_plan(load_workflow(CHUTEFLOW_SOURCE_DIR "/workflows/quickstart.json"));
  const StageRequest& settle = plan.nodes.at(0).request;
  ASSERT_EQ(stage_name(settle.stage), "settle");
  db::ExecutionKey key;
  key.stage = "settle";
  key.config = canonical_stage_config(settle.stage, settle.config);
  key.engine_version = "0.1.0+dem.7";
  EXPECT_EQ(key.key_hash(), "a100065146cfa02bba6c350d949f4e763e6fca863db3d913d49d0b0281270df0");
}

}  // namespace
}  // namespace chuteflow::pipeline
