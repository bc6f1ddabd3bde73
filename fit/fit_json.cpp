// JSON of fit options and results: what the catalog stores for a fit.
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string_view>
#include <utility>

#include "core/config_reader.h"
#include "fit/errors.h"
#include "fit/fit.h"
#include "fit/json_optional.h"

namespace chuteflow::fit {

namespace {

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

double number_or_nan(const nlohmann::json& j, const std::string& key) {
  return j.at(key).is_null() ? std::nan("") : j.at(key).get<double>();
}

constexpr std::array<std::pair<std::string_view, InertialErrors>, 3> kInertialErrors = {{
    {"ignore", InertialErrors::kIgnore},
    {"effective_variance", InertialErrors::kEffectiveVariance},
    {"latent", InertialErrors::kLatent},
}};

constexpr std::array<std::pair<std::string_view, LossKind>, 3> kLosses = {{
    {"none", LossKind::kNone},
    {"huber", LossKind::kHuber},
    {"cauchy", LossKind::kCauchy},
}};

/// A count of iterations or intervals: an integer in [1, 10^6].
int count(core::ConfigReader& reader, std::string_view key, int fallback) {
  const std::int64_t value = reader.integer(key, fallback);
  if (value < 1 || value > 1'000'000) {
    core::fail_field(reader.field_path(key), value, "must satisfy 1 <= n <= 1000000");
  }
  return static_cast<int>(value);
}

/// An object of label -> number.
std::map<std::string, double> numbers_by_label(const nlohmann::json& object,
                                               const std::string& path) {
  core::ConfigReader reader(object, path);
  std::map<std::string, double> numbers;
  for (const auto& [label, value] : object.items()) {
    numbers[label] = reader.number(label, std::nullopt);
  }
  return numbers;
}

}  // namespace

void to_json(nlohmann::json& j, const FitOptions& o) {
  nlohmann::json bounds = nlohmann::json::object();
  for (const auto& [label, b] : o.bounds) bounds[label] = {b.lower, b.upper};
  j = {{"laws",
        {{"friction", o.laws.friction},
         {"dilatancy", o.laws.dilatancy},
         {"first_normal", o.laws.first_normal},
         {"second_normal", o.laws.second_normal}}},
       {"inertial_errors", core::choice_name<InertialErrors>(o.inertial_errors, kInertialErrors)},
       {"loss", core::choice_name<LossKind>(o.loss, kLosses)},
       {"loss_scale", o.loss_scale},
       {"bounds", bounds},
       {"initial", o.initial},
       {"unidentifiable_ratio", o.unidentifiable_ratio},
       {"parameter_scale", o.parameter_scale},
       {"min_reciprocal_condition_number", o.min_reciprocal_condition_number},
       {"max_iterations", o.max_iterations},
       {"misspecified_below_p", o.misspecified_below_p},
       {"predict",
        {{"normal_stress_differences", o.predict.normal_stress_differences},
         {"inertial_max", o.predict.inertial_max},
         {"scan_intervals", o.predict.scan_intervals}}}};
}

FitOptions read_fit_options(const nlohmann::json& json, const std::string& path) {
  FitOptions o;
  core::ConfigReader options(json, path);
  core::ConfigReader laws(options.object("laws"), options.field_path("laws"));
  o.laws.friction = laws.string("friction", o.laws.friction);
  o.laws.dilatancy = laws.string("dilatancy", o.laws.dilatancy);
  o.laws.first_normal = laws.string("first_normal", o.laws.first_normal);
  o.laws.second_normal = laws.string("second_normal", o.laws.second_normal);
  laws.reject_unknown();
  o.inertial_errors =
      options.choice<InertialErrors>("inertial_errors", o.inertial_errors, kInertialErrors);
  o.loss = options.choice<LossKind>("loss", o.loss, kLosses);
  o.loss_scale = options.number("loss_scale", o.loss_scale);
  const std::string bounds_path = options.field_path("bounds");
  for (const auto& [label, b] : options.object("bounds").items()) {
    const std::string bound_path = bounds_path + "." + label;
    if (!b.is_array() || b.size() != 2 || !b[0].is_number() || !b[1].is_number()) {
      core::fail_field(bound_path, b, "must be [lower, upper]");
    }
    o.bounds[label] = Bounds{b[0].get<double>(), b[1].get<double>()};
  }
  o.initial = numbers_by_label(options.object("initial"), options.field_path("initial"));
  o.unidentifiable_ratio = options.number("unidentifiable_ratio", o.unidentifiable_ratio);
  o.parameter_scale = options.number("parameter_scale", o.parameter_scale);
  o.min_reciprocal_condition_number =
      options.number("min_reciprocal_condition_number", o.min_reciprocal_condition_number);
  o.max_iterations = count(options, "max_iterations", o.max_iterations);
  o.misspecified_below_p = options.number("misspecified_below_p", o.misspecified_below_p);
  core::ConfigReader predict(options.object("predict"), options.field_path("predict"));
  o.predict.normal_stress_differences =
      predict.boolean("normal_stress_differences", o.predict.normal_stress_differences);
  o.predict.inertial_max = predict.number("inertial_max", o.predict.inertial_max);
  o.predict.scan_intervals = count(predict, "scan_intervals", o.predict.scan_intervals);
  predict.reject_unknown();
  options.reject_unknown();
  o.validate();
  return o;
}

void from_json(const nlohmann::json& j, FitOptions& o) { o = read_fit_options(j, "fit.options"); }

void to_json(nlohmann::json& j, const FitResult& r) {
  nlohmann::json laws = nlohmann::json::array();
  for (const auto& law : r.laws) {
    nlohmann::json parameters = nlohmann::json::array();
    for (const auto& p : law.parameters) {
      parameters.push_back({{"name", p.name},
                            {"value", detail::optional_to_json(p.value)},
                            {"std_error", detail::optional_to_json(p.std_error)},
                            {"estimate", detail::optional_to_json(p.estimate)},
                            {"identifiable", p.identifiable},
                            {"at_bound", p.at_bound},
                            {"note", p.note}});
    }
    laws.push_back({{"law", law.law},
                    {"quantity", law.quantity},
                    {"parameters", parameters},
                    {"chi2", detail::optional_to_json(law.chi2)},
                    {"residuals", law.residuals},
                    {"aic", detail::optional_to_json(law.aic)},
                    {"bic", detail::optional_to_json(law.bic)}});
  }
  nlohmann::json correlation = nlohmann::json::array();
  for (const auto& row : r.correlation) {
    nlohmann::json jr = nlohmann::json::array();
    for (const auto& c : row) jr.push_back(detail::optional_to_json(c));
    correlation.push_back(jr);
  }
  nlohmann::json covariance = nlohmann::json::array();
  for (const double c : r.covariance) covariance.push_back(finite_or_null(c));
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& g : r.groups) {
    groups.push_back({{"name", g.name}, {"chi2", g.chi2}, {"residuals", g.residuals}});
  }
  j = {{"method", r.method},
       {"laws", laws},
       {"correlation_labels", r.correlation_labels},
       {"covariance", covariance},
       {"correlation", correlation},
       {"groups", groups},
       {"chi2", r.chi2},
       {"chi2_per_dof", finite_or_null(r.chi2_per_dof)},
       {"chi2_p_value", finite_or_null(r.chi2_p_value)},
       {"covariance_scale", r.covariance_scale},
       {"aic", r.aic},
       {"bic", r.bic},
       {"points", r.points},
       {"residuals", r.residuals},
       {"parameters", r.parameters},
       {"runs", r.runs},
       {"calibrated", r.calibrated},
       {"options", r.options},
       {"solution_usable", r.solution_usable},
       {"covariance_computed", r.covariance_computed},
       {"termination", r.termination},
       {"ceres_report", r.ceres_report}};
}

void from_json(const nlohmann::json& j, FitResult& r) {
  r = FitResult{};
  j.at("method").get_to(r.method);
  for (const auto& jl : j.at("laws")) {
    FittedLaw law;
    jl.at("law").get_to(law.law);
    jl.at("quantity").get_to(law.quantity);
    for (const auto& jp : jl.at("parameters")) {
      ParameterEstimate p;
      jp.at("name").get_to(p.name);
      p.value = detail::optional_from_json<double>(jp, "value");
      p.std_error = detail::optional_from_json<double>(jp, "std_error");
      p.estimate = detail::optional_from_json<double>(jp, "estimate");
      jp.at("identifiable").get_to(p.identifiable);
      jp.at("at_bound").get_to(p.at_bound);
      jp.at("note").get_to(p.note);
      law.parameters.push_back(std::move(p));
    }
    law.chi2 = detail::optional_from_json<double>(jl, "chi2");
    jl.at("residuals").get_to(law.residuals);
    law.aic = detail::optional_from_json<double>(jl, "aic");
    law.bic = detail::optional_from_json<double>(jl, "bic");
    r.laws.push_back(std::move(law));
  }
  j.at("correlation_labels").get_to(r.correlation_labels);
  for (const auto& jr : j.at("correlation")) {
    std::vector<std::optional<double>> row;
    for (const auto& c : jr) {
      row.push_back(c.is_null() ? std::nullopt : std::optional<double>(c.get<double>()));
    }
    r.correlation.push_back(std::move(row));
  }
  // Fits stored before the covariance was kept have none: the empty vector says so.
  if (j.contains("covariance")) {
    for (const auto& c : j.at("covariance")) {
      r.covariance.push_back(c.is_null() ? std::nan("") : c.get<double>());
    }
  }
  for (const auto& jg : j.at("groups")) {
    r.groups.push_back({jg.at("name").get<std::string>(), jg.at("chi2").get<double>(),
                        jg.at("residuals").get<std::size_t>()});
  }
  j.at("chi2").get_to(r.chi2);
  r.chi2_per_dof = number_or_nan(j, "chi2_per_dof");
  r.chi2_p_value = j.contains("chi2_p_value") ? number_or_nan(j, "chi2_p_value") : std::nan("");
  r.covariance_scale = j.value("covariance_scale", 1.0);
  j.at("aic").get_to(r.aic);
  j.at("bic").get_to(r.bic);
  j.at("points").get_to(r.points);
  j.at("residuals").get_to(r.residuals);
  j.at("parameters").get_to(r.parameters);
  j.at("runs").get_to(r.runs);
  j.at("calibrated").get_to(r.calibrated);
  j.at("options").get_to(r.options);
  j.at("solution_usable").get_to(r.solution_usable);
  j.at("covariance_computed").get_to(r.covariance_computed);
  j.at("termination").get_to(r.termination);
  j.at("ceres_report").get_to(r.ceres_report);
}

}  // namespace chuteflow::fit
