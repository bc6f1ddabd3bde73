// The one statement of chuteflow's units (also in docs/units.md).
//
// The engine, the catalog and every output are dimensionless, in the paper's units:
//   length  d            the mean particle diameter
//   mass    m            the mass of a sphere of diameter d and density rho_p, m = rho_p pi d^3 / 6
//   time    t0 = sqrt(d/g)
//   force   m g
// Derived: velocity sqrt(g d); energy m g d; stress m g / d^2; frequency 1/t0.
// In these units g = 1, d = 1, m = 1, so rho_p = 6/pi and an inertial number is
// I = gamma_dot d / sqrt(P / rho_p) = gamma_dot / sqrt(P pi / 6).
//
// Dimensional inputs (a Young's modulus in Pa, a diameter in m) appear only in configs; they are
// converted here, once, when a config is read.
#pragma once

#include <cmath>
#include <numbers>

namespace chuteflow::units {

inline constexpr double kGravity = 1.0;   // g in units of d / t0^2
inline constexpr double kDiameter = 1.0;  // d
inline constexpr double kMass = 1.0;      // m
/// Particle density in units of m / d^3.
inline constexpr double kParticleDensity = 6.0 / std::numbers::pi;

/// Angles: the config and every output give degrees, the engine works in radians; this is the
/// one place the conversion is written.
constexpr double radians_from_degrees(double degrees) { return degrees * std::numbers::pi / 180.0; }
constexpr double degrees_from_radians(double radians) { return radians * 180.0 / std::numbers::pi; }

/// SI reference scales of a scene: the mean diameter d [m], the particle density rho_p [kg/m^3]
/// and the gravitational acceleration g [m/s^2].
struct ReferenceScales {
  double diameter_m = 1.0e-3;
  double density_kg_m3 = 2500.0;
  double gravity_m_s2 = 9.81;

  double mass_kg() const {
    return density_kg_m3 * std::numbers::pi * diameter_m * diameter_m * diameter_m / 6.0;
  }
  double time_s() const { return std::sqrt(diameter_m / gravity_m_s2); }
  double force_N() const { return mass_kg() * gravity_m_s2; }
  double stress_Pa() const { return force_N() / (diameter_m * diameter_m); }

  /// A modulus or stress given in Pa, in units of m g / d^2.
  double stress_from_Pa(double pascal) const { return pascal / stress_Pa(); }
  double stress_to_Pa(double dimensionless) const { return dimensionless * stress_Pa(); }
};

}  // namespace chuteflow::units
