#include "synthetic.h"

#include <cmath>
#include <numbers>
#include <string>

namespace chuteflow::fit::testing {

std::vector<RheologyPoint> synthetic_points(const Rheology& truth, int count, double i_min,
                                            double i_max, const PointNoise& noise, int runs,
                                            std::mt19937& random) {
  std::normal_distribution<double> gauss(0.0, noise.understated);
  std::vector<RheologyPoint> points;
  for (int k = 0; k < count; ++k) {
    const double i_true = i_min + (i_max - i_min) * (count == 1 ? 0.0 : k / (count - 1.0));
    RheologyPoint p;
    p.inertial_err = noise.i_relative * i_true + noise.i_absolute;
    p.inertial = i_true + p.inertial_err * gauss(random);
    p.mu_err = noise.mu;
    p.mu = truth.friction(i_true) + noise.mu * gauss(random);
    p.phi_err = noise.phi;
    p.phi = truth.dilatancy(i_true) + noise.phi * gauss(random);
    p.n1_err = noise.n1;
    p.n1_over_p = (*truth.first_normal)(i_true) + noise.n1 * gauss(random);
    p.n2_err = noise.n2;
    p.n2_over_p = (*truth.second_normal)(i_true) + noise.n2 * gauss(random);
    p.run_id = "run-" + std::to_string(k % runs);
    const double k_factor = 1.0 + (p.n2_over_p - p.n1_over_p) / 3.0;
    p.theta_deg = std::atan(truth.friction(i_true) / k_factor) * 180.0 / std::numbers::pi;
    p.layer_height = (k % 2 == 0) ? 20.0 : 40.0;
    points.push_back(p);
  }
  return points;
}

RunProfile synthetic_profile(const Rheology& truth, double theta_deg, double h_min, double v_slip,
                             const ProfileNoise& noise, std::mt19937& random) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto bulk = predict_bulk(truth, Scene{theta_deg, h_min, v_slip});
  RunProfile run;
  run.run_id = "theta-" + std::to_string(theta_deg);
  run.theta_deg = theta_deg;
  run.h_min = h_min;
  run.v_slip = v_slip;
  const double height = bulk.state->height;
  run.bulk_y_min = 4.0;
  run.bulk_y_max = height - 4.0;
  for (double y = 0.0; y < height; y += 1.0) run.y.push_back(y);
  const auto model = predict_profiles(bulk, run.y);
  for (const auto field : kProfileFields) {
    auto& series = run.series(field);
    for (const double v : model.field(field)) {
      double error = 0.0;
      switch (field) {
        case ProfileField::kVelocity:
          error = noise.velocity_relative * std::abs(v) + noise.velocity_absolute;
          break;
        case ProfileField::kSolidsFraction:
          error = noise.phi;
          break;
        case ProfileField::kInertial:
          error = noise.inertial_relative * std::abs(v) + noise.inertial_absolute;
          break;
        default:
          error = noise.stress_relative * std::abs(v) + noise.stress_absolute;
          break;
      }
      series.value.push_back(v + error * gauss(random));
      series.error.push_back(error);
    }
  }
  return run;
}

RunData synthetic_run(const Rheology& truth, double theta_deg, double h_min, double v_slip,
                      const ProfileNoise& noise, const PointNoise& bulk, std::mt19937& random) {
  RunData run;
  run.profile = synthetic_profile(truth, theta_deg, h_min, v_slip, noise, random);
  const auto state = *predict_bulk(truth, Scene{theta_deg, h_min, v_slip}).state;
  std::normal_distribution<double> gauss(0.0, bulk.understated);
  RheologyPoint& p = run.bulk;
  p.inertial_err = bulk.i_relative * state.inertial + bulk.i_absolute;
  p.inertial = state.inertial + p.inertial_err * gauss(random);
  p.mu_err = bulk.mu;
  p.mu = state.mu + bulk.mu * gauss(random);
  p.phi_err = bulk.phi;
  p.phi = state.phi + bulk.phi * gauss(random);
  p.n1_err = bulk.n1;
  p.n1_over_p = state.f1 + bulk.n1 * gauss(random);
  p.n2_err = bulk.n2;
  p.n2_over_p = state.f2 + bulk.n2 * gauss(random);
  p.run_id = run.profile.run_id;
  p.theta_deg = theta_deg;
  p.layer_height = h_min;
  return run;
}

}  // namespace chuteflow::fit::testing
