// Leave-one-out prediction of synthetic runs: with the generating laws the held-out runs are
// predicted to within their error bars; with a law of the wrong shape they are not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "fit/errors.h"
#include "fit/out_of_sample.h"
#include "synthetic.h"

namespace chuteflow::fit {
namespace {

using testing::PointNoise;
using testing::ProfileNoise;
using testing::synthetic_run;

/// Seven runs at 24-36 deg, H_min = 35, from the paper's laws with noise.
std::vector<RunData> paper_runs(std::uint32_t seed) {
  std::mt19937 random(seed);
  std::vector<RunData> runs;
  for (double theta = 24.0; theta <= 36.0; theta += 2.0) {
    runs.push_back(synthetic_run(patro2024(), theta, 35.0, 0.1, ProfileNoise{}, PointNoise{}, random));
  }
  return runs;
}

FitOptions profile_options() {
  FitOptions options;
  options.predict.scan_intervals = 400;  // the profile fit solves the balance at every step
  return options;
}

void print(const OutOfSample& o) {
  std::printf("  %-8s chi2/sample %.3f  rms bulk pull %.3f  predicted %zu\n", o.method.c_str(),
              o.chi2_per_sample, o.rms_bulk_pull, o.predicted_runs);
  for (const auto& run : o.runs) {
    if (!run.predicted()) std::printf("    %s: %s\n", run.run_id.c_str(), run.outcome.c_str());
  }
}

// Every run left out is predicted by the profiles fitted to the other six. A prediction adds
// the fitted laws' own error to the noise, so the chi^2 per sample exceeds 1 a little: [0.8, 1.5]
// (1 +- 0.05 from the ~1000 samples' noise, and up to ~+0.3 from six runs' parameter errors,
// extrapolated at 24 and 36 deg; seed 41 gives 1.28). The bulk pulls likewise: RMS in
// [0.5, 2.0] over 35 pulls. The six bulk points alone leave some of the twelve parameters
// unidentifiable (MK's four from six values of mu); their best-fit curves still predict (seed
// 41: 6 of 7 runs, 36 deg extrapolated to an accelerating flow, chi^2 per sample 6.9), but at
// least twice worse per sample than the profiles': the profiles method is the better predictor.
TEST(LeaveOneOut, ProfilesPredictHeldOutRunsOfTheGeneratingLaws) {
  const auto runs = paper_runs(41);
  const OutOfSample profiles = leave_one_out(runs, FitMethod::kProfiles, profile_options());
  const OutOfSample points = leave_one_out(runs, FitMethod::kPoints, profile_options());
  print(profiles);
  print(points);
  EXPECT_EQ(profiles.method, "profiles");
  ASSERT_EQ(profiles.runs.size(), runs.size());
  EXPECT_EQ(profiles.predicted_runs, runs.size());
  for (const auto& run : profiles.runs) {
    EXPECT_TRUE(run.predicted()) << run.run_id << ": " << run.outcome;
    EXPECT_GT(run.profile_samples, 100u) << run.run_id;
    EXPECT_EQ(run.bulk_pulls.size(), 5u) << run.run_id;
  }
  EXPECT_GT(profiles.chi2_per_sample, 0.8);
  EXPECT_LT(profiles.chi2_per_sample, 1.5);
  EXPECT_GT(profiles.rms_bulk_pull, 0.5);
  EXPECT_LT(profiles.rms_bulk_pull, 2.0);
  EXPECT_GE(points.predicted_runs, 4u);
  EXPECT_GT(points.chi2_per_sample, 2.0 * profiles.chi2_per_sample);
  EXPECT_EQ(better_predictor(points, profiles), "profiles");
  const nlohmann::json j = profiles;
  EXPECT_EQ(j["runs"].size(), runs.size());
  EXPECT_EQ(j["method"], "profiles");
  EXPECT_GT(j["runs"][0]["unidentifiable_parameters"].get<int>() +
                nlohmann::json(points)["runs"][0]["unidentifiable_parameters"].get<int>(),
            0);  // the six bulk points leave some parameter undetermined
}

// A friction law that cannot bend down past I ~ 1.7 (JFP on MK data reaching I ~ 1.8 at
// 36 deg) predicts the runs both laws predict worse than the generating MK law.
TEST(LeaveOneOut, WrongLawPredictsWorse) {
  const auto runs = paper_runs(43);
  FitOptions jfp = profile_options();
  jfp.laws.friction = "jfp";
  OutOfSample mk = leave_one_out(runs, FitMethod::kProfiles, profile_options());
  OutOfSample wrong = leave_one_out(runs, FitMethod::kProfiles, jfp);
  print(mk);
  print(wrong);
  ASSERT_GE(mk.predicted_runs, 5u);
  wrong.method = "jfp";  // better_predictor names the method: tell the two apart
  mk.method = "mk";
  EXPECT_EQ(better_predictor(wrong, mk), "mk");
}

TEST(LeaveOneOut, NeedsTwoRuns) {
  const auto runs = paper_runs(1);
  EXPECT_THROW(leave_one_out(std::span(runs).first(1), FitMethod::kPoints, FitOptions{}),
               FitInputError);
  EXPECT_THROW(method_from_name("bins", "fit.method"), FitInputError);
  EXPECT_EQ(method_from_name("profiles", "fit.method"), FitMethod::kProfiles);
}

}  // namespace
}  // namespace chuteflow::fit
