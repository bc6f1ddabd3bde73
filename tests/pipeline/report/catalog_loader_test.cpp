// load_report_data on a real catalog file: a flow, its sample, a fit and a prediction written
// through the catalog's API come back as the report's records.
#include "pipeline/report/catalog_loader.h"
#include "pipeline/report/errors.h"

#include "fit/predict.h"
#include "fit/rheology.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <fstream>

namespace chuteflow::pipeline::report {
namespace {

class CatalogLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("chuteflow-loader-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  db::ExecutionId run(db::Catalog& catalog, const std::string& stage, nlohmann::json config,
                      std::vector<std::string> inputs, db::StageOutputs outputs) {
    const db::ExecutionKey key{stage, std::move(config), std::move(inputs), "test"};
    const auto id = catalog.begin_execution(key);
    catalog.commit_stage(id, outputs);
    return id;
  }

  /// A done flow at theta with this series and a profile_frames artifact; returns the artifact's
  /// hash, the input by which a sample is found to have read it.
  std::string flow_run(db::Catalog& catalog, double theta, db::TimeSeries series) {
    const std::string frames = "frames at " + std::to_string(theta);
    const auto ref = catalog.store_artifact("profile_frames", std::as_bytes(std::span(frames)));
    db::StageOutputs flow;
    flow.artifacts.push_back({"profile_frames", ref});
    flow.time_series.push_back(std::move(series));
    run(catalog, "flow", {{"theta_deg", theta}}, {}, flow);
    return ref.hash;
  }

  std::filesystem::path dir_;
};

TEST_F(CatalogLoaderTest, ReadsRunsSeriesBulkProfilesSpectraFitsAndPredictions) {
  auto catalog = db::Catalog::open(dir_ / "catalog.db");

  const std::string frames = "profile frames";
  const auto frames_ref =
      catalog.store_artifact("profile_frames", std::as_bytes(std::span(frames)));
  db::StageOutputs flow;
  flow.wall_time = 12.5;
  flow.particle_steps_per_second = 2.0e6;
  flow.artifacts.push_back({"profile_frames", frames_ref});
  flow.time_series.push_back({"flow",
                              {{"t", {0.0, 1.0, 2.0}},
                               {"ke", {0.0, 3.0, 4.0}},
                               {"y_com", {10.0, 10.5, 10.4}},
                               {"surface_height", {20.0, 21.0, 20.5}}}});
  flow.scalars = {{"steps", {1000.0, 0.0}},
                  {"max_overlap", {0.0412, 0.0}},
                  {"overlap_above_5_percent", {0.0, 0.0}},
                  {"overlap_above_10_percent", {0.0, 0.0}},
                  {"max_impact_speed", {11.5, 0.0}},
                  {"contact_steps", {2.5e6, 0.0}}};
  const auto flow_id = run(catalog, "flow", {{"theta_deg", 26.0}}, {}, flow);

  db::StageOutputs sample;
  db::BulkResult bulk;
  bulk.theta_deg = {26.0, 0.0};
  bulk.layer_height = {40.0, 0.0};
  bulk.inertial_number = {0.48, 0.01};
  bulk.phi = {0.52, 0.003};
  bulk.mu = {0.62, 0.01};
  bulk.n1_over_p = {0.1, 0.01};
  bulk.n2_over_p = {0.2, 0.01};
  bulk.box_x = 20.0;
  bulk.box_z = 20.0;
  sample.bulk = bulk;
  sample.scalars = {{"t95", {57.0, 0.0}},
                    {"steady_kinetic_energy", {38.0, 0.7}},
                    {"h_bulk", {45.9, 0.3}},
                    {"slip_velocity", {0.3, 0.05}}};
  sample.profiles.push_back(
      {"steady", {1.0, 2.0}, {{"vx", {1.0, 2.0}, {0.1, 0.1}}, {"phi", {0.55, 0.54}, {0.0, 0.0}}}});
  sample.spectra.push_back({"y_com", {0.1, 0.2}, {0.01, 0.05}, 0.2, 0.1, "oscillating"});
  sample.spectra.push_back({"other", {0.1}, {0.0}, 0.1, 0.1, ""});
  // The steady window the sample analysed and its per-frame h_bulk over it.
  const std::string analysis =
      R"({"steady": {"verdict": "steady", "onset_time": 1.0}, "window": {"start": 1.0, "end": 2.0}})";
  sample.artifacts.push_back(
      {"sample_result",
       catalog.store_artifact("sample_result", std::as_bytes(std::span(analysis)))});
  sample.time_series.push_back(
      {"sample", {{"t", {1.0, 1.5, 2.0}}, {"h_bulk", {45.0, 46.0, 45.5}}}});
  const auto sample_id = run(catalog, "sample", {{"window", 100}}, {frames_ref.hash}, sample);

  db::StageOutputs fit;
  db::FitResult result;
  result.laws.push_back(
      {"n1_over_p", "n1_linear", {{"A", 0.2, 0.01, true}, {"B", -0.003, 0.002, true}}, {}});
  result.covariance = {1e-4, 0.0, 0.0, 4e-6};
  result.runs = {sample_id};
  fit.fit = result;
  run(catalog, "fit", {{"model", "mk"}}, {}, fit);
  // A later fit with another friction law: its laws join the first fit's, none is dropped.
  db::StageOutputs later;
  db::FitResult jfp;
  jfp.laws.push_back(
      {"mu",
       "jfp",
       {{"mu_s", 0.38, 0.01, true}, {"mu_2", 0.9, 0.02, true}, {"I0", 0.5, 0.05, true}},
       {}});
  jfp.laws.push_back(
      {"n1_over_p", "n1_linear", {{"A", 0.3, 0.01, true}, {"B", 0.0, 0.002, true}}, {}});
  // Row-major 5 x 5: the JFP block (3 x 3) first, then n1_linear's (2 x 2) with a covariance.
  jfp.covariance.assign(25, 0.0);
  for (int k = 0; k < 3; ++k) jfp.covariance[k * 5 + k] = 1e-4;
  jfp.covariance[3 * 5 + 3] = 1e-4;
  jfp.covariance[3 * 5 + 4] = jfp.covariance[4 * 5 + 3] = 2e-5;
  jfp.covariance[4 * 5 + 4] = 4e-6;
  later.fit = jfp;
  run(catalog, "fit", {{"model", "jfp"}}, {}, later);

  db::StageOutputs predict;
  db::Prediction prediction;
  prediction.theta_deg = 26.0;
  prediction.inputs = {{"settled_height", 40.0}};
  prediction.inertial_number = 0.47;
  prediction.phi = 0.53;
  prediction.flowing_height = 45.0;
  prediction.compared_run = sample_id;
  prediction.profiles.push_back({"predicted", {1.0, 2.0}, {{"vx", {1.1, 2.1}, {0.0, 0.0}}}});
  predict.predictions.push_back(prediction);
  run(catalog, "predict",
      {{"laws", "patro2024"}, {"options", {{"normal_stress_differences", false}}}}, {}, predict);

  const ReportData data = load_report_data(catalog);
  ASSERT_EQ(data.runs.size(), 5u);
  EXPECT_EQ(data.runs[0].stage, "flow");
  EXPECT_EQ(data.runs[0].status, "done");
  EXPECT_EQ(data.runs[0].wall_time_s, 12.5);
  EXPECT_EQ(data.runs[0].particle_steps_per_s, 2.0e6);
  // The flow takes the label of the sample that read it.
  EXPECT_EQ(data.runs[0].label.layer_height, 40.0);
  // The sample measured no wall time: the catalog's start and end stamps give it.
  EXPECT_EQ(data.runs[1].stage, "sample");
  EXPECT_GE(data.runs[1].wall_time_s, 0.0);
  EXPECT_LT(data.runs[1].wall_time_s, 60.0) << "a commit right after its begin";

  // The flow's contact figures, labelled with the flow's own id and its sample's layer.
  ASSERT_EQ(data.contacts.size(), 1u);
  EXPECT_EQ(data.contacts[0].label.run_id, std::to_string(flow_id.value));
  EXPECT_EQ(data.contacts[0].label.layer_height, 40.0);
  EXPECT_EQ(data.contacts[0].max_overlap, 0.0412);
  EXPECT_EQ(data.contacts[0].above_5_percent, 0.0);
  EXPECT_EQ(data.contacts[0].max_impact_speed, 11.5);
  EXPECT_EQ(data.contacts[0].contact_steps, 2.5e6);

  ASSERT_EQ(data.series.size(), 1u);
  EXPECT_EQ(data.series[0].kinetic_energy, (std::vector<double>{0.0, 3.0, 4.0}));
  // h_bulk is the sample's, at its own times; the flow's surface height is not drawn for it.
  EXPECT_EQ(data.series[0].bulk_height, (std::vector<double>{45.0, 46.0, 45.5}));
  EXPECT_EQ(data.series[0].bulk_height_time, (std::vector<double>{1.0, 1.5, 2.0}));
  EXPECT_EQ(data.series[0].steady_from, 1.0);
  EXPECT_EQ(data.series[0].steady_to, 2.0);
  EXPECT_EQ(data.series[0].no_window_reason, "");
  EXPECT_EQ(data.series[0].label.theta_deg, 26.0);

  ASSERT_EQ(data.bulk.size(), 1u);
  EXPECT_EQ(data.bulk[0].inertial_number.value, 0.48);
  EXPECT_EQ(data.bulk[0].bulk_height.value, 45.9);
  EXPECT_EQ(data.bulk[0].slip_velocity.error, 0.05);
  EXPECT_EQ(data.bulk[0].kinetic_energy.value, 38.0);
  EXPECT_EQ(data.bulk[0].t95, 57.0);
  ASSERT_EQ(data.rheology.size(), 1u);
  EXPECT_EQ(data.rheology[0].mu, 0.62);

  ASSERT_EQ(data.profiles.size(), 1u);
  EXPECT_EQ(data.profiles[0].velocity_x, (std::vector<double>{1.0, 2.0}));
  EXPECT_TRUE(std::isnan(data.profiles[0].pressure[0]))
      << "a field the sample did not store is missing";
  ASSERT_EQ(data.spectra.size(), 1u) << "only the report's three signals are kept";
  EXPECT_EQ(data.spectra[0].dominant_frequency, 0.2);

  // The later fit's laws come first; its n1_linear wins over the earlier one.
  ASSERT_EQ(data.fits.size(), 2u);
  EXPECT_EQ(data.fits[0].law, "jfp");
  EXPECT_EQ(data.fits[0].quantity, RheologyQuantity::kFriction);
  const LawFit& n1 = data.fits[1];
  EXPECT_EQ(n1.law, "n1_linear");
  EXPECT_EQ(n1.quantity, RheologyQuantity::kN1OverP);
  EXPECT_EQ(n1.parameters[0].value, 0.3);
  ASSERT_FALSE(n1.curve.x.empty());
  // The band is n1's block of the joint covariance: 1.96 sqrt(I^2 C_AA + 2 I C_AB + C_BB).
  // Central differences of a linear law are exact up to rounding (~1e-10).
  const double i = n1.curve.x.front();
  EXPECT_NEAR(n1.curve.upper.front() - n1.curve.y.front(),
              1.96 * std::sqrt(i * i * 1e-4 + 2.0 * i * 2e-5 + 4e-6), 1e-9);

  // The recorded prediction, then its counterpart with N1 and N2 computed from the paper's laws
  // for Fig. 14 (the fits here have no fit_result artifact, so they add none).
  ASSERT_EQ(data.predictions.size(), 2u);
  EXPECT_TRUE(data.predictions[1].with_normal_stress_differences);
  EXPECT_EQ(data.predictions[1].laws, "patro2024");
  EXPECT_EQ(data.predictions[1].theta_deg, 26.0);
  EXPECT_EQ(data.predictions[0].model, "mk");
  EXPECT_EQ(data.predictions[0].laws, "patro2024");
  EXPECT_FALSE(data.predictions[0].with_normal_stress_differences);
  EXPECT_EQ(data.predictions[0].layer_height, 40.0);
  ASSERT_EQ(data.predicted_profiles.size(), 1u);
  EXPECT_EQ(data.predicted_profiles[0].label.run_id, data.profiles[0].label.run_id);
}

// An accelerating run has no steady window: its series still comes (Fig. 3 shows its approach)
// with the reason, and it gives no bulk or rheology row.
TEST_F(CatalogLoaderTest, ANonSteadyRunComesWithoutAWindowAndSaysWhy) {
  auto catalog = db::Catalog::open(dir_ / "accelerating.db");
  const std::string frames = flow_run(
      catalog, 40.0, {"flow", {{"t", {0.0, 1.0}}, {"ke", {1.0, 2.0}}, {"y_com", {5.0, 5.1}}}});
  db::StageOutputs sample;
  sample.status = db::Status::kAccelerating;
  db::BulkResult bulk;
  bulk.theta_deg = {40.0, 0.0};
  bulk.layer_height = {10.0, 0.0};
  bulk.inertial_number = bulk.phi = bulk.mu = bulk.n1_over_p =
      bulk.n2_over_p = {kMissing, kMissing};
  bulk.verdict = "accelerating";
  sample.bulk = bulk;
  const std::string analysis =
      R"({"steady": {"verdict": "accelerating", "onset_time": null}, "window": {"start": null, "end": null}})";
  sample.artifacts.push_back(
      {"sample_result",
       catalog.store_artifact("sample_result", std::as_bytes(std::span(analysis)))});
  run(catalog, "sample", {{"window", 100}}, {frames}, sample);

  const ReportData data = load_report_data(catalog);
  ASSERT_EQ(data.series.size(), 1u);
  EXPECT_EQ(data.series[0].label.theta_deg, 40.0);
  EXPECT_EQ(data.series[0].label.layer_height, 10.0) << "labelled by its sample";
  EXPECT_TRUE(std::isnan(data.series[0].steady_from));
  EXPECT_EQ(data.series[0].no_window_reason, "not steady: accelerating");
  EXPECT_TRUE(data.bulk.empty());
  EXPECT_TRUE(data.rheology.empty());
}

// The predict stage records bulk values only: the profile figures' lines are computed from the
// laws at each DEM run's angle, settled height and slip velocity.
TEST_F(CatalogLoaderTest, PredictsTheProfileOfEachDemRunFromTheLaws) {
  auto catalog = db::Catalog::open(dir_ / "profiles.db");
  const std::string frames = flow_run(catalog, 30.0, {"flow", {{"t", {0.0}}}});
  db::StageOutputs sample;
  db::BulkResult bulk;
  bulk.theta_deg = {30.0, 0.0};
  bulk.layer_height = {20.0, 0.0};
  bulk.inertial_number = bulk.phi = bulk.mu = bulk.n1_over_p = bulk.n2_over_p = {0.4, 0.01};
  sample.bulk = bulk;
  sample.scalars = {{"slip_velocity", {0.2, 0.01}}};
  // tau_yx < 0 in the DEM frame.
  sample.profiles.push_back({"steady", {1.0, 2.0}, {{"tau_yx", {-8.0, -7.5}, {0.1, 0.1}}}});
  run(catalog, "sample", {{"window", 100}}, {frames}, sample);
  db::StageOutputs predict;
  db::Prediction row;
  row.theta_deg = 30.0;
  row.inputs = {{"laws", "patro2024"}, {"settled_height", 20.0}};
  row.outcome = "steady";
  predict.predictions.push_back(row);
  run(catalog, "predict", {{"laws", "patro2024"}, {"theta_deg", 30.0}}, {}, predict);

  const ReportData data = load_report_data(catalog);
  ASSERT_EQ(data.profiles.size(), 1u);
  ASSERT_EQ(data.predicted_profiles.size(), 1u);
  const Profile& line = data.predicted_profiles[0];
  EXPECT_EQ(line.label.run_id, data.profiles[0].label.run_id);
  EXPECT_EQ(line.laws, "patro2024");
  const auto expected = fit::predict_bulk(fit::patro2024(), fit::Scene{30.0, 20.0, 0.2});
  ASSERT_TRUE(expected.state.has_value());
  ASSERT_EQ(line.y.size(), 101u);
  EXPECT_EQ(line.y.front(), 0.0);
  EXPECT_DOUBLE_EQ(line.y.back(), expected.state->height) << "up to the predicted surface";
  const std::vector<double> top = {expected.state->height};
  const auto profile = fit::predict_profiles(expected, top);
  EXPECT_DOUBLE_EQ(line.velocity_x.back(), profile.field(fit::ProfileField::kVelocity).front());
  EXPECT_NEAR(line.velocity_x.front(), 0.2, 1e-12) << "the measured slip at the base";
  EXPECT_LT(line.shear_stress.front(), 0.0) << "drawn with the DEM's sign of tau_yx";
}

TEST_F(CatalogLoaderTest, ReadsTheAccuracyStudysPoints) {
  auto catalog = db::Catalog::open(dir_ / "accuracy.db");
  const auto points = dir_ / "accuracy_points.json";
  std::ofstream(points) << R"([{"quantity": "I", "configuration": "reference", "cost_s": 120.5,
    "relative_error": 0.0, "z": 0.0}, {"quantity": "N1/P", "configuration": "dt-x2", "cost_s": 60.0,
    "relative_error": null}])";
  const ReportData data = load_report_data(catalog, {"study", {}, points});
  ASSERT_EQ(data.accuracy.size(), 2u);
  EXPECT_EQ(data.accuracy[0].quantity, "I");
  EXPECT_EQ(data.accuracy[0].cost_s, 120.5);
  EXPECT_EQ(data.accuracy[1].configuration, "dt-x2");
  EXPECT_TRUE(std::isnan(data.accuracy[1].relative_error));
  std::ofstream(points) << "{\"not\": \"a list\"}";
  EXPECT_THROW(load_report_data(catalog, {"study", {}, points}), ReportIoError);
}

TEST_F(CatalogLoaderTest, CompletesFig14WithThePredictionsWithoutNormalStressDifferences) {
  auto catalog = db::Catalog::open(dir_ / "fig14.db");
  // The workflow recorded only the paper's laws with N1 and N2 at 30 deg, H_min = 20.
  const fit::BulkPrediction with = fit::predict_bulk(fit::patro2024(), fit::Scene{30.0, 20.0, 0.0});
  ASSERT_TRUE(with.state.has_value());
  db::StageOutputs predict;
  db::Prediction row;
  row.theta_deg = 30.0;
  row.inputs = {{"laws", "patro2024"}, {"settled_height", 20.0}};
  row.outcome = "steady";
  row.inertial_number = with.state->inertial;
  predict.predictions.push_back(row);
  run(catalog, "predict",
      {{"laws", "patro2024"}, {"theta_deg", 30.0}, {"options", nlohmann::json::object()}}, {},
      predict);

  const ReportData data = load_report_data(catalog, {"fig14", {}, {}});
  ASSERT_EQ(data.predictions.size(), 2u);
  const BulkPrediction& without = data.predictions[1];
  EXPECT_FALSE(without.with_normal_stress_differences);
  EXPECT_EQ(without.laws, "patro2024");
  EXPECT_EQ(without.model, "mk");
  EXPECT_EQ(without.theta_deg, 30.0);
  fit::PredictOptions no_nsd;
  no_nsd.normal_stress_differences = false;
  const auto expected = fit::predict_bulk(fit::patro2024(), fit::Scene{30.0, 20.0, 0.0}, no_nsd);
  ASSERT_TRUE(expected.state.has_value());
  EXPECT_DOUBLE_EQ(without.inertial_number, expected.state->inertial);
  // Without N1 and N2 the pressure factor k = 1: another bulk balance, another I (Fig. 14's point).
  EXPECT_GT(std::abs(without.inertial_number - with.state->inertial), 0.01);
}

// A result's message is a warning; a prediction answered inside its range only says so, and a
// failure's message is its error, not a warning.
TEST(WarningOf, TheMessagesOfResultsButNotNotesNorErrors) {
  db::Execution e;
  e.key.stage = "predict";
  e.status = db::Status::kDone;
  e.message = "outside the calibrated range (θ = 38°; calibrated on θ ∈ [22, 30]°): DEM needed";
  EXPECT_EQ(warning_of(e), e.message);
  e.message = "answered from fitted laws, calibrated on θ ∈ [22, 30]°";
  EXPECT_EQ(warning_of(e), "");
  e.key.stage = "sample";
  e.status = db::Status::kArrested;
  e.message = "the flow came to rest";
  EXPECT_EQ(warning_of(e), "the flow came to rest");
  e.status = db::Status::kFailed;
  e.message = "sample: input flow artifact is damaged";
  EXPECT_EQ(warning_of(e), "");
  e.status = db::Status::kDone;
  e.message.clear();
  EXPECT_EQ(warning_of(e), "");
}

TEST_F(CatalogLoaderTest, AnEmptyCatalogGivesEmptyData) {
  auto catalog = db::Catalog::open(dir_ / "empty.db");
  const ReportData data = load_report_data(catalog, {"empty", {}, {}});
  EXPECT_EQ(data.title, "empty");
  EXPECT_TRUE(data.runs.empty());
  EXPECT_TRUE(data.fits.empty());
}

}  // namespace
}  // namespace chuteflow::pipeline::report
