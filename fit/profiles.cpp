#include "fit/profiles.h"

#include <cmath>
#include <utility>

#include "fit/errors.h"

namespace chuteflow::fit {

std::string_view profile_field_name(ProfileField field) {
  switch (field) {
    case ProfileField::kVelocity:
      return "vx";
    case ProfileField::kSolidsFraction:
      return "phi";
    case ProfileField::kPressure:
      return "pressure";
    case ProfileField::kShearStress:
      return "shear_stress";
    case ProfileField::kN1:
      return "n1";
    case ProfileField::kN2:
      return "n2";
    case ProfileField::kInertial:
      return "I";
  }
  return "unknown";
}

const ProfileSeries& RunProfile::series(ProfileField field) const {
  switch (field) {
    case ProfileField::kVelocity:
      return velocity;
    case ProfileField::kSolidsFraction:
      return solids_fraction;
    case ProfileField::kPressure:
      return pressure;
    case ProfileField::kShearStress:
      return shear_stress;
    case ProfileField::kN1:
      return n1;
    case ProfileField::kN2:
      return n2;
    case ProfileField::kInertial:
      return inertial;
  }
  return velocity;
}

ProfileSeries& RunProfile::series(ProfileField field) {
  return const_cast<ProfileSeries&>(std::as_const(*this).series(field));
}

void RunProfile::validate() const {
  const std::string where = "profile '" + run_id + "'";
  if (!(theta_deg > 0.0 && theta_deg < 90.0)) {
    throw FitInputError(where + ".theta_deg = " + std::to_string(theta_deg) +
                        ": must satisfy 0 < theta < 90");
  }
  if (!(h_min > 0.0)) {
    throw FitInputError(where + ".h_min = " + std::to_string(h_min) + ": must be > 0");
  }
  if (!(bulk_y_min < bulk_y_max)) {
    throw FitInputError(where + ".bulk_y_min = " + std::to_string(bulk_y_min) +
                        ": must be < bulk_y_max = " + std::to_string(bulk_y_max));
  }
  for (const auto field : kProfileFields) {
    const auto& s = series(field);
    if (s.value.empty() && s.error.empty()) continue;
    if (s.value.size() != y.size() || s.error.size() != y.size()) {
      throw FitInputError(where + "." + std::string(profile_field_name(field)) +
                          ": value and error must have the size of y (" + std::to_string(y.size()) +
                          ")");
    }
  }
}

}  // namespace chuteflow::fit
