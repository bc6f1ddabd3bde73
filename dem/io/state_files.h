// A State as a LAMMPS/LIGGGHTS data file (SI) and back, and as a VTK point set: how a user's
// LIGGGHTS or LAMMPS configuration becomes a starting state, and how any stored state goes to
// the reference codes, OVITO or ParaView. Text in, text out; the callers read and write files.
//
// The data file's layout (bench/reference/*/scene.in reads it):
//   type 1  the flowing spheres, data id = chuteflow id + 1
//   type 2  the fixed base spheres, data ids after the flowing ones
//   box     x in [0, box_x d), z in [0, box_z d), y from below the base to `headroom` above the
//           highest centre; positions wrapped into the box with image flags
// SI from chuteflow's units (dem/units.h) with the scene's reference scales: lengths times d,
// velocities times sqrt(g d), angular velocities divided by sqrt(d/g), density rho_p; the base
// spheres get rho_p times base_density_factor (a near-infinite mass, m* = m_i as in chuteflow).
//
// Import takes the scene (contact law, reference scales, time step, skin) from a SceneConfig and
// from the file the box (x, z lengths), the particles and the base: type-2 spheres, all of one
// diameter with centres at one height, which becomes y = 0. A file without type-2 spheres gets
// the scene's own base (make_base) and its positions are taken as they are. The imported State
// is a settled one (phase kSettled, theta 0, step 0) without contact history, forces or list:
// flow tilts it and starts its clock, as after settle. Each particle's density must be the
// scene's rho_p (the engine's masses are (D/d)^3 m).
#pragma once

#include <cstdint>
#include <string>

#include "dem/io/lammps_data.h"
#include "dem/scene.h"
#include "dem/state.h"

namespace chuteflow::dem::io {

inline constexpr int kFlowingType = 1;
inline constexpr int kBaseType = 2;

struct DataExportOptions {
  double headroom = 40.0;             // box top above the highest centre, in d (flows dilate)
  double base_density_factor = 1.0e6;  // base sphere density / rho_p

  void validate() const;  // paths start with "export."
};

LammpsData to_lammps_data(const State& state, const DataExportOptions& options = {});

/// Throws DataFileError for atom types other than 1 and 2, a base of mixed diameters or heights,
/// a density other than the scene's, no flowing spheres, or a y image flag; ConfigError when the
/// file's box does not suit the scene (SceneConfig::validate).
State state_from_lammps_data(const LammpsData& data, SceneConfig scene);

/// Legacy-VTK PolyData (ASCII), one vertex per sphere, flowing then base, in chuteflow's units
/// (docs/units.md), positions wrapped into the box. Point data: id (the data file's ids),
/// type (1 flowing, 2 base), diameter, velocity, angular_velocity. The field data holds TIME.
std::string format_state_vtk(const State& state);

}  // namespace chuteflow::dem::io
