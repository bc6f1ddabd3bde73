#include "dem/time_step.h"

#include <algorithm>
#include <cmath>

namespace chuteflow::dem {

double characteristic_contact_time(const ContactConfig& contact) {
  const contact::HertzMindlin law(contact.law_params());
  return law.contact_time(contact::HertzMindlin::Pair{0.25, 0.5}, 1.0);
}

double adaptive_time_step(const SceneConfig& scene, double impact_speed) {
  const AdaptiveTimeStep& rule = scene.time_step.adaptive.value();
  const double design_speed = rule.speed_margin * std::max(1.0, impact_speed);
  return (1.0 - scene.polydispersity) * characteristic_contact_time(scene.contact) *
         std::pow(design_speed, -0.2) / rule.steps_per_contact;
}

double resolve_time_step(const SceneConfig& scene) {
  if (scene.time_step.dt) return *scene.time_step.dt;
  if (scene.time_step.adaptive) {
    return adaptive_time_step(scene, std::sqrt(2.0 * scene.insertion.height));
  }
  return scene.time_step.dt_fraction * characteristic_contact_time(scene.contact);
}

}  // namespace chuteflow::dem
