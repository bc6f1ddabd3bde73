// Per-bin sums over one snapshot: what measurement keeps of a ParticleFrame.
//
// Everything is stored as an extensive sum per bin so that frames add: a time average is the sum
// over frames divided by the frame count and the bin volume V = box_x box_z width. Each particle
// enters bin b with the weight w_ib = (volume of sphere i inside slab b) / (volume of sphere i),
// computed exactly from spherical caps (dem/measure/sphere_slab.h); each contact enters bin b
// with the fraction of its branch vector's length inside slab b.
//
// The offset moments weigh each particle by its centre's height above the bin centre,
// dy_ib = y_i - y_b. They let the sampler take the velocity fluctuation about a mean profile that
// is linear across the bin, u(y_i) = u_b + g_b dy_ib, instead of about the bin's single mean: a
// sphere carries its centre's velocity into every bin it overlaps, so in a sheared layer the
// spread of the centres' mean velocities, of variance about (w^2 / 12 + R^2 / 5) (du/dy)^2,
// would otherwise count as fluctuation (pipeline/sample/profiles.h).
#pragma once

#include "dem/measure/bin_spec.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace chuteflow::dem::measure {

struct ProfileFrame {
  double time = 0.0;
  double box_x = 0.0;
  double box_z = 0.0;
  double theta_rad = 0.0;
  BinSpec bins;
  std::int64_t particle_count = 0;
  /// Totals over all particles, inside the bins or not (coverage check: sum(volume) == total).
  double total_volume = 0.0;
  double total_mass = 0.0;

  // One entry per bin.
  std::vector<double> volume;                    ///< sum_i V_i w_ib (solid volume in the bin)
  std::vector<double> mass;                      ///< sum_i m_i w_ib
  std::vector<Eigen::Vector3d> momentum;         ///< sum_i m_i w_ib v_i
  std::vector<Eigen::Matrix3d> velocity_moment;  ///< sum_i m_i w_ib v_i v_i^T (symmetric)
  std::vector<double> offset_mass;               ///< sum_i m_i w_ib dy_ib
  std::vector<double> offset_square_mass;        ///< sum_i m_i w_ib dy_ib^2
  std::vector<Eigen::Vector3d> offset_momentum;  ///< sum_i m_i w_ib dy_ib v_i
  /// sum_c s_cb l_c f_c^T: entry (a, b) is l_a f_b, l the branch vector (partner -> i), f the
  /// force on i, s_cb the fraction of the branch inside bin b. Divided by V it is the contact
  /// stress, compressive positive, with the plane normal as first index (sigma_yx = sum l_y f_x).
  std::vector<Eigen::Matrix3d> contact_moment;

  /// Volume of one bin, box_x box_z width.
  double bin_volume() const { return box_x * box_z * bins.width; }
};

}  // namespace chuteflow::dem::measure
