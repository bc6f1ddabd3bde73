#include "dem/base.h"

#include <algorithm>
#include <cmath>

namespace chuteflow::dem {

int base_spheres_along(double period, double diameter) {
  return std::max(1, static_cast<int>(std::lround(period / diameter)));
}

std::vector<Eigen::Vector3d> make_base(const SceneConfig& scene) {
  const double d_b = scene.base.diameter;
  const int n_x = base_spheres_along(scene.box_x, d_b);
  const double a_x = scene.box_x / n_x;
  int n_z = 0;
  if (scene.base.layout == BaseLayout::kSquare) {
    n_z = base_spheres_along(scene.box_z, d_b);
  } else {
    const double row_spacing = d_b * std::sqrt(3.0) / 2.0;
    n_z = std::max(2, 2 * static_cast<int>(std::lround(scene.box_z / (2.0 * row_spacing))));
  }
  const double a_z = scene.box_z / n_z;
  std::vector<Eigen::Vector3d> base;
  base.reserve(static_cast<std::size_t>(n_x) * static_cast<std::size_t>(n_z));
  for (int row = 0; row < n_z; ++row) {
    // Even rows at (column + 1/4) a_x, odd rows half a spacing further (hexagonal); square rows
    // all at (column + 1/2) a_x. Every centre lies inside [0, box_x).
    const double offset = scene.base.layout == BaseLayout::kSquare ? 0.5
                          : row % 2 == 0                            ? 0.25
                                                                    : 0.75;
    for (int column = 0; column < n_x; ++column) {
      base.emplace_back((column + offset) * a_x, 0.0, (row + 0.5) * a_z);
    }
  }
  return base;
}

}  // namespace chuteflow::dem
