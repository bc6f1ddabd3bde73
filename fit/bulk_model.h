// The steady, fully developed chute flow implied by a rheology, under the bulk assumption that
// I and phi are constant across the layer. Templated on the scalar so that the same equations
// serve predict (double) and the global profile fit (Ceres Jets). Derivation: docs/rheology.md.
//
// Momentum balance (x along the flow, y normal to the base, compressive stresses positive,
// rho = phi rho_p constant, zero traction at the free surface y = H):
//   |tau_yx| = rho g sin(theta) (H - y),   sigma_yy = rho g cos(theta) (H - y).
// With N1 = sigma_xx - sigma_yy = f1 P, N2 = sigma_yy - sigma_zz = f2 P and P = tr(sigma) / 3:
//   3P = 3 sigma_yy + N1 - N2   =>   P = sigma_yy / k(I),   k(I) = 1 + (f2(I) - f1(I)) / 3.
// Then mu = |tau_yx| / P gives the bulk balance
//   mu(I) = tan(theta) k(I)       (NOT mu = tan(theta) / k, as the paper's Eq. 12 prints),
// solved here as the root of b(I) = mu(I) - tan(theta) k(I), which has the sign of
// mu_eff(I) - tan(theta) with mu_eff = mu / k wherever k > 0.
// Profiles (units of dem/units.h: d = g = 1, rho_p = 6/pi):
//   P(y) = phi rho_p g cos(theta) (H - y) / k,  |tau_yx| = mu P,  N1 = f1 P,  N2 = f2 P,
//   v_x(y) = v_slip + (2/3) (I/d) sqrt(phi g cos(theta) / k) [H^{3/2} - (H - y)^{3/2}]
//   (from dv_x/dy = I sqrt(P / rho_p) / d, and P / rho_p = phi g cos(theta) (H - y) / k).
#pragma once

#include <cmath>

#include "dem/units.h"
#include "fit/laws.h"
#include "fit/profiles.h"

namespace chuteflow::fit {

/// One law bound to its parameters of scalar type T (double or a Ceres Jet); unset means absent.
template <typename T>
struct BoundLaw {
  const Law* law = nullptr;
  const T* parameters = nullptr;

  T value(const T& inertial) const { return evaluate_law(*law, inertial, parameters); }
  T slope(const T& inertial) const { return law_slope(*law, inertial, parameters); }
  /// An absent normal-stress law means f = 0.
  T value_or_zero(const T& inertial) const { return law ? value(inertial) : T(0.0); }
  T slope_or_zero(const T& inertial) const { return law ? slope(inertial) : T(0.0); }
};

/// The laws of a rheology with parameters of scalar type T; friction and dilatancy are required,
/// the normal-stress laws optional.
template <typename T>
struct RheologyView {
  BoundLaw<T> friction;
  BoundLaw<T> dilatancy;
  BoundLaw<T> first_normal;
  BoundLaw<T> second_normal;

  BoundLaw<T>& operator[](Quantity quantity) {
    switch (quantity) {
      case Quantity::kFriction:
        return friction;
      case Quantity::kSolidsFraction:
        return dilatancy;
      case Quantity::kFirstNormalStress:
        return first_normal;
      case Quantity::kSecondNormalStress:
        break;
    }
    return second_normal;
  }

  T mu(const T& inertial) const { return friction.value(inertial); }
  T phi(const T& inertial) const { return dilatancy.value(inertial); }
  T f1(const T& inertial) const { return first_normal.value_or_zero(inertial); }
  T f2(const T& inertial) const { return second_normal.value_or_zero(inertial); }
  /// k(I) = 1 + (f2 - f1) / 3 = sigma_yy / P.
  T pressure_factor(const T& inertial) const {
    return T(1.0) + (f2(inertial) - f1(inertial)) / T(3.0);
  }
  /// b(I) = mu(I) - tan(theta) k(I): zero at a steady bulk state.
  T balance(const T& inertial, double tan_theta) const {
    return mu(inertial) - T(tan_theta) * pressure_factor(inertial);
  }
  /// db/dI.
  T balance_slope(const T& inertial, double tan_theta) const {
    const T df = second_normal.slope_or_zero(inertial) - first_normal.slope_or_zero(inertial);
    return friction.slope(inertial) - T(tan_theta) * df / T(3.0);
  }
};

/// The bulk state of a steady flow at inclination theta: the constant I and phi of the bulk and
/// the flowing height H = H_min phi_max / phi (mass balance: phi H = phi_max H_min).
template <typename T>
struct BulkState {
  T inertial;
  T phi;
  T height;
  T mu;
  T f1;
  T f2;
  T pressure_factor;
  double theta_rad = 0.0;
  double v_slip = 0.0;
};

/// phi_max of a rheology: phi at I = 0.
template <typename T>
T phi_max_of(const RheologyView<T>& view) {
  return view.phi(T(0.0));
}

template <typename T>
BulkState<T> bulk_state(const RheologyView<T>& view, const T& inertial, double theta_rad,
                        double h_min, double v_slip) {
  BulkState<T> s{inertial,
                 view.phi(inertial),
                 T(0.0),
                 view.mu(inertial),
                 view.f1(inertial),
                 view.f2(inertial),
                 view.pressure_factor(inertial),
                 theta_rad,
                 v_slip};
  s.height = T(h_min) * phi_max_of(view) / s.phi;
  return s;
}

/// Depth below the free surface, zero above it.
template <typename T>
T depth_below_surface(const BulkState<T>& s, double y) {
  const T depth = s.height - T(y);
  return depth > T(0.0) ? depth : T(0.0);
}

/// P(y) = phi rho_p g cos(theta) (H - y) / k.
template <typename T>
T pressure_at(const BulkState<T>& s, double y) {
  return s.phi * T(units::kParticleDensity * units::kGravity * std::cos(s.theta_rad)) *
         depth_below_surface(s, y) / s.pressure_factor;
}

/// x^{3/2}, with a derivative that stays finite at x = 0.
template <typename T>
T pow_three_halves(const T& x) {
  using std::sqrt;
  return x > T(0.0) ? x * sqrt(x) : T(0.0);
}

/// v_x(y) = v_slip + (2/3) (I/d) sqrt(phi g cos(theta) / k) [H^{3/2} - (H - y)^{3/2}].
template <typename T>
T velocity_at(const BulkState<T>& s, double y) {
  using std::sqrt;
  const T shear_scale =
      s.inertial / T(units::kDiameter) *
      sqrt(s.phi * T(units::kGravity * std::cos(s.theta_rad)) / s.pressure_factor);
  const T below = pow_three_halves(depth_below_surface(s, y > 0.0 ? y : 0.0));
  return T(s.v_slip) + T(2.0 / 3.0) * shear_scale * (pow_three_halves(s.height) - below);
}

/// The predicted value of a profile field at height y.
template <typename T>
T profile_value(const BulkState<T>& s, ProfileField field, double y) {
  switch (field) {
    case ProfileField::kVelocity:
      return velocity_at(s, y);
    case ProfileField::kSolidsFraction:
      return s.phi;
    case ProfileField::kPressure:
      return pressure_at(s, y);
    case ProfileField::kShearStress:
      return s.mu * pressure_at(s, y);
    case ProfileField::kN1:
      return s.f1 * pressure_at(s, y);
    case ProfileField::kN2:
      return s.f2 * pressure_at(s, y);
    case ProfileField::kInertial:
      return s.inertial;
  }
  return T(0.0);
}

}  // namespace chuteflow::fit
