// The joint fit's covariance against Monte Carlo. Refits of many independent synthetic data sets
// drawn from the paper's laws give the true sampling distribution of the estimates; the
// covariance each fit reports must match it, the cross-law terms that the shared I creates
// included, and so must the confidence band the report draws from it.
//
// Tolerances come from the sampling error of the Monte Carlo itself (N refits):
//   a correlation, through Fisher's z = atanh(r): standard error 1 / sqrt(N - 3);
//   a standard deviation: relative standard error 1 / sqrt(2 (N - 1)).
// Each check allows 4 of those standard errors: with ~70 comparisons a chance failure is then
// below 1 %, while an absent cross-law covariance (the effective-variance fit reports exactly 0)
// or a standard error off by 25 % still fails.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "fit/fit.h"
#include "pipeline/report/confidence_band.h"
#include "synthetic.h"

namespace chuteflow::fit {
namespace {

using testing::PointNoise;
using testing::synthetic_points;

constexpr int kDraws = 200;
constexpr int kPoints = 80;

/// The refits of one data-generating set-up: each fit's estimates, the mean of the covariances
/// they report, and how many of them judged the model misspecified.
struct MonteCarlo {
  std::vector<std::string> labels;
  std::vector<std::string> laws;  // the law of each label
  std::vector<Eigen::VectorXd> estimates;
  std::vector<Eigen::VectorXd> reported_std_errors;
  std::vector<Eigen::MatrixXd> reported;
  Eigen::MatrixXd mean_reported;
  int misspecified = 0;

  Eigen::MatrixXd empirical_covariance() const {
    const auto n = static_cast<Eigen::Index>(labels.size());
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
    for (const auto& e : estimates) mean += e;
    mean /= static_cast<double>(estimates.size());
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
    for (const auto& e : estimates) c += (e - mean) * (e - mean).transpose();
    return c / static_cast<double>(estimates.size() - 1);
  }
};

MonteCarlo refit(int draws, int points_per_fit, const PointNoise& noise,
                 const FitOptions& options, std::uint32_t first_seed) {
  MonteCarlo mc;
  for (int d = 0; d < draws; ++d) {
    std::mt19937 random(first_seed + static_cast<std::uint32_t>(d));
    const auto points =
        synthetic_points(patro2024(), points_per_fit, 0.05, 1.9, noise, 8, random);
    const FitResult fit = fit_points(points, options);
    EXPECT_TRUE(fit.solution_usable) << "draw " << d;
    const auto n = static_cast<Eigen::Index>(fit.correlation_labels.size());
    if (mc.labels.empty()) {
      mc.labels = fit.correlation_labels;
      for (const auto& law : fit.laws) {
        for (std::size_t i = 0; i < law.parameters.size(); ++i) mc.laws.push_back(law.law);
      }
      mc.mean_reported = Eigen::MatrixXd::Zero(n, n);
    }
    Eigen::VectorXd estimate(n);
    Eigen::VectorXd std_error(n);
    Eigen::MatrixXd covariance(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto* e = fit.parameter(mc.labels[static_cast<std::size_t>(i)]);
      EXPECT_TRUE(e && e->identifiable) << mc.labels[static_cast<std::size_t>(i)] << " draw " << d;
      estimate(i) = e && e->value ? *e->value : std::nan("");
      std_error(i) = e && e->std_error ? *e->std_error : std::nan("");
      for (Eigen::Index j = 0; j < n; ++j) {
        covariance(i, j) = fit.covariance[static_cast<std::size_t>(i * n + j)];
      }
    }
    mc.mean_reported += covariance / draws;
    mc.reported.push_back(covariance);
    mc.estimates.push_back(estimate);
    mc.reported_std_errors.push_back(std_error);
    mc.misspecified += fit.misspecified();
  }
  return mc;
}

/// Error bars in I of 10 %: large enough that the error each point's four ratios share couples
/// the laws visibly (cross-law correlations up to ~0.4 here).
PointNoise shared_inertial_noise() {
  PointNoise noise;
  noise.i_relative = 0.10;
  return noise;
}

const MonteCarlo& latent_monte_carlo() {
  static const MonteCarlo mc = refit(kDraws, kPoints, shared_inertial_noise(), FitOptions{}, 5000);
  return mc;
}

double fisher_z(double r) {
  return std::atanh(std::clamp(r, -0.999999, 0.999999));
}

// The covariance recovers the known correlation (the Monte Carlo's) between every pair of
// parameters, the cross-law pairs included, and the standard errors recover the spread.
TEST(FitCovariance, LatentCovarianceMatchesMonteCarlo) {
  const MonteCarlo& mc = latent_monte_carlo();
  ASSERT_EQ(mc.estimates.size(), static_cast<std::size_t>(kDraws));
  const Eigen::MatrixXd empirical = mc.empirical_covariance();
  const Eigen::MatrixXd& reported = mc.mean_reported;
  const auto n = empirical.rows();
  const double z_tolerance = 4.0 / std::sqrt(kDraws - 3.0);
  const double sd_tolerance = 4.0 / std::sqrt(2.0 * (kDraws - 1.0));
  int nonzero_cross_law = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double sd_ratio = std::sqrt(reported(i, i) / empirical(i, i));
    std::printf("  %-18s reported sd / Monte Carlo sd %.3f\n",
                mc.labels[static_cast<std::size_t>(i)].c_str(), sd_ratio);
    EXPECT_NEAR(sd_ratio, 1.0, sd_tolerance) << mc.labels[static_cast<std::size_t>(i)];
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double r_mc = empirical(i, j) / std::sqrt(empirical(i, i) * empirical(j, j));
      const double r_fit = reported(i, j) / std::sqrt(reported(i, i) * reported(j, j));
      const bool cross_law = mc.laws[static_cast<std::size_t>(i)] !=
                             mc.laws[static_cast<std::size_t>(j)];
      const bool nonzero = std::abs(fisher_z(r_mc)) > z_tolerance;
      nonzero_cross_law += cross_law && nonzero;
      if (cross_law && nonzero) {
        std::printf("  %-18s %-18s correlation: fit %+.3f Monte Carlo %+.3f\n",
                    mc.labels[static_cast<std::size_t>(i)].c_str(),
                    mc.labels[static_cast<std::size_t>(j)].c_str(), r_fit, r_mc);
      }
      EXPECT_NEAR(fisher_z(r_fit), fisher_z(r_mc), z_tolerance)
          << mc.labels[static_cast<std::size_t>(i)] << " x "
          << mc.labels[static_cast<std::size_t>(j)] << ": fit " << r_fit << ", Monte Carlo "
          << r_mc;
    }
  }
  // The shared I makes cross-law correlations that differ from 0 by more than the tolerance:
  // the effective-variance fit's exact 0 fails the comparison above for each of them (8 pairs
  // at seeds 5000-5199).
  EXPECT_GE(nonzero_cross_law, 3);
  // A correct model with correct error bars is judged misspecified at the rate the threshold
  // sets (1 %): 2 of 200 expected; more than 10 has binomial probability < 1e-4.
  std::printf("  judged misspecified: %d of %d\n", mc.misspecified, kDraws);
  EXPECT_LE(mc.misspecified, 10);
}

// The effective-variance fit of the same data has no residual touching two laws: its cross-law
// covariances are exactly 0, which the Monte Carlo above refutes.
TEST(FitCovariance, EffectiveVarianceHasNoCrossLawCovariance) {
  std::mt19937 random(5000);
  const auto points =
      synthetic_points(patro2024(), kPoints, 0.05, 1.9, shared_inertial_noise(), 8, random);
  FitOptions options;
  options.inertial_errors = InertialErrors::kEffectiveVariance;
  const FitResult effective = fit_points(points, options);
  const FitResult latent = fit_points(points, FitOptions{});
  EXPECT_EQ(effective.covariance_of("mk.mu_s", "phi_power.phi_max"), 0.0);
  EXPECT_NE(latent.covariance_of("mk.mu_s", "phi_power.phi_max"), 0.0);
  EXPECT_TRUE(std::isnan(latent.covariance_of("mk.mu_s", "no_such.parameter")));
}

// The band the report draws (delta method on the law's block of the full covariance, z = 1)
// has the width of the Monte Carlo spread of the fitted law at each I.
TEST(FitCovariance, ReportBandWidthMatchesMonteCarlo) {
  const MonteCarlo& mc = latent_monte_carlo();
  const double tolerance = 4.0 / std::sqrt(2.0 * (kDraws - 1.0));
  const std::vector<double> inertial{0.1, 0.5, 1.0, 1.8};
  std::size_t first = 0;
  while (first < mc.labels.size()) {
    const std::string& name = mc.laws[first];
    const Law law = law_from_name(name);
    const std::size_t k = parameter_count_of(law);
    const pipeline::report::LawFunction f = [law](double i, std::span<const double> p) {
      return evaluate_law(law, i, p.data());
    };
    for (const double i : inertial) {
      // The mean of the bands' variances that each fit's report would draw.
      double band_variance = 0.0;
      double sum = 0.0;
      double sum_squares = 0.0;
      for (std::size_t d = 0; d < mc.estimates.size(); ++d) {
        const auto segment = mc.estimates[d].segment(static_cast<Eigen::Index>(first),
                                                     static_cast<Eigen::Index>(k));
        const std::vector<double> values(segment.begin(), segment.end());
        std::vector<double> covariance;
        for (std::size_t a = 0; a < k; ++a) {
          for (std::size_t b = 0; b < k; ++b) {
            covariance.push_back(mc.reported[d](static_cast<Eigen::Index>(first + a),
                                                static_cast<Eigen::Index>(first + b)));
          }
        }
        const auto curve =
            pipeline::report::sample_with_band(f, values, covariance, {i, i + 1.0, 2, 1.0});
        band_variance += std::pow(curve.upper.front() - curve.y.front(), 2);
        const double v = curve.y.front();
        sum += v;
        sum_squares += v * v;
      }
      const double draws = static_cast<double>(mc.estimates.size());
      const double spread = std::sqrt((sum_squares - sum * sum / draws) / (draws - 1.0));
      const double band = std::sqrt(band_variance / draws);
      std::printf("  %-12s I = %.1f  band %.5f  Monte Carlo %.5f  ratio %.3f\n", name.c_str(), i,
                  band, spread, band / spread);
      EXPECT_NEAR(band / spread, 1.0, tolerance) << name << " at I = " << i;
    }
    first += k;
  }
}

// Error bars understated by 2: chi^2/dof ~ 4 flags every fit as misspecified, and the covariance
// scaled by chi^2/dof gives pulls of unit RMS. Unscaled, the RMS would be ~2. 40 fits: the RMS
// of 40 standard normals is 1 +- 0.11, so [0.75, 1.3] as in fit_test's coverage test. 160
// points per fit keep MK's c2 identifiable under the doubled noise.
TEST(FitCovariance, UnderstatedErrorsAreScaledByChi2PerDof) {
  PointNoise noise;
  noise.understated = 2.0;
  const int draws = 40;
  const MonteCarlo mc = refit(draws, 160, noise, FitOptions{}, 7000);
  EXPECT_EQ(mc.misspecified, draws);
  const Rheology truth = patro2024();
  std::vector<double> true_values;
  for (const LawParameters* p :
       {&truth.friction, &truth.dilatancy, &*truth.first_normal, &*truth.second_normal}) {
    true_values.insert(true_values.end(), p->values.begin(), p->values.end());
  }
  ASSERT_EQ(true_values.size(), mc.labels.size());
  for (std::size_t i = 0; i < mc.labels.size(); ++i) {
    double sum_squares = 0.0;
    for (std::size_t d = 0; d < mc.estimates.size(); ++d) {
      const auto ii = static_cast<Eigen::Index>(i);
      const double pull = (mc.estimates[d](ii) - true_values[i]) / mc.reported_std_errors[d](ii);
      sum_squares += pull * pull;
    }
    const double rms = std::sqrt(sum_squares / draws);
    std::printf("  %-18s rms pull with scaled errors %.2f\n", mc.labels[i].c_str(), rms);
    EXPECT_GT(rms, 0.75) << mc.labels[i];
    EXPECT_LT(rms, 1.3) << mc.labels[i];
  }
}

// The rule itself on one fit: misspecified exactly when chi^2's p-value is below the option, and
// then every standard error carries sqrt(chi^2/dof).
TEST(FitCovariance, ScaleFollowsTheStatedRule) {
  PointNoise noise;
  noise.understated = 2.0;
  std::mt19937 random(11);
  const auto points = synthetic_points(patro2024(), kPoints, 0.05, 1.9, noise, 8, random);
  FitOptions strict;
  strict.misspecified_below_p = 1.0e-300;  // accept any chi^2: never scale
  const FitResult unscaled = fit_points(points, strict);
  const FitResult scaled = fit_points(points, FitOptions{});
  EXPECT_FALSE(unscaled.misspecified());
  ASSERT_TRUE(scaled.misspecified());
  EXPECT_LT(scaled.chi2_p_value, 0.01);
  EXPECT_DOUBLE_EQ(scaled.covariance_scale, scaled.chi2_per_dof);
  for (const auto& label : scaled.correlation_labels) {
    EXPECT_NEAR(*scaled.parameter(label)->std_error,
                *unscaled.parameter(label)->std_error * std::sqrt(scaled.chi2_per_dof),
                1e-9 * *scaled.parameter(label)->std_error)
        << label;
  }
  const nlohmann::json j = scaled;
  EXPECT_EQ(j.get<FitResult>().covariance, scaled.covariance);
  EXPECT_DOUBLE_EQ(j["covariance_scale"].get<double>(), scaled.chi2_per_dof);
}

}  // namespace
}  // namespace chuteflow::fit
