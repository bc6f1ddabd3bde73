#include "dem/io/state_files.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "dem/base.h"
#include "dem/errors.h"
#include "dem/neighbor_list.h"
#include "dem/time_step.h"

namespace chuteflow::dem::io {

namespace {

// Base spheres count as one diameter and one height when they agree to this fraction of d: far
// below any physical difference, far above a round trip's rounding (~1e-16).
constexpr double kBaseAgreement = 1.0e-9;
// A particle density counts as the scene's rho_p to this relative difference.
constexpr double kDensityAgreement = 1.0e-9;

struct Scales {
  double length;            // d [m]
  double speed;             // sqrt(g d) [m/s]
  double time;              // sqrt(d/g) [s]
  double density;           // rho_p [kg/m^3]
};

Scales scales_of(const units::ReferenceScales& ref) {
  return {ref.diameter_m, std::sqrt(ref.gravity_m_s2 * ref.diameter_m), ref.time_s(),
          ref.density_kg_m3};
}

Eigen::Vector3d wrapped(const Eigen::Vector3d& x, double box_x, double box_z) {
  return {wrap_periodic(x.x(), box_x), x.y(), wrap_periodic(x.z(), box_z)};
}

int image_of(double x, double length) { return static_cast<int>(std::floor(x / length)); }

std::string atom_label(const DataAtom& atom) {
  return "atom " + std::to_string(atom.id) + " (type " + std::to_string(atom.type) + ")";
}

}  // namespace

void DataExportOptions::validate() const {
  if (!(headroom > 0.0)) {
    throw ConfigError("export.headroom = " + std::to_string(headroom) + ": must be > 0");
  }
  if (!(base_density_factor >= 1.0)) {
    throw ConfigError("export.base_density_factor = " + std::to_string(base_density_factor) +
                      ": must be >= 1");
  }
}

LammpsData to_lammps_data(const State& state, const DataExportOptions& options) {
  options.validate();
  const Scales s = scales_of(state.scene.reference);
  const double box_x = state.scene.box_x;
  const double box_z = state.scene.box_z;
  const Particles& p = state.particles;
  std::vector<std::size_t> by_id(p.size());
  double top = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    by_id[static_cast<std::size_t>(p.id[k])] = k;
    top = std::max(top, p.position[k].y());
  }
  LammpsData data;
  data.title = "chuteflow state: " + std::to_string(p.size()) + " spheres on a " +
               std::to_string(state.base_position.size()) + "-sphere base, t = " +
               std::to_string(state.time()) + " sqrt(d/g), SI";
  data.atom_types = 2;
  data.box.lo = Eigen::Vector3d(0.0, -(state.base_radius + 0.5) * s.length, 0.0);
  data.box.hi = Eigen::Vector3d(box_x, top + options.headroom, box_z) * s.length;
  std::int64_t id = 1;
  for (const std::size_t k : by_id) {
    const Eigen::Vector3d& x = p.position[k];
    DataAtom atom;
    atom.id = id++;
    atom.type = kFlowingType;
    atom.diameter = 2.0 * p.radius[k] * s.length;
    atom.density = s.density;
    atom.position = wrapped(x, box_x, box_z) * s.length;
    atom.image = {image_of(x.x(), box_x), 0, image_of(x.z(), box_z)};
    atom.velocity = p.velocity[k] * s.speed;
    atom.angular_velocity = p.angular_velocity[k] / s.time;
    data.atoms.push_back(atom);
  }
  for (const Eigen::Vector3d& b : state.base_position) {
    DataAtom atom;
    atom.id = id++;
    atom.type = kBaseType;
    atom.diameter = 2.0 * state.base_radius * s.length;
    atom.density = s.density * options.base_density_factor;
    atom.position = b * s.length;
    data.atoms.push_back(atom);
  }
  return data;
}

State state_from_lammps_data(const LammpsData& data, SceneConfig scene) {
  const Scales s = scales_of(scene.reference);
  const Eigen::Vector3d box = data.box.length() / s.length;
  std::vector<const DataAtom*> flowing;
  std::vector<const DataAtom*> base;
  for (const DataAtom& atom : data.atoms) {
    if (atom.type == kFlowingType) {
      flowing.push_back(&atom);
    } else if (atom.type == kBaseType) {
      base.push_back(&atom);
    } else {
      throw DataFileError(atom_label(atom) + ": chuteflow reads type 1 (flowing) and type 2 "
                                             "(fixed base spheres) only");
    }
  }
  if (flowing.empty()) throw DataFileError("the data file has no flowing (type 1) spheres");
  std::sort(flowing.begin(), flowing.end(),
            [](const DataAtom* a, const DataAtom* b) { return a->id < b->id; });

  scene.box_x = box.x();
  scene.box_z = box.z();
  scene.particle_count = static_cast<std::int64_t>(flowing.size());
  double base_height = 0.0;
  if (!base.empty()) {
    const DataAtom& first = *base.front();
    for (const DataAtom* atom : base) {
      if (std::fabs(atom->diameter - first.diameter) > kBaseAgreement * s.length) {
        throw DataFileError(atom_label(*atom) + ": base spheres of two diameters (" +
                            std::to_string(first.diameter) + " and " +
                            std::to_string(atom->diameter) + " m); chuteflow's base has one");
      }
      if (std::fabs(atom->position.y() - first.position.y()) > kBaseAgreement * s.length) {
        throw DataFileError(atom_label(*atom) + ": base sphere centres at two heights (" +
                            std::to_string(first.position.y()) + " and " +
                            std::to_string(atom->position.y()) +
                            " m); chuteflow's base centres lie in one plane");
      }
    }
    scene.base.diameter = first.diameter / s.length;
    base_height = first.position.y() / s.length;
  }
  // The neighbour list's reach follows the largest diameter the scene allows: cover the file's.
  double largest_deviation = 0.0;
  for (const DataAtom* atom : flowing) {
    largest_deviation = std::max(largest_deviation, std::fabs(atom->diameter / s.length - 1.0));
  }
  scene.polydispersity = std::max(scene.polydispersity, largest_deviation);
  scene.validate();

  State state;
  state.scene = scene;
  state.dt = resolve_time_step(scene);
  state.phase = Phase::kSettled;
  const Eigen::Vector3d origin(data.box.lo.x(), 0.0, data.box.lo.z());
  Particles& p = state.particles;
  for (const DataAtom* atom : flowing) {
    if (std::fabs(atom->density / s.density - 1.0) > kDensityAgreement) {
      throw DataFileError(atom_label(*atom) + ": density " + std::to_string(atom->density) +
                          " kg/m^3, the scene's reference.density_kg_m3 is " +
                          std::to_string(s.density));
    }
    if (atom->image[1] != 0) {
      throw DataFileError(atom_label(*atom) + ": a y image flag; y is not periodic");
    }
    const double diameter = atom->diameter / s.length;
    Eigen::Vector3d x = (atom->position - origin) / s.length;
    x.x() += atom->image[0] * scene.box_x;
    x.y() -= base_height;
    x.z() += atom->image[2] * scene.box_z;
    p.id.push_back(static_cast<std::int32_t>(p.id.size()));
    p.position.push_back(x);
    p.velocity.push_back(atom->velocity / s.speed);
    p.angular_velocity.push_back(atom->angular_velocity * s.time);
    p.force.push_back(Eigen::Vector3d::Zero());
    p.torque.push_back(Eigen::Vector3d::Zero());
    p.radius.push_back(0.5 * diameter);
    p.mass.push_back(diameter * diameter * diameter);
  }
  if (base.empty()) {
    state.base_position = make_base(scene);
  } else {
    for (const DataAtom* atom : base) {
      Eigen::Vector3d b = (atom->position - origin) / s.length;
      b.y() = 0.0;
      state.base_position.push_back(b);
    }
  }
  state.base_radius = 0.5 * scene.base.diameter;
  state.layer_height = surface_height(p, scene.box_x, scene.box_z);
  return state;
}

std::string format_state_vtk(const State& state) {
  const Particles& p = state.particles;
  const std::size_t flowing = p.size();
  const std::size_t total = flowing + state.base_position.size();
  std::vector<std::size_t> by_id(flowing);
  for (std::size_t k = 0; k < flowing; ++k) by_id[static_cast<std::size_t>(p.id[k])] = k;
  std::string out;
  out.reserve(400 + total * 200);
  auto number = [&out](double value) { append_number(out, value); };
  auto vector = [&](const Eigen::Vector3d& v) {
    number(v.x());
    out += ' ';
    number(v.y());
    out += ' ';
    number(v.z());
    out += '\n';
  };
  // Per sphere in file order: flowing by id, then the base.
  auto each = [&](auto&& flowing_value, auto&& base_value) {
    for (const std::size_t k : by_id) flowing_value(k);
    for (std::size_t b = 0; b < state.base_position.size(); ++b) base_value(b);
  };
  const std::string n = std::to_string(total);
  out += "# vtk DataFile Version 3.0\nchuteflow state, units of docs/units.md\nASCII\n"
         "DATASET POLYDATA\nFIELD FieldData 1\nTIME 1 1 double\n";
  number(state.time());
  out += "\nPOINTS " + n + " double\n";
  each([&](std::size_t k) { vector(wrapped(p.position[k], state.scene.box_x, state.scene.box_z)); },
       [&](std::size_t b) { vector(state.base_position[b]); });
  out += "VERTICES " + n + ' ' + std::to_string(2 * total) + '\n';
  for (std::size_t k = 0; k < total; ++k) out += "1 " + std::to_string(k) + '\n';
  out += "POINT_DATA " + n + "\nSCALARS id int 1\nLOOKUP_TABLE default\n";
  for (std::size_t k = 0; k < total; ++k) out += std::to_string(k + 1) + '\n';
  out += "SCALARS type int 1\nLOOKUP_TABLE default\n";
  each([&](std::size_t) { out += std::to_string(kFlowingType) + '\n'; },
       [&](std::size_t) { out += std::to_string(kBaseType) + '\n'; });
  out += "SCALARS diameter double 1\nLOOKUP_TABLE default\n";
  each([&](std::size_t k) { number(2.0 * p.radius[k]); out += '\n'; },
       [&](std::size_t) { number(2.0 * state.base_radius); out += '\n'; });
  out += "VECTORS velocity double\n";
  each([&](std::size_t k) { vector(p.velocity[k]); },
       [&](std::size_t) { vector(Eigen::Vector3d::Zero()); });
  out += "VECTORS angular_velocity double\n";
  each([&](std::size_t k) { vector(p.angular_velocity[k]); },
       [&](std::size_t) { vector(Eigen::Vector3d::Zero()); });
  return out;
}

}  // namespace chuteflow::dem::io
