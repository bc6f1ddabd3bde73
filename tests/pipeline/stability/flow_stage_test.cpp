// The flow stage's own options on a real catalog file: VTK snapshots parsed back, the
// target_error_I stop recorded with the run, both validated, and the soft-grain failure message.
#include "pipeline/errors.h"
#include "pipeline/report/vtk_writer.h"
#include "pipeline/stage_registry.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stage_runner.h"
#include "small_bed.h"

#include "db/catalog.h"
#include "tests/db/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace chuteflow::pipeline {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

class FlowStage : public ::testing::Test {
 protected:
  db::testing::ScratchDirectory scratch_{"flow-stage"};
  const std::filesystem::path& dir_ = scratch_.path();

  static StageRequest settle_request() {
    nlohmann::json scene = accuracy::testing::small_scene_json();
    scene["particle_count"] = 180;  // a 5d layer: enough for contacts, cheap to run
    return {StageKind::settle, "bed", scene, {}};
  }

  static StageRequest flow_request(nlohmann::json extra) {
    nlohmann::json config = {{"theta_deg", 25.0},
                             {"duration", 20.0},
                             {"output_interval", 0.1},
                             {"profile_interval", 0.5}};
    config.update(extra);
    return {StageKind::flow, "theta_deg=25", config, {{"settled", {settle_request()}}}};
  }

  StageReport run(const StageRequest& request) {
    db::Catalog catalog = db::Catalog::open(catalog_path());
    CatalogStack catalogs(catalog);
    StageContext context{catalogs, 1, log_, false};
    return run_stage(request, context);
  }

  std::filesystem::path catalog_path() const { return dir_ / "catalog.db"; }

  double scalar(const StageReport& report, const std::string& name) {
    const db::Catalog catalog = db::Catalog::open(catalog_path());
    for (const db::NamedValue& value : catalog.scalars(report.execution)) {
      if (value.name == name) return value.measured.value;
    }
    return std::nan("");
  }

  std::ostringstream log_;
};

TEST_F(FlowStage, WritesVtkSnapshotsThatParseBackWithContactForces) {
  ASSERT_EQ(run(settle_request()).status, db::Status::kDone) << log_.str();
  const StageReport flow = run(flow_request({{"vtk", {{"interval", 5.0}, {"end", 10.0}}}}));
  ASSERT_EQ(flow.status, db::Status::kDone) << flow.message;

  const std::filesystem::path folder = dir_ / "vtk" / flow.key_hash.substr(0, 12);
  EXPECT_THAT(log_.str(), HasSubstr(folder.string()));
  const nlohmann::json index = nlohmann::json::parse(std::ifstream(folder / "flow.vtk.series"));
  ASSERT_EQ(index.at("files").size(), 3u) << index.dump();  // t = 0, 5, 10 of the 20 t0 run
  for (std::size_t k = 0; k < 3; ++k) {
    const nlohmann::json& entry = index.at("files")[k];
    // Snapshot times are whole steps, round(5 / dt) apart: within k dt / 2 of 5 k.
    EXPECT_NEAR(entry.at("time").get<double>(), 5.0 * static_cast<double>(k), 1e-2);
    const report::VtkSnapshot snapshot =
        report::read_vtk_snapshot(folder / entry.at("name").get<std::string>());
    // The 180 grains in id order, then the base spheres (y = 0, ids -1, -2, ...).
    ASSERT_GT(snapshot.position.size(), 180u);
    ASSERT_EQ(snapshot.diameter.size(), snapshot.position.size());
    ASSERT_EQ(snapshot.id.size(), snapshot.position.size());
    int base_loaded = 0;
    for (std::size_t i = 0; i < snapshot.position.size(); ++i) {
      const bool base = i >= 180;
      EXPECT_EQ(snapshot.base[i], base ? 1 : 0) << i;
      EXPECT_EQ(snapshot.id[i], base ? -1 - static_cast<std::int64_t>(i - 180)
                                     : static_cast<std::int64_t>(i));
      if (!base) continue;
      EXPECT_EQ(snapshot.position[i].y(), 0.0);
      if (snapshot.contact_force_magnitude[i] > 0.0) ++base_loaded;
    }
    EXPECT_GT(base_loaded, 0) << "the bed rests on the base: some base sphere carries a force";
    int loaded = 0;
    for (std::size_t i = 0; i < 180; ++i) {
      // Polydispersity 0.05 of the default scene: diameters within 10 % of d.
      EXPECT_NEAR(snapshot.diameter[i], 1.0, 0.1);
      EXPECT_TRUE(std::isfinite(snapshot.contact_force_magnitude[i]));
      EXPECT_GE(snapshot.position[i].y(), -0.5) << "a grain below the base";
      if (snapshot.contact_force_magnitude[i] > 0.0) ++loaded;
    }
    // A dense bed: nearly every grain touches another (the net force is zero only by chance).
    EXPECT_GT(loaded, 150) << "snapshot " << k << " carries no contact forces";
    if (k > 0) {
      double mean_vx = 0.0;
      for (std::size_t i = 0; i < 180; ++i) mean_vx += snapshot.velocity[i].x() / 180.0;
      EXPECT_GT(mean_vx, 0.0) << "at 25 deg the layer moves down the slope (+x)";
    }
  }
  const db::Catalog catalog = db::Catalog::open(catalog_path());
  bool indexed = false;
  for (const auto& a : catalog.artifacts(flow.execution))
    indexed = indexed || a.role == "vtk_series";
  EXPECT_TRUE(indexed) << "the snapshot index is not an artifact of the run";
}

TEST_F(FlowStage, TargetErrorOfIIsRecordedAndAnUnreachableOneRunsToTheCap) {
  ASSERT_EQ(run(settle_request()).status, db::Status::kDone) << log_.str();
  // 1e-4 of I needs ~1e6 t0 of steady flow: never reached within the 20 t0 cap. (That the rule
  // stops a flow early is ConvergenceTest's: the same ConvergenceMonitor and engine hook.)
  const StageReport flow = run(flow_request({{"target_error_I", 1.0e-4}}));
  ASSERT_EQ(flow.status, db::Status::kDone) << flow.message;
  EXPECT_EQ(scalar(flow, "target_error_I"), 1.0e-4);
  EXPECT_EQ(scalar(flow, "stopped_at_target"), 0.0);
  // The engine runs round(duration / dt) steps: the end lies within half a step of 20.
  EXPECT_NEAR(scalar(flow, "stop_time"), 20.0, 1e-3);
  EXPECT_THAT(log_.str(), HasSubstr("target error of I not reached"));

  // The target is part of the run's identity: without it, the same flow is another run.
  const nlohmann::json with =
      canonical_stage_config(StageKind::flow, flow_request({{"target_error_I", 1.0e-4}}).config);
  const nlohmann::json without =
      canonical_stage_config(StageKind::flow, flow_request(nlohmann::json::object()).config);
  EXPECT_EQ(with.at("target_error_I"), 1.0e-4);
  EXPECT_FALSE(without.contains("target_error_I")) << "runs made without a target changed key";
}

TEST_F(FlowStage, AnAdaptiveTimeStepIsStoredWithEveryChange) {
  StageRequest settle = settle_request();
  settle.config["time_step"] = {{"adaptive", nlohmann::json::object()}};
  StageRequest flow_config = flow_request({{"duration", 5.0}});
  flow_config.inputs.at("settled") = {settle};
  ASSERT_EQ(run(settle).status, db::Status::kDone) << log_.str();
  const StageReport flow = run(flow_config);
  ASSERT_EQ(flow.status, db::Status::kDone) << flow.message;
  const std::optional<db::TimeSeries> stored =
      db::Catalog::open(catalog_path()).time_series(flow.execution, "time_steps");
  ASSERT_TRUE(stored.has_value());
  const db::TimeSeries& history = *stored;
  ASSERT_EQ(history.columns.size(), 4u);
  const std::vector<double>& dt = history.columns[2].values;
  ASSERT_FALSE(dt.empty());
  EXPECT_EQ(history.columns[0].values.front(), 0.0);  // the first dt from the tilt
  EXPECT_EQ(scalar(flow, "dt_changes"), static_cast<double>(dt.size() - 1));
  EXPECT_EQ(scalar(flow, "dt_min"), *std::min_element(dt.begin(), dt.end()));
  EXPECT_EQ(scalar(flow, "dt_max"), *std::max_element(dt.begin(), dt.end()));
  EXPECT_EQ(scalar(flow, "dt"), dt.back());
  EXPECT_THAT(log_.str(), HasSubstr(": dt = "));
}

TEST_F(FlowStage, RejectsABadTargetOrSnapshotIntervalNamingTheField) {
  const auto message = [](const nlohmann::json& extra) -> std::string {
    try {
      canonical_stage_config(StageKind::flow, flow_request(extra).config);
    } catch (const InputError& error) {
      return error.what();
    }
    return "accepted";
  };
  EXPECT_THAT(message({{"target_error_I", 1.5}}), HasSubstr("flow.target_error_I"));
  EXPECT_THAT(message({{"target_error_I", "small"}}), HasSubstr("flow.target_error_I"));
  EXPECT_THAT(message({{"vtk", {{"interval", -1.0}}}}), HasSubstr("flow.vtk.interval"));
  EXPECT_THAT(message({{"vtk", {{"interval", 1.0}, {"start", 5.0}, {"end", 2.0}}}}),
              HasSubstr("flow.vtk.end"));
  EXPECT_THAT(message({{"vtk", {{"every", 1.0}}}}), HasSubstr("every"));
}

TEST_F(FlowStage, GrainsTooSoftAreNamedAsTheCauseNotTheTimeStep) {
  ASSERT_EQ(run(settle_request()).status, db::Status::kDone) << log_.str();
  // At E = 1e6 Pa the flowing grains overlap by ~0.03 d (docs/stability.md); an overlap limit of
  // 0.01 d makes that a failure at the default dt = t_c/50, exactly as softer grains fail at the
  // engine's 0.1 d: the cause is the stiffness, and the message must say so.
  const StageReport flow = run(flow_request(
      {{"instability", {{"max_overlap_fraction", 0.01}, {"warn_overlap_fraction", 0.005}}}}));
  ASSERT_EQ(flow.status, db::Status::kUnstable) << flow.message;
  EXPECT_THAT(flow.message, AllOf(HasSubstr("too soft"), HasSubstr("% of d"),
                                  HasSubstr("scene.contact.young_modulus_pa"),
                                  Not(HasSubstr("reduce scene.time_step"))));
  // The remedy is a stiffer grain: (0.01 / 0.005)^(5/2) = 5.7 x the 1e6 Pa of the scene.
  std::smatch remedy;
  ASSERT_TRUE(std::regex_search(flow.message, remedy, std::regex(R"(at least ([0-9.e+]+) Pa)")))
      << flow.message;
  EXPECT_GT(std::stod(remedy[1].str()), 1.0e6) << flow.message;
}

}  // namespace
}  // namespace chuteflow::pipeline
