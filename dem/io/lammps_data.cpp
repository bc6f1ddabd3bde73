#include "dem/io/lammps_data.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <unordered_map>

namespace chuteflow::dem::io {

namespace {

struct Line {
  std::size_t number = 0;  // 1-based, for messages
  std::vector<std::string_view> tokens;
  std::string_view comment;  // after '#', trimmed
};

std::string_view trim(std::string_view s) {
  const std::size_t first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const std::size_t last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

Line tokenize(std::string_view text, std::size_t number) {
  Line line;
  line.number = number;
  const std::size_t hash = text.find('#');
  if (hash != std::string_view::npos) {
    line.comment = trim(text.substr(hash + 1));
    text = text.substr(0, hash);
  }
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t begin = text.find_first_not_of(" \t\r", at);
    if (begin == std::string_view::npos) break;
    const std::size_t end = std::min(text.find_first_of(" \t\r", begin), text.size());
    line.tokens.push_back(text.substr(begin, end - begin));
    at = end;
  }
  return line;
}

[[noreturn]] void fail(const Line& line, const std::string& what) {
  throw DataFileError("data file line " + std::to_string(line.number) + ": " + what);
}

template <typename Number>
Number parse_number(const Line& line, std::size_t index, const char* name) {
  const std::string_view token = line.tokens.at(index);
  Number value{};
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) {
    fail(line, std::string(name) + " '" + std::string(token) + "' is not a number");
  }
  if constexpr (std::is_floating_point_v<Number>) {
    if (!std::isfinite(value)) fail(line, std::string(name) + " is not finite");
  }
  return value;
}

Eigen::Vector3d parse_vector(const Line& line, std::size_t first, const char* name) {
  return {parse_number<double>(line, first, name), parse_number<double>(line, first + 1, name),
          parse_number<double>(line, first + 2, name)};
}

bool is_section_keyword(const Line& line) {
  return !line.tokens.empty() && std::isupper(static_cast<unsigned char>(line.tokens[0][0]));
}

struct Header {
  std::optional<std::int64_t> atoms;
  std::optional<int> atom_types;
  std::array<std::optional<std::array<double, 2>>, 3> bounds;
};

void read_header_line(const Line& line, Header& header) {
  const std::vector<std::string_view>& t = line.tokens;
  if (t.size() == 2 && t[1] == "atoms") {
    header.atoms = parse_number<std::int64_t>(line, 0, "atom count");
    if (*header.atoms < 0) fail(line, "a negative atom count");
    return;
  }
  if (t.size() == 3 && t[1] == "atom" && t[2] == "types") {
    header.atom_types = parse_number<int>(line, 0, "atom type count");
    if (*header.atom_types < 1) fail(line, "the atom type count must be at least 1");
    return;
  }
  if (t.size() == 6 && t[3] == "xy") fail(line, "triclinic boxes (xy xz yz) are not supported");
  static constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const std::string axis_name(kAxes[axis]);
    if (t.size() == 4 && t[2] == axis_name + "lo" && t[3] == axis_name + "hi") {
      const double lo = parse_number<double>(line, 0, "box bound");
      const double hi = parse_number<double>(line, 1, "box bound");
      if (!(hi > lo)) fail(line, axis_name + "hi must exceed " + axis_name + "lo");
      header.bounds[axis] = std::array<double, 2>{lo, hi};
      return;
    }
  }
  fail(line, "unsupported header line (granular data files have atoms, atom types and the box)");
}

/// The non-blank lines of a section of `count` entries after its keyword line at `at`.
std::vector<Line> section_body(const std::vector<Line>& lines, std::size_t& at,
                               std::int64_t count) {
  const Line& keyword = lines[at++];
  std::vector<Line> body;
  while (static_cast<std::int64_t>(body.size()) < count) {
    if (at == lines.size()) {
      fail(keyword, std::string(keyword.tokens[0]) + " ends after " +
                        std::to_string(body.size()) + " of " + std::to_string(count) + " lines");
    }
    const Line& line = lines[at++];
    if (line.tokens.empty()) continue;
    if (is_section_keyword(line)) {
      fail(line, "section " + std::string(line.tokens[0]) + " starts after " +
                     std::to_string(body.size()) + " of " + std::to_string(count) + " " +
                     std::string(keyword.tokens[0]) + " lines");
    }
    body.push_back(line);
  }
  return body;
}

DataAtom read_atom(const Line& line, int atom_types) {
  if (line.tokens.size() != 7 && line.tokens.size() != 10) {
    fail(line, "an atom has 7 values (id type diameter density x y z) or 10 with image flags, "
               "not " + std::to_string(line.tokens.size()));
  }
  DataAtom atom;
  atom.id = parse_number<std::int64_t>(line, 0, "atom id");
  if (atom.id < 1) fail(line, "atom ids start at 1");
  atom.type = parse_number<int>(line, 1, "atom type");
  if (atom.type < 1 || atom.type > atom_types) {
    fail(line, "atom type " + std::to_string(atom.type) + " outside 1.." +
                   std::to_string(atom_types));
  }
  atom.diameter = parse_number<double>(line, 2, "diameter");
  atom.density = parse_number<double>(line, 3, "density");
  if (!(atom.diameter > 0.0)) fail(line, "the diameter must be positive");
  if (!(atom.density > 0.0)) fail(line, "the density must be positive");
  atom.position = parse_vector(line, 4, "position");
  if (line.tokens.size() == 10) {
    for (std::size_t k = 0; k < 3; ++k) atom.image[k] = parse_number<int>(line, 7 + k, "image flag");
  }
  return atom;
}

void append_vector(std::string& out, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    append_number(out, v[k]);
  }
}

void append_bounds(std::string& out, const DataBox& box) {
  static constexpr std::array<const char*, 3> kAxes{"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    append_number(out, box.lo[k]);
    out += ' ';
    append_number(out, box.hi[k]);
    out += ' ';
    out += kAxes[static_cast<std::size_t>(k)];
    out += "lo ";
    out += kAxes[static_cast<std::size_t>(k)];
    out += "hi\n";
  }
}

}  // namespace

void append_number(std::string& out, double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

LammpsData parse_lammps_data(std::string_view text) {
  std::vector<Line> lines;
  for (std::size_t begin = 0, number = 1; begin <= text.size(); ++number) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    lines.push_back(tokenize(text.substr(begin, end - begin), number));
    if (number == 1) lines.back().tokens.clear();  // the title line is free text
    begin = end + 1;
  }
  LammpsData data;
  data.title = std::string(trim(text.substr(0, text.find('\n'))));

  Header header;
  std::size_t at = 1;
  for (; at < lines.size() && !is_section_keyword(lines[at]); ++at) {
    if (!lines[at].tokens.empty()) read_header_line(lines[at], header);
  }
  const Line end_of_header = at < lines.size() ? lines[at] : Line{lines.size(), {}, {}};
  if (!header.atoms) fail(end_of_header, "the header has no \"N atoms\" line");
  for (std::size_t axis = 0; axis < 3; ++axis) {
    if (!header.bounds[axis]) {
      fail(end_of_header, std::string("the header has no ") + "xyz"[axis] + "lo " + "xyz"[axis] +
                              "hi line");
    }
    data.box.lo[static_cast<Eigen::Index>(axis)] = (*header.bounds[axis])[0];
    data.box.hi[static_cast<Eigen::Index>(axis)] = (*header.bounds[axis])[1];
  }
  data.atom_types = header.atom_types.value_or(1);

  std::unordered_map<std::int64_t, std::size_t> index_of;
  bool have_atoms = false;
  bool have_velocities = false;
  while (at < lines.size()) {
    const Line& keyword = lines[at];
    if (keyword.tokens.empty()) {
      ++at;
      continue;
    }
    if (keyword.tokens.size() == 1 && keyword.tokens[0] == "Atoms") {
      if (have_atoms) fail(keyword, "a second Atoms section");
      if (!keyword.comment.empty() && keyword.comment != "sphere" &&
          keyword.comment != "granular") {
        fail(keyword, "atom style '" + std::string(keyword.comment) +
                          "': only sphere (LAMMPS) or granular (LIGGGHTS) is read");
      }
      have_atoms = true;
      for (const Line& line : section_body(lines, at, *header.atoms)) {
        DataAtom atom = read_atom(line, data.atom_types);
        if (!index_of.emplace(atom.id, data.atoms.size()).second) {
          fail(line, "atom id " + std::to_string(atom.id) + " appears twice");
        }
        data.atoms.push_back(atom);
      }
    } else if (keyword.tokens.size() == 1 && keyword.tokens[0] == "Velocities") {
      if (!have_atoms) fail(keyword, "Velocities before Atoms");
      if (have_velocities) fail(keyword, "a second Velocities section");
      have_velocities = true;
      for (const Line& line : section_body(lines, at, *header.atoms)) {
        if (line.tokens.size() != 7) {
          fail(line, "a velocity line has 7 values (id vx vy vz wx wy wz), not " +
                         std::to_string(line.tokens.size()));
        }
        const std::int64_t id = parse_number<std::int64_t>(line, 0, "atom id");
        const auto found = index_of.find(id);
        if (found == index_of.end()) fail(line, "velocity of unknown atom id " + std::to_string(id));
        data.atoms[found->second].velocity = parse_vector(line, 1, "velocity");
        data.atoms[found->second].angular_velocity = parse_vector(line, 4, "angular velocity");
      }
    } else {
      fail(keyword, "unsupported section '" + std::string(keyword.tokens[0]) +
                        "' (a granular data file has Atoms and Velocities)");
    }
  }
  if (!have_atoms && *header.atoms > 0) fail(end_of_header, "no Atoms section");
  return data;
}

std::string format_lammps_data(const LammpsData& data) {
  std::string out;
  out.reserve(200 + data.atoms.size() * 260);
  out += data.title.empty() ? std::string("chuteflow state") : data.title;
  out += "\n\n" + std::to_string(data.atoms.size()) + " atoms\n" +
         std::to_string(data.atom_types) + " atom types\n\n";
  append_bounds(out, data.box);
  out += "\nAtoms # sphere\n\n";
  for (const DataAtom& a : data.atoms) {
    out += std::to_string(a.id) + ' ' + std::to_string(a.type) + ' ';
    append_number(out, a.diameter);
    out += ' ';
    append_number(out, a.density);
    append_vector(out, a.position);
    for (const int image : a.image) out += ' ' + std::to_string(image);
    out += '\n';
  }
  out += "\nVelocities\n\n";
  for (const DataAtom& a : data.atoms) {
    out += std::to_string(a.id);
    append_vector(out, a.velocity);
    append_vector(out, a.angular_velocity);
    out += '\n';
  }
  return out;
}

std::string format_dump_custom(const LammpsData& data, std::int64_t timestep) {
  std::string out;
  out.reserve(200 + data.atoms.size() * 300);
  out += "ITEM: TIMESTEP\n" + std::to_string(timestep) + "\nITEM: NUMBER OF ATOMS\n" +
         std::to_string(data.atoms.size()) + "\nITEM: BOX BOUNDS pp fm pp\n";
  for (int k = 0; k < 3; ++k) {
    append_number(out, data.box.lo[k]);
    out += ' ';
    append_number(out, data.box.hi[k]);
    out += '\n';
  }
  out += "ITEM: ATOMS id type diameter mass x y z vx vy vz omegax omegay omegaz\n";
  for (const DataAtom& a : data.atoms) {
    out += std::to_string(a.id) + ' ' + std::to_string(a.type) + ' ';
    append_number(out, a.diameter);
    out += ' ';
    append_number(out, a.density * std::numbers::pi / 6.0 * a.diameter * a.diameter * a.diameter);
    append_vector(out, a.position);
    append_vector(out, a.velocity);
    append_vector(out, a.angular_velocity);
    out += '\n';
  }
  return out;
}

}  // namespace chuteflow::dem::io
