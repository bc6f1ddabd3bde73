#include "fit/predict.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>

#include "fit/errors.h"
#include "fit/roots.h"

#include "dem/units.h"

namespace chuteflow::fit {
namespace {


std::string number(double x) {
  std::ostringstream out;
  out.precision(4);
  out << x;
  return out.str();
}

std::string interval(double lo, double hi) {
  std::ostringstream out;
  out.precision(4);
  out << '[' << lo << ", " << hi << ']';
  return out.str();
}

/// The largest I up to inertial_max where phi > 0 and k > 0 hold (the laws' physical domain).
double physical_limit(const RheologyView<double>& view, const PredictOptions& options) {
  const auto physical = [&](double i) { return std::min(view.phi(i), view.pressure_factor(i)); };
  const double ratio =
      std::pow(options.inertial_max / kInertialFloor, 1.0 / options.scan_intervals);
  double previous = kInertialFloor;
  for (int i = 1; i <= options.scan_intervals; ++i) {
    const double current =
        i == options.scan_intervals ? options.inertial_max : kInertialFloor * std::pow(ratio, i);
    if (!(physical(current) > 0.0)) {
      return refine_root(physical, previous, current) * (1.0 - 1.0e-12);
    }
    previous = current;
  }
  return options.inertial_max;
}

CalibrationVerdict judge(const Rheology& rheology, const Scene& scene,
                         const std::optional<BulkState<double>>& state) {
  if (!rheology.calibrated) {
    return {false, "outside the calibrated range (the laws record none): DEM needed"};
  }
  const CalibratedRange& c = *rheology.calibrated;
  std::string calibrated_on = "θ ∈ " + interval(c.theta_min_deg, c.theta_max_deg) + "°, I ∈ " +
                              interval(c.inertial_min, c.inertial_max);
  if (c.layer_height_min) {
    calibrated_on += ", H_min ∈ " + interval(*c.layer_height_min, *c.layer_height_max);
  }
  std::vector<std::string> outside;
  if (scene.theta_deg < c.theta_min_deg || scene.theta_deg > c.theta_max_deg) {
    outside.push_back("θ = " + number(scene.theta_deg) + "°");
  }
  if (!state) {
    outside.push_back("no steady flow from the laws");
  } else if (state->inertial < c.inertial_min || state->inertial > c.inertial_max) {
    outside.push_back("I = " + number(state->inertial));
  }
  if (c.layer_height_min &&
      (scene.h_min < *c.layer_height_min || scene.h_min > *c.layer_height_max)) {
    outside.push_back("H_min = " + number(scene.h_min));
  }
  if (outside.empty()) return {true, "answered from fitted laws, calibrated on " + calibrated_on};
  std::string why;
  for (const auto& o : outside) why += (why.empty() ? "" : ", ") + o;
  return {false, "outside the calibrated range (" + why + "; calibrated on " + calibrated_on +
                     "): DEM needed"};
}

}  // namespace

void Scene::validate() const {
  if (!(theta_deg > 0.0 && theta_deg < 90.0)) {
    throw FitInputError("scene.theta_deg = " + number(theta_deg) + ": must satisfy 0 < θ < 90");
  }
  if (!(h_min > 0.0)) throw FitInputError("scene.h_min = " + number(h_min) + ": must be > 0");
  if (!std::isfinite(v_slip)) throw FitInputError("scene.v_slip: must be finite");
}

double settled_height(std::size_t particles, double box_x, double box_z, double phi_max) {
  if (!(box_x > 0.0 && box_z > 0.0))
    throw FitInputError("settled_height: box_x, box_z must be > 0");
  if (!(phi_max > 0.0 && phi_max < 1.0)) {
    throw FitInputError("settled_height: phi_max = " + number(phi_max) + ": must be in (0, 1)");
  }
  return static_cast<double>(particles) * (std::numbers::pi / 6.0) / (phi_max * box_x * box_z);
}

void PredictOptions::validate() const {
  if (!(inertial_max > kInertialFloor)) {
    throw FitInputError("predict.inertial_max = " + number(inertial_max) + ": must be > 1e-6");
  }
  if (scan_intervals < 10) {
    throw FitInputError("predict.scan_intervals = " + std::to_string(scan_intervals) +
                        ": must be >= 10");
  }
}

std::string_view status_text(FlowStatus status) {
  switch (status) {
    case FlowStatus::kSteady:
      return "steady";
    case FlowStatus::kBelowYield:
      return "no steady flow: below yield";
    case FlowStatus::kAccelerating:
      return "no steady flow: accelerating";
  }
  return "unknown";
}

RheologyView<double> view_of(const Rheology& rheology, bool normal_stress_differences) {
  const auto bind = [](const LawParameters& bound) {
    return BoundLaw<double>{&bound.law, bound.values.data()};
  };
  RheologyView<double> view;
  view.friction = bind(rheology.friction);
  view.dilatancy = bind(rheology.dilatancy);
  if (normal_stress_differences && rheology.first_normal) {
    view.first_normal = bind(*rheology.first_normal);
  }
  if (normal_stress_differences && rheology.second_normal) {
    view.second_normal = bind(*rheology.second_normal);
  }
  return view;
}

BulkSolution solve_bulk(const RheologyView<double>& view, double theta_rad,
                        const PredictOptions& options) {
  const double tan_theta = std::tan(theta_rad);
  const auto balance = [&](double i) { return view.balance(i, tan_theta); };
  BulkSolution solution;
  const double k0 = view.pressure_factor(0.0);
  if (!(k0 > 0.0)) throw FitInputError("rheology: k(0) = 1 + (f2(0) - f1(0))/3 must be > 0");
  solution.yield_angle_deg = units::degrees_from_radians(std::atan(view.mu(0.0) / k0));
  solution.inertial_limit = physical_limit(view, options);
  if (solution.inertial_limit > kInertialFloor) {
    solution.roots =
        bracketed_roots(balance, kInertialFloor, solution.inertial_limit, options.scan_intervals);
  }
  const double b0 = balance(0.0);
  if (b0 < 0.0 && balance(kInertialFloor) > 0.0) {
    // Just above yield: the root lies below the grid's first point.
    solution.roots.insert(solution.roots.begin(), refine_root(balance, 0.0, kInertialFloor));
  }
  if (b0 >= 0.0) {
    solution.status = FlowStatus::kBelowYield;
  } else if (solution.roots.empty()) {
    solution.status = FlowStatus::kAccelerating;
  } else {
    solution.status = FlowStatus::kSteady;
    solution.inertial = solution.roots.front();
  }
  return solution;
}

BulkPrediction predict_bulk(const Rheology& rheology, const Scene& scene,
                            const PredictOptions& options) {
  rheology.validate();
  scene.validate();
  options.validate();
  BulkPrediction p;
  p.scene = scene;
  p.laws_source = rheology.source;
  p.normal_stress_differences = options.normal_stress_differences;
  const auto view = view_of(rheology, options.normal_stress_differences);
  const double theta_rad = units::radians_from_degrees(scene.theta_deg);
  p.solution = solve_bulk(view, theta_rad, options);
  if (p.solution.inertial) {
    p.state = bulk_state(view, *p.solution.inertial, theta_rad, scene.h_min, scene.v_slip);
  }
  p.calibration = judge(rheology, scene, p.state);
  return p;
}

std::vector<double> mk_cubic_coefficients(const Rheology& rheology, double theta_rad) {
  if (name_of(rheology.friction.law) != MkFriction::kName || !rheology.first_normal ||
      name_of(rheology.first_normal->law) != N1Linear::kName || !rheology.second_normal ||
      name_of(rheology.second_normal->law) != N2Quadratic::kName) {
    throw FitInputError("mk_cubic_coefficients: needs the laws mk, n1_linear and n2_quadratic");
  }
  const auto& m = rheology.friction.values;  // mu_s, c1, c2, I0
  const double a = rheology.first_normal->values[0];
  const double b = rheology.first_normal->values[1];
  const auto& q = rheology.second_normal->values;  // F, G, H
  const double t = std::tan(theta_rad);
  const double i0 = m[3];
  return {-q[0] * t, (a - q[1] - q[0] * i0) * t - 3.0 * m[2],
          (-3.0 + b - q[2] + a * i0 - q[1] * i0) * t + 3.0 * m[0] + 3.0 * m[1],
          ((-3.0 + b - q[2]) * t + 3.0 * m[0]) * i0};
}

ProfilePrediction predict_profiles(const BulkPrediction& prediction, std::span<const double> y) {
  if (!prediction.state) {
    throw FitInputError("predict_profiles: θ = " + number(prediction.scene.theta_deg) +
                        "°: " + std::string(status_text(prediction.solution.status)));
  }
  const BulkState<double>& s = *prediction.state;
  ProfilePrediction out;
  out.y.assign(y.begin(), y.end());
  for (const double yi : y) {
    for (const auto field : kProfileFields) out.field(field).push_back(profile_value(s, field, yi));
  }
  return out;
}

ProfileComparison compare_to_dem(const Rheology& rheology, const RunProfile& dem,
                                 const PredictOptions& options) {
  dem.validate();
  const auto prediction =
      predict_bulk(rheology, Scene{dem.theta_deg, dem.h_min, dem.v_slip}, options);
  ProfileComparison c;
  c.run_id = dem.run_id;
  c.status = prediction.solution.status;
  if (!prediction.state) return c;
  const auto predicted = predict_profiles(prediction, dem.y);
  for (const auto field : kProfileFields) {
    const auto& measured = dem.series(field).value;
    if (measured.empty()) continue;
    const auto& model = predicted.field(field);
    double squared_error = 0.0;
    double squared_value = 0.0;
    FieldError e{field, 0.0, 0};
    for (std::size_t i = 0; i < dem.y.size(); ++i) {
      if (dem.y[i] < dem.bulk_y_min || dem.y[i] > dem.bulk_y_max || !std::isfinite(measured[i])) {
        continue;
      }
      squared_error += (model[i] - measured[i]) * (model[i] - measured[i]);
      squared_value += measured[i] * measured[i];
      ++e.samples;
    }
    e.normalized_rms = squared_value > 0.0 ? std::sqrt(squared_error / squared_value)
                                           : std::numeric_limits<double>::quiet_NaN();
    c.fields.push_back(e);
  }
  return c;
}

nlohmann::json prediction_to_json(const BulkPrediction& prediction,
                                  const ProfilePrediction* profiles) {
  const auto& s = prediction.state;
  const auto value = [&](auto member) {
    return s ? nlohmann::json((*s).*member) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {
      {"theta_deg", prediction.scene.theta_deg},
      {"h_min", prediction.scene.h_min},
      {"v_slip", prediction.scene.v_slip},
      {"status", std::string(status_text(prediction.solution.status))},
      {"I", value(&BulkState<double>::inertial)},
      {"phi", value(&BulkState<double>::phi)},
      {"H", value(&BulkState<double>::height)},
      {"mu", value(&BulkState<double>::mu)},
      {"f1", value(&BulkState<double>::f1)},
      {"f2", value(&BulkState<double>::f2)},
      {"pressure_factor", value(&BulkState<double>::pressure_factor)},
      {"yield_angle_deg", prediction.solution.yield_angle_deg},
      {"roots", prediction.solution.roots},
      {"inertial_limit", prediction.solution.inertial_limit},
      {"normal_stress_differences", prediction.normal_stress_differences},
      {"laws", prediction.laws_source},
      {"calibration",
       {{"inside", prediction.calibration.inside}, {"message", prediction.calibration.message}}}};
  if (profiles) {
    nlohmann::json p = {{"y", profiles->y}};
    for (const auto field : kProfileFields) {
      p[std::string(profile_field_name(field))] = profiles->field(field);
    }
    j["profiles"] = p;
  }
  return j;
}

nlohmann::json comparison_to_json(const ProfileComparison& comparison) {
  nlohmann::json fields = nlohmann::json::object();
  for (const auto& f : comparison.fields) {
    fields[std::string(profile_field_name(f.field))] = {
        {"normalized_rms", std::isfinite(f.normalized_rms) ? nlohmann::json(f.normalized_rms)
                                                           : nlohmann::json(nullptr)},
        {"samples", f.samples}};
  }
  return {{"run_id", comparison.run_id},
          {"status", std::string(status_text(comparison.status))},
          {"fields", fields}};
}

}  // namespace chuteflow::fit
