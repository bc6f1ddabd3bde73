#include "pipeline/state_export.h"

#include <fstream>

#include "db/catalog.h"
#include "dem/serialization.h"
#include "pipeline/errors.h"

namespace chuteflow::pipeline {

namespace {

constexpr const char* kStateKind = "state";

db::OutputArtifact state_artifact(const db::Catalog& catalog, const StateExportRequest& request) {
  const std::string run = "run " + std::to_string(request.run_id);
  if (!catalog.execution(db::ExecutionId{request.run_id})) {
    throw InputError(run + ": no such run in " + request.catalog.string() +
                     " (chuteflow query runs lists them)");
  }
  std::vector<db::OutputArtifact> states;
  std::string roles;
  for (const db::OutputArtifact& output : catalog.artifacts(db::ExecutionId{request.run_id})) {
    if (output.artifact.kind != kStateKind) continue;
    states.push_back(output);
    roles += (roles.empty() ? "" : ", ") + output.role;
  }
  if (states.empty()) throw InputError(run + ": holds no state (only settle and flow runs do)");
  if (request.role.empty()) {
    if (states.size() > 1) throw InputError(run + ": give --role, one of " + roles);
    return states.front();
  }
  for (const db::OutputArtifact& output : states) {
    if (output.role == request.role) return output;
  }
  throw InputError(run + ": no state with role '" + request.role + "'; it has " + roles);
}

std::filesystem::path write_file(const std::filesystem::path& prefix, const std::string& suffix,
                                 const std::string& text) {
  std::filesystem::path path = prefix;
  path += suffix;
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw InputError(path.string() + ": cannot write");
  return path;
}

}  // namespace

std::vector<std::filesystem::path> export_state(const StateExportRequest& request) {
  request.options.validate();
  db::OpenOptions read_only;
  read_only.read_only = true;
  read_only.create_if_missing = false;
  if (!std::filesystem::exists(request.catalog)) {
    throw InputError("--catalog " + request.catalog.string() + ": no catalog there");
  }
  const db::Catalog catalog = db::Catalog::open(request.catalog, read_only);
  const db::OutputArtifact output = state_artifact(catalog, request);
  const dem::State state = dem::deserialize(catalog.read_artifact(output.artifact.hash));
  const dem::io::LammpsData data = dem::io::to_lammps_data(state, request.options);
  return {write_file(request.out_prefix, ".data", dem::io::format_lammps_data(data)),
          write_file(request.out_prefix, ".dump", dem::io::format_dump_custom(data, state.step)),
          write_file(request.out_prefix, ".vtk", dem::io::format_state_vtk(state))};
}

}  // namespace chuteflow::pipeline
