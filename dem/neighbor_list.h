// Verlet neighbour lists built from cell lists, periodic in x and z, and the layered Morton
// ordering applied to the particles before each build.
//
// Pairs of flowing particles form a half list (each pair once, j > i in working order) in
// compressed rows; a pair is listed when its centre distance is below r_i + r_j + skin, so the
// list stays complete until some particle has moved skin / 2 from where the list was built.
// Each pair carries its periodic image: branch = x_i - x_j + shift(image). Two bounds per row
// boundary tell a thread which of its rows and which particles beyond its block meet a later
// block. Contacts with the fixed base spheres form a per-particle list.
// Each pair also keeps its surface gap at the build, |branch| - (r_i + r_j). A row holds its
// pairs in descending gap (ties by partner index), so that the force pass, which runs over a row
// from its last entry to its first, meets them nearest first and can stop at the first that
// cannot touch yet (dem/force_kernel.h). A list is a function of the positions alone.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace chuteflow::dem {

struct PeriodicBox {
  double x = 0.0;
  double z = 0.0;
};

/// A periodic coordinate mapped into [0, length).
inline double wrap_periodic(double coordinate, double length) {
  const double wrapped = coordinate - length * std::floor(coordinate / length);
  return wrapped < length ? wrapped : 0.0;  // a tiny negative can round up to length
}

/// The nine periodic image shifts; code = (s_x + 1) + 3 (s_z + 1), s in {-1, 0, 1}.
class ImageShifts {
 public:
  explicit ImageShifts(PeriodicBox box);
  const Eigen::Vector3d& operator[](std::uint8_t code) const { return shift_[code]; }
  static std::uint8_t code(int s_x, int s_z) {
    return static_cast<std::uint8_t>((s_x + 1) + 3 * (s_z + 1));
  }

 private:
  std::array<Eigen::Vector3d, 9> shift_;
};

struct NeighborList {
  std::vector<std::int32_t> row_start;  // N + 1
  std::vector<std::int32_t> partner;    // j of each slot
  std::vector<std::uint8_t> image;      // ImageShifts code of each slot
  std::vector<float> gap;  // surface gap at the build, rounded down to a float; rows descending
  // N + 1: the lowest slot whose partner is the particle or a later one (pair_count() past the
  // last), so that the rows before that slot's row list no partner from the particle on
  std::vector<std::int32_t> lowest_slot_from;
  // N + 1: the highest partner in the rows before the particle's (-1 if none), so that the rows
  // before it read no particle beyond that one
  std::vector<std::int32_t> highest_partner_before;
  std::vector<std::int32_t> base_start;      // N + 1
  std::vector<std::int32_t> base_partner;    // base sphere index
  std::vector<std::uint8_t> base_image;

  std::size_t pair_count() const { return partner.size(); }
  std::size_t base_pair_count() const { return base_partner.size(); }
};

struct NeighborGeometry {
  PeriodicBox box;
  double skin = 0.5;
  std::span<const Eigen::Vector3d> base_position;
  double base_radius = 1.0;
};

/// The rows of particles [first, last), built by one thread (NeighborListBuilder).
struct ListRows {
  std::int64_t first = 0;
  std::int64_t last = 0;
  std::vector<std::int32_t> length;  // entries per row
  std::vector<std::int32_t> partner;
  std::vector<std::uint8_t> image;
  std::vector<float> gap;
};

/// Builds the lists in ranges of rows that threads can share: the constructor bins the
/// particles, build_rows() fills a range (concurrently for disjoint ranges), assemble() joins
/// the ranges in order and adds the row-boundary bounds and the base lists. Any ranges that
/// tile the particles give the same list, bit for bit. The spans must outlive the builder.
class NeighborListBuilder {
 public:
  NeighborListBuilder(std::span<const Eigen::Vector3d> position, std::span<const double> radius,
                      const NeighborGeometry& geometry);
  ~NeighborListBuilder();
  NeighborListBuilder(const NeighborListBuilder&) = delete;
  NeighborListBuilder& operator=(const NeighborListBuilder&) = delete;

  void build_rows(std::int64_t first, std::int64_t last, ListRows& rows) const;
  /// Throws std::logic_error if the ranges do not tile 0..N in order.
  NeighborList assemble(std::span<const ListRows> ranges) const;

 private:
  struct Grid;
  std::span<const Eigen::Vector3d> position_;
  std::span<const double> radius_;
  NeighborGeometry geometry_;
  double max_radius_;
  std::unique_ptr<const Grid> grid_;
};

/// Builds the lists for these positions (periodic coordinates may lie slightly outside the box).
NeighborList build_neighbor_list(std::span<const Eigen::Vector3d> position,
                                 std::span<const double> radius, const NeighborGeometry& geometry);

/// The permutation that sorts particles into layers of cells of side `cell` stacked in y, bottom
/// first, each layer along a Morton (Z-order) curve of its cells in x and z, ties broken by id:
/// new position k holds old particle order[k]. Neighbours stay close in memory (a partner is
/// at most about two layers ahead), and a contiguous block of particles, a thread's share of
/// the rows (dem/row_balance.h), is a horizontal slab: it meets the next block at one plane
/// (a 3D Morton curve's halves meet at two, through the periodic boundary), which halves the
/// pairs whose force crosses between threads.
std::vector<std::int32_t> layered_morton_order(std::span<const Eigen::Vector3d> position,
                                       std::span<const std::int32_t> id, PeriodicBox box,
                                       double cell);

}  // namespace chuteflow::dem
