// Scene presets: the paper's scene in one place, for the tests, the benchmarks and the
// comparison with LIGGGHTS (bench/vs-liggghts, bench/reference).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>

#include "dem/scene.h"

namespace chuteflow::dem {

/// The paper's material, E = 1e7 Pa, nu = 0.3, e_n = 0.5, mu = 0.5 (calibrated damping), on a
/// box x box periodic base; every other field at its default (dem/scene.h). As JSON, so that a
/// caller can change a field before validation.
nlohmann::json paper_scene_json(double box, std::int64_t particles);
SceneConfig paper_scene(double box, std::int64_t particles);

/// The scene both codes run in bench/vs-liggghts: the paper's scene with LIGGGHTS' damping law,
/// dt = tau / 3120 (about t_c / 50), a 0.5 d skin and the square base of 2 d spheres, as in
/// bench/reference/*/flow.in.
SceneConfig liggghts_comparison_scene(double box, std::int64_t particles, std::uint64_t seed);

/// dt of liggghts_comparison_scene, in tau = sqrt(d / g).
inline constexpr double kLiggghtsComparisonStepsPerTau = 3120.0;

}  // namespace chuteflow::dem
