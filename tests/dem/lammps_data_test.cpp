// LAMMPS/LIGGGHTS data files: the parser on the files LAMMPS and LIGGGHTS write, its errors,
// and the State round trip export -> import.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dem/errors.h"
#include "dem/io/lammps_data.h"
#include "dem/io/state_files.h"
#include "dem/rng.h"
#include "dem/drivers/settle.h"
#include "dem/presets.h"

namespace chuteflow::dem::io {
namespace {

using ::testing::HasSubstr;

// What `write_data` of LIGGGHTS 3.8 wrote for atom_style granular (two of its atoms), with the
// image flags and 17-digit numbers it uses; LAMMPS writes "Atoms # sphere" and shorter numbers.
constexpr const char* kLiggghtsFile =
    "LAMMPS data file via write_data, version Version LIGGGHTS-PUBLIC 3.8.0, timestep = 0\n"
    "\n"
    "2 atoms\n"
    "2 atom types\n"
    "\n"
    "0.0000000000000000e+00 4.0000000000000001e-03 xlo xhi\n"
    "-1.5000000000000000e-03 4.3779999999999999e-02 ylo yhi\n"
    "0.0000000000000000e+00 4.0000000000000001e-03 zlo zhi\n"
    "\n"
    "Atoms\n"
    "\n"
    "1 1 9.6343642439999998e-04 2.5000000000000000e+03 6.8308291070000001e-04 "
    "1.5750000000000000e-03 6.7913001739999996e-04 0 0 0\n"
    "2 2 2.0000000000000000e-03 2.5000000000000000e+09 1.0000000000000000e-03 "
    "0.0000000000000000e+00 1.0000000000000000e-03 -1 0 2\n"
    "\n"
    "Velocities\n"
    "\n"
    "2 0 0 0 0 0 0\n"
    "1 1.0000000000000000e-02 -2.0000000000000000e-02 2.9999999999999999e-02 1 2 3\n";

TEST(LammpsData, ReadsLiggghtsWriteData) {
  const LammpsData data = parse_lammps_data(kLiggghtsFile);
  EXPECT_EQ(data.atom_types, 2);
  EXPECT_DOUBLE_EQ(data.box.hi.x(), 4.0e-3);
  EXPECT_DOUBLE_EQ(data.box.lo.y(), -1.5e-3);
  ASSERT_EQ(data.atoms.size(), 2u);
  const DataAtom& a = data.atoms[0];
  EXPECT_EQ(a.id, 1);
  EXPECT_EQ(a.type, 1);
  EXPECT_DOUBLE_EQ(a.diameter, 9.6343642439999998e-04);
  EXPECT_DOUBLE_EQ(a.position.z(), 6.7913001739999996e-04);
  EXPECT_DOUBLE_EQ(a.velocity.y(), -2.0e-2);  // matched by id: its line comes second
  EXPECT_DOUBLE_EQ(a.angular_velocity.z(), 3.0);
  EXPECT_EQ(data.atoms[1].image, (std::array<int, 3>{-1, 0, 2}));
}

TEST(LammpsData, FormatReadsBackExactly) {
  LammpsData data = parse_lammps_data(kLiggghtsFile);
  data.atoms[0].position.x() = 0.1 + 0.2;  // a double with no short decimal form
  const LammpsData again = parse_lammps_data(format_lammps_data(data));
  ASSERT_EQ(again.atoms.size(), 2u);
  EXPECT_EQ(again.atoms[0].position.x(), data.atoms[0].position.x());  // bit for bit
  EXPECT_EQ(again.atoms[1].image, data.atoms[1].image);
  EXPECT_EQ(again.atoms[0].angular_velocity, data.atoms[0].angular_velocity);
  EXPECT_EQ(again.box.hi, data.box.hi);
}

/// The message of the DataFileError that parsing `text` throws.
std::string parse_error(const std::string& text) {
  try {
    parse_lammps_data(text);
  } catch (const DataFileError& error) {
    return error.what();
  }
  return "no error";
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(LammpsData, BadFilesNameTheLine) {
  const std::string good = kLiggghtsFile;
  EXPECT_THAT(parse_error(with(good, "Velocities", "Masses")),
              HasSubstr("line 15: unsupported section 'Masses'"));
  EXPECT_THAT(parse_error(with(good, "2 atoms", "3 atoms")),
              HasSubstr("section Velocities starts after 2 of 3 Atoms lines"));
  EXPECT_THAT(parse_error(with(good, "\n2 2 2.0", "\n1 2 2.0")),
              HasSubstr("line 13: atom id 1 appears twice"));
  EXPECT_THAT(parse_error(with(good, "\n2 2 2.0", "\n2 3 2.0")),
              HasSubstr("line 13: atom type 3 outside 1..2"));
  EXPECT_THAT(parse_error(with(good, "2.5000000000000000e+03", "2.5e+03x")),
              HasSubstr("line 12: density '2.5e+03x' is not a number"));
  EXPECT_THAT(parse_error(with(good, "\n2 0 0 0 0 0 0", "\n7 0 0 0 0 0 0")),
              HasSubstr("line 17: velocity of unknown atom id 7"));
  EXPECT_THAT(parse_error(with(good, "2 atom types\n", "2 atom types\n0 0 0 xy xz yz\n")),
              HasSubstr("line 5: triclinic boxes"));
  EXPECT_THAT(parse_error(with(good, "Atoms", "Atoms # full")), HasSubstr("atom style 'full'"));
  EXPECT_THAT(parse_error(with(good, " 0 0 0\n", " 0 0\n")),
              HasSubstr("line 12: an atom has 7 values"));
  EXPECT_THAT(parse_error(with(good, "\n-1.5000000000000000e-03", "\n5e-02")),
              HasSubstr("line 7: yhi must exceed ylo"));
  EXPECT_THAT(parse_error(with(good, "2 atoms\n", "")), HasSubstr("no \"N atoms\" line"));
}

TEST(LammpsData, DumpCustomHasTheColumnsAndMass) {
  const std::string dump = format_dump_custom(parse_lammps_data(kLiggghtsFile), 42);
  EXPECT_THAT(dump, HasSubstr("ITEM: TIMESTEP\n42\nITEM: NUMBER OF ATOMS\n2\n"));
  EXPECT_THAT(dump, HasSubstr("ITEM: ATOMS id type diameter mass x y z vx vy vz omegax omegay "
                              "omegaz\n1 1 0.0009634364244 "));
  // mass = rho pi D^3 / 6 of the base sphere: 2.5e9 kg/m^3 * pi/6 * (2 mm)^3 = 10.4719755 kg
  EXPECT_THAT(dump, HasSubstr("\n2 2 0.002 10.47197551196"));
}

/// A small bed in motion: particles on the insertion lattice, some pushed across the periodic
/// boundaries (as between two list builds), with random velocities and spins.
State moving_bed() {
  SceneConfig scene = paper_scene(6.0, 150);
  State state = insert_particles(scene);
  PortableRng rng(5);
  for (std::size_t k = 0; k < state.particles.size(); ++k) {
    state.particles.velocity[k] =
        Eigen::Vector3d(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    state.particles.angular_velocity[k] =
        Eigen::Vector3d(rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(-9, 9));
  }
  state.particles.position[0].x() = -0.1;
  state.particles.position[1].z() = scene.box_z + 0.12;
  return state;
}

TEST(StateFiles, ExportThenImportKeepsTheParticles) {
  const State state = moving_bed();
  const std::string text = format_lammps_data(to_lammps_data(state));
  const State back = state_from_lammps_data(parse_lammps_data(text), state.scene);
  const Particles& p = state.particles;
  const Particles& q = back.particles;
  ASSERT_EQ(q.size(), p.size());
  EXPECT_EQ(back.scene.box_x, state.scene.box_x);
  EXPECT_EQ(back.scene.particle_count, state.scene.particle_count);
  EXPECT_EQ(back.dt, state.dt);
  // The file holds SI doubles exactly (shortest round-trip digits); going to SI and back is a
  // multiplication and a division by the scale, a few ulp: 1e-14 relative to a value of order
  // the box or the speeds. The wrap into the box and the image flag add one rounding of box_x.
  constexpr double kTolerance = 1.0e-13;
  for (std::size_t k = 0; k < p.size(); ++k) {
    ASSERT_EQ(q.id[k], p.id[k]);  // insert_particles numbers them in order, as the import
    EXPECT_LT((q.position[k] - p.position[k]).norm(), kTolerance) << k;
    EXPECT_LT((q.velocity[k] - p.velocity[k]).norm(), kTolerance) << k;
    EXPECT_LT((q.angular_velocity[k] - p.angular_velocity[k]).norm(), kTolerance) << k;
    EXPECT_NEAR(q.radius[k], p.radius[k], 1.0e-15);
    EXPECT_NEAR(q.mass[k], p.mass[k], 1.0e-14);
  }
  EXPECT_LT(q.position[0].x(), 0.0);  // the image flag brings it back outside the box
  ASSERT_EQ(back.base_position.size(), state.base_position.size());
  for (std::size_t b = 0; b < state.base_position.size(); ++b) {
    EXPECT_LT((back.base_position[b] - state.base_position[b]).norm(), kTolerance);
  }
  EXPECT_EQ(back.base_radius, state.base_radius);
}

TEST(StateFiles, ImportMovesTheBaseToZeroAndWidensThePolydispersity) {
  State state = moving_bed();
  LammpsData data = to_lammps_data(state);
  const double d = state.scene.reference.diameter_m;
  for (DataAtom& atom : data.atoms) atom.position.y() += 0.25 * d;
  data.atoms.front().diameter = 1.2 * d;
  data.atoms.front().density = state.scene.reference.density_kg_m3;
  const State back = state_from_lammps_data(data, state.scene);
  EXPECT_NEAR(back.particles.position[5].y(), state.particles.position[5].y(), 1.0e-13);
  EXPECT_NEAR(back.scene.polydispersity, 0.2, 1.0e-12);
  EXPECT_NEAR(back.particles.mass[0], 1.2 * 1.2 * 1.2, 1.0e-12);
}

std::string import_error(const LammpsData& data, const SceneConfig& scene) {
  try {
    state_from_lammps_data(data, scene);
  } catch (const DataFileError& error) {
    return error.what();
  }
  return "no error";
}

TEST(StateFiles, ImportRefusesWhatTheEngineCannotHold) {
  const State state = moving_bed();
  const LammpsData good = to_lammps_data(state);
  LammpsData data = good;
  data.atoms[3].density *= 1.01;
  EXPECT_THAT(import_error(data, state.scene), HasSubstr("atom 4 (type 1): density 2525"));
  data = good;
  data.atoms.back().diameter *= 1.5;
  EXPECT_THAT(import_error(data, state.scene), HasSubstr("base spheres of two diameters"));
  data = good;
  data.atoms.back().position.y() += 1.0e-4;
  EXPECT_THAT(import_error(data, state.scene), HasSubstr("base sphere centres at two heights"));
  data = good;
  data.atoms[2].type = 3;
  data.atom_types = 3;
  EXPECT_THAT(import_error(data, state.scene), HasSubstr("atom 3 (type 3): chuteflow reads"));
  data = good;
  data.box.hi.x() *= 1.1;  // 6.6 d: not a whole number of 2 d base spheres
  EXPECT_THROW(state_from_lammps_data(data, state.scene), ConfigError);
}

TEST(StateFiles, VtkListsEverySphereWithItsId) {
  const State state = moving_bed();
  const std::string vtk = format_state_vtk(state);
  const std::size_t total = state.particles.size() + state.base_position.size();
  EXPECT_THAT(vtk, HasSubstr("POINTS " + std::to_string(total) + " double\n"));
  EXPECT_THAT(vtk, HasSubstr("SCALARS id int 1\nLOOKUP_TABLE default\n1\n2\n"));
  EXPECT_THAT(vtk, HasSubstr("\n" + std::to_string(total) + "\nSCALARS type int 1\n"));
  std::string types = "\n1\n";  // the last flowing sphere, then the base
  for (std::size_t b = 0; b < state.base_position.size(); ++b) types += "2\n";
  EXPECT_THAT(vtk, HasSubstr(types + "SCALARS diameter"));
}

}  // namespace
}  // namespace chuteflow::dem::io
