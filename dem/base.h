// The bumpy base: fixed spheres of diameter scene.base.diameter, centres at y = 0 (or below it,
// disordered), covering the periodic (x, z) plane without a seam.
//   kSquare:    n_x = round(box_x / d_b) by n_z = round(box_z / d_b) spheres on a square
//               lattice of spacings box_x / n_x and box_z / n_z: touching, as the paper's
//               20 d x 20 d base of 10 x 10 spheres of 2 d (SceneConfig::validate refuses a
//               period more than 1 % off a whole number of diameters).
//   kHexagonal: rows along x of n_x = round(box_x / d_b) spheres, n_z rows (n_z even, nearest
//               to box_z / (d_b sqrt(3) / 2)) at spacing box_z / n_z, odd rows shifted by half
//               a spacing: close packed when commensurate, slightly stretched otherwise.
//   kDisordered: a rough layer, deterministic from scene.seed (its own stream): discs of d_b
//               at 82 % of the plane (near random close packing), placed at random and pushed
//               apart until none overlaps by more than 1 % of d_b; then every hole is filled,
//               a sphere at the farthest point of the plane until every point lies within
//               disordered_hole_radius of a centre; each centre is sunk by a uniform depth in
//               [0, d_b / 2). Any period fits. Only this layout puts centres below y = 0.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "dem/scene.h"

namespace chuteflow::dem {

std::vector<Eigen::Vector3d> make_base(const SceneConfig& scene);

/// How many base spheres of `diameter` a row along a period holds: the nearest whole number, at
/// least one (make_base's n_x and square n_z; SceneConfig::validate checks the spacing it gives).
int base_spheres_along(double period, double diameter);

/// How far a point of the floor may lie from the nearest disordered base centre. A grain of the
/// smallest radius r passes a column only where every centre is r_b + r away; with the centres'
/// depths spread over r_b, neighbouring columns' blocked heights still overlap within
/// sqrt((r_b + r)^2 - r_b^2 / 4). Less the error of the grid the holes are sought on.
double disordered_hole_radius(const SceneConfig& scene);

}  // namespace chuteflow::dem
