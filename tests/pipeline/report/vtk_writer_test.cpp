#include "pipeline/report/errors.h"
#include "pipeline/report/vtk_writer.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <random>
#include <unistd.h>

namespace chuteflow::pipeline::report {
namespace {

dem::ParticleFrame random_frame(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  dem::ParticleFrame frame;
  frame.time = 123.456789012345;
  frame.box_x = 20.0;
  frame.box_z = 20.0;
  frame.theta_rad = 0.4537856;
  for (int k = 0; k < n; ++k) {
    frame.position.emplace_back(10.0 + 10.0 * u(random), 20.0 + 19.0 * u(random), 10.0 + 10.0 * u(random));
    frame.velocity.emplace_back(5.0 * u(random), u(random), u(random));
    frame.angular_velocity.emplace_back(u(random), u(random), u(random));
    frame.radius.push_back(0.5 + 0.025 * u(random));
    frame.mass.push_back(1.0);
  }
  for (int k = 0; k + 1 < n; k += 2) {
    frame.contacts.push_back({k, k + 1, Eigen::Vector3d(0.0, 1.0, 0.0), Eigen::Vector3d(u(random), 2.0, 0.0)});
  }
  frame.contacts.push_back({0, -1, Eigen::Vector3d(0.0, 1.0, 0.0), Eigen::Vector3d(0.0, 3.0, 0.0)});
  return frame;
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("chuteflow-vtk-" + std::to_string(::getpid()) + "-" + name);
}

TEST(VtkWriterTest, NetContactForceActsOnBothPartners) {
  dem::ParticleFrame frame;
  frame.position.assign(3, Eigen::Vector3d::Zero());
  frame.contacts.push_back({0, 1, Eigen::Vector3d::UnitX(), Eigen::Vector3d(3.0, 4.0, 0.0)});
  frame.contacts.push_back({1, -1, Eigen::Vector3d::UnitY(), Eigen::Vector3d(3.0, 4.0, 0.0)});
  const auto f = contact_force_magnitude(frame);
  // Particle 0: (3,4,0); particle 1: -(3,4,0) + (3,4,0) = 0; particle 2: no contact.
  EXPECT_DOUBLE_EQ(f[0], 5.0);
  EXPECT_DOUBLE_EQ(f[1], 0.0);
  EXPECT_DOUBLE_EQ(f[2], 0.0);
}

// The base spheres follow the particles: ids -1 - b, flagged, at rest, each with the force of the
// base contacts whose partner centre is nearest to it (across the periodic x boundary too).
TEST(VtkWriterTest, BaseSpheresFollowTheParticlesWithIdsAndTheirForces) {
  dem::ParticleFrame frame;
  frame.box_x = frame.box_z = 4.0;
  frame.position = {{0.2, 1.5, 1.0}, {3.0, 1.4, 3.0}};
  frame.velocity = {{1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}};
  frame.angular_velocity.assign(2, Eigen::Vector3d::Zero());
  frame.radius = {0.5, 0.5};
  // Particle 0 rests on base sphere 1 (centre (3, 0, 1), across x = 0), particle 1 on sphere 0.
  frame.contacts.push_back({0, -1, Eigen::Vector3d(1.2, 1.5, 0.0), Eigen::Vector3d(0.0, 3.0, 4.0)});
  frame.contacts.push_back({1, -1, Eigen::Vector3d(2.0, 1.4, 2.0), Eigen::Vector3d(0.0, 1.0, 0.0)});
  const VtkBase base{{{1.0, 0.0, 1.0}, {3.0, 0.0, 1.0}, {1.0, 0.0, 3.0}}, 1.0};
  const auto force = base_force_magnitude(frame, base);
  EXPECT_EQ(force, (std::vector<double>{1.0, 5.0, 0.0}));

  const auto path = temp_path("base.vtk");
  write_vtk_snapshot(frame, path, {17}, base);
  const auto back = read_vtk_snapshot(path);
  EXPECT_EQ(back.id, (std::vector<std::int64_t>{0, 1, -1, -2, -3}));
  EXPECT_EQ(back.base, (std::vector<int>{0, 0, 1, 1, 1}));
  EXPECT_EQ(back.position[3], base.centres[1]);
  EXPECT_EQ(back.diameter, (std::vector<double>{1.0, 1.0, 2.0, 2.0, 2.0}));
  EXPECT_EQ(back.velocity[0], frame.velocity[0]);
  EXPECT_EQ(back.velocity[2], Eigen::Vector3d::Zero());
  EXPECT_EQ(back.contact_force_magnitude[2], 1.0);
  EXPECT_EQ(back.contact_force_magnitude[3], 5.0);
  std::filesystem::remove(path);
}

TEST(VtkWriterTest, RoundTripsToTheWrittenPrecision) {
  const auto frame = random_frame(200, 7);
  const auto path = temp_path("round-trip.vtk");
  write_vtk_snapshot(frame, path, {9});
  const auto back = read_vtk_snapshot(path);
  ASSERT_EQ(back.position.size(), frame.position.size());
  // 9 significant digits: relative rounding error at most 5e-9 of each value.
  const auto close = [](double a, double b) { return std::abs(a - b) <= 5e-9 * std::abs(b) + 1e-300; };
  EXPECT_TRUE(close(back.time, frame.time));
  const auto forces = contact_force_magnitude(frame);
  for (std::size_t k = 0; k < frame.position.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(close(back.position[k][c], frame.position[k][c])) << k;
      EXPECT_TRUE(close(back.velocity[k][c], frame.velocity[k][c])) << k;
      EXPECT_TRUE(close(back.angular_velocity[k][c], frame.angular_velocity[k][c])) << k;
    }
    EXPECT_TRUE(close(back.diameter[k], 2.0 * frame.radius[k])) << k;
    EXPECT_TRUE(close(back.contact_force_magnitude[k], forces[k])) << k;
  }
  std::filesystem::remove(path);
}

TEST(VtkWriterTest, SeventeenDigitsRoundTripExactly) {
  const auto frame = random_frame(50, 11);
  const auto path = temp_path("exact.vtk");
  write_vtk_snapshot(frame, path, {17});
  const auto back = read_vtk_snapshot(path);
  EXPECT_EQ(back.position, frame.position);
  EXPECT_EQ(back.velocity, frame.velocity);
  EXPECT_EQ(back.time, frame.time);
  std::filesystem::remove(path);
}

TEST(VtkWriterTest, SeriesWritesNumberedFilesAndAnIndex) {
  const auto dir = temp_path("series");
  std::filesystem::remove_all(dir);
  VtkSnapshotSeries series(dir, "flow");
  auto frame = random_frame(10, 3);
  series.write(frame);
  frame.time = 130.0;
  const auto second = series.write(frame);
  EXPECT_EQ(second.filename(), "flow_000001.vtk");
  EXPECT_EQ(read_vtk_snapshot(second).time, 130.0);
  std::ifstream in(series.index_path());
  const auto index = nlohmann::json::parse(in);
  EXPECT_EQ(index.at("file-series-version"), "1.0");
  ASSERT_EQ(index.at("files").size(), 2u);
  EXPECT_EQ(index["files"][0]["name"], "flow_000000.vtk");
  EXPECT_EQ(index["files"][1]["time"], 130.0);
  std::filesystem::remove_all(dir);
}

TEST(VtkWriterTest, RejectsBadInput) {
  EXPECT_THROW(VtkSnapshotOptions{0}.validate(), ReportConfigError);
  EXPECT_THROW(VtkSnapshotOptions{18}.validate(), ReportConfigError);
  auto frame = random_frame(5, 1);
  frame.radius.pop_back();
  EXPECT_THROW(write_vtk_snapshot(frame, temp_path("bad.vtk")), ReportIoError);
  const auto garbage = temp_path("garbage.vtk");
  std::ofstream(garbage) << "# vtk DataFile Version 3.0\ntitle\nBINARY\n";
  EXPECT_THROW(read_vtk_snapshot(garbage), ReportIoError);
  std::filesystem::remove(garbage);
}

}  // namespace
}  // namespace chuteflow::pipeline::report
