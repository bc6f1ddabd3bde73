#include "db/results.h"

#include <string>

namespace chuteflow::db::results {
namespace {

using sqlite::Connection;
using sqlite::Statement;

Measured measured(const Statement& row, int column) {
  return {row.real(column), row.real(column + 1)};
}

ResidualStats stats(const Statement& row, int first) {
  return {row.real(first),     row.integer(first + 1), row.integer(first + 2),
          row.real(first + 3), row.real(first + 4),    row.real(first + 5)};
}

Profile read_profile(Connection& connection, std::int64_t profile_id, std::string name) {
  Profile profile;
  profile.name = std::move(name);
  Statement bins(connection, "SELECT y FROM profile_bin WHERE profile_id = ? ORDER BY bin");
  bins.bind_all(profile_id);
  while (bins.step()) profile.y.push_back(bins.real(0));
  Statement fields(connection,
                   "SELECT id, name FROM profile_field WHERE profile_id = ? ORDER BY ordinal");
  Statement values(connection,
                   "SELECT value, err FROM profile_value WHERE field_id = ? ORDER BY bin");
  fields.bind_all(profile_id);
  while (fields.step()) {
    ProfileField field;
    field.name = fields.text(1);
    values.bind_all(fields.integer(0));
    while (values.step()) {
      field.values.push_back(values.real(0));
      field.errors.push_back(values.real(1));
    }
    profile.fields.push_back(std::move(field));
  }
  return profile;
}

std::vector<Profile> read_profiles_where(Connection& connection, std::string_view condition,
                                         std::int64_t owner, std::optional<std::string_view> name) {
  Statement select(connection, "SELECT id, name FROM profile WHERE " + std::string(condition) +
                                   " AND (?2 IS NULL OR name = ?2) ORDER BY ordinal");
  select.bind_all(owner, name);
  std::vector<std::pair<std::int64_t, std::string>> found;
  while (select.step()) found.emplace_back(select.integer(0), select.text(1));
  std::vector<Profile> profiles;
  for (auto& [id, profile_name] : found) {
    profiles.push_back(read_profile(connection, id, std::move(profile_name)));
  }
  return profiles;
}

FitResult read_fit_body(Connection& connection, std::int64_t fit_id, const Statement& head) {
  FitResult fit;
  fit.total = stats(head, 2);
  fit.options = nlohmann::json::parse(head.text(8));
  fit.solver_report = head.text(9);
  fit.method = head.text(10);
  Statement laws(connection,
                 "SELECT id, law, model, chi2, points, dof, chi2_per_dof, aic, bic FROM fit_law "
                 "WHERE fit_id = ? ORDER BY ordinal");
  Statement parameters(connection,
                       "SELECT name, value, std_err, identifiable FROM fit_parameter "
                       "WHERE law_id = ? ORDER BY ordinal");
  laws.bind_all(fit_id);
  while (laws.step()) {
    FitLaw law{laws.text(1), laws.text(2), {}, stats(laws, 3)};
    parameters.bind_all(laws.integer(0));
    while (parameters.step()) {
      law.parameters.push_back(
          {parameters.text(0), parameters.real(1), parameters.real(2), parameters.integer(3) != 0});
    }
    fit.laws.push_back(std::move(law));
  }
  Statement covariance(connection,
                       "SELECT value FROM fit_covariance WHERE fit_id = ? ORDER BY i, j");
  covariance.bind_all(fit_id);
  while (covariance.step()) fit.covariance.push_back(covariance.real(0));
  Statement runs(connection, "SELECT execution_id FROM fit_run WHERE fit_id = ? ORDER BY ordinal");
  runs.bind_all(fit_id);
  while (runs.step()) fit.runs.push_back(ExecutionId{runs.integer(0)});
  return fit;
}

std::vector<FitRecord> read_fits_where(Connection& connection, std::string_view condition,
                                       std::optional<std::int64_t> value) {
  Statement head(connection,
                 "SELECT id, execution_id, chi2, points, dof, chi2_per_dof, aic, bic, "
                 "options_json, solver_report, method FROM fit_result WHERE " +
                     std::string(condition) + " ORDER BY id");
  if (value) head.bind_all(*value);
  std::vector<FitRecord> fits;
  while (head.step()) {
    const std::int64_t fit_id = head.integer(0);
    fits.push_back(
        {FitId{fit_id}, ExecutionId{head.integer(1)}, read_fit_body(connection, fit_id, head)});
  }
  return fits;
}

}  // namespace

std::vector<OutputArtifact> read_artifacts(Connection& connection, ExecutionId execution) {
  Statement select(connection,
                   "SELECT x.role, a.hash, a.kind, a.size FROM execution_artifact x "
                   "JOIN artifact a ON a.hash = x.hash WHERE x.execution_id = ? "
                   "ORDER BY x.ordinal");
  select.bind_all(execution.value);
  std::vector<OutputArtifact> artifacts;
  while (select.step()) {
    artifacts.push_back(
        {select.text(0), ArtifactRef{select.text(1), select.text(2), select.integer(3)}});
  }
  return artifacts;
}

std::vector<NamedValue> read_scalars(Connection& connection, ExecutionId execution) {
  Statement select(connection,
                   "SELECT name, value, err FROM scalar_value WHERE execution_id = ? "
                   "ORDER BY ordinal");
  select.bind_all(execution.value);
  std::vector<NamedValue> scalars;
  while (select.step()) scalars.push_back({select.text(0), measured(select, 1)});
  return scalars;
}

std::vector<TimeSeries> read_time_series(Connection& connection, ExecutionId execution,
                                         std::optional<std::string_view> name) {
  Statement series(connection,
                   "SELECT id, name FROM series WHERE execution_id = ?1 "
                   "AND (?2 IS NULL OR name = ?2) ORDER BY ordinal");
  Statement columns(connection,
                    "SELECT id, name FROM series_column WHERE series_id = ? ORDER BY ordinal");
  Statement values(connection, "SELECT value FROM series_value WHERE column_id = ? ORDER BY i");
  series.bind_all(execution.value, name);
  std::vector<TimeSeries> all;
  while (series.step()) {
    TimeSeries item;
    item.name = series.text(1);
    columns.bind_all(series.integer(0));
    while (columns.step()) {
      SeriesColumn column;
      column.name = columns.text(1);
      values.bind_all(columns.integer(0));
      while (values.step()) column.values.push_back(values.real(0));
      item.columns.push_back(std::move(column));
    }
    all.push_back(std::move(item));
  }
  return all;
}

std::vector<Profile> read_profiles(Connection& connection, ExecutionId execution,
                                   std::optional<std::string_view> name) {
  return read_profiles_where(connection, "execution_id = ?1 AND prediction_id IS NULL",
                             execution.value, name);
}

std::optional<BulkResult> read_bulk(Connection& connection, ExecutionId execution) {
  Statement select(connection,
                   "SELECT theta_deg, theta_deg_err, layer_height, layer_height_err, e_n, e_n_err, "
                   "inertial_number, inertial_number_err, phi, phi_err, mu, mu_err, n1_over_p, "
                   "n1_over_p_err, n2_over_p, n2_over_p_err, box_x, box_z, particle_count, "
                   "verdict FROM bulk_result WHERE execution_id = ?");
  select.bind_all(execution.value);
  if (!select.step()) return std::nullopt;
  return BulkResult{
      measured(select, 0),  measured(select, 2),  measured(select, 4),
      measured(select, 6),  measured(select, 8),  measured(select, 10),
      measured(select, 12), measured(select, 14), select.real(16),
      select.real(17),      select.integer(18),   select.optional_text(19).value_or("")};
}

std::vector<Spectrum> read_spectra(Connection& connection, ExecutionId execution) {
  Statement spectra(connection,
                    "SELECT id, signal, dominant_frequency, resolution, verdict FROM spectrum "
                    "WHERE execution_id = ? ORDER BY ordinal");
  Statement points(connection,
                   "SELECT frequency, amplitude FROM spectrum_point WHERE spectrum_id = ? "
                   "ORDER BY i");
  spectra.bind_all(execution.value);
  std::vector<Spectrum> all;
  while (spectra.step()) {
    Spectrum item;
    item.signal = spectra.text(1);
    item.dominant_frequency = spectra.real(2);
    item.resolution = spectra.real(3);
    item.verdict = spectra.text(4);
    points.bind_all(spectra.integer(0));
    while (points.step()) {
      item.frequency.push_back(points.real(0));
      item.amplitude.push_back(points.real(1));
    }
    all.push_back(std::move(item));
  }
  return all;
}

std::optional<FitRecord> read_fit_of(Connection& connection, ExecutionId execution) {
  auto fits = read_fits_where(connection, "execution_id = ?", execution.value);
  if (fits.empty()) return std::nullopt;
  return std::move(fits.front());
}

std::optional<FitRecord> read_fit(Connection& connection, FitId fit) {
  auto fits = read_fits_where(connection, "id = ?", fit.value);
  if (fits.empty()) return std::nullopt;
  return std::move(fits.front());
}

std::vector<FitRecord> read_fits(Connection& connection) {
  return read_fits_where(connection, "1", std::nullopt);
}

std::vector<Prediction> read_predictions(Connection& connection, ExecutionId execution) {
  Statement select(connection,
                   "SELECT id, theta_deg, inputs_json, outcome, inertial_number, phi, "
                   "flowing_height, mu, fit_id, compared_run FROM prediction "
                   "WHERE execution_id = ? ORDER BY ordinal");
  Statement errors(connection,
                   "SELECT field, metric, value FROM prediction_error WHERE prediction_id = ? "
                   "ORDER BY ordinal");
  select.bind_all(execution.value);
  std::vector<std::pair<std::int64_t, Prediction>> found;
  while (select.step()) {
    Prediction item;
    item.theta_deg = select.real(1);
    item.inputs = nlohmann::json::parse(select.text(2));
    item.outcome = select.text(3);
    item.inertial_number = select.real(4);
    item.phi = select.real(5);
    item.flowing_height = select.real(6);
    item.mu = select.real(7);
    if (const auto fit = select.optional_integer(8)) item.fit = FitId{*fit};
    if (const auto run = select.optional_integer(9)) item.compared_run = ExecutionId{*run};
    errors.bind_all(select.integer(0));
    while (errors.step()) item.errors.push_back({errors.text(0), errors.text(1), errors.real(2)});
    found.emplace_back(select.integer(0), std::move(item));
  }
  std::vector<Prediction> predictions;
  for (auto& [id, item] : found) {
    item.profiles = read_profiles_where(connection, "prediction_id = ?1", id, std::nullopt);
    predictions.push_back(std::move(item));
  }
  return predictions;
}

}  // namespace chuteflow::db::results
