#include "dem/measure/profile_kernel.h"

#include "dem/errors.h"
#include "dem/measure/sphere_slab.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace chuteflow::dem::measure {
namespace {

void require_size(std::size_t size, std::size_t expected, const char* field) {
  if (size != expected) {
    throw ConfigError(std::string("frame.") + field + ".size() = " + std::to_string(size) +
                      ": must equal frame.position.size() = " + std::to_string(expected));
  }
}

void validate_frame(const ParticleFrame& frame) {
  if (!(frame.box_x > 0.0) || !(frame.box_z > 0.0)) {
    throw ConfigError("frame.box_x, frame.box_z = " + std::to_string(frame.box_x) + ", " +
                      std::to_string(frame.box_z) + ": must be > 0");
  }
  const std::size_t n = frame.position.size();
  require_size(frame.velocity.size(), n, "velocity");
  require_size(frame.radius.size(), n, "radius");
  require_size(frame.mass.size(), n, "mass");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(frame.radius[i] > 0.0)) {
      throw ConfigError("frame.radius[" + std::to_string(i) +
                        "] = " + std::to_string(frame.radius[i]) + ": must be > 0");
    }
  }
  for (std::size_t c = 0; c < frame.contacts.size(); ++c) {
    const ContactRecord& contact = frame.contacts[c];
    const bool i_ok = contact.i >= 0 && static_cast<std::size_t>(contact.i) < n;
    const bool partner_ok = contact.partner >= -1 &&
                            (contact.partner < 0 || static_cast<std::size_t>(contact.partner) < n);
    if (!i_ok || !partner_ok) {
      throw ConfigError("frame.contacts[" + std::to_string(c) + "] = (" +
                        std::to_string(contact.i) + ", " + std::to_string(contact.partner) +
                        "): indices must lie in [0, " + std::to_string(n) +
                        ") (partner -1 for a base sphere)");
    }
  }
}

/// Index range [first, last] of the bins that the interval [lo, hi] touches, clipped to the bins;
/// empty (first > last) when the interval lies outside.
struct BinRange {
  std::ptrdiff_t first = 0;
  std::ptrdiff_t last = -1;
};

BinRange bins_touched(const BinSpec& bins, double lo, double hi) {
  const auto count = static_cast<std::ptrdiff_t>(bins.count);
  const auto first = static_cast<std::ptrdiff_t>(std::floor((lo - bins.y_min) / bins.width));
  const auto last = static_cast<std::ptrdiff_t>(std::floor((hi - bins.y_min) / bins.width));
  return {std::max<std::ptrdiff_t>(first, 0), std::min<std::ptrdiff_t>(last, count - 1)};
}

void add_particle(const ParticleFrame& frame, std::size_t i, ProfileFrame& out) {
  const double y = frame.position[i].y();
  const double r = frame.radius[i];
  const double sphere_volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double m = frame.mass[i];
  const Eigen::Vector3d& v = frame.velocity[i];
  const Eigen::Matrix3d vv = v * v.transpose();
  out.total_volume += sphere_volume;
  out.total_mass += m;
  const BinRange range = bins_touched(out.bins, y - r, y + r);
  for (std::ptrdiff_t k = range.first; k <= range.last; ++k) {
    const auto b = static_cast<std::size_t>(k);
    const double lower = out.bins.lower_edge(b);
    const double inside = sphere_slab_volume(y, r, lower, lower + out.bins.width);
    const double weight = inside / sphere_volume;
    const double offset = y - out.bins.centre(b);
    out.volume[b] += inside;
    out.mass[b] += m * weight;
    out.momentum[b] += m * weight * v;
    out.velocity_moment[b] += m * weight * vv;
    out.offset_mass[b] += m * weight * offset;
    out.offset_square_mass[b] += m * weight * offset * offset;
    out.offset_momentum[b] += m * weight * offset * v;
  }
}

void add_contact(const ParticleFrame& frame, const ContactRecord& contact, ProfileFrame& out) {
  const double y_i = frame.position[static_cast<std::size_t>(contact.i)].y();
  const double y_partner = y_i - contact.branch.y();
  const Eigen::Matrix3d moment = contact.branch * contact.force_on_i.transpose();
  const double lo = std::min(y_i, y_partner);
  const double hi = std::max(y_i, y_partner);
  const double span = hi - lo;
  const BinRange range = bins_touched(out.bins, lo, hi);
  for (std::ptrdiff_t k = range.first; k <= range.last; ++k) {
    const auto b = static_cast<std::size_t>(k);
    const double lower = out.bins.lower_edge(b);
    // A branch lying in a plane y = const belongs wholly to the bin that holds that plane.
    const double fraction =
        span > 0.0 ? (std::min(hi, lower + out.bins.width) - std::max(lo, lower)) / span : 1.0;
    out.contact_moment[b] += fraction * moment;
  }
}

}  // namespace

ProfileFrame measure_profile(const ParticleFrame& frame, const BinSpec& bins) {
  bins.validate();
  validate_frame(frame);
  ProfileFrame out;
  out.time = frame.time;
  out.box_x = frame.box_x;
  out.box_z = frame.box_z;
  out.theta_rad = frame.theta_rad;
  out.bins = bins;
  out.particle_count = static_cast<std::int64_t>(frame.position.size());
  out.volume.assign(bins.count, 0.0);
  out.mass.assign(bins.count, 0.0);
  out.momentum.assign(bins.count, Eigen::Vector3d::Zero());
  out.velocity_moment.assign(bins.count, Eigen::Matrix3d::Zero());
  out.offset_mass.assign(bins.count, 0.0);
  out.offset_square_mass.assign(bins.count, 0.0);
  out.offset_momentum.assign(bins.count, Eigen::Vector3d::Zero());
  out.contact_moment.assign(bins.count, Eigen::Matrix3d::Zero());
  for (std::size_t i = 0; i < frame.position.size(); ++i) add_particle(frame, i, out);
  for (const ContactRecord& contact : frame.contacts) add_contact(frame, contact, out);
  return out;
}

}  // namespace chuteflow::dem::measure
