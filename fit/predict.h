// Steady chute flows predicted from a rheology: the bulk I, phi and H at an inclination, the
// profiles across the layer, the errors of a prediction against DEM profiles, and the JSON the
// `predict` executable prints. The equations are in fit/bulk_model.h, derived in
// docs/rheology.md.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fit/bulk_model.h"
#include "fit/profiles.h"
#include "fit/rheology.h"

namespace chuteflow::fit {

/// The flow conditions asked about.
struct Scene {
  double theta_deg = 0.0;
  double h_min = 0.0;  // settled height at phi_max (see settled_height)
  double v_slip = 0.0;

  void validate() const;
};

/// H_min of N spheres of diameter d = 1 settled at phi_max on a base of area Lx Lz:
/// N (pi/6) = phi_max Lx Lz H_min, so H_min = N (pi/6) / (phi_max Lx Lz).
double settled_height(std::size_t particles, double box_x, double box_z, double phi_max);

struct PredictOptions {
  /// Without them f1 = f2 = 0: the paper's Fig. 14 comparison.
  bool normal_stress_differences = true;
  /// Roots are sought in (0, inertial_max], further limited to where the laws stay physical
  /// (phi > 0 and k = 1 + (f2 - f1)/3 > 0).
  double inertial_max = 10.0;
  int scan_intervals = 4000;  // geometric grid cells from kInertialFloor to inertial_max

  void validate() const;
};

/// The smallest I looked at: I = 0 itself is the yield test.
inline constexpr double kInertialFloor = 1.0e-6;

enum class FlowStatus { kSteady, kBelowYield, kAccelerating };
/// "steady", "no steady flow: below yield", "no steady flow: accelerating".
std::string_view status_text(FlowStatus status);

/// The roots of the bulk balance and the one chosen. Rule (docs/rheology.md): a bed at rest
/// yields when tan(theta) > mu_eff(0+) = mu(0)/k(0); it then accelerates, I grows from 0, and
/// stops at the first I where mu_eff(I) = tan(theta): the smallest root, where b(I) crosses from
/// negative to positive, i.e. mu_eff increases with I, so the state is stable to a perturbation.
/// It is the root continuous from the yield angle. Below yield (b(0) >= 0) the bed stays at
/// rest even if larger roots exist; with no root the flow accelerates.
struct BulkSolution {
  FlowStatus status = FlowStatus::kAccelerating;
  std::optional<double> inertial;
  std::vector<double> roots;     // every root in (0, inertial_limit]
  double inertial_limit = 0.0;   // the upper end of the search
  double yield_angle_deg = 0.0;  // atan(mu_eff(0+))
};

/// Solves b(I) = mu(I) - tan(theta) k(I) = 0 for any laws (bracketing + TOMS 748).
BulkSolution solve_bulk(const RheologyView<double>& view, double theta_rad,
                        const PredictOptions& options);

/// A view of a validated rheology; without normal stress differences f1 = f2 = 0.
/// The view points into `rheology`, which must outlive it.
RheologyView<double> view_of(const Rheology& rheology, bool normal_stress_differences);
RheologyView<double> view_of(const Rheology&& rheology, bool normal_stress_differences) = delete;

/// Whether a scene lies inside the range the laws were calibrated on.
struct CalibrationVerdict {
  bool inside = false;
  std::string message;  // "answered from fitted laws, ..." or "outside the calibrated range ..."
};

struct BulkPrediction {
  Scene scene;
  BulkSolution solution;
  std::optional<BulkState<double>> state;  // present when the flow is steady
  CalibrationVerdict calibration;
  std::string laws_source;
  bool normal_stress_differences = true;
};

/// Throws FitInputError on an invalid rheology, scene or options.
BulkPrediction predict_bulk(const Rheology& rheology, const Scene& scene,
                            const PredictOptions& options = {});

/// The cubic A0 I^3 + B0 I^2 + C0 I + D0 = 0 that the bulk balance becomes, times 3 (I + I0),
/// for MK + linear f1 + quadratic f2 (docs/rheology.md; the paper's printed B0 lacks the factor 3
/// on c2, and its C0 has an undefined mu_m where 3 c1 belongs). Coefficients in that order.
/// Throws FitInputError unless the laws are mk, n1_linear and n2_quadratic.
std::vector<double> mk_cubic_coefficients(const Rheology& rheology, double theta_rad);

struct ProfilePrediction {
  std::vector<double> y;
  /// One series per ProfileField, indexed by the field (shear stress is |tau_yx|).
  std::array<std::vector<double>, std::size(kProfileFields)> values;

  const std::vector<double>& field(ProfileField f) const {
    return values[static_cast<std::size_t>(f)];
  }
  std::vector<double>& field(ProfileField f) { return values[static_cast<std::size_t>(f)]; }
};

/// Profiles on the given y; throws FitInputError unless the prediction is steady.
ProfilePrediction predict_profiles(const BulkPrediction& prediction, std::span<const double> y);

/// Error of a prediction against one DEM field over the bulk window: the normalised RMS error
/// sqrt(sum (pred - dem)^2 / sum dem^2), with its sample count.
struct FieldError {
  ProfileField field = ProfileField::kVelocity;
  double normalized_rms = 0.0;
  std::size_t samples = 0;
};

/// The errors of every field the run measured. Predicts at the run's theta, h_min and v_slip.
struct ProfileComparison {
  std::string run_id;
  FlowStatus status = FlowStatus::kAccelerating;
  std::vector<FieldError> fields;  // empty unless the prediction is steady
};
ProfileComparison compare_to_dem(const Rheology& rheology, const RunProfile& dem,
                                 const PredictOptions& options = {});

/// {theta_deg, status, I, phi, H, mu, f1, f2, pressure_factor, yield_angle_deg, roots,
///  inertial_limit, normal_stress_differences, laws, calibration{inside, message}} with JSON null
/// for I, phi, H, mu, f1, f2, pressure_factor where there is no steady flow; with "profiles"
/// when given.
nlohmann::json prediction_to_json(const BulkPrediction& prediction,
                                  const ProfilePrediction* profiles = nullptr);
nlohmann::json comparison_to_json(const ProfileComparison& comparison);

}  // namespace chuteflow::fit
