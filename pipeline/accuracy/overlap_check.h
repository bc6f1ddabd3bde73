// The large-overlap warning: grains so soft that their overlaps reach a few percent of d.
//
// The engine counts contact evaluations above InstabilityLimits::warn_overlap_fraction (State::
// large_overlap_warnings) and stops the run above max_overlap_fraction; between the two the run
// goes on, but its grains are no longer nearly rigid: phi rises and the rheology drifts from the
// rigid limit. The expected overlap follows from Hertz with the weight of the layer: a contact at
// the base carries about F = P d^2 with P = phi rho_p g cos(theta) h, and
//   F = (4/3) E* sqrt(R*) delta^{3/2},  R* = d/4,  E* = E / (2 (1 - nu^2))
// gives delta = (3 F / (2 E*))^{2/3}, so the modulus that keeps delta below a fraction f of d is
//   E_min = 2 (1 - nu^2) (3/2) P / f^{3/2}.
#pragma once

#include "dem/scene.h"
#include "pipeline/sample/time_series.h"

#include <cstdint>
#include <optional>
#include <string>

namespace chuteflow::pipeline::accuracy {

/// Dimensionless modulus keeping the base overlap below `fraction` d under a layer of `height`
/// (solids fraction `phi`) at `theta_rad`.
double minimum_young_modulus(double height, double phi, double theta_rad, double poisson_ratio,
                             double fraction);

struct OverlapCheck {
  double warn_fraction = 0.02;  ///< as InstabilityLimits::warn_overlap_fraction
};

/// A warning naming the largest overlap, the count of large-overlap contacts, the cause and the
/// remedy (the modulus that would keep overlaps below warn_fraction), or nothing when all is well.
std::optional<std::string> overlap_warning(const sample::TimeSeries& series,
                                           std::int64_t large_overlap_warnings,
                                           double young_modulus, double poisson_ratio,
                                           double layer_height, double theta_rad,
                                           const OverlapCheck& check = {});

/// Time steps at or below this fraction of t_c are far inside the stable range (the scan of
/// docs/stability.md found the first failures at 0.2-0.3 t_c for every stiffness).
inline constexpr double kSafeDtFraction = 0.05;

/// The engine's UnstableError message with its cause named. When the overlap limit tripped at a
/// safe time step, the cause is the stiffness, not dt: the message then says how large the
/// overlap was (in % of d) and the modulus that would keep it at the warning level, or at half
/// the limit that tripped if lower (impact overlaps scale as E^(-2/5), so E (delta / aim)^(5/2)),
/// in the scene's Pa and m g/d^2, and that
/// a lower insertion height or a thinner layer also helps. Any other message is returned as is.
std::string explain_instability(const std::string& engine_message, const dem::SceneConfig& scene,
                                double dt, const OverlapCheck& check = {});

}  // namespace chuteflow::pipeline::accuracy
