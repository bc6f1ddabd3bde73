// The value types the catalog stores and returns. They are plain data: stages fill them, the
// catalog writes them in one transaction (Catalog::commit_stage) and reads them back equal
// (operator== compares every field, doubles exactly; a NaN is stored as SQL NULL and read back
// as a quiet NaN).
//
// All quantities are dimensionless in the units of dem/units.h; angles are in degrees where the
// field name says so; times of executions are Unix seconds (UTC).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::db {

/// The state of one stage execution. kRunning is the only non-final state.
///   kDone          finished; outputs committed
///   kUnstable      finished, but the run blew up numerically (outputs may hold the diagnosis)
///   kAccelerating  a flow that never reached a steady state (kinetic energy kept growing)
///   kArrested      a flow that stopped (kinetic energy decayed to rest)
///   kFailed        an error or an interrupted process (message says which)
///   kCancelled     stopped on request
enum class Status { kRunning, kDone, kFailed, kUnstable, kAccelerating, kArrested, kCancelled };

/// The lower-case name stored in the catalog: "running", "done", "failed", ...
std::string_view to_string(Status status);
/// Inverse of to_string; throws InvalidArgumentError naming the unknown value.
Status status_from_string(std::string_view name);

/// A strongly typed row id of a stage execution.
struct ExecutionId {
  std::int64_t value = 0;
  friend bool operator==(const ExecutionId&, const ExecutionId&) = default;
  friend auto operator<=>(const ExecutionId&, const ExecutionId&) = default;
};

/// A strongly typed row id of a fit.
struct FitId {
  std::int64_t value = 0;
  friend bool operator==(const FitId&, const FitId&) = default;
  friend auto operator<=>(const FitId&, const FitId&) = default;
};

/// What identifies a stage execution: its content hash (key_hash()) is
///   sha256_hex(canonical_json({"stage": stage, "config": config,
///                               "inputs": input_hashes, "engine_version": engine_version}))
/// Two executions with the same key compute the same thing; a `done` one is up to date.
/// input_hashes are the content hashes of the input artifacts, in the order the stage defines.
struct ExecutionKey {
  std::string stage;
  nlohmann::json config = nlohmann::json::object();
  std::vector<std::string> input_hashes;
  std::string engine_version;

  std::string key_hash() const;
  friend bool operator==(const ExecutionKey&, const ExecutionKey&) = default;
};

/// Facts about an execution known when it starts.
struct BeginOptions {
  int threads = 1;
  /// The canonical scene's hash (Catalog::put_scene) when the stage works on a scene.
  std::optional<std::string> scene_hash;
};

/// One stage execution as recorded.
struct Execution {
  ExecutionId id;
  ExecutionKey key;
  std::string key_hash;
  std::optional<std::string> scene_hash;
  Status status = Status::kRunning;
  double started_at = 0.0;         // Unix seconds
  std::optional<double> ended_at;  // Unix seconds; set when the status becomes final
  double heartbeat_at = 0.0;       // Unix seconds of the last sign of life
  int threads = 1;
  std::optional<double> wall_time;  // seconds, as measured by the stage
  std::optional<double> particle_steps_per_second;
  std::string host;
  std::int64_t pid = 0;
  std::string message;  // why it failed; empty otherwise

  friend bool operator==(const Execution&, const Execution&) = default;
};

/// A content-addressed artifact: hash = sha256_hex of its bytes.
/// kind names what it is: "state", "checkpoint", "snapshot", "profile_frame", "report", ...
struct ArtifactRef {
  std::string hash;
  std::string kind;
  std::int64_t size = 0;  // bytes
  friend bool operator==(const ArtifactRef&, const ArtifactRef&) = default;
};

/// An artifact as an output of an execution, under a role unique within that execution
/// (e.g. "settled_state", "checkpoint/000120", "snapshot/t=250").
struct OutputArtifact {
  std::string role;
  ArtifactRef artifact;
  friend bool operator==(const OutputArtifact&, const OutputArtifact&) = default;
};

/// A checkpoint recorded while an execution runs (Catalog::record_checkpoint), trusted at once so
/// that an interrupted execution can be resumed from it.
struct Checkpoint {
  ExecutionId execution;
  double time = 0.0;  // simulation time of the checkpoint
  ArtifactRef artifact;
  friend bool operator==(const Checkpoint&, const Checkpoint&) = default;
};

/// A value with its one-standard-error bar (0 where the value is exact, e.g. an input).
struct Measured {
  double value = 0.0;
  double err = 0.0;
  friend bool operator==(const Measured&, const Measured&) = default;
};

/// A named scalar result of an execution (e.g. "layer_height" of a settle, "pressure_base").
struct NamedValue {
  std::string name;
  Measured measured;
  friend bool operator==(const NamedValue&, const NamedValue&) = default;
};

/// One column of a time series.
struct SeriesColumn {
  std::string name;  // "t", "ke", "y_com", "surface_height", "bulk_height", ...
  std::vector<double> values;
  friend bool operator==(const SeriesColumn&, const SeriesColumn&) = default;
};

/// A time series of a run: equally long columns, one of which is usually "t".
struct TimeSeries {
  std::string name;  // unique within the execution, e.g. "flow"
  std::vector<SeriesColumn> columns;
  friend bool operator==(const TimeSeries&, const TimeSeries&) = default;
};

/// One field of a profile: a value and its error per bin.
struct ProfileField {
  std::string name;  // "phi", "v_x", "sigma_xx", "I", "mu", ...
  std::vector<double> values;
  std::vector<double> errors;
  friend bool operator==(const ProfileField&, const ProfileField&) = default;
};

/// A profile across the layer: bin centres y and named fields over the same bins.
struct Profile {
  std::string name;  // unique within its owner, e.g. "steady"
  std::vector<double> y;
  std::vector<ProfileField> fields;
  friend bool operator==(const Profile&, const Profile&) = default;
};

/// The bulk (layer-averaged, time-averaged) result of one sampled run. Only a `steady` run has
/// rheology (I, phi, mu, N1/P, N2/P); the others keep the scene's columns and NaN rheology.
struct BulkResult {
  Measured theta_deg;     // inclination
  Measured layer_height;  // flowing layer height H
  Measured e_n;           // normal restitution coefficient
  Measured inertial_number;
  Measured phi;
  Measured mu;
  Measured n1_over_p;
  Measured n2_over_p;
  double box_x = 0.0;
  double box_z = 0.0;
  std::int64_t particle_count = 0;
  /// steady, accelerating, decelerating, arrested or unstable; empty (catalogs before schema 3):
  /// derived from the execution's status.
  std::string verdict;
  friend bool operator==(const BulkResult&, const BulkResult&) = default;
};

/// The amplitude spectrum of one signal (e.g. "ke", "y_com").
struct Spectrum {
  std::string signal;
  std::vector<double> frequency;
  std::vector<double> amplitude;
  double dominant_frequency = 0.0;
  double resolution = 0.0;  // frequency bin width
  std::string verdict;      // e.g. "steady", "oscillating", "drifting"
  friend bool operator==(const Spectrum&, const Spectrum&) = default;
};

/// Goodness of fit of one law (or of the whole joint fit).
struct ResidualStats {
  double chi2 = 0.0;
  std::int64_t points = 0;
  std::int64_t dof = 0;
  double chi2_per_dof = 0.0;
  double aic = 0.0;
  double bic = 0.0;
  friend bool operator==(const ResidualStats&, const ResidualStats&) = default;
};

/// A fitted parameter.
struct FitParameter {
  std::string name;  // "mu_s", "I_0", "c_1", ...
  double value = 0.0;
  double std_err = 0.0;
  bool identifiable = true;  // false where the data do not constrain it (singular covariance)
  friend bool operator==(const FitParameter&, const FitParameter&) = default;
};

/// One law of a joint fit: which quantity ("mu", "phi", "n1_over_p", "n2_over_p") is described by
/// which registered model ("mk", "jfp", "power", "linear", "quadratic").
struct FitLaw {
  std::string law;
  std::string model;
  std::vector<FitParameter> parameters;
  ResidualStats residuals;
  friend bool operator==(const FitLaw&, const FitLaw&) = default;
};

/// A joint fit over a set of runs.
struct FitResult {
  std::string method = "points";  // "points" (bulk averages) or "profiles" (the global fit)
  std::vector<FitLaw> laws;
  /// Row-major covariance over all parameters, in the order laws[0].parameters...,
  /// laws[1].parameters...; size n*n with n the total parameter count, or empty.
  std::vector<double> covariance;
  ResidualStats total;
  std::vector<ExecutionId> runs;  // the executions whose bulk rows were fitted
  nlohmann::json options = nlohmann::json::object();
  std::string solver_report;  // Ceres Summary::FullReport()
  friend bool operator==(const FitResult&, const FitResult&) = default;
};

/// A fit as stored, with its id and the execution that produced it.
struct FitRecord {
  FitId id;
  ExecutionId execution;
  FitResult result;
  friend bool operator==(const FitRecord&, const FitRecord&) = default;
};

/// One error of a prediction against a DEM run: e.g. field "phi", metric "relative_bulk".
struct FieldError {
  std::string field;
  std::string metric;
  double value = 0.0;
  friend bool operator==(const FieldError&, const FieldError&) = default;
};

/// A predicted steady flow from fitted laws.
struct Prediction {
  double theta_deg = 0.0;
  nlohmann::json inputs = nlohmann::json::object();  // e.g. {"fit": 3, "settled_height": 20}
  std::string outcome;                               // e.g. "steady", "no_root", "accelerating"
  double inertial_number = 0.0;
  double phi = 0.0;
  double flowing_height = 0.0;  // H
  double mu = 0.0;
  std::optional<FitId> fit;
  std::optional<ExecutionId> compared_run;  // the DEM run the errors are against
  std::vector<Profile> profiles;
  std::vector<FieldError> errors;
  friend bool operator==(const Prediction&, const Prediction&) = default;
};

/// Everything one stage execution produces. Catalog::commit_stage stores all of it and sets the
/// final status in ONE transaction.
struct StageOutputs {
  Status status = Status::kDone;  // kDone, kUnstable, kAccelerating or kArrested
  std::string message;
  std::optional<double> wall_time;
  std::optional<double> particle_steps_per_second;
  std::vector<OutputArtifact> artifacts;  // each previously written by Catalog::store_artifact
  std::vector<NamedValue> scalars;
  std::vector<TimeSeries> time_series;
  std::vector<Profile> profiles;
  std::optional<BulkResult> bulk;
  std::vector<Spectrum> spectra;
  std::optional<FitResult> fit;
  std::vector<Prediction> predictions;
  friend bool operator==(const StageOutputs&, const StageOutputs&) = default;
};

}  // namespace chuteflow::db
