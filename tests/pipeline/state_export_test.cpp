// `chuteflow export` over a real catalog: a stored state comes out as a data file that imports
// back to the same particles, a dump frame and VTK; a wrong run or role is named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "db/catalog.h"
#include "dem/drivers/settle.h"
#include "dem/io/lammps_data.h"
#include "dem/presets.h"
#include "dem/serialization.h"
#include "pipeline/errors.h"
#include "pipeline/state_export.h"

namespace chuteflow::pipeline {
namespace {

using ::testing::HasSubstr;

class StateExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("chuteflow-export-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    state_ = dem::insert_particles(dem::paper_scene(6.0, 60));
    state_.particles.velocity[7] = Eigen::Vector3d(0.5, -0.25, 3.0);
    db::Catalog catalog = db::Catalog::open(dir_ / "c.db");
    settle_ = catalog.begin_execution({"settle", {{"n", 60}}, {}, "test"});
    db::StageOutputs outputs;
    outputs.artifacts.push_back(
        {"settled_state", catalog.store_artifact("state", dem::serialize(state_))});
    catalog.commit_stage(settle_, outputs);
    empty_ = catalog.begin_execution({"fit", {{"n", 1}}, {}, "test"});
    catalog.commit_stage(empty_, db::StageOutputs{});
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  StateExportRequest request(std::int64_t run, std::string role = "") const {
    return {dir_ / "c.db", run, std::move(role), dir_ / "bed", {}};
  }
  std::string error_of(const StateExportRequest& r) const {
    try {
      export_state(r);
    } catch (const InputError& error) {
      return error.what();
    }
    return "no error";
  }

  std::filesystem::path dir_;
  dem::State state_;
  db::ExecutionId settle_;
  db::ExecutionId empty_;
};

TEST_F(StateExport, WritesTheThreeFilesAndTheDataImportsBack) {
  const std::vector<std::filesystem::path> written = export_state(request(settle_.value));
  ASSERT_EQ(written.size(), 3u);
  for (const auto& path : written) EXPECT_TRUE(std::filesystem::exists(path)) << path;
  std::ifstream in(dir_ / "bed.data");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const dem::State back =
      dem::io::state_from_lammps_data(dem::io::parse_lammps_data(text), state_.scene);
  ASSERT_EQ(back.particles.size(), state_.particles.size());
  // SI and back: a few ulp of values of order 1-10 (dem_lammps_data_test).
  EXPECT_LT((back.particles.velocity[7] - state_.particles.velocity[7]).norm(), 1.0e-13);
  EXPECT_LT((back.particles.position[59] - state_.particles.position[59]).norm(), 1.0e-13);
  std::ifstream dump(dir_ / "bed.dump");
  std::string first;
  std::getline(dump, first);
  EXPECT_EQ(first, "ITEM: TIMESTEP");
}

TEST_F(StateExport, NamesAMissingRunOrRole) {
  EXPECT_THAT(error_of(request(99)), HasSubstr("run 99: no such run"));
  EXPECT_THAT(error_of(request(empty_.value)), HasSubstr("holds no state"));
  EXPECT_THAT(error_of(request(settle_.value, "final_state")),
              HasSubstr("no state with role 'final_state'; it has settled_state"));
  StateExportRequest missing = request(settle_.value);
  missing.catalog = dir_ / "none.db";
  EXPECT_THAT(error_of(missing), HasSubstr("no catalog there"));
}

}  // namespace
}  // namespace chuteflow::pipeline
