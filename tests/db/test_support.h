// Shared by the catalog tests and their helper process: a scratch directory and a StageOutputs
// that exercises every record kind.
#pragma once

#include "db/records.h"
#include "db/sha256.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace chuteflow::db::testing {

/// A fresh directory under the system temp dir, removed with its contents on destruction.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("chuteflow-db-" + tag + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The SHA-256 of a file's bytes, to show that a refused operation left the file as it was.
inline std::string file_hash(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return sha256_hex(
      std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
}

inline ExecutionKey sample_key(const std::string& stage, int variant = 0) {
  ExecutionKey key;
  key.stage = stage;
  key.config = {{"theta_deg", 26.0},
                {"steps", 9360},
                {"variant", variant},
                {"contact", {{"e_n", 0.5}, {"mu", 0.5}}}};
  key.input_hashes = {std::string(64, 'a')};
  key.engine_version = "0.1.0-test";
  return key;
}

/// A time series of n samples: t, ke, y_com; values are smooth functions of i.
inline TimeSeries sample_series(const std::string& name, std::size_t n) {
  TimeSeries series{name, {{"t", {}}, {"ke", {}}, {"y_com", {}}}};
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.01 * static_cast<double>(i);
    series.columns[0].values.push_back(t);
    series.columns[1].values.push_back(1.0 / 3.0 + std::sin(t));
    series.columns[2].values.push_back(9.6 + 1e-3 * std::cos(7.0 * t));
  }
  return series;
}

inline Profile sample_profile(const std::string& name, std::size_t bins) {
  Profile profile{name, {}, {{"phi", {}, {}}, {"v_x", {}, {}}}};
  for (std::size_t b = 0; b < bins; ++b) {
    const double y = 0.5 + static_cast<double>(b);
    profile.y.push_back(y);
    profile.fields[0].values.push_back(0.6 - 0.001 * y);
    profile.fields[0].errors.push_back(0.002);
    profile.fields[1].values.push_back(std::pow(y, 1.5) / 7.0);
    profile.fields[1].errors.push_back(0.01 * y);
  }
  return profile;
}

inline BulkResult sample_bulk(double theta_deg) {
  return BulkResult{
      {theta_deg, 0.0}, {21.3, 0.04},  {0.5, 0.0}, {0.41, 0.012}, {0.571, 0.003}, {0.4877, 0.002},
      {0.02, 0.01},     {0.11, 0.008}, 20.0,       20.0,          8000,           "steady"};
}

/// Outputs with every record kind filled (artifacts excluded: they need a store).
inline StageOutputs sample_outputs(std::size_t series_length = 50) {
  StageOutputs outputs;
  outputs.status = Status::kDone;
  outputs.message = "steady after t = 250";
  outputs.wall_time = 12.5;
  outputs.particle_steps_per_second = 1.9e6;
  outputs.scalars = {{"layer_height", {19.2, 0.05}}, {"pressure_base", {11.9, 0.1}}};
  outputs.time_series = {sample_series("flow", series_length), sample_series("blocks", 7)};
  outputs.profiles = {sample_profile("steady", 24), sample_profile("early", 3)};
  outputs.bulk = sample_bulk(26.0);
  outputs.spectra = {{"ke", {0.0, 0.1, 0.2, 0.3}, {1.0, 0.25, 0.5, 0.125}, 0.2, 0.1, "steady"},
                     {"y_com", {0.0, 0.1}, {0.0, 3.0}, 0.1, 0.1, "oscillating"}};
  FitResult fit;
  fit.laws = {{"mu",
               "mk",
               {{"mu_s", 0.36, 0.01, true}, {"I_0", 0.28, 0.05, true}},
               {2.1, 12, 10, 0.21, -3.5, -1.2}},
              {"phi",
               "power",
               {{"phi_max", 0.6, 0.002, true}, {"a", 0.12, 0.0, false}},
               {1.0, 12, 10, 0.1, -5.0, -3.0}}};
  fit.covariance = {1e-4, 2e-5, 0, 0, 2e-5, 2.5e-3, 0, 0, 0, 0, 4e-6, 0, 0, 0, 0, 0};
  fit.total = {3.1, 24, 20, 0.155, -8.5, -4.2};
  fit.runs = {ExecutionId{1}};
  fit.options = {{"loss", "huber"}, {"scale", 0.1}};
  fit.solver_report = "Ceres Solver Report: Iterations: 12, Termination: CONVERGENCE";
  outputs.fit = fit;
  Prediction prediction;
  prediction.theta_deg = 28.0;
  prediction.inputs = {{"settled_height", 20}};
  prediction.outcome = "steady";
  prediction.inertial_number = 0.52;
  prediction.phi = 0.56;
  prediction.flowing_height = 22.1;
  prediction.mu = 0.5317;
  prediction.compared_run = ExecutionId{1};
  prediction.profiles = {sample_profile("steady", 5)};
  prediction.errors = {{"phi", "relative_bulk", 0.012}, {"v_x", "rms_profile", 0.05}};
  outputs.predictions = {prediction, Prediction{30.0, {}, "no_root", 0, 0, 0, 0, {}, {}, {}, {}}};
  return outputs;
}

}  // namespace chuteflow::db::testing
