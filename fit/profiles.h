// Measured (DEM) profiles of one steady run across the layer, as the profile fit and the
// prediction-vs-DEM comparison take them. Values in the units of dem/units.h.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::fit {

/// One measured field on the run's y grid with its 1-sigma error bars. An empty series is a
/// field that was not measured; a non-positive or non-finite error drops that sample.
struct ProfileSeries {
  std::vector<double> value;
  std::vector<double> error;
};

/// The fields a prediction and a DEM run share; the bulk model's I(y) is the constant bulk I.
enum class ProfileField { kVelocity, kSolidsFraction, kPressure, kShearStress, kN1, kN2, kInertial };
inline constexpr ProfileField kProfileFields[] = {
    ProfileField::kVelocity, ProfileField::kSolidsFraction, ProfileField::kPressure,
    ProfileField::kShearStress, ProfileField::kN1, ProfileField::kN2, ProfileField::kInertial};

/// "vx", "phi", "pressure", "shear_stress", "n1", "n2", "I".
std::string_view profile_field_name(ProfileField field);

struct RunProfile {
  std::string run_id;
  double theta_deg = 0.0;
  double h_min = 0.0;   // settled height H_min
  double v_slip = 0.0;  // measured slip velocity, taken as given
  /// The bulk window: only samples with bulk_y_min <= y <= bulk_y_max count.
  double bulk_y_min = 0.0;
  double bulk_y_max = 0.0;
  std::vector<double> y;
  ProfileSeries velocity;
  ProfileSeries solids_fraction;
  ProfileSeries pressure;
  ProfileSeries shear_stress;  // the magnitude |tau_yx|
  ProfileSeries n1;
  ProfileSeries n2;
  ProfileSeries inertial;  // the inertial number I(y)

  const ProfileSeries& series(ProfileField field) const;
  ProfileSeries& series(ProfileField field);
  /// Throws FitInputError naming the field: each non-empty series has the size of y, the bulk
  /// window is non-empty, theta and h_min are in range.
  void validate() const;
};

}  // namespace chuteflow::fit
