#include "db/results.h"

#include "db/artifact_store.h"
#include "db/errors.h"

#include <set>
#include <string>

namespace chuteflow::db::results {
namespace {

using sqlite::Connection;
using sqlite::Statement;

std::string indexed(const std::string& field, std::size_t index) {
  return field + "[" + std::to_string(index) + "]";
}

void require_name(const std::string& name, const std::string& field) {
  if (name.empty()) throw InvalidArgumentError(field + " is empty: it must name the record");
}

/// Requires the names of `items` (by `name_of`) to be non-empty and distinct.
template <typename Items, typename NameOf>
void require_unique_names(const Items& items, const std::string& field, NameOf name_of) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string& name = name_of(items[i]);
    require_name(name, indexed(field, i) + " name");
    if (!seen.insert(name).second) {
      throw InvalidArgumentError(indexed(field, i) + " name '" + name +
                                 "' repeats an earlier one: names must be unique");
    }
  }
}

void require_length(std::size_t actual, std::size_t expected, const std::string& field,
                    const std::string& reference) {
  if (actual != expected) {
    throw InvalidArgumentError(field + " has " + std::to_string(actual) + " values, " + reference +
                               " has " + std::to_string(expected) + ": they must be equally long");
  }
}

void validate_profile(const Profile& profile, const std::string& field) {
  require_name(profile.name, field + ".name");
  require_unique_names(
      profile.fields, field + ".fields", [](const auto& f) -> const auto& { return f.name; });
  for (std::size_t i = 0; i < profile.fields.size(); ++i) {
    const ProfileField& item = profile.fields[i];
    const std::string name = field + "." + indexed("fields", i) + " ('" + item.name + "')";
    require_length(item.values.size(), profile.y.size(), name + ".values", field + ".y");
    require_length(item.errors.size(), profile.y.size(), name + ".errors", field + ".y");
  }
}

void insert_profile(Connection& connection, ExecutionId execution,
                    std::optional<std::int64_t> prediction, std::size_t ordinal,
                    const Profile& profile) {
  Statement insert(connection,
                   "INSERT INTO profile (execution_id, prediction_id, ordinal, name) "
                   "VALUES (?, ?, ?, ?)");
  insert.bind_all(execution.value, prediction, static_cast<std::int64_t>(ordinal), profile.name)
      .run();
  const std::int64_t profile_id = sqlite::last_insert_id(connection);
  Statement bin(connection, "INSERT INTO profile_bin (profile_id, bin, y) VALUES (?, ?, ?)");
  for (std::size_t b = 0; b < profile.y.size(); ++b) {
    bin.bind_all(profile_id, static_cast<std::int64_t>(b), profile.y[b]).run();
  }
  Statement field(connection,
                  "INSERT INTO profile_field (profile_id, ordinal, name) VALUES (?, ?, ?)");
  Statement value(connection,
                  "INSERT INTO profile_value (field_id, bin, value, err) VALUES (?, ?, ?, ?)");
  for (std::size_t f = 0; f < profile.fields.size(); ++f) {
    const ProfileField& item = profile.fields[f];
    field.bind_all(profile_id, static_cast<std::int64_t>(f), item.name).run();
    const std::int64_t field_id = sqlite::last_insert_id(connection);
    for (std::size_t b = 0; b < item.values.size(); ++b) {
      value.bind_all(field_id, static_cast<std::int64_t>(b), item.values[b], item.errors[b]).run();
    }
  }
}

void insert_time_series(Connection& connection, ExecutionId execution,
                        const std::vector<TimeSeries>& all) {
  Statement series(connection, "INSERT INTO series (execution_id, ordinal, name) VALUES (?, ?, ?)");
  Statement column(connection,
                   "INSERT INTO series_column (series_id, ordinal, name) VALUES (?, ?, ?)");
  Statement value(connection, "INSERT INTO series_value (column_id, i, value) VALUES (?, ?, ?)");
  for (std::size_t s = 0; s < all.size(); ++s) {
    series.bind_all(execution.value, static_cast<std::int64_t>(s), all[s].name).run();
    const std::int64_t series_id = sqlite::last_insert_id(connection);
    for (std::size_t c = 0; c < all[s].columns.size(); ++c) {
      const SeriesColumn& item = all[s].columns[c];
      column.bind_all(series_id, static_cast<std::int64_t>(c), item.name).run();
      const std::int64_t column_id = sqlite::last_insert_id(connection);
      for (std::size_t i = 0; i < item.values.size(); ++i) {
        value.bind_all(column_id, static_cast<std::int64_t>(i), item.values[i]).run();
      }
    }
  }
}

void insert_bulk(Connection& connection, ExecutionId execution, const BulkResult& bulk) {
  Statement insert(connection,
                   "INSERT INTO bulk_result (execution_id, theta_deg, theta_deg_err, layer_height, "
                   "layer_height_err, e_n, e_n_err, inertial_number, inertial_number_err, phi, "
                   "phi_err, mu, mu_err, n1_over_p, n1_over_p_err, n2_over_p, n2_over_p_err, "
                   "box_x, box_z, particle_count, verdict) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert
      .bind_all(execution.value, bulk.theta_deg.value, bulk.theta_deg.err, bulk.layer_height.value,
                bulk.layer_height.err, bulk.e_n.value, bulk.e_n.err, bulk.inertial_number.value,
                bulk.inertial_number.err, bulk.phi.value, bulk.phi.err, bulk.mu.value, bulk.mu.err,
                bulk.n1_over_p.value, bulk.n1_over_p.err, bulk.n2_over_p.value, bulk.n2_over_p.err,
                bulk.box_x, bulk.box_z, bulk.particle_count,
                bulk.verdict.empty() ? std::nullopt : std::optional<std::string>(bulk.verdict))
      .run();
}

void insert_spectra(Connection& connection, ExecutionId execution,
                    const std::vector<Spectrum>& spectra) {
  Statement spectrum(connection,
                     "INSERT INTO spectrum (execution_id, ordinal, signal, dominant_frequency, "
                     "resolution, verdict) VALUES (?, ?, ?, ?, ?, ?)");
  Statement point(connection,
                  "INSERT INTO spectrum_point (spectrum_id, i, frequency, amplitude) "
                  "VALUES (?, ?, ?, ?)");
  for (std::size_t s = 0; s < spectra.size(); ++s) {
    const Spectrum& item = spectra[s];
    spectrum
        .bind_all(execution.value, static_cast<std::int64_t>(s), item.signal,
                  item.dominant_frequency, item.resolution, item.verdict)
        .run();
    const std::int64_t spectrum_id = sqlite::last_insert_id(connection);
    for (std::size_t i = 0; i < item.frequency.size(); ++i) {
      point
          .bind_all(spectrum_id, static_cast<std::int64_t>(i), item.frequency[i], item.amplitude[i])
          .run();
    }
  }
}

void bind_stats(Statement& statement, int first, const ResidualStats& stats) {
  statement.bind(first, stats.chi2);
  statement.bind(first + 1, stats.points);
  statement.bind(first + 2, stats.dof);
  statement.bind(first + 3, stats.chi2_per_dof);
  statement.bind(first + 4, stats.aic);
  statement.bind(first + 5, stats.bic);
}

std::int64_t insert_fit(Connection& connection, ExecutionId execution, const FitResult& fit) {
  Statement insert(connection,
                   "INSERT INTO fit_result (execution_id, chi2, points, dof, chi2_per_dof, aic, "
                   "bic, options_json, solver_report, method) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind_all(execution.value);
  bind_stats(insert, 2, fit.total);
  insert.bind(8, fit.options.dump());
  insert.bind(9, fit.solver_report);
  insert.bind(10, fit.method);
  insert.run();
  const std::int64_t fit_id = sqlite::last_insert_id(connection);

  Statement law(connection,
                "INSERT INTO fit_law (fit_id, ordinal, law, model, chi2, points, dof, "
                "chi2_per_dof, aic, bic) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  Statement parameter(connection,
                      "INSERT INTO fit_parameter (law_id, ordinal, fit_index, name, value, "
                      "std_err, identifiable) VALUES (?, ?, ?, ?, ?, ?, ?)");
  std::int64_t fit_index = 0;
  for (std::size_t l = 0; l < fit.laws.size(); ++l) {
    const FitLaw& item = fit.laws[l];
    law.bind_all(fit_id, static_cast<std::int64_t>(l), item.law, item.model);
    bind_stats(law, 5, item.residuals);
    law.run();
    const std::int64_t law_id = sqlite::last_insert_id(connection);
    for (std::size_t p = 0; p < item.parameters.size(); ++p) {
      const FitParameter& value = item.parameters[p];
      parameter
          .bind_all(law_id, static_cast<std::int64_t>(p), fit_index++, value.name, value.value,
                    value.std_err, value.identifiable)
          .run();
    }
  }
  const auto n = static_cast<std::size_t>(fit_index);
  Statement covariance(connection,
                       "INSERT INTO fit_covariance (fit_id, i, j, value) VALUES (?, ?, ?, ?)");
  for (std::size_t k = 0; k < fit.covariance.size(); ++k) {
    covariance
        .bind_all(fit_id, static_cast<std::int64_t>(k / n), static_cast<std::int64_t>(k % n),
                  fit.covariance[k])
        .run();
  }
  Statement run(connection, "INSERT INTO fit_run (fit_id, ordinal, execution_id) VALUES (?, ?, ?)");
  for (std::size_t r = 0; r < fit.runs.size(); ++r) {
    run.bind_all(fit_id, static_cast<std::int64_t>(r), fit.runs[r].value).run();
  }
  return fit_id;
}

void insert_predictions(Connection& connection, ExecutionId execution,
                        const std::vector<Prediction>& predictions) {
  Statement insert(connection,
                   "INSERT INTO prediction (execution_id, ordinal, theta_deg, inputs_json, "
                   "outcome, inertial_number, phi, flowing_height, mu, fit_id, compared_run) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  Statement error(connection,
                  "INSERT INTO prediction_error (prediction_id, ordinal, field, metric, value) "
                  "VALUES (?, ?, ?, ?, ?)");
  for (std::size_t p = 0; p < predictions.size(); ++p) {
    const Prediction& item = predictions[p];
    insert.bind_all(execution.value, static_cast<std::int64_t>(p), item.theta_deg,
                    item.inputs.dump(), item.outcome, item.inertial_number, item.phi,
                    item.flowing_height, item.mu);
    if (item.fit) insert.bind(10, item.fit->value);  // unbound parameters are NULL
    if (item.compared_run) insert.bind(11, item.compared_run->value);
    insert.run();
    const std::int64_t prediction_id = sqlite::last_insert_id(connection);
    for (std::size_t e = 0; e < item.errors.size(); ++e) {
      const FieldError& value = item.errors[e];
      error
          .bind_all(prediction_id, static_cast<std::int64_t>(e), value.field, value.metric,
                    value.value)
          .run();
    }
    for (std::size_t f = 0; f < item.profiles.size(); ++f) {
      insert_profile(connection, execution, prediction_id, f, item.profiles[f]);
    }
  }
}

void validate_fit(const FitResult& fit) {
  if (fit.method != "points" && fit.method != "profiles") {
    throw InvalidArgumentError("outputs.fit.method = '" + fit.method +
                               "': must be \"points\" or \"profiles\"");
  }
  std::size_t parameters = 0;
  for (std::size_t l = 0; l < fit.laws.size(); ++l) {
    const std::string field = "outputs.fit." + indexed("laws", l);
    require_name(fit.laws[l].law, field + ".law");
    require_name(fit.laws[l].model, field + ".model");
    require_unique_names(
        fit.laws[l].parameters, field + ".parameters",
        [](const auto& p) -> const auto& { return p.name; });
    parameters += fit.laws[l].parameters.size();
  }
  if (!fit.covariance.empty() && fit.covariance.size() != parameters * parameters) {
    throw InvalidArgumentError("outputs.fit.covariance has " +
                               std::to_string(fit.covariance.size()) +
                               " entries: must be empty or " + std::to_string(parameters) +
                               "^2 for " + std::to_string(parameters) + " parameters");
  }
}

}  // namespace

void validate(const StageOutputs& outputs) {
  if (outputs.status != Status::kDone && outputs.status != Status::kUnstable &&
      outputs.status != Status::kAccelerating && outputs.status != Status::kArrested) {
    throw InvalidArgumentError("outputs.status = '" + std::string(to_string(outputs.status)) +
                               "': must be done, unstable, accelerating or arrested");
  }
  validate_records(outputs);
}

void validate_records(const StageOutputs& outputs) {
  require_unique_names(
      outputs.artifacts, "outputs.artifacts", [](const auto& a) -> const auto& { return a.role; });
  for (std::size_t i = 0; i < outputs.artifacts.size(); ++i) {
    check_hash(outputs.artifacts[i].artifact.hash);
    require_name(outputs.artifacts[i].artifact.kind, indexed("outputs.artifacts", i) + " kind");
  }
  require_unique_names(
      outputs.scalars, "outputs.scalars", [](const auto& s) -> const auto& { return s.name; });
  require_unique_names(
      outputs.time_series, "outputs.time_series",
      [](const auto& s) -> const auto& { return s.name; });
  for (std::size_t s = 0; s < outputs.time_series.size(); ++s) {
    const TimeSeries& series = outputs.time_series[s];
    const std::string field = indexed("outputs.time_series", s);
    require_unique_names(
        series.columns, field + ".columns", [](const auto& c) -> const auto& { return c.name; });
    for (std::size_t c = 1; c < series.columns.size(); ++c) {
      require_length(series.columns[c].values.size(), series.columns[0].values.size(),
                     field + "." + indexed("columns", c) + " ('" + series.columns[c].name + "')",
                     "column '" + series.columns[0].name + "'");
    }
  }
  require_unique_names(
      outputs.profiles, "outputs.profiles", [](const auto& p) -> const auto& { return p.name; });
  for (std::size_t p = 0; p < outputs.profiles.size(); ++p) {
    validate_profile(outputs.profiles[p], indexed("outputs.profiles", p));
  }
  require_unique_names(
      outputs.spectra, "outputs.spectra", [](const auto& s) -> const auto& { return s.signal; });
  for (std::size_t s = 0; s < outputs.spectra.size(); ++s) {
    const std::string field = indexed("outputs.spectra", s);
    require_length(outputs.spectra[s].amplitude.size(), outputs.spectra[s].frequency.size(),
                   field + ".amplitude", field + ".frequency");
  }
  if (outputs.fit) validate_fit(*outputs.fit);
  for (std::size_t p = 0; p < outputs.predictions.size(); ++p) {
    const Prediction& prediction = outputs.predictions[p];
    const std::string field = indexed("outputs.predictions", p);
    require_unique_names(
        prediction.profiles, field + ".profiles",
        [](const auto& q) -> const auto& { return q.name; });
    for (std::size_t q = 0; q < prediction.profiles.size(); ++q) {
      validate_profile(prediction.profiles[q], field + "." + indexed("profiles", q));
    }
  }
}

void write_artifact_row(Connection& connection, const ArtifactRef& artifact) {
  Statement insert(connection,
                   "INSERT INTO artifact (hash, kind, size) VALUES (?, ?, ?) "
                   "ON CONFLICT (hash) DO NOTHING");
  insert.bind_all(artifact.hash, artifact.kind, artifact.size).run();
}

void write(Connection& connection, ExecutionId execution, const StageOutputs& outputs) {
  Statement link(connection,
                 "INSERT INTO execution_artifact (execution_id, role, ordinal, hash) "
                 "VALUES (?, ?, ?, ?)");
  for (std::size_t a = 0; a < outputs.artifacts.size(); ++a) {
    const OutputArtifact& item = outputs.artifacts[a];
    write_artifact_row(connection, item.artifact);
    link.bind_all(execution.value, item.role, static_cast<std::int64_t>(a), item.artifact.hash)
        .run();
  }
  Statement scalar(connection,
                   "INSERT INTO scalar_value (execution_id, name, ordinal, value, err) "
                   "VALUES (?, ?, ?, ?, ?)");
  for (std::size_t s = 0; s < outputs.scalars.size(); ++s) {
    const NamedValue& item = outputs.scalars[s];
    scalar
        .bind_all(execution.value, item.name, static_cast<std::int64_t>(s), item.measured.value,
                  item.measured.err)
        .run();
  }
  insert_time_series(connection, execution, outputs.time_series);
  for (std::size_t p = 0; p < outputs.profiles.size(); ++p) {
    insert_profile(connection, execution, std::nullopt, p, outputs.profiles[p]);
  }
  if (outputs.bulk) insert_bulk(connection, execution, *outputs.bulk);
  insert_spectra(connection, execution, outputs.spectra);
  if (outputs.fit) insert_fit(connection, execution, *outputs.fit);
  insert_predictions(connection, execution, outputs.predictions);
}

}  // namespace chuteflow::db::results
