#include "synthetic_report.h"

#include "pipeline/report/confidence_band.h"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace chuteflow::pipeline::report::testing {
namespace {

// The paper's laws and parameters (Tables I-IV).
double mk(double i, std::span<const double> p) {
  return p[0] + (p[1] - p[2] * i) / (1.0 + p[3] / i);
}
double phi_law(double i, std::span<const double> p) {
  return p[0] - p[1] * std::pow(i, p[2]);
}
double n1_law(double i, std::span<const double> p) {
  return p[0] * i + p[1];
}
double n2_law(double i, std::span<const double> p) {
  return p[0] * i * i + p[1] * i + p[2];
}

struct Law {
  const char* name;
  RheologyQuantity quantity;
  LawFunction function;
  std::vector<std::string> names;
  std::vector<double> values;
  double relative_error;
};

RunLabel label(double theta, double height, double box) {
  return {"flow-" + std::to_string(static_cast<int>(theta)) + "-L" +
              std::to_string(static_cast<int>(height)) + "-B" +
              std::to_string(static_cast<int>(box)),
          theta, height, box, box};
}

double bulk_inertial_number(double theta) {
  return 0.12 + 0.09 * (theta - 22.0);
}

}  // namespace

ReportData synthetic_report_data() {
  std::mt19937 random(20261213);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::vector<Law> laws = {
      {"mk",
       RheologyQuantity::kFriction,
       mk,
       {"mu_s", "c1", "c2", "I0"},
       {0.383, 0.821, 0.131, 1.002},
       0.03},
      {"phi_power",
       RheologyQuantity::kSolidsFraction,
       phi_law,
       {"phi_max", "a", "alpha"},
       {0.595, 0.137, 0.797},
       0.02},
      {"n1_linear", RheologyQuantity::kN1OverP, n1_law, {"A", "B"}, {0.217, -0.003}, 0.05},
      {"n2_quadratic",
       RheologyQuantity::kN2OverP,
       n2_law,
       {"F", "G", "H"},
       {-0.078, 0.23, 0.132},
       0.05},
  };

  ReportData data;
  data.title = "synthetic report";
  for (const auto& law : laws) {
    LawFit fit{law.name, law.quantity, {}, {}};
    std::vector<double> covariance(law.values.size() * law.values.size(), 0.0);
    for (std::size_t k = 0; k < law.values.size(); ++k) {
      const double se = law.relative_error * std::abs(law.values[k]);
      fit.parameters.push_back(
          {law.names[k], law.values[k] * (1.0 + 0.5 * law.relative_error), se});
      covariance[k * law.values.size() + k] = se * se;
    }
    fit.curve = sample_with_band(law.function, law.values, covariance, {0.05, 2.1, 80, 1.96});
    data.fits.push_back(fit);
  }

  struct Case {
    double height;
    double box;
    double theta_max;
  };
  const Case cases[] = {
      {40.0, 20.0, 42.0}, {20.0, 20.0, 38.0}, {40.0, 15.0, 38.0}, {40.0, 30.0, 38.0}};
  for (const auto& c : cases) {
    const double theta_min = c.box == 20.0 ? 22.0 : 38.0;
    for (double theta = theta_min; theta <= c.theta_max; theta += 2.0) {
      const auto l = label(theta, c.height, c.box);
      const double t_rad = theta * std::numbers::pi / 180.0;
      const double i = bulk_inertial_number(theta);
      const double phi = phi_law(i, laws[1].values);
      const double h = c.height * 0.595 / phi;
      const double ke = 2.0 + 9.0 * (theta - 22.0);
      const double frequency = 0.17 - 0.003 * (theta - 22.0) * (theta > 29 ? 1.0 : 0.3);
      data.runs.push_back({l, "flow", theta > 41 ? "failed" : "done", 800.0 + 40.0 * theta, 1.9e6,
                           theta > 41 ? "interrupted" : ""});

      FlowSeries s;
      s.label = l;
      s.steady_from = 60.0 + 4.0 * (theta - 22.0);
      for (double t = 0.0; t <= s.steady_from + 250.0; t += 0.5) {
        const double wave = std::sin(2.0 * std::numbers::pi * frequency * t);
        s.time.push_back(t);
        s.kinetic_energy.push_back(ke * (1.0 - std::exp(-3.0 * t / s.steady_from)) *
                                   (1.0 + 0.01 * wave));
        s.y_com.push_back(0.5 * h + 0.02 * (theta - 20.0) * wave);
        s.bulk_height.push_back(h + 0.05 * (theta - 20.0) * wave);
      }
      data.series.push_back(s);

      const double slip = theta > 30 ? 0.8 * (theta - 30.0) : 0.05 * (theta - 20.0);
      data.bulk.push_back({l,
                           {i, 0.01 * i},
                           {phi, 0.004},
                           {h, 0.3},
                           {slip, 0.05},
                           {ke, 0.02 * ke},
                           0.95 * s.steady_from});

      for (int bin = 0; bin < 6; ++bin) {
        const double local_i = i * (1.0 + 0.03 * noise(random));
        data.rheology.push_back({l, local_i,
                                 mk(local_i, laws[0].values) * (1.0 + 0.01 * noise(random)),
                                 phi_law(local_i, laws[1].values) + 0.003 * noise(random),
                                 n1_law(local_i, laws[2].values) + 0.01 * noise(random),
                                 n2_law(local_i, laws[3].values) + 0.01 * noise(random),
                                 0.03 * local_i, 0.005, 0.002, 0.01, 0.01});
      }

      Profile dem;
      dem.label = l;
      Profile predicted = dem;
      for (double y = 1.0; y < h; y += 1.0) {
        const double depth = h - y;
        const double p = phi * std::cos(t_rad) * depth * 6.0 / std::numbers::pi;
        const double v = slip + (2.0 / 3.0) * i * std::sqrt(phi * std::cos(t_rad)) *
                                    (std::pow(h, 1.5) - std::pow(depth, 1.5));
        for (Profile* profile : {&dem, &predicted}) {
          const double scatter = profile == &dem ? 1.0 + 0.02 * noise(random) : 1.0;
          profile->y.push_back(y);
          profile->velocity_x.push_back(v * scatter);
          profile->solids_fraction.push_back(phi * scatter);
          profile->inertial_number.push_back(i * scatter);
          profile->pressure.push_back(p * scatter);
          profile->shear_stress.push_back(-p * std::tan(t_rad) * scatter);
          profile->n1.push_back(n1_law(i, laws[2].values) * p * scatter);
          profile->n2.push_back(n2_law(i, laws[3].values) * p * scatter);
        }
      }
      data.profiles.push_back(dem);
      data.predicted_profiles.push_back(predicted);

      const SpectrumQuantity quantities[] = {SpectrumQuantity::kCentreOfMass,
                                             SpectrumQuantity::kBulkHeight,
                                             SpectrumQuantity::kKineticEnergy};
      for (auto q : quantities) {
        Spectrum spectrum{l, q, {}, {}, frequency};
        for (double f = 0.005; f <= 1.0; f += 0.005) {
          const double width = 0.01;
          spectrum.frequency.push_back(f);
          spectrum.amplitude.push_back(
              0.01 * (theta - 20.0) / (1.0 + std::pow((f - frequency) / width, 2)) + 0.002);
        }
        data.spectra.push_back(spectrum);
      }
    }
  }
  for (const char* model : {"mk", "jfp"}) {
    for (bool with : {true, false}) {
      for (double height : {40.0, 20.0}) {
        for (double theta = 22.0; theta <= 38.0; theta += 1.0) {
          const double i = bulk_inertial_number(theta) * (with ? 1.02 : 0.85) *
                           (std::string(model) == "jfp" ? 0.95 : 1.0);
          const double phi = phi_law(i, laws[1].values);
          data.predictions.push_back({std::string("all/") + model, model, with, theta, height, i,
                                      phi, height * 0.595 / phi, ""});
        }
      }
    }
  }
  // The paper's laws as a second source of MK predictions (Fig. 13's dashed lines).
  for (double theta = 22.0; theta <= 38.0; theta += 2.0) {
    const double i = 0.9 * bulk_inertial_number(theta);
    const double phi = phi_law(i, laws[1].values);
    data.predictions.push_back({"patro2024", "mk", true, theta, 40.0, i, phi, 40.0 * 0.595 / phi,
                                theta > 38 ? "outside the calibrated range (theta > 38)" : ""});
  }
  for (const char* quantity : {"I", "phi", "mu", "N1/P", "N2/P"}) {
    for (int k = 0; k < 12; ++k) {
      const double cost = 10.0 * std::pow(2.0, k * 0.7 + 0.3 * noise(random));
      // Every third configuration outside its error (z = 3), the others within (z = 1).
      data.accuracy.push_back({quantity, "config " + std::to_string(k), cost,
                               0.5 / std::sqrt(cost) * std::exp(0.4 * noise(random)),
                               k % 3 == 0 ? 3.0 : 1.0});
    }
  }
  return data;
}

}  // namespace chuteflow::pipeline::report::testing
