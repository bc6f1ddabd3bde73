#include "dem/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace chuteflow::dem {
namespace {

int wrap_index(int index, int count) {
  index %= count;
  return index < 0 ? index + count : index;
}

/// Cell index along a periodic axis for a coordinate that may lie slightly outside [0, length).
int periodic_cell(double coordinate, double cell_size, int count) {
  return wrap_index(static_cast<int>(std::floor(coordinate / cell_size)), count);
}

/// The distinct cells c - 1, c, c + 1 along a periodic axis of `count` cells.
int periodic_stencil(int cell, int count, std::array<int, 3>& out) {
  int size = 0;
  for (int offset = -1; offset <= 1; ++offset) {
    const int neighbor = wrap_index(cell + offset, count);
    if (std::find(out.begin(), out.begin() + size, neighbor) == out.begin() + size) {
      out[size++] = neighbor;
    }
  }
  return size;
}

/// The minimum-image shift along one periodic axis: s such that |delta + s L| <= L / 2.
int minimum_image_shift(double delta, double length) {
  if (delta > 0.5 * length) return -1;
  if (delta < -0.5 * length) return 1;
  return 0;
}

/// Particles binned into cells by a counting sort; members of a cell in ascending index.
struct CellGrid {
  int n_x = 1, n_y = 1, n_z = 1;
  double size_x = 1.0, size_y = 1.0, size_z = 1.0, y_low = 0.0;
  std::vector<std::int32_t> start;
  std::vector<std::int32_t> member;

  int index(int i_x, int i_y, int i_z) const { return (i_y * n_z + i_z) * n_x + i_x; }
  int cell_x(double x) const { return periodic_cell(x, size_x, n_x); }
  int cell_z(double z) const { return periodic_cell(z, size_z, n_z); }
  int cell_y(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - y_low) / size_y)), 0, n_y - 1);
  }
};

CellGrid bin_particles(std::span<const Eigen::Vector3d> position, PeriodicBox box, double cutoff) {
  CellGrid grid;
  grid.n_x = std::max(1, static_cast<int>(std::floor(box.x / cutoff)));
  grid.n_z = std::max(1, static_cast<int>(std::floor(box.z / cutoff)));
  grid.size_x = box.x / grid.n_x;
  grid.size_z = box.z / grid.n_z;
  double y_low = 0.0, y_high = 0.0;
  if (!position.empty()) {
    y_low = y_high = position[0].y();
    for (const auto& p : position) {
      y_low = std::min(y_low, p.y());
      y_high = std::max(y_high, p.y());
    }
  }
  grid.y_low = y_low;
  grid.size_y = cutoff;
  // A particle thrown far up must not blow up the grid: above a generous height all particles
  // share the top cell (still correct, since clamping keeps neighbouring cells adjacent).
  const double columns = static_cast<double>(grid.n_x) * grid.n_z;
  const double max_n_y = 16.0 + 8.0 * static_cast<double>(position.size()) / columns;
  grid.n_y = static_cast<int>(std::min(std::floor((y_high - y_low) / cutoff) + 1.0, max_n_y));

  const std::size_t cells = static_cast<std::size_t>(grid.n_x) * grid.n_y * grid.n_z;
  std::vector<std::int32_t> cell_of(position.size());
  grid.start.assign(cells + 1, 0);
  for (std::size_t i = 0; i < position.size(); ++i) {
    const auto& p = position[i];
    cell_of[i] = grid.index(grid.cell_x(p.x()), grid.cell_y(p.y()), grid.cell_z(p.z()));
    ++grid.start[cell_of[i] + 1];
  }
  std::partial_sum(grid.start.begin(), grid.start.end(), grid.start.begin());
  grid.member.resize(position.size());
  std::vector<std::int32_t> fill(grid.start.begin(), grid.start.end() - 1);
  for (std::size_t i = 0; i < position.size(); ++i) {
    grid.member[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }
  return grid;
}

/// Spreads the low 21 bits of v to every second bit (the even ones).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 16) & 0x0000ffff0000ffffULL;
  v = (v | v << 8) & 0x00ff00ff00ff00ffULL;
  v = (v | v << 4) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | v << 2) & 0x3333333333333333ULL;
  v = (v | v << 1) & 0x5555555555555555ULL;
  return v;
}

void sort_row(std::vector<std::pair<std::int32_t, std::uint8_t>>& row,
              std::vector<std::int32_t>& partner, std::vector<std::uint8_t>& image) {
  std::sort(row.begin(), row.end());
  for (const auto& [j, code] : row) {
    partner.push_back(j);
    image.push_back(code);
  }
  row.clear();
}

/// The largest float not above value: a stored gap never exceeds the true one, and the map is
/// monotone, so rows sorted by the double gaps stay sorted in floats.
float round_down(double value) {
  const float nearest = static_cast<float>(value);
  return static_cast<double>(nearest) > value
             ? std::nextafter(nearest, -std::numeric_limits<float>::infinity())
             : nearest;
}

/// A flowing pair found by the cell search: its surface gap, partner and image.
struct ListedPair {
  double gap;  // the squared centre distance during the search, then the surface gap
  std::int32_t partner;
  std::uint8_t image;
};

/// Appends a row in descending gap, ties by partner (the image is unique per partner).
void append_row_by_gap(std::span<ListedPair> row, ListRows& rows) {
  std::sort(row.begin(), row.end(), [](const ListedPair& a, const ListedPair& b) {
    return a.gap != b.gap ? a.gap > b.gap : a.partner < b.partner;
  });
  for (const ListedPair& pair : row) {
    rows.partner.push_back(pair.partner);
    rows.image.push_back(pair.image);
    rows.gap.push_back(round_down(pair.gap));
  }
}

/// Appends the rows of particles [first, last) to `rows`, each in descending gap.
void append_rows(std::span<const Eigen::Vector3d> position, std::span<const double> radius,
                 const NeighborGeometry& geometry, const CellGrid& grid, std::int64_t first,
                 std::int64_t last, ListRows& rows) {
  const PeriodicBox box = geometry.box;
  std::vector<ListedPair> row;
  for (std::int64_t i = first; i < last; ++i) {
    const Eigen::Vector3d& p = position[i];
    const auto self = static_cast<std::int32_t>(i);
    std::array<int, 3> xs{}, zs{};
    const int count_x = periodic_stencil(grid.cell_x(p.x()), grid.n_x, xs);
    const int count_z = periodic_stencil(grid.cell_z(p.z()), grid.n_z, zs);
    const int c_y = grid.cell_y(p.y());
    const int y_first = std::max(0, c_y - 1);
    const int y_last = std::min(grid.n_y - 1, c_y + 1);
    // Room for every candidate, so that the search below can write without a check.
    std::size_t candidates = 0;
    for (int y = y_first; y <= y_last; ++y) {
      for (int a = 0; a < count_z; ++a) {
        for (int b = 0; b < count_x; ++b) {
          const int cell = grid.index(xs[b], y, zs[a]);
          candidates += static_cast<std::size_t>(grid.start[cell + 1] - grid.start[cell]);
        }
      }
    }
    if (row.size() < candidates) row.resize(candidates);
    std::size_t count = 0;
    for (int y = y_first; y <= y_last; ++y) {
      for (int a = 0; a < count_z; ++a) {
        for (int b = 0; b < count_x; ++b) {
          const int cell = grid.index(xs[b], y, zs[a]);
          // A cell's members are in ascending index: only those after i are i's partners.
          std::int32_t m = grid.start[cell];
          const std::int32_t end = grid.start[cell + 1];
          if (m == end || grid.member[end - 1] <= self) continue;
          while (grid.member[m] <= self) ++m;
          for (; m < end; ++m) {
            const std::int32_t j = grid.member[m];
            // Scalars, not an Eigen vector: GCC spills a partly written vector to the stack
            // and reloads it whole, a failed store forwarding that tripled this loop's time.
            const Eigen::Vector3d& q = position[j];
            const double d_y = p.y() - q.y();
            double d_x = p.x() - q.x();
            double d_z = p.z() - q.z();
            const int s_x = minimum_image_shift(d_x, box.x);
            const int s_z = minimum_image_shift(d_z, box.z);
            d_x += s_x * box.x;
            d_z += s_z * box.z;
            const double reach = radius[i] + radius[j] + geometry.skin;
            // Written at the row's end, kept only if near: whether a candidate is near is
            // close to a coin toss, and a mispredicted branch costs more than the store.
            const double distance_sq = d_x * d_x + d_y * d_y + d_z * d_z;
            row[count] = {distance_sq, j, ImageShifts::code(s_x, s_z)};
            count += distance_sq < reach * reach ? 1 : 0;
          }
        }
      }
    }
    for (std::size_t c = 0; c < count; ++c) {  // squared distance -> surface gap
      row[c].gap = std::sqrt(row[c].gap) - (radius[i] + radius[row[c].partner]);
    }
    append_row_by_gap(std::span(row.data(), count), rows);
    rows.length.push_back(static_cast<std::int32_t>(count));
  }
}

/// The bounds that tell a thread which of its rows and which particles beyond its block meet a
/// later block (NeighborList::lowest_slot_from, highest_partner_before).
void build_block_bounds(std::size_t n, NeighborList& list) {
  const auto pairs = static_cast<std::int32_t>(list.partner.size());
  // First the lowest slot of each partner, then the minimum over it and the later ones.
  list.lowest_slot_from.assign(n + 1, pairs);
  for (std::int32_t k = pairs; k-- > 0;) list.lowest_slot_from[list.partner[k]] = k;
  for (std::size_t j = n; j-- > 0;) {
    list.lowest_slot_from[j] = std::min(list.lowest_slot_from[j], list.lowest_slot_from[j + 1]);
  }
  list.highest_partner_before.assign(n + 1, -1);
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t highest = list.highest_partner_before[i];
    for (std::int32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      highest = std::max(highest, list.partner[k]);
    }
    list.highest_partner_before[i + 1] = highest;
  }
}

void build_base_pairs(std::span<const Eigen::Vector3d> position, std::span<const double> radius,
                      const NeighborGeometry& geometry, double max_radius, NeighborList& list) {
  const std::size_t n = position.size();
  const PeriodicBox box = geometry.box;
  const double cutoff = max_radius + geometry.base_radius + geometry.skin;
  // A 2D cell grid over the base spheres' (x, z), and the heights their centres span (one plane
  // but for the disordered layout).
  std::vector<Eigen::Vector3d> flat(geometry.base_position.begin(), geometry.base_position.end());
  double base_low = 0.0, base_high = 0.0;
  for (std::size_t b = 0; b < flat.size(); ++b) {
    base_low = b == 0 ? flat[b].y() : std::min(base_low, flat[b].y());
    base_high = b == 0 ? flat[b].y() : std::max(base_high, flat[b].y());
    flat[b].y() = 0.0;
  }
  const CellGrid grid = bin_particles(flat, box, cutoff);
  list.base_start.assign(n + 1, 0);
  std::vector<std::pair<std::int32_t, std::uint8_t>> row;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = position[i];
    const double reach = radius[i] + geometry.base_radius + geometry.skin;
    if (!flat.empty() && p.y() < base_high + reach && p.y() > base_low - reach) {
      std::array<int, 3> xs{}, zs{};
      const int count_x = periodic_stencil(grid.cell_x(p.x()), grid.n_x, xs);
      const int count_z = periodic_stencil(grid.cell_z(p.z()), grid.n_z, zs);
      for (int a = 0; a < count_z; ++a) {
        for (int b = 0; b < count_x; ++b) {
          const int cell = grid.index(xs[b], 0, zs[a]);
          for (int m = grid.start[cell]; m < grid.start[cell + 1]; ++m) {
            const std::int32_t base = grid.member[m];
            Eigen::Vector3d delta = p - geometry.base_position[base];
            const int s_x = minimum_image_shift(delta.x(), box.x);
            const int s_z = minimum_image_shift(delta.z(), box.z);
            delta.x() += s_x * box.x;
            delta.z() += s_z * box.z;
            if (delta.squaredNorm() < reach * reach) {
              row.emplace_back(base, ImageShifts::code(s_x, s_z));
            }
          }
        }
      }
    }
    sort_row(row, list.base_partner, list.base_image);
    list.base_start[i + 1] = static_cast<std::int32_t>(list.base_partner.size());
  }
}

}  // namespace

ImageShifts::ImageShifts(PeriodicBox box) {
  for (int s_z = -1; s_z <= 1; ++s_z) {
    for (int s_x = -1; s_x <= 1; ++s_x) {
      shift_[code(s_x, s_z)] = Eigen::Vector3d(s_x * box.x, 0.0, s_z * box.z);
    }
  }
}

struct NeighborListBuilder::Grid {
  CellGrid cells;
};

NeighborListBuilder::NeighborListBuilder(std::span<const Eigen::Vector3d> position,
                                         std::span<const double> radius,
                                         const NeighborGeometry& geometry)
    : position_(position),
      radius_(radius),
      geometry_(geometry),
      max_radius_(radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end())),
      grid_(std::make_unique<const Grid>(
          Grid{bin_particles(position, geometry.box, 2.0 * max_radius_ + geometry.skin)})) {}

NeighborListBuilder::~NeighborListBuilder() = default;

void NeighborListBuilder::build_rows(std::int64_t first, std::int64_t last,
                                     ListRows& rows) const {
  rows.first = first;
  rows.last = last;
  rows.length.clear();
  rows.partner.clear();
  rows.image.clear();
  rows.gap.clear();
  append_rows(position_, radius_, geometry_, grid_->cells, first, last, rows);
}

NeighborList NeighborListBuilder::assemble(std::span<const ListRows> ranges) const {
  const std::size_t n = position_.size();
  NeighborList list;
  std::size_t pairs = 0;
  for (const ListRows& rows : ranges) pairs += rows.partner.size();
  list.partner.reserve(pairs);
  list.image.reserve(pairs);
  list.gap.reserve(pairs);
  list.row_start.assign(n + 1, 0);
  std::int64_t next = 0;
  for (const ListRows& rows : ranges) {
    if (rows.first != next || rows.last < rows.first ||
        rows.length.size() != static_cast<std::size_t>(rows.last - rows.first)) {
      throw std::logic_error("NeighborListBuilder: the ranges of rows do not tile the particles");
    }
    for (std::int64_t i = rows.first; i < rows.last; ++i) {
      list.row_start[i + 1] = list.row_start[i] + rows.length[i - rows.first];
    }
    list.partner.insert(list.partner.end(), rows.partner.begin(), rows.partner.end());
    list.image.insert(list.image.end(), rows.image.begin(), rows.image.end());
    list.gap.insert(list.gap.end(), rows.gap.begin(), rows.gap.end());
    next = rows.last;
  }
  if (next != static_cast<std::int64_t>(n)) {
    throw std::logic_error("NeighborListBuilder: the ranges of rows do not cover the particles");
  }
  build_block_bounds(n, list);
  build_base_pairs(position_, radius_, geometry_, max_radius_, list);
  return list;
}

NeighborList build_neighbor_list(std::span<const Eigen::Vector3d> position,
                                 std::span<const double> radius,
                                 const NeighborGeometry& geometry) {
  const NeighborListBuilder builder(position, radius, geometry);
  ListRows rows;
  builder.build_rows(0, static_cast<std::int64_t>(position.size()), rows);
  return builder.assemble(std::span(&rows, 1));
}

std::vector<std::int32_t> layered_morton_order(std::span<const Eigen::Vector3d> position,
                                       std::span<const std::int32_t> id, PeriodicBox box,
                                       double cell) {
  const CellGrid grid = bin_particles(position, box, cell);
  std::vector<std::pair<std::uint64_t, std::int32_t>> key(position.size());
  for (std::size_t k = 0; k < position.size(); ++k) {
    const auto& p = position[k];
    // The layer above the 2 x 21 bits of the interleaved x and z cells.
    const std::uint64_t code = static_cast<std::uint64_t>(grid.cell_y(p.y())) << 42 |
                               spread_bits(static_cast<std::uint64_t>(grid.cell_x(p.x()))) |
                               spread_bits(static_cast<std::uint64_t>(grid.cell_z(p.z()))) << 1;
    key[k] = {code, static_cast<std::int32_t>(k)};
  }
  std::sort(key.begin(), key.end(), [&](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : id[a.second] < id[b.second];
  });
  std::vector<std::int32_t> order(position.size());
  for (std::size_t k = 0; k < key.size(); ++k) order[k] = key[k].second;
  return order;
}

}  // namespace chuteflow::dem
