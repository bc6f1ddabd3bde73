// The time-step rules. Fixed: dt = dt_fraction * t_c unless dt is given, where t_c is the
// elastic Hertz contact time of two mean spheres (d = 1, m = 1: R* = 1/4, m* = 1/2) meeting
// head on at the scene's characteristic impact speed sqrt(g d) = 1,
//   t_c = 2.868 (m*^2 / (R* E*^2 v))^{1/5}          (HertzMindlin::contact_time).
// The default dt_fraction 0.02 (dt = t_c / 50) is the LIGGGHTS users' rule; for the paper's
// E = 1e7 Pa it gives t_c = 0.0160 and dt = 3.2e-4 sqrt(d/g).
// Adaptive (scene.time_step.adaptive): the shortest contact at the design speed
//   v_d = speed_margin max(1, v),  v the fastest normal impact met recently,
// that of the smallest grains (t_c scales as d), spans steps_per_contact steps:
//   dt = (1 - p) t_c v_d^{-1/5} / steps_per_contact.
// The flow driver applies it at its output samples (dem/drivers/flow.h); a settle runs at the
// rule's dt for the free-fall speed from the insertion height, which bounds its impacts.
#pragma once

#include "dem/scene.h"

namespace chuteflow::dem {

double characteristic_contact_time(const ContactConfig& contact);
/// The fixed dt, or for an adaptive scene the settle's: the rule at sqrt(2 insertion.height).
double resolve_time_step(const SceneConfig& scene);
/// The adaptive rule's dt for the fastest recent normal impact speed (needs time_step.adaptive).
double adaptive_time_step(const SceneConfig& scene, double impact_speed);

}  // namespace chuteflow::dem
