// The per-snapshot measurement kernel: bins a ParticleFrame across y.
//
// Per bin b of volume V (box_x box_z width), with w_ib the exact fraction of sphere i inside the
// slab (spherical caps) and s_cb the fraction of contact c's branch vector inside the slab:
//   phi_b       = sum_i V_i w_ib / V
//   rho_b       = sum_i m_i w_ib / V
//   momentum_b  = sum_i m_i w_ib v_i,     velocity moment_b = sum_i m_i w_ib v_i v_i^T
//   offset moments_b = sum_i m_i w_ib dy_ib {1, dy_ib, v_i},  dy_ib = y_i - (centre of bin b)
//   contact_b   = sum_c s_cb l_c f_c^T    (l from partner centre to i's centre, f the force on i)
// The contact stress sigma^c_ab = contact_b(a, b) / V is compressive positive: a repulsive contact
// has f parallel to l, so l f^T is positive definite; in a static bed sigma_yy is the weight of
// the material above per unit area. Contacts with base spheres (partner = -1) are included, their
// branch starting at the base sphere's centre (y <= 0); the part of a branch below y_min is
// outside the bins. Pure function: no I/O, no state.
#pragma once

#include "dem/frame.h"
#include "dem/measure/bin_spec.h"
#include "dem/measure/profile_frame.h"

namespace chuteflow::dem::measure {

/// Throws dem::ConfigError for an invalid BinSpec or an inconsistent frame (array sizes, a
/// non-positive box or radius, a contact index out of range).
ProfileFrame measure_profile(const ParticleFrame& frame, const BinSpec& bins);

}  // namespace chuteflow::dem::measure
