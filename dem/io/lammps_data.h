// LAMMPS/LIGGGHTS data files (the `read_data` / `write_data` format) for spheres: atom_style
// sphere (LAMMPS) and granular (LIGGGHTS) share one layout. A value type and a parser over text;
// files are read and written by the callers.
//
// The subset read:
//   line 1         title (ignored)
//   header         "N atoms", "N atom types", "xlo xhi", "ylo yhi", "zlo zhi" lines; '#' starts a
//                  comment; a tilt line "xy xz yz" (triclinic box) is refused
//   Atoms [# sphere|granular]   N lines: id type diameter density x y z [ix iy iz]
//   Velocities                  N lines: id vx vy vz wx wy wz (absent: all zero)
// Any other header line or section (Masses, Bonds, Ellipsoids, ...) is refused with its line
// number: granular data files have none, and silently dropping one would change the state.
// Values are in the file's units (SI for chuteflow's files); state_files.h converts.
//
// Checked against LAMMPS (29 Sep 2021) and LIGGGHTS 3.8: both read format_lammps_data's output,
// and parse_lammps_data reads what their write_data writes (17-digit numbers, image flags).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::dem::io {

/// A data file that does not parse: the message names the line and what is wrong.
class DataFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DataAtom {
  std::int64_t id = 0;  // >= 1, unique
  int type = 1;         // 1 .. atom_types
  double diameter = 0.0;
  double density = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::array<int, 3> image{0, 0, 0};  // periodic images: the unwrapped x is x + ix (xhi - xlo)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

struct DataBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  Eigen::Vector3d length() const { return hi - lo; }
};

struct LammpsData {
  std::string title;
  DataBox box;
  int atom_types = 1;
  std::vector<DataAtom> atoms;  // in the order of the Atoms section
};

/// Throws DataFileError naming the line for anything outside the subset above, a count that
/// does not match, a duplicate or unknown id, a type out of range, a non-positive diameter or
/// density, or a box with hi <= lo.
LammpsData parse_lammps_data(std::string_view text);

/// The data file, every number in its shortest form that reads back to the same double; image
/// flags are written. Velocities are always written.
std::string format_lammps_data(const LammpsData& data);

/// One frame in LAMMPS `dump custom` form with the columns
///   id type diameter mass x y z vx vy vz omegax omegay omegaz
/// (mass = density pi diameter^3 / 6; positions as stored, not unwrapped), boundary flags
/// "pp fm pp" as chuteflow's scene is periodic in x and z.
std::string format_dump_custom(const LammpsData& data, std::int64_t timestep);

/// Appends the shortest decimal form of `value` that reads back to the same double.
void append_number(std::string& out, double value);

}  // namespace chuteflow::dem::io
