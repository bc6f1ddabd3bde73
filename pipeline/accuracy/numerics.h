// "No more model than a scene needs": the cheapest numerics that meet a target accuracy, from the
// accuracy study's results (docs/accuracy.md) and the contact law's measured restitution error
// (docs/contact.md, "With the engine's integrator").
//
// Rules, each the cheapest setting the measurements allow:
//   dt      dt_fraction = 1 / n with n the fewest steps per contact whose worst restitution error
//           (over e_n = 0.3 ... 0.9) is within target.restitution_error, and never above
//           kMaxAccurateDtFraction (the largest dt whose bulk I, phi, mu stayed within their
//           statistical error in the study) nor kStabilitySafety x the smallest measured dt_fail.
//   E       the larger of the modulus keeping the base overlap below target.overlap_fraction d
//           (overlap_check.h) and kMinAccurateYoungModulus (the softest whose bulk values
//           stayed within error in the study); never more: dt grows as E^(-2/5).
//   box     kMinAccurateBox, or kMinBoxForTightTargets when target.relative_error is below the
//           bias of I that the small base showed (kSmallBoxBiasI), rounded up to a multiple of
//           the base-sphere diameter (another base spacing is another base roughness).
//   time    onset + T_ref (e_ref / target)^2 (A_ref / A): the block error of a time average falls
//           as 1 / sqrt(window x area), scaled from the reference run's measured error e_ref over
//           its window T_ref on area A_ref.
#pragma once

#include "dem/scene.h"

#include <string>
#include <vector>

namespace chuteflow::pipeline::accuracy {

/// Measured in the steady-state study of 2026-12-13 (docs/accuracy.md): reduced scene, 6d x 6d,
/// h ~ 10d, theta = 25 deg, E = 1e6 Pa, each variant compared in its own steady window with the
/// reference's. t_c/12.5 kept I, phi, mu, N1/P, N2/P within z <= 1.1 (one bed, a rough 2-block
/// error bar); t_c/25 gave I = 0.241 on both of its steady beds (z = 3.5 against the reference's
/// three beds, within 1.6 spreads of the eleven 6d runs: no trend in dt, so not taken as an
/// effect of dt). The stability cap below is lower than this one and binds first.
inline constexpr double kMaxAccurateDtFraction = 0.08;
/// dt_fail / t_c, the smallest over E = 1e5 ... 1e8 Pa (docs/stability.md).
/// E = 1e5 Pa failed at 0.2 t_c, 1e6 and 1e7 Pa at 0.3 t_c.
inline constexpr double kSmallestFailingDtFraction = 0.2;
inline constexpr double kStabilitySafety = 0.25;
/// 3e5 Pa found no steady state in 400 t0 (decelerating) and 1e5 Pa hit the 0.1 d overlap stop.
/// 1e6 Pa is not stiff enough: on the 20d layer of paper-small (10d base, 2000 grains) it gave
/// I = 0.0975 +- 0.0009 at 22 deg against 0.0874 +- 0.0014 and 0.0895 +- 0.0010 at 1e7 Pa
/// (t_c/50, t_c/25; +9..11 %, z >= 5), and was still accelerating at 26 deg after 1000 t0 where
/// 1e7 Pa was steady; on the study's 6d base, 3e6 and 1e7 Pa gave I 8 % and 6 % below 1e6 Pa
/// (z = 2.3, 3.2). So the paper's modulus is the softest accurate one (docs/accuracy.md).
inline constexpr double kMinAccurateYoungModulus = 1.0e7 / 12.84;  // 1e7 Pa, d = 1 mm
/// The base-size axis (second round, 2026-12-13, h ~ 10d, 2d base spheres; docs/accuracy.md):
/// against the 30d base (9000 particles, I = 0.2496), the 6d base's three realisations give I
/// 4.1 % higher (0.2598, z = 3.0), the 20d base 0.6 % lower (z = 0.5); phi, mu, N1/P and N2/P
/// stay within z <= 1.9 on every base whose spacing is 2d. So 6d suffices for a target on I
/// looser than its bias, and a tighter one needs 20d.
inline constexpr double kSmallBoxBiasI = 0.041;
inline constexpr double kMinAccurateBox = 6.0;
inline constexpr double kMinBoxForTightTargets = 20.0;
inline constexpr double kReferenceWindow = 143.0;  // sqrt(d/g): steady window of the 300 t0 run
inline constexpr double kReferenceRelativeErrorI = 0.024;  // block error of I / I over it
inline constexpr double kReferenceArea = 36.0;             // d^2
/// The start-up: the 300 t0 reference became steady at t = 157 (sample stage onset).
inline constexpr double kOnsetTime = 160.0;

struct AccuracyTarget {
  double relative_error = 0.05;      ///< block error of bulk I over I
  double restitution_error = 0.005;  ///< |e_measured - e_n| / e_n per collision
  double overlap_fraction = 0.01;    ///< base overlap / d
  /// Throws pipeline::InputError naming the field and the bound.
  void validate() const;
};

/// What the scene is, independent of its numerics.
struct SceneDemand {
  double layer_height = 10.0;  ///< d
  double theta_deg = 28.0;
  double box = 10.0;  ///< base length, d (square base)
  /// Of the bumpy base's spheres, d: dem/base.cpp spaces round(box / d_b) of them evenly, so a
  /// box that is not a multiple of d_b changes the base (15d: 1.875d spacing, I 11 % lower).
  double base_diameter = 2.0;
  double poisson_ratio = 0.3;
  void validate() const;
};

struct Numerics {
  double dt_fraction = 0.0;
  double young_modulus = 0.0;        ///< m g / d^2
  double box = 0.0;                  ///< d
  double duration = 0.0;             ///< flow run length, sqrt(d/g)
  std::vector<std::string> reasons;  ///< one line per choice: which rule set it
};

Numerics choose_numerics(const AccuracyTarget& target, const SceneDemand& scene);

/// The worst relative restitution error (over e_n = 0.3 ... 0.9) at n steps per contact,
/// interpolated in log n in docs/contact.md's table, clamped at its ends.
double restitution_error_at(double steps_per_contact);

}  // namespace chuteflow::pipeline::accuracy
