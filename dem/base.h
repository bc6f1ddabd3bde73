// The bumpy base: fixed spheres of diameter scene.base.diameter, centres at y = 0, covering the
// periodic (x, z) plane without a seam.
//   kSquare:    n_x = round(box_x / d_b) by n_z = round(box_z / d_b) spheres on a square
//               lattice of spacings box_x / n_x and box_z / n_z: touching, as the paper's
//               20 d x 20 d base of 10 x 10 spheres of 2 d (SceneConfig::validate refuses a
//               period more than 1 % off a whole number of diameters).
//   kHexagonal: rows along x of n_x = round(box_x / d_b) spheres, n_z rows (n_z even, nearest
//               to box_z / (d_b sqrt(3) / 2)) at spacing box_z / n_z, odd rows shifted by half
//               a spacing: close packed when commensurate, slightly stretched otherwise.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "dem/scene.h"

namespace chuteflow::dem {

std::vector<Eigen::Vector3d> make_base(const SceneConfig& scene);

/// How many base spheres of `diameter` a row along a period holds: the nearest whole number, at
/// least one (make_base's n_x and square n_z; SceneConfig::validate checks the spacing it gives).
int base_spheres_along(double period, double diameter);

}  // namespace chuteflow::dem
