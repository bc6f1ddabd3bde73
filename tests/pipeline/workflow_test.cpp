// Workflow files: validation errors name the field; sweeps expand to the cartesian product;
// the plan shares settle nodes between angles and orders every node after its inputs.
#include "pipeline/errors.h"
#include "pipeline/plan.h"
#include "pipeline/workflow.h"

#include "core/config_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace chuteflow::pipeline {
namespace {

using ::testing::HasSubstr;

nlohmann::json minimal() {
  return nlohmann::json::parse(R"({
    "name": "t",
    "scene": {"box_x": 10, "box_z": 10, "particle_count": 200},
    "flow": {"theta_deg": 26, "duration": 5},
    "studies": [{"vary": {"flow.theta_deg": [22, 26]}}]
  })");
}

std::string error_of(const nlohmann::json& document) {
  try {
    parse_workflow(document, "w.json");
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(Workflow, UnknownKeyNamesTheField) {
  nlohmann::json document = minimal();
  document["studies"][0]["vray"] = {};
  EXPECT_THAT(error_of(document), HasSubstr("w.json: studies[0].vray: unknown key"));
}

TEST(Workflow, WrongTypeNamesTheField) {
  nlohmann::json document = minimal();
  document["report"] = {{"enabled", "yes"}};
  EXPECT_THAT(error_of(document), HasSubstr("report.enabled = \"yes\": must be true or false"));
}

TEST(Workflow, BadRangeNamesTheBound) {
  nlohmann::json document = minimal();
  document["studies"][0]["vary"]["flow.theta_deg"] = {{"from", 22}, {"to", 30}, {"step", 0}};
  EXPECT_THAT(error_of(document), HasSubstr("studies[0].vary.flow.theta_deg.step = 0: must be > 0"));
  document["studies"][0]["vary"]["flow.theta_deg"] = {{"from", 30}, {"to", 22}, {"step", 2}};
  EXPECT_THAT(error_of(document), HasSubstr("flow.theta_deg.to = 22: must be >= from"));
}

TEST(Workflow, AVaryAxisIsAListOrARangeNotOneValue) {
  nlohmann::json document = minimal();
  document["studies"][0]["vary"]["flow.theta_deg"] = 17.5;
  EXPECT_THAT(error_of(document),
              HasSubstr("studies[0].vary.flow.theta_deg = 17.5: must be a list of values or a "
                        "range"));
}

TEST(Workflow, APredictionRangeOutOfBoundsNamesItsEnd) {
  nlohmann::json document = minimal();
  document["fits"] = nlohmann::json::array();
  document["predictions"] = {
      {{"laws", "patro2024"}, {"theta_deg", {{"from", -1}, {"to", 30}, {"step", 1}}}}};
  EXPECT_THAT(error_of(document), HasSubstr("predictions[0].theta_deg.from = -1"));
}

TEST(Workflow, SweepPathMustNameAStageConfig) {
  nlohmann::json document = minimal();
  document["studies"][0]["vary"] = {{"theta_deg", {22, 24}}};
  EXPECT_THAT(error_of(document), HasSubstr("must be a dotted path of config keys"));
}

TEST(Workflow, PredictionMustNameAFitOfTheWorkflow) {
  nlohmann::json document = minimal();
  document["fits"] = {{{"name", "all"}, {"models", {"mk"}}}};
  document["predictions"] = {{{"laws", "all/jfp"}, {"theta_deg", {24}}}};
  EXPECT_THAT(error_of(document), HasSubstr("predictions[0].laws = \"all/jfp\""));
  document["predictions"][0]["laws"] = "all/mk";
  EXPECT_EQ(error_of(document), "");
}

TEST(Workflow, StagesMustBeAPrefixOfTheChain) {
  nlohmann::json document = minimal();
  document["stages"] = {"settle", "sample"};
  EXPECT_THAT(error_of(document), HasSubstr("stages[1] = \"sample\""));
}

TEST(Workflow, RangeIsInclusiveAndExact) {
  const auto values =
      expand_values(nlohmann::json{{"from", 22}, {"to", 42}, {"step", 2}}, "theta");
  ASSERT_EQ(values.size(), 11u);
  EXPECT_EQ(values.front(), 22);
  EXPECT_EQ(values.back(), 42);
  // 0.1 steps accumulate rounding error; values are rounded to 12 digits so keys stay stable.
  const auto fine = expand_values(nlohmann::json{{"from", 0.1}, {"to", 0.3}, {"step", 0.1}}, "x");
  ASSERT_EQ(fine.size(), 3u);
  EXPECT_EQ(fine[2].get<double>(), 0.3);
}

TEST(Workflow, ScenesAreTheCartesianProductTimesCases) {
  nlohmann::json document = minimal();
  document["studies"] = nlohmann::json::parse(R"([
    {"name": "angles", "vary": {"flow.theta_deg": [22, 26, 30], "scene.particle_count": [200, 400]}},
    {"name": "box", "set": {"flow.theta_deg": 30},
     "cases": [{"scene.box_x": 10, "scene.box_z": 10, "scene.particle_count": 200},
               {"scene.box_x": 15, "scene.box_z": 15, "scene.particle_count": 450}]}
  ])");
  const Workflow workflow = parse_workflow(document, "w.json");
  const std::vector<Scene> scenes = expand_scenes(workflow);
  // 3 x 2 angle scenes; the first box case equals the angle scene (30 deg, 200): deduplicated.
  ASSERT_EQ(scenes.size(), 7u);
  EXPECT_EQ(scenes[6].scene["box_x"], 15);
  EXPECT_EQ(scenes[6].scene["particle_count"], 450);
  EXPECT_EQ(scenes[6].flow["theta_deg"], 30);
  EXPECT_EQ(scenes[0].flow["duration"], 5);  // base values kept
}

TEST(Plan, AnglesShareTheirSettleAndInputsComeFirst) {
  nlohmann::json document = minimal();
  document["studies"][0]["vary"]["flow.theta_deg"] = {22, 26, 30};
  document["fits"] = {{{"name", "all"}, {"models", {"mk", "jfp"}}}};
  document["predictions"] = {{{"laws", "all/mk"}, {"theta_deg", {24, 28}}}};
  const Plan plan = build_plan(parse_workflow(document, "w.json"));
  std::map<StageKind, int> count;
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    ++count[plan.nodes[i].request.stage];
    for (std::size_t dep : plan.nodes[i].deps) EXPECT_LT(dep, i);
  }
  EXPECT_EQ(count[StageKind::settle], 1);  // theta does not change the settled bed
  EXPECT_EQ(count[StageKind::flow], 3);
  EXPECT_EQ(count[StageKind::sample], 3);
  EXPECT_EQ(count[StageKind::fit], 2);
  EXPECT_EQ(count[StageKind::predict], 2);
  EXPECT_EQ(count[StageKind::report], 1);
  // Everything downstream of the settle: all but the settle itself.
  EXPECT_EQ(dependents(plan, 0).size(), plan.nodes.size() - 1);
  // A flow's dependents: its sample, both fits, the predictions from the mk fit, the report.
  EXPECT_EQ(dependents(plan, 1).size(), 1u + 2u + 2u + 1u);
}

TEST(Plan, RequestsRoundTripThroughJson) {
  const Plan plan = build_plan(parse_workflow(minimal(), "w.json"));
  for (const PlanNode& node : plan.nodes) {
    const StageRequest back = StageRequest::from_json(node.request.to_json());
    EXPECT_EQ(back.to_json(), node.request.to_json());
  }
}

}  // namespace
}  // namespace chuteflow::pipeline

namespace chuteflow::pipeline {
namespace {

std::string parse_error_of(const std::string& text) {
  try {
    core::parse_document(text, "w.json");
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

TEST(WorkflowDocument, DuplicateKeysAreRefusedWithTheirPath) {
  EXPECT_THAT(parse_error_of(R"({"name": "a", "studies": [], "studies": []})"),
              HasSubstr("w.json: studies: duplicate key"));
  EXPECT_THAT(parse_error_of(R"({"scene": {"seed": 1, "box_x": 2, "seed": 3}})"),
              HasSubstr("w.json: scene.seed: duplicate key"));
  EXPECT_EQ(parse_error_of(R"({"a": {"x": 1}, "b": {"x": 1}})"), "");  // same key, two objects
}

TEST(WorkflowDocument, DeepNestingIsRefusedWhileParsing) {
  // 10^5 levels overflowed the stack in a recursive copy or dump before the limit.
  const std::string arrays = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_THAT(parse_error_of(arrays), HasSubstr("nested deeper than 64 levels"));
  std::string objects = R"({"scene": {"seed": )";
  for (int i = 0; i < 100000; ++i) objects += R"({"a": )";
  objects += "1" + std::string(100000, '}') + "}}";
  EXPECT_THAT(parse_error_of(objects), HasSubstr("w.json: scene.seed.a"));
  EXPECT_EQ(parse_error_of(std::string(64, '[') + std::string(64, ']')), "");
}

TEST(WorkflowDocument, AnOverflowingNumberNamesTheFileAndField) {
  EXPECT_THAT(parse_error_of(R"({"scene": {"box_x": 1e999}})"),
              HasSubstr("w.json: scene.box_x: a number beyond the range of a double"));
  EXPECT_THAT(parse_error_of(R"({"studies": [{"vary": {"flow.theta_deg": [22, 1e999]}}]})"),
              HasSubstr("studies[0].vary.flow.theta_deg[1]: a number beyond"));
}

TEST(WorkflowDocument, AFolderOrMissingFileIsNamed) {
  EXPECT_THAT([] {
    try {
      core::read_document(std::filesystem::temp_directory_path(), "");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  }(), HasSubstr("is a folder, not a JSON file"));
}

TEST(Workflow, NamesThatWouldLeaveTheirFolderAreRefused) {
  for (const std::string& name :
       {std::string("../../../escape"), std::string(""), std::string(100000, 'n'),
        std::string("a/b"), std::string("a\0b", 3), std::string(".hidden")}) {
    nlohmann::json document = minimal();
    document["name"] = name;
    EXPECT_THAT(error_of(document), HasSubstr("w.json: name = ")) << name.size();
    EXPECT_LT(error_of(document).size(), 400u);
  }
  nlohmann::json document = minimal();
  document["report"] = {{"output", "../../etc/x"}};
  EXPECT_THAT(error_of(document), HasSubstr("report.output = \"../../etc/x\": must be a folder"));
}

TEST(Workflow, ListsAndPlansHaveCaps) {
  nlohmann::json document = minimal();
  document["studies"][0]["vary"]["flow.theta_deg"] = std::vector<double>(20000, 24.0);
  EXPECT_THAT(error_of(document), HasSubstr("lists 20000 values, more than 10000"));
  EXPECT_LT(error_of(document).size(), 400u);  // the list is not quoted whole
  document["studies"][0]["vary"] = {{"flow.theta_deg", std::vector<double>(200, 24.0)},
                                    {"scene.seed", std::vector<int>(100, 1)}};
  EXPECT_THAT(error_of(document), HasSubstr("20000 scenes, more than 10000"));
}

TEST(Workflow, VaryPathsAreConfigKeysAndNotPointers) {
  for (const char* path : {"flow.~2", "flow.measure/bin_width", "scene.a b"}) {
    nlohmann::json document = minimal();
    document["studies"][0]["vary"] = {{path, {1}}};
    EXPECT_THAT(error_of(document), HasSubstr("must be a dotted path of config keys")) << path;
  }
  nlohmann::json document = minimal();
  document["studies"][0]["vary"] = {{"scene.box_x.foo", {1}}};
  EXPECT_THAT(error_of(document),
              HasSubstr("w.json: key \"scene.box_x.foo\": scene.box_x holds 10"));
}

}  // namespace
}  // namespace chuteflow::pipeline
