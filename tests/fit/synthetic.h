// Synthetic data for the fit tests: points and profiles generated from a rheology (the paper's
// tables) plus seeded Gaussian noise.
#pragma once

#include <random>
#include <vector>

#include "fit/fit.h"

namespace chuteflow::fit::testing {

/// Error bars of synthetic points: sigma_I = i_relative I + i_absolute, and absolute errors of
/// each ratio. The noise drawn is `understated` times the error bars stated (1: correct bars).
struct PointNoise {
  double i_relative = 0.02;
  double i_absolute = 0.002;
  double mu = 0.01;
  double phi = 0.004;
  double n1 = 0.01;
  double n2 = 0.01;
  double understated = 1.0;
};

/// `count` points with true I spread uniformly over [i_min, i_max], values from the laws at the
/// true I, observed I and values with Gaussian noise of the stated error bars. Runs are labelled
/// by the index modulo `runs` and given theta from the laws' balance.
std::vector<RheologyPoint> synthetic_points(const Rheology& truth, int count, double i_min,
                                            double i_max, const PointNoise& noise, int runs,
                                            std::mt19937& random);

/// Noise of synthetic profiles: relative + absolute error bars per field.
struct ProfileNoise {
  double velocity_relative = 0.02;
  double velocity_absolute = 0.05;
  double phi = 0.005;
  double stress_relative = 0.02;
  double stress_absolute = 0.2;
  double inertial_relative = 0.03;
  double inertial_absolute = 0.005;
};

/// The profiles predict gives at theta (y = 0, 1, ..., up to the surface), plus noise; the bulk
/// window leaves out 4d at the base and 4d below the surface.
RunProfile synthetic_profile(const Rheology& truth, double theta_deg, double h_min, double v_slip,
                             const ProfileNoise& noise, std::mt19937& random);

/// A run as the fit stage gives it: synthetic_profile's profiles and, as its bulk point, the
/// predicted bulk state with `bulk` noise (the run id and theta of the profile).
RunData synthetic_run(const Rheology& truth, double theta_deg, double h_min, double v_slip,
                      const ProfileNoise& noise, const PointNoise& bulk, std::mt19937& random);

}  // namespace chuteflow::fit::testing
