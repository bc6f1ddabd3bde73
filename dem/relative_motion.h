// How far the flowing particles have moved relative to each other since the neighbour list was
// built: a bound that lets the list live through the mean flow.
//
// A list built with skin s holds every pair within r_i + r_j + s, and stays complete while no
// unlisted pair has closed its gap, i.e. while |dx_i - dx_j| < s for every pair (dx: the
// displacement since the build). max |dx| < s / 2 is enough, but in a chute the whole layer
// advects at up to tens of sqrt(g d), so that bound rebuilds the list every few steps though
// neighbours hardly move relative to each other. Here the particles are binned by their height
// at the build (bins of width w: the layers of cells of the particles' order); each bin's displacements lie in a box of half-diagonal E_b
// around its centre U_b. For particles i, j in bins b_i, b_j:
//   |dx_i - dx_j| <= E_b_i + E_b_j + |U_b_i - U_b_j| <= 2 E + J |b_i - b_j|,
// with E the largest E_b and J the largest change of U per bin between occupied bins; and
// |b_i - b_j| <= |y_i - y_j| / w + 1 <= d0 / w + 1 for a pair at distance d0 at the build.
// With spread = 2 E + J and strain = J / w, a pair at build distance d0 has closed at most
//   spread + strain d0,
// so no unlisted pair (d0 >= r_i + r_j + s) can touch while spread + strain (2 r_max + s) < s.
// The bins' boxes come from minima and maxima, which are exact in any order: the bound, and so
// the rebuild decision, do not depend on the thread count. Base spheres do not move: a particle
// meets an unlisted one only after moving its own clearance (Simulation, base_clearance_sq_).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <vector>

namespace chuteflow::dem {

/// The bound of the header: a pair at build distance d0 has closed at most spread + strain d0.
struct RelativeMotion {
  double spread = 0.0;  // 2 E + J, in d
  double strain = 0.0;  // J / w

  /// Whether some pair that was not listed may touch now.
  bool may_have_missed_a_pair(double skin, double max_contact) const {
    return strain >= 1.0 || spread + strain * (max_contact + skin) >= skin;
  }
  /// The gap at the build beyond which a pair cannot touch, for pairs up to max_contact apart
  /// at contact: gap > spread + strain (gap + contact).
  double reach(double max_contact) const {
    return strain >= 1.0 ? std::numeric_limits<double>::infinity()
                         : (spread + strain * max_contact) / (1.0 - strain);
  }
};

/// Each height bin's box of displacements, filled by one thread for its particles. The bins are
/// the layers of the particles' order (dem/neighbor_list.h), so that a thread meets its
/// particles' bins in ascending order: add() widens an open box, which the caller keeps (in
/// registers), and writes it to its bin only when the bin changes; flush() writes the last.
class DisplacementBins {
 public:
  /// The box being widened for one bin.
  struct OpenBox {
    std::int32_t bin = -1;
    Eigen::Vector3d low = Eigen::Vector3d::Zero();
    Eigen::Vector3d high = Eigen::Vector3d::Zero();
  };

  void reset(std::size_t bins, double width) {
    width_ = width;
    low_.assign(bins, Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
    high_.assign(bins, Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity()));
  }
  std::size_t size() const { return low_.size(); }

  void add(OpenBox& box, std::int32_t bin, const Eigen::Vector3d& displacement) {
    if (bin != box.bin) {
      flush(box);
      box = OpenBox{bin, displacement, displacement};
      return;
    }
    box.low = box.low.cwiseMin(displacement);
    box.high = box.high.cwiseMax(displacement);
  }
  /// Writes the open box to its bin; before the bins are read.
  void flush(OpenBox& box) {
    if (box.bin < 0) return;
    low_[box.bin] = low_[box.bin].cwiseMin(box.low);
    high_[box.bin] = high_[box.bin].cwiseMax(box.high);
    box.bin = -1;
  }
  void combine(const DisplacementBins& other) {
    for (std::size_t b = 0; b < low_.size(); ++b) {
      low_[b] = low_[b].cwiseMin(other.low_[b]);
      high_[b] = high_[b].cwiseMax(other.high_[b]);
    }
  }

  /// The bound over the occupied bins; `margin` covers the rounding of centres and extents.
  RelativeMotion motion(double margin) const {
    double extent = 0.0;  // E
    double jump = 0.0;    // J
    Eigen::Vector3d previous_centre = Eigen::Vector3d::Zero();
    std::int64_t previous = -1;
    for (std::size_t b = 0; b < low_.size(); ++b) {
      if (!(low_[b].x() <= high_[b].x())) continue;  // empty
      const Eigen::Vector3d centre = 0.5 * (low_[b] + high_[b]);
      extent = std::max(extent, (0.5 * (high_[b] - low_[b])).norm());
      if (previous >= 0) {
        const double bins_apart = static_cast<double>(static_cast<std::int64_t>(b) - previous);
        jump = std::max(jump, (centre - previous_centre).norm() / bins_apart);
      }
      previous_centre = centre;
      previous = static_cast<std::int64_t>(b);
    }
    const double spread_jump = jump + margin;
    return {2.0 * (extent + margin) + spread_jump, spread_jump / width_};
  }

 private:
  double width_ = 1.0;
  std::vector<Eigen::Vector3d> low_;
  std::vector<Eigen::Vector3d> high_;
};

}  // namespace chuteflow::dem
