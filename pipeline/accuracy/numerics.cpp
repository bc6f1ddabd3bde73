#include "pipeline/accuracy/numerics.h"

#include "pipeline/accuracy/overlap_check.h"
#include "pipeline/sample/errors.h"

#include "dem/units.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

namespace chuteflow::pipeline::accuracy {

namespace {

// docs/contact.md: |relative error of e| (%) against steps per contact, the worst row of
// e_n = 0.3, 0.5, 0.7, 0.9 at each n.
constexpr std::array<std::pair<double, double>, 9> kRestitutionTable{{{20, 0.86},
                                                                      {25, 0.70},
                                                                      {30, 0.44},
                                                                      {40, 0.30},
                                                                      {50, 0.21},
                                                                      {100, 0.12},
                                                                      {200, 0.10},
                                                                      {400, 0.07},
                                                                      {1000, 0.03}}};

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}

}  // namespace

void AccuracyTarget::validate() const {
  sample::require_config(relative_error > 0.0 && relative_error < 1.0,
                         "accuracy_target.relative_error", relative_error,
                         "must satisfy 0 < e < 1");
  sample::require_config(restitution_error > 0.0 && restitution_error < 1.0,
                         "accuracy_target.restitution_error", restitution_error,
                         "must satisfy 0 < e < 1");
  sample::require_config(overlap_fraction > 0.0 && overlap_fraction <= 0.1,
                         "accuracy_target.overlap_fraction", overlap_fraction,
                         "must satisfy 0 < f <= 0.1 (the engine stops at 0.1)");
}

void SceneDemand::validate() const {
  sample::require_config(layer_height > 0.0, "scene_demand.layer_height", layer_height,
                         "must be > 0");
  sample::require_config(theta_deg >= 0.0 && theta_deg < 90.0, "scene_demand.theta_deg", theta_deg,
                         "must satisfy 0 <= theta < 90");
  sample::require_config(box > 0.0, "scene_demand.box", box, "must be > 0");
  sample::require_config(base_diameter > 0.0, "scene_demand.base_diameter", base_diameter,
                         "must be > 0");
  sample::require_config(poisson_ratio >= 0.0 && poisson_ratio < 0.5, "scene_demand.poisson_ratio",
                         poisson_ratio, "must satisfy 0 <= nu < 0.5");
}

double restitution_error_at(double n) {
  if (n <= kRestitutionTable.front().first) return kRestitutionTable.front().second / 100.0;
  for (std::size_t k = 1; k < kRestitutionTable.size(); ++k) {
    const auto [n1, e1] = kRestitutionTable[k];
    if (n <= n1) {
      const auto [n0, e0] = kRestitutionTable[k - 1];
      const double s = std::log(n / n0) / std::log(n1 / n0);
      return (e0 + s * (e1 - e0)) / 100.0;
    }
  }
  return kRestitutionTable.back().second / 100.0;
}

Numerics choose_numerics(const AccuracyTarget& target, const SceneDemand& scene) {
  target.validate();
  scene.validate();
  Numerics out;

  double n = kRestitutionTable.back().first;
  for (const auto& [steps, error] : kRestitutionTable) {
    if (error / 100.0 <= target.restitution_error) {
      n = steps;
      break;
    }
  }
  out.dt_fraction = 1.0 / n;
  out.reasons.push_back("dt = t_c / " + number(n) + ": restitution within " +
                        number(100.0 * restitution_error_at(n)) + " %");
  const double ceiling =
      std::min(kMaxAccurateDtFraction, kStabilitySafety * kSmallestFailingDtFraction);
  if (out.dt_fraction > ceiling) {
    out.dt_fraction = ceiling;
    out.reasons.push_back("dt capped at t_c / " + number(1.0 / ceiling) +
                          " (bulk accuracy and stability margin of the study)");
  }

  const double theta = units::radians_from_degrees(scene.theta_deg);
  const double for_overlap = minimum_young_modulus(scene.layer_height, 0.6, theta,
                                                   scene.poisson_ratio, target.overlap_fraction);
  out.young_modulus = std::max(for_overlap, kMinAccurateYoungModulus);
  out.reasons.push_back(
      out.young_modulus == for_overlap
          ? "E = " + number(out.young_modulus) + " m g/d^2: base overlap " +
                number(target.overlap_fraction) + " d under h = " + number(scene.layer_height) +
                " d"
          : "E = " + number(out.young_modulus) +
                " m g/d^2: the softest modulus whose bulk values matched the reference");

  const bool tight = target.relative_error < kSmallBoxBiasI;
  const double smallest = tight ? kMinBoxForTightTargets : kMinAccurateBox;
  const double wanted = std::max(scene.box, smallest);
  out.box = std::round(wanted / scene.base_diameter) * scene.base_diameter;
  if (out.box < wanted) out.box += scene.base_diameter;
  if (wanted > scene.box) {
    out.reasons.push_back(
        "box raised to " + number(out.box) + " d: the smallest base whose I matched the 30d " +
        "base " +
        (tight ? "within the target (the 6d base was " + number(100 * kSmallBoxBiasI) + " % high)"
               : "within the target"));
  }
  if (out.box != wanted) {
    out.reasons.push_back("box rounded up to " + number(out.box) +
                          " d, a multiple of the base spheres' " + number(scene.base_diameter) +
                          " d, so that they keep their spacing");
  }

  const double area = out.box * out.box;
  const double ratio = kReferenceRelativeErrorI / target.relative_error;
  out.duration = kOnsetTime + kReferenceWindow * ratio * ratio * kReferenceArea / area;
  out.reasons.push_back("duration = " + number(out.duration) + " sqrt(d/g): onset " +
                        number(kOnsetTime) +
                        " + window for error(I)/I = " + number(target.relative_error));
  return out;
}

}  // namespace chuteflow::pipeline::accuracy
