#include "pipeline/accuracy/overlap_check.h"

#include "dem/time_step.h"
#include "dem/units.h"

#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>

namespace chuteflow::pipeline::accuracy {

namespace {
constexpr double kTypicalPhi = 0.6;  // a flowing dense layer (the study's bulk phi is 0.57-0.60)
}

double minimum_young_modulus(double height, double phi, double theta_rad, double poisson_ratio,
                             double fraction) {
  const double pressure =
      phi * units::kParticleDensity * units::kGravity * std::cos(theta_rad) * height;
  return 2.0 * (1.0 - poisson_ratio * poisson_ratio) * 1.5 * pressure / std::pow(fraction, 1.5);
}

std::optional<std::string> overlap_warning(const sample::TimeSeries& series,
                                           std::int64_t large_overlap_warnings,
                                           double young_modulus, double poisson_ratio,
                                           double layer_height, double theta_rad,
                                           const OverlapCheck& check) {
  const double largest = series.max_overlap.empty() ? 0.0
                                                    : *std::max_element(series.max_overlap.begin(),
                                                                        series.max_overlap.end());
  if (largest <= check.warn_fraction && large_overlap_warnings == 0) return std::nullopt;
  const double needed = minimum_young_modulus(layer_height, kTypicalPhi, theta_rad, poisson_ratio,
                                              check.warn_fraction);
  std::ostringstream out;
  out << "large overlaps: the largest overlap was " << largest << " d (warning level "
      << check.warn_fraction << " d) in " << large_overlap_warnings
      << " contact evaluations. Likely cause: the grains are too soft for the weight of the layer "
      << "(E = " << young_modulus << " m g/d^2 under h = " << layer_height
      << " d); the rheology is no longer that of rigid grains. Remedy: raise "
      << "scene.contact.young_modulus to at least " << needed << " m g/d^2 (dt shrinks as E^-2/5)";
  return out.str();
}

std::string explain_instability(const std::string& engine_message, const dem::SceneConfig& scene,
                                double dt, const OverlapCheck& check) {
  const double t_c = dem::characteristic_contact_time(scene.contact);
  std::smatch overlap;
  static const std::regex kOverlap(R"(an overlap of ([0-9.eE+-]+) d)");
  if (dt > kSafeDtFraction * t_c || !std::regex_search(engine_message, overlap, kOverlap)) {
    return engine_message;
  }
  const double delta = std::stod(overlap[1].str());
  // Aim at the warning level, and below half the limit that tripped when that is lower.
  std::smatch limit;
  static const std::regex kLimit(R"(\(limit ([0-9.eE+-]+) d\))");
  const double aim = std::regex_search(engine_message, limit, kLimit)
                         ? std::min(check.warn_fraction, 0.5 * std::stod(limit[1].str()))
                         : check.warn_fraction;
  const std::size_t cause = engine_message.find(". Likely cause:");
  const double e = scene.contact.young_modulus;
  const double needed = e * std::pow(delta / aim, 2.5);
  std::ostringstream out;
  out << engine_message.substr(0, cause) << ". Cause: the grains are too soft, not the time step "
      << "(dt = t_c / " << t_c / dt
      << " is well inside the stable range): at E = " << scene.reference.stress_to_Pa(e) << " Pa ("
      << e << " m g/d^2) an overlap reached " << 100.0 * delta
      << " % of d. Remedy: raise scene.contact.young_modulus_pa to at least "
      << scene.reference.stress_to_Pa(needed) << " Pa (" << needed
      << " m g/d^2: impact overlaps scale as E^-2/5, this keeps them near " << 100.0 * aim
      << " % of d), or lower scene.insertion.height or the layer's height";
  return out.str();
}

}  // namespace chuteflow::pipeline::accuracy
