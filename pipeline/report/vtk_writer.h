// Particle snapshots for ParaView: legacy-VTK PolyData files (ASCII, format version 3.0), one
// vertex per flowing particle, then one per fixed base sphere, plus a ParaView file-series index
// (".vtk.series", JSON) that gives each snapshot its simulation time.
//
// Point data written per point (units of dem/units.h):
//   id                       a flowing particle's stable id 0..N-1 (the same grain in every
//                            snapshot); a base sphere b: -1 - b (the engine's contact convention)
//   base                     1 for a base sphere, 0 for a flowing particle
//   velocity                 [sqrt(g d)] (0 for the base)
//   angular_velocity         [1 / sqrt(d/g)] (0 for the base)
//   diameter                 [d]
//   contact_force_magnitude  |sum of the contact forces on the point| [m g]
// The dataset's field data holds TIME (the frame's time, [sqrt(d/g)]). In ParaView, a Glyph
// filter (Sphere, scale by diameter) draws the grains; Threshold on `base` shows one kind.
//
// ASCII is chosen over binary so the files can be read by eye and diffed; a snapshot of the paper's
// 8000 particles is about 1.5 MB.
#pragma once

#include "dem/frame.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace chuteflow::pipeline::report {

struct VtkSnapshotOptions {
  /// Significant digits of every number written: 9 round-trips a float, 17 a double.
  int precision = 9;

  void validate() const;
};

/// Magnitude of the net contact force on each flowing particle (a contact between two flowing
/// particles acts on both, with opposite signs).
std::vector<double> contact_force_magnitude(const dem::ParticleFrame& frame);

/// The fixed base spheres of a scene (dem::State::base_position, base_radius).
struct VtkBase {
  std::vector<Eigen::Vector3d> centres;
  double radius = 1.0;
};

/// Magnitude of the net contact force on each base sphere: each base contact of the frame goes
/// to the base sphere nearest to its partner's centre (the branch vector's origin).
std::vector<double> base_force_magnitude(const dem::ParticleFrame& frame, const VtkBase& base);

/// Writes one frame, and the base spheres after its particles, as a legacy-VTK PolyData file.
/// Throws ReportIoError if the file cannot be written.
void write_vtk_snapshot(const dem::ParticleFrame& frame, const std::filesystem::path& path,
                        const VtkSnapshotOptions& options = {}, const VtkBase& base = {});

/// A snapshot as read back from a file written by write_vtk_snapshot: flowing particles first,
/// then the base spheres.
struct VtkSnapshot {
  double time = 0.0;
  std::vector<std::int64_t> id;
  std::vector<int> base;  // 1 for a base sphere
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Vector3d> velocity;
  std::vector<Eigen::Vector3d> angular_velocity;
  std::vector<double> diameter;
  std::vector<double> contact_force_magnitude;
};

/// Reads a file written by write_vtk_snapshot (not arbitrary VTK). Throws ReportIoError naming
/// the file and the section on any mismatch.
VtkSnapshot read_vtk_snapshot(const std::filesystem::path& path);

struct VtkSeriesEntry {
  std::string file_name;  // relative to the index file's folder
  double time = 0.0;
};

/// Writes ParaView's file-series index: {"file-series-version": "1.0", "files": [{name, time}]}.
void write_vtk_series_index(const std::filesystem::path& path,
                            const std::vector<VtkSeriesEntry>& entries);

/// Snapshots of one run in one folder: `<stem>_<n>.vtk` and the index `<stem>.vtk.series`,
/// rewritten after every snapshot so that a run stopped early still leaves a loadable series.
class VtkSnapshotSeries {
 public:
  VtkSnapshotSeries(std::filesystem::path folder, std::string stem,
                    VtkSnapshotOptions options = {}, VtkBase base = {});

  /// A resumed run: keep the snapshots of the folder's index up to `time` (those the run before
  /// the checkpoint wrote); later ones are overwritten. Throws ReportIoError for a bad index.
  void keep_until(double time);

  /// Writes the frame as the next snapshot and returns its path.
  std::filesystem::path write(const dem::ParticleFrame& frame);

  const std::vector<VtkSeriesEntry>& entries() const { return entries_; }
  std::filesystem::path index_path() const;

 private:
  std::filesystem::path folder_;
  std::string stem_;
  VtkSnapshotOptions options_;
  VtkBase base_;
  std::vector<VtkSeriesEntry> entries_;
};

}  // namespace chuteflow::pipeline::report
