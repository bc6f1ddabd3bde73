// Profiles across the layer, averaged over a set of ProfileFrames.
//
// Over F frames on the same bins (volume V each), with sums S over frames and particles:
//   rho        = S[m w] / (F V),              phi = S[V_i w] / (F V)
//   u_b        = S[m w v] / S[m w]            (the time-and-bin mean velocity, reported as v)
// The kinetic stress is rho <dv dv^T> with dv the fluctuation about the mean velocity AT EACH
// PARTICLE'S CENTRE, not about the bin's one mean: a sphere carries its centre's velocity into
// every bin it overlaps, so in a shear flow of rate g the centres feeding bin b sit at offsets
// dy = y_i - y_b spread over the bin and the sphere (variance about w^2/12 + R^2/5), and their
// mean velocities differ by g dy. Taken about u_b that spread would count as fluctuation and add
// about rho (w^2/12 + R^2/5) g^2 to sigma_xx (some 20 % of N1/P at I ~ 1.8). The mean velocity
// is taken as linear across the bin, u(y_i) = c_b + g_b dy, fitted by mass-weighted least
// squares to the window's sums (LinearVelocity below):
//   [S[m w]  S[m w dy]; S[m w dy]  S[m w dy^2]] [c; g] = [S[m w v]; S[m w dy v]]
// and then, by linearity, exactly
//   sum m w (v - c - g dy)(v - c - g dy)^T = S[m w v v^T] - c S[m w v]^T - S[m w v] c^T
//       - g S[m w dy v]^T - S[m w dy v] g^T + S[m w] c c^T + S[m w dy] (c g^T + g c^T)
//       + S[m w dy^2] g g^T,
//   sigma^k    = that / (F V).
// A uniform shear without fluctuations gives sigma^k = 0 at any bin width. Where the fit is
// singular (frames of codec version 1 hold no offset moments) g = 0 and c = u_b: the
// fluctuation about the bin mean. The contact stress is sigma^c = S[contact moment] / (F V);
// both are compressive positive with the plane normal as first index, sigma = sigma^k + sigma^c.
// Derived: P = tr sigma / 3, tau_yx = sigma_yx, N1 = sigma_xx - sigma_yy,
// N2 = sigma_yy - sigma_zz, T = tr sigma^k / (3 rho), shear rate dv_x/dy by local quadratic least
// squares (derivative.h), I = |dv_x/dy| d / sqrt(P / rho_p) with rho_p = 6/pi, mu = |tau_yx| / P.
// Empty bins (no mass) and bins with P <= 0 give NaN where a quantity is undefined.
#pragma once

#include "dem/measure/profile_frame.h"
#include "pipeline/sample/statistics.h"

#include <Eigen/Core>

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

namespace chuteflow::pipeline::sample {

/// The extensive sums of a set of frames (they add frame by frame).
struct ProfileSums {
  std::size_t frame_count = 0;
  dem::measure::BinSpec bins;
  double box_x = 0.0;
  double box_z = 0.0;
  double theta_rad = 0.0;
  std::vector<double> volume;
  std::vector<double> mass;
  std::vector<Eigen::Vector3d> momentum;
  std::vector<Eigen::Matrix3d> velocity_moment;
  std::vector<double> offset_mass;
  std::vector<double> offset_square_mass;
  std::vector<Eigen::Vector3d> offset_momentum;
  std::vector<Eigen::Matrix3d> contact_moment;

  /// Throws DataError if `frame` has other bins, box or inclination than the frames before.
  void add(const dem::measure::ProfileFrame& frame);
  double bin_volume() const { return box_x * box_z * bins.width; }
};

ProfileSums sum_frames(std::span<const dem::measure::ProfileFrame> frames);

/// One value per bin for every profile quantity.
struct ProfileColumns {
  std::vector<double> y;  ///< bin centre
  std::vector<double> phi, density, vx, vy, vz, granular_temperature;
  std::vector<double> sxx, syy, szz, sxy, sxz, syz;  ///< symmetric part of sigma
  std::vector<double> tau_yx;                        ///< sigma_yx (traction on a y-plane, in x)
  std::vector<double> pressure, n1, n2;
  std::vector<double> shear_rate, inertial_number, friction, n1_over_p, n2_over_p;

  /// Calls f(name, column) for every column, y first, in a fixed order.
  template <class Self, class F>
  static void for_each(Self& self, F&& f) {
    f("y", self.y);
    f("phi", self.phi);
    f("density", self.density);
    f("vx", self.vx);
    f("vy", self.vy);
    f("vz", self.vz);
    f("granular_temperature", self.granular_temperature);
    f("sxx", self.sxx);
    f("syy", self.syy);
    f("szz", self.szz);
    f("sxy", self.sxy);
    f("sxz", self.sxz);
    f("syz", self.syz);
    f("tau_yx", self.tau_yx);
    f("pressure", self.pressure);
    f("n1", self.n1);
    f("n2", self.n2);
    f("shear_rate", self.shear_rate);
    f("inertial_number", self.inertial_number);
    f("friction", self.friction);
    f("n1_over_p", self.n1_over_p);
    f("n2_over_p", self.n2_over_p);
  }
  /// Pointers to the columns, in for_each order (index 0 is y).
  template <class Self>
  static auto column_pointers(Self& self) {
    std::vector<decltype(&self.y)> pointers;
    for_each(self, [&pointers](std::string_view, auto& column) { pointers.push_back(&column); });
    return pointers;
  }
  std::size_t size() const { return y.size(); }
};

/// Profiles from sums; `shear_rate_half_window` bins on each side for the derivative.
ProfileColumns derive_profiles(const ProfileSums& sums, std::size_t shear_rate_half_window);

/// Mass-weighted mean velocity over the bins whose centres lie in [y_lo, y_hi) (NaN if empty).
Eigen::Vector3d mean_velocity_in(const ProfileSums& sums, double y_lo, double y_hi);

/// The particle sums of one bin that the kinetic stress needs (of one frame, or of a window).
struct BinMoments {
  double mass = 0.0;                                          ///< S[m w]
  double offset_mass = 0.0;                                   ///< S[m w dy]
  double offset_square_mass = 0.0;                            ///< S[m w dy^2]
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();         ///< S[m w v]
  Eigen::Vector3d offset_momentum = Eigen::Vector3d::Zero();  ///< S[m w dy v]
  Eigen::Matrix3d velocity_moment = Eigen::Matrix3d::Zero();  ///< S[m w v v^T]

  static BinMoments of(const dem::measure::ProfileFrame& frame, std::size_t bin);
  static BinMoments of(const ProfileSums& sums, std::size_t bin);
};

/// A mean velocity linear across a bin: u(y) = at_centre + gradient (y - y_b).
struct LinearVelocity {
  Eigen::Vector3d at_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();

  /// The mass-weighted least-squares fit to a bin's moments (gradient 0 where it is singular).
  static LinearVelocity fit(const BinMoments& moments);
};

/// sum m w (v - u(y_i))(v - u(y_i))^T over the particles of `moments`: the kinetic stress times
/// the volume (and frame count) the moments were summed over.
Eigen::Matrix3d fluctuation_moment(const BinMoments& moments, const LinearVelocity& mean);

/// The total stress of one frame's bin b with the fluctuation taken about a given mean profile
/// (the window's): (fluctuation_moment + contact moment) / V. Averaged over the window's frames it
/// is exactly the window's sigma.
Eigen::Matrix3d frame_stress(const dem::measure::ProfileFrame& frame, std::size_t bin,
                             const LinearVelocity& mean);

}  // namespace chuteflow::pipeline::sample
