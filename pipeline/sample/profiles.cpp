#include "pipeline/sample/profiles.h"

#include "dem/units.h"
#include "pipeline/sample/derivative.h"
#include "pipeline/sample/errors.h"
#include "pipeline/sample/statistics.h"

#include <cmath>
#include <string>

namespace chuteflow::pipeline::sample {

void ProfileSums::add(const dem::measure::ProfileFrame& frame) {
  const std::size_t n = frame.bins.count;
  const bool sizes_ok = frame.volume.size() == n && frame.mass.size() == n &&
                        frame.momentum.size() == n && frame.velocity_moment.size() == n &&
                        frame.offset_mass.size() == n && frame.offset_square_mass.size() == n &&
                        frame.offset_momentum.size() == n && frame.contact_moment.size() == n;
  if (!sizes_ok) {
    throw DataError("profile frame at t = " + std::to_string(frame.time) +
                    ": per-bin arrays do not all hold bins.count = " + std::to_string(n) +
                    " values");
  }
  if (frame_count == 0) {
    bins = frame.bins;
    box_x = frame.box_x;
    box_z = frame.box_z;
    theta_rad = frame.theta_rad;
    volume.assign(n, 0.0);
    mass.assign(n, 0.0);
    momentum.assign(n, Eigen::Vector3d::Zero());
    velocity_moment.assign(n, Eigen::Matrix3d::Zero());
    offset_mass.assign(n, 0.0);
    offset_square_mass.assign(n, 0.0);
    offset_momentum.assign(n, Eigen::Vector3d::Zero());
    contact_moment.assign(n, Eigen::Matrix3d::Zero());
  } else if (!(frame.bins == bins) || frame.box_x != box_x || frame.box_z != box_z ||
             frame.theta_rad != theta_rad) {
    throw DataError("profile frame at t = " + std::to_string(frame.time) +
                    ": bins, box or theta differ from the first frame of the window");
  }
  for (std::size_t b = 0; b < n; ++b) {
    volume[b] += frame.volume[b];
    mass[b] += frame.mass[b];
    momentum[b] += frame.momentum[b];
    velocity_moment[b] += frame.velocity_moment[b];
    offset_mass[b] += frame.offset_mass[b];
    offset_square_mass[b] += frame.offset_square_mass[b];
    offset_momentum[b] += frame.offset_momentum[b];
    contact_moment[b] += frame.contact_moment[b];
  }
  ++frame_count;
}

ProfileSums sum_frames(std::span<const dem::measure::ProfileFrame> frames) {
  ProfileSums sums;
  for (const auto& frame : frames) sums.add(frame);
  if (sums.frame_count == 0) throw DataError("profiles: no frames in the window");
  return sums;
}

ProfileColumns derive_profiles(const ProfileSums& sums, std::size_t shear_rate_half_window) {
  const std::size_t n = sums.bins.count;
  const double norm = 1.0 / (static_cast<double>(sums.frame_count) * sums.bin_volume());
  ProfileColumns c;
  ProfileColumns::for_each(
      c, [n](std::string_view, std::vector<double>& column) { column.assign(n, kNaN); });
  for (std::size_t b = 0; b < n; ++b) {
    c.y[b] = sums.bins.centre(b);
    c.phi[b] = sums.volume[b] * norm;
    c.density[b] = sums.mass[b] * norm;
    const Eigen::Matrix3d contact = sums.contact_moment[b] * norm;
    Eigen::Matrix3d kinetic = Eigen::Matrix3d::Zero();
    if (sums.mass[b] > 0.0) {
      const Eigen::Vector3d u = sums.momentum[b] / sums.mass[b];
      c.vx[b] = u.x();
      c.vy[b] = u.y();
      c.vz[b] = u.z();
      const BinMoments moments = BinMoments::of(sums, b);
      kinetic = fluctuation_moment(moments, LinearVelocity::fit(moments)) * norm;
      c.granular_temperature[b] = kinetic.trace() / (3.0 * c.density[b]);
    }
    const Eigen::Matrix3d sigma = kinetic + contact;
    const Eigen::Matrix3d symmetric = 0.5 * (sigma + sigma.transpose());
    c.sxx[b] = symmetric(0, 0);
    c.syy[b] = symmetric(1, 1);
    c.szz[b] = symmetric(2, 2);
    c.sxy[b] = symmetric(0, 1);
    c.sxz[b] = symmetric(0, 2);
    c.syz[b] = symmetric(1, 2);
    c.tau_yx[b] = sigma(1, 0);
    c.pressure[b] = sigma.trace() / 3.0;
    c.n1[b] = sigma(0, 0) - sigma(1, 1);
    c.n2[b] = sigma(1, 1) - sigma(2, 2);
  }
  c.shear_rate = savitzky_golay_derivative(c.vx, sums.bins.width, shear_rate_half_window);
  for (std::size_t b = 0; b < n; ++b) {
    const double p = c.pressure[b];
    if (!(p > 0.0)) continue;
    c.inertial_number[b] = std::abs(c.shear_rate[b]) / std::sqrt(p / units::kParticleDensity);
    c.friction[b] = std::abs(c.tau_yx[b]) / p;
    c.n1_over_p[b] = c.n1[b] / p;
    c.n2_over_p[b] = c.n2[b] / p;
  }
  return c;
}

Eigen::Vector3d mean_velocity_in(const ProfileSums& sums, double y_lo, double y_hi) {
  double mass = 0.0;
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();
  for (std::size_t b = 0; b < sums.bins.count; ++b) {
    const double y = sums.bins.centre(b);
    if (y < y_lo || y >= y_hi) continue;
    mass += sums.mass[b];
    momentum += sums.momentum[b];
  }
  if (!(mass > 0.0)) return Eigen::Vector3d::Constant(kNaN);
  return momentum / mass;
}

BinMoments BinMoments::of(const dem::measure::ProfileFrame& frame, std::size_t bin) {
  return {frame.mass[bin],     frame.offset_mass[bin],     frame.offset_square_mass[bin],
          frame.momentum[bin], frame.offset_momentum[bin], frame.velocity_moment[bin]};
}

BinMoments BinMoments::of(const ProfileSums& sums, std::size_t bin) {
  return {sums.mass[bin],     sums.offset_mass[bin],     sums.offset_square_mass[bin],
          sums.momentum[bin], sums.offset_momentum[bin], sums.velocity_moment[bin]};
}

LinearVelocity LinearVelocity::fit(const BinMoments& m) {
  LinearVelocity mean;
  if (!(m.mass > 0.0)) return mean;
  const double determinant = m.mass * m.offset_square_mass - m.offset_mass * m.offset_mass;
  // Relative to its terms, the determinant is ~0.1 for a filled bin; 1e-9 means all the mass
  // sits at one offset (or the frames carry no offset moments), where no gradient is defined.
  if (!(determinant > 1e-9 * m.mass * m.offset_square_mass)) {
    mean.at_centre = m.momentum / m.mass;
    return mean;
  }
  mean.at_centre = (m.offset_square_mass * m.momentum - m.offset_mass * m.offset_momentum) /
                   determinant;
  mean.gradient = (m.mass * m.offset_momentum - m.offset_mass * m.momentum) / determinant;
  return mean;
}

Eigen::Matrix3d fluctuation_moment(const BinMoments& m, const LinearVelocity& mean) {
  const Eigen::Vector3d& c = mean.at_centre;
  const Eigen::Vector3d& g = mean.gradient;
  const Eigen::Matrix3d cross = c * m.momentum.transpose() + g * m.offset_momentum.transpose();
  return m.velocity_moment - cross - cross.transpose() + m.mass * c * c.transpose() +
         m.offset_mass * (c * g.transpose() + g * c.transpose()) +
         m.offset_square_mass * g * g.transpose();
}

Eigen::Matrix3d frame_stress(const dem::measure::ProfileFrame& frame, std::size_t bin,
                             const LinearVelocity& mean) {
  return (fluctuation_moment(BinMoments::of(frame, bin), mean) + frame.contact_moment[bin]) /
         frame.bin_volume();
}

}  // namespace chuteflow::pipeline::sample
