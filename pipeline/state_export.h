// `chuteflow export`: a state stored in the catalog (a settle's settled_state, a flow's
// final_state) as the files other tools read: a LAMMPS/LIGGGHTS data file (SI; read_data starts
// LIGGGHTS or LAMMPS from it), a `dump custom` frame (OVITO) and a legacy-VTK point set
// (ParaView) with the base spheres and the particle ids (dem/io/state_files.h). The catalog is
// opened read-only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/io/state_files.h"

namespace chuteflow::pipeline {

struct StateExportRequest {
  std::filesystem::path catalog;
  std::int64_t run_id = 0;  // the run_id of `chuteflow query runs`
  std::string role;         // the artifact's role; empty: the run's one state artifact
  std::filesystem::path out_prefix;  // writes <prefix>.data, <prefix>.dump, <prefix>.vtk
  dem::io::DataExportOptions options;
};

/// Returns the files written. Throws InputError naming the run, the role (with the roles the run
/// has) or the file that cannot be written; catalog errors pass through.
std::vector<std::filesystem::path> export_state(const StateExportRequest& request);

}  // namespace chuteflow::pipeline
