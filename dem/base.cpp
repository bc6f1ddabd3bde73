#include "dem/base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>

#include "dem/rng.h"

namespace chuteflow::dem {

namespace {

// The discs cover this much of the plane before the holes are filled: near random close packing.
constexpr double kDisorderedCoverage = 0.82;
constexpr int kRelaxationSweeps = 2000;

/// Minimum-image difference a - b along a period.
double periodic_delta(double a, double b, double period) {
  double delta = a - b;
  if (delta > 0.5 * period) delta -= period;
  if (delta < -0.5 * period) delta += period;
  return delta;
}

/// x in [0, period).
double wrap(double x, double period) {
  x = std::fmod(x, period);
  if (x < 0.0) x += period;
  return x < period ? x : 0.0;  // -1e-17 + period rounds to period
}

/// The disordered layout (base.h): a relaxed random packing of discs of d_b in the periodic
/// plane, its holes filled, each centre sunk by up to one base radius.
std::vector<Eigen::Vector3d> make_disordered_base(const SceneConfig& scene) {
  const double d_b = scene.base.diameter;
  const double r_b = 0.5 * d_b;
  const double box_x = scene.box_x, box_z = scene.box_z;
  // Its own stream of the scene's seed: the grains' insertion draws from another.
  PortableRng rng(scene.seed ^ 0x6261736562617365ULL);
  const auto count = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(kDisorderedCoverage * box_x * box_z /
                                              (std::numbers::pi * r_b * r_b))));
  std::vector<Eigen::Vector2d> disc(count);
  for (Eigen::Vector2d& c : disc) c = {rng.uniform(0.0, box_x), rng.uniform(0.0, box_z)};

  // Overlapping discs push each other apart, half the overlap each, until none overlaps by more
  // than 1 % of d_b (or the sweeps run out: a few jammed overlaps are harmless, the base is
  // frozen).
  std::vector<Eigen::Vector2d> push(count);
  for (int sweep = 0; sweep < kRelaxationSweeps; ++sweep) {
    std::fill(push.begin(), push.end(), Eigen::Vector2d::Zero());
    double worst = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      for (std::size_t j = i + 1; j < count; ++j) {
        const Eigen::Vector2d delta(periodic_delta(disc[i].x(), disc[j].x(), box_x),
                                    periodic_delta(disc[i].y(), disc[j].y(), box_z));
        const double distance = delta.norm();
        if (distance >= d_b) continue;
        const double overlap = d_b - distance;
        worst = std::max(worst, overlap);
        const Eigen::Vector2d unit =
            distance > 0.0 ? Eigen::Vector2d(delta / distance) : Eigen::Vector2d(1.0, 0.0);
        push[i] += 0.5 * overlap * unit;
        push[j] -= 0.5 * overlap * unit;
      }
    }
    if (worst <= 0.01 * d_b) break;
    for (std::size_t i = 0; i < count; ++i) {
      disc[i] = {wrap(disc[i].x() + push[i].x(), box_x), wrap(disc[i].y() + push[i].y(), box_z)};
    }
  }

  // Fill every hole: while a point of the plane (on a grid of 1/20 d_b) lies farther than
  // hole_radius from every centre, a sphere goes to the farthest such point.
  const double hole = disordered_hole_radius(scene);
  const int n_x = static_cast<int>(std::ceil(20.0 * box_x / d_b));
  const int n_z = static_cast<int>(std::ceil(20.0 * box_z / d_b));
  const auto point = [&](int k) {
    return Eigen::Vector2d((k % n_x + 0.5) * box_x / n_x, (k / n_x + 0.5) * box_z / n_z);
  };
  const auto distance_sq = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double dx = periodic_delta(a.x(), b.x(), box_x);
    const double dz = periodic_delta(a.y(), b.y(), box_z);
    return dx * dx + dz * dz;
  };
  std::vector<double> nearest_sq(static_cast<std::size_t>(n_x) * n_z, std::numeric_limits<double>::infinity());
  const auto cover = [&](const Eigen::Vector2d& c) {
    for (std::size_t k = 0; k < nearest_sq.size(); ++k) {
      nearest_sq[k] = std::min(nearest_sq[k], distance_sq(point(static_cast<int>(k)), c));
    }
  };
  for (const Eigen::Vector2d& c : disc) cover(c);
  for (;;) {
    const auto farthest = std::max_element(nearest_sq.begin(), nearest_sq.end());
    if (*farthest <= hole * hole) break;
    const Eigen::Vector2d c = point(static_cast<int>(farthest - nearest_sq.begin()));
    disc.push_back(c);
    cover(c);
  }

  std::vector<Eigen::Vector3d> base;
  base.reserve(disc.size());
  for (const Eigen::Vector2d& c : disc) base.emplace_back(c.x(), -r_b * rng.uniform(), c.y());
  return base;
}

}  // namespace

double disordered_hole_radius(const SceneConfig& scene) {
  const double r_b = 0.5 * scene.base.diameter;
  const double reach = r_b + 0.5 * (1.0 - scene.polydispersity);
  // Less the half-diagonal of the 1/20 d_b grid the holes are sought on.
  return std::sqrt(reach * reach - 0.25 * r_b * r_b) - 0.036 * scene.base.diameter;
}

int base_spheres_along(double period, double diameter) {
  return std::max(1, static_cast<int>(std::lround(period / diameter)));
}

std::vector<Eigen::Vector3d> make_base(const SceneConfig& scene) {
  if (scene.base.layout == BaseLayout::kDisordered) return make_disordered_base(scene);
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
