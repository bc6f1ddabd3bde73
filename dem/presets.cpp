#include "dem/presets.h"

namespace chuteflow::dem {

nlohmann::json paper_scene_json(double box, std::int64_t particles) {
  return {{"box_x", box},
          {"box_z", box},
          {"particle_count", particles},
          {"contact",
           {{"young_modulus_pa", 1.0e7},
            {"poisson_ratio", 0.3},
            {"restitution", 0.5},
            {"friction", 0.5}}}};
}

SceneConfig paper_scene(double box, std::int64_t particles) {
  return SceneConfig::from_json(paper_scene_json(box, particles));
}

SceneConfig liggghts_comparison_scene(double box, std::int64_t particles, std::uint64_t seed) {
  nlohmann::json scene = paper_scene_json(box, particles);
  scene["polydispersity"] = 0.05;
  scene["seed"] = seed;
  scene["base"] = {{"diameter", 2.0}, {"layout", "square"}};
  scene["contact"]["damping"] = "liggghts";
  scene["time_step"] = {{"dt", 1.0 / kLiggghtsComparisonStepsPerTau}};
  scene["neighbor"] = {{"skin", 0.5}};
  return SceneConfig::from_json(scene);
}

}  // namespace chuteflow::dem
