#include "pipeline/report/vtk_writer.h"

#include "pipeline/report/errors.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <utility>

namespace chuteflow::pipeline::report {
namespace {

constexpr const char* kHeader = "# vtk DataFile Version 3.0";

void write_vectors(std::ostream& out, const char* name, const std::vector<Eigen::Vector3d>& v) {
  out << "VECTORS " << name << " double\n";
  for (const auto& x : v) out << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
}

template <typename T>
void write_scalars(std::ostream& out, const char* name, const std::vector<T>& v) {
  const char* type = std::is_integral_v<T> ? "int" : "double";
  out << "SCALARS " << name << ' ' << type << " 1\nLOOKUP_TABLE default\n";
  for (T x : v) out << x << '\n';
}

// Reads the fixed layout that write_vtk_snapshot produces, token by token: the VTK library that
// would read it cannot be installed beside Debian's ParaView (python3-vtk9 conflicts), and the
// layout is ours, so a strict reader of exactly that layout is all a round trip needs.
class SnapshotReader {
 public:
  SnapshotReader(std::istream& in, std::filesystem::path path) : in_(in), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ReportIoError(path_.string() + ": " + what);
  }

  void expect(const std::string& token) {
    std::string got;
    if (!(in_ >> got) || got != token) fail("expected '" + token + "', found '" + got + "'");
  }

  std::size_t read_count() {
    long long n = -1;
    if (!(in_ >> n) || n < 0) fail("expected a non-negative count");
    return static_cast<std::size_t>(n);
  }

  double read_number() {
    double x = 0.0;
    if (!(in_ >> x)) fail("expected a number");
    return x;
  }

  std::vector<Eigen::Vector3d> read_vectors(std::size_t n) {
    std::vector<Eigen::Vector3d> v(n);
    for (auto& x : v) {
      for (int k = 0; k < 3; ++k) x[k] = read_number();
    }
    return v;
  }

  std::vector<double> read_scalars(std::size_t n) {
    std::vector<double> v(n);
    for (auto& x : v) x = read_number();
    return v;
  }

  std::vector<Eigen::Vector3d> read_named_vectors(const std::string& name, std::size_t n) {
    expect("VECTORS");
    expect(name);
    expect("double");
    return read_vectors(n);
  }

  std::vector<double> read_named_scalars(const std::string& name, std::size_t n,
                                         const char* type = "double") {
    expect("SCALARS");
    expect(name);
    expect(type);
    expect("1");
    expect("LOOKUP_TABLE");
    expect("default");
    return read_scalars(n);
  }

 private:
  std::istream& in_;
  std::filesystem::path path_;
};

}  // namespace

void VtkSnapshotOptions::validate() const {
  if (precision < 1 || precision > 17) {
    throw ReportConfigError("vtk.precision = " + std::to_string(precision) +
                            ": must satisfy 1 <= precision <= 17");
  }
}

std::vector<double> contact_force_magnitude(const dem::ParticleFrame& frame) {
  std::vector<Eigen::Vector3d> net(frame.position.size(), Eigen::Vector3d::Zero());
  const auto n = static_cast<std::int32_t>(net.size());
  for (const auto& c : frame.contacts) {
    if (c.i >= 0 && c.i < n) net[static_cast<std::size_t>(c.i)] += c.force_on_i;
    if (c.partner >= 0 && c.partner < n) net[static_cast<std::size_t>(c.partner)] -= c.force_on_i;
  }
  std::vector<double> magnitude(net.size());
  for (std::size_t k = 0; k < net.size(); ++k) magnitude[k] = net[k].norm();
  return magnitude;
}

std::vector<double> base_force_magnitude(const dem::ParticleFrame& frame, const VtkBase& base) {
  std::vector<Eigen::Vector3d> net(base.centres.size(), Eigen::Vector3d::Zero());
  if (net.empty()) return {};
  const auto n = static_cast<std::int32_t>(frame.position.size());
  const auto periodic = [](double delta, double length) {
    return length > 0.0 ? delta - length * std::round(delta / length) : delta;
  };
  for (const auto& c : frame.contacts) {
    if (c.partner >= 0 || c.i < 0 || c.i >= n) continue;
    const Eigen::Vector3d partner = frame.position[static_cast<std::size_t>(c.i)] - c.branch;
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < base.centres.size(); ++b) {
      Eigen::Vector3d d = partner - base.centres[b];
      d.x() = periodic(d.x(), frame.box_x);
      d.z() = periodic(d.z(), frame.box_z);
      if (d.squaredNorm() < best) {
        best = d.squaredNorm();
        nearest = b;
      }
    }
    net[nearest] -= c.force_on_i;
  }
  std::vector<double> magnitude(net.size());
  for (std::size_t b = 0; b < net.size(); ++b) magnitude[b] = net[b].norm();
  return magnitude;
}

void write_vtk_snapshot(const dem::ParticleFrame& frame, const std::filesystem::path& path,
                        const VtkSnapshotOptions& options, const VtkBase& base) {
  options.validate();
  const std::size_t n = frame.position.size();
  if (frame.velocity.size() != n || frame.angular_velocity.size() != n ||
      frame.radius.size() != n) {
    throw ReportIoError(path.string() +
                        ": frame arrays differ in length (position, velocity, angular_velocity, "
                        "radius must all have one entry per particle)");
  }
  const std::size_t points = n + base.centres.size();
  std::vector<std::int64_t> id(points);
  std::vector<int> is_base(points, 0);
  std::vector<double> diameter(points, 2.0 * base.radius);
  std::vector<Eigen::Vector3d> velocity(frame.velocity), spin(frame.angular_velocity);
  velocity.resize(points, Eigen::Vector3d::Zero());
  spin.resize(points, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    id[k] = static_cast<std::int64_t>(k);  // frames are in id order (dem::make_frame)
    diameter[k] = 2.0 * frame.radius[k];
  }
  for (std::size_t b = 0; b < base.centres.size(); ++b) {
    id[n + b] = -1 - static_cast<std::int64_t>(b);
    is_base[n + b] = 1;
  }
  std::vector<double> force = contact_force_magnitude(frame);
  const std::vector<double> base_force = base_force_magnitude(frame, base);
  force.insert(force.end(), base_force.begin(), base_force.end());

  std::ostringstream out;
  out << std::setprecision(options.precision);
  out << kHeader << '\n'
      << "chuteflow particles, theta_rad " << frame.theta_rad << ", box " << frame.box_x << " x "
      << frame.box_z << '\n'
      << "ASCII\nDATASET POLYDATA\n"
      << "FIELD FieldData 1\nTIME 1 1 double\n"
      << frame.time << '\n';
  out << "POINTS " << points << " double\n";
  for (const auto& x : frame.position) out << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  for (const auto& x : base.centres) out << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  out << "VERTICES " << points << ' ' << 2 * points << '\n';
  for (std::size_t k = 0; k < points; ++k) out << "1 " << k << '\n';
  out << "POINT_DATA " << points << '\n';
  write_scalars(out, "id", id);
  write_scalars(out, "base", is_base);
  write_vectors(out, "velocity", velocity);
  write_vectors(out, "angular_velocity", spin);
  write_scalars(out, "diameter", diameter);
  write_scalars(out, "contact_force_magnitude", force);

  std::ofstream file(path, std::ios::binary);
  file << out.str();
  if (!file) throw ReportIoError(path.string() + ": cannot write VTK snapshot");
}

VtkSnapshot read_vtk_snapshot(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) throw ReportIoError(path.string() + ": cannot open VTK snapshot");
  std::string line;
  std::getline(file, line);
  if (line != kHeader) throw ReportIoError(path.string() + ": not a legacy VTK 3.0 file");
  std::getline(file, line);  // free-text title

  SnapshotReader reader(file, path);
  VtkSnapshot snapshot;
  reader.expect("ASCII");
  reader.expect("DATASET");
  reader.expect("POLYDATA");
  reader.expect("FIELD");
  reader.expect("FieldData");
  reader.expect("1");
  reader.expect("TIME");
  reader.expect("1");
  reader.expect("1");
  reader.expect("double");
  snapshot.time = reader.read_number();

  reader.expect("POINTS");
  const std::size_t n = reader.read_count();
  reader.expect("double");
  snapshot.position = reader.read_vectors(n);

  reader.expect("VERTICES");
  if (reader.read_count() != n || reader.read_count() != 2 * n) reader.fail("VERTICES sizes");
  for (std::size_t k = 0; k < n; ++k) {
    if (reader.read_count() != 1 || reader.read_count() != k) reader.fail("VERTICES entry");
  }
  reader.expect("POINT_DATA");
  if (reader.read_count() != n) reader.fail("POINT_DATA count differs from POINTS");
  for (double x : reader.read_named_scalars("id", n, "int")) {
    snapshot.id.push_back(static_cast<std::int64_t>(x));
  }
  for (double x : reader.read_named_scalars("base", n, "int")) {
    snapshot.base.push_back(static_cast<int>(x));
  }
  snapshot.velocity = reader.read_named_vectors("velocity", n);
  snapshot.angular_velocity = reader.read_named_vectors("angular_velocity", n);
  snapshot.diameter = reader.read_named_scalars("diameter", n);
  snapshot.contact_force_magnitude = reader.read_named_scalars("contact_force_magnitude", n);
  return snapshot;
}

void write_vtk_series_index(const std::filesystem::path& path,
                            const std::vector<VtkSeriesEntry>& entries) {
  nlohmann::json files = nlohmann::json::array();
  for (const auto& e : entries) files.push_back({{"name", e.file_name}, {"time", e.time}});
  const nlohmann::json index = {{"file-series-version", "1.0"}, {"files", files}};
  std::ofstream file(path);
  file << index.dump(2) << '\n';
  if (!file) throw ReportIoError(path.string() + ": cannot write VTK series index");
}

VtkSnapshotSeries::VtkSnapshotSeries(std::filesystem::path folder, std::string stem,
                                     VtkSnapshotOptions options, VtkBase base)
    : folder_(std::move(folder)), stem_(std::move(stem)), options_(options),
      base_(std::move(base)) {
  options_.validate();
  std::filesystem::create_directories(folder_);
}

void VtkSnapshotSeries::keep_until(double time) {
  entries_.clear();
  std::ifstream file(index_path());
  if (!file) return;
  try {
    for (const nlohmann::json& entry : nlohmann::json::parse(file).at("files")) {
      const double t = entry.at("time").get<double>();
      if (t <= time) entries_.push_back({entry.at("name").get<std::string>(), t});
    }
  } catch (const nlohmann::json::exception& error) {
    throw ReportIoError(index_path().string() + ": not a VTK series index (" + error.what() + ")");
  }
}

std::filesystem::path VtkSnapshotSeries::index_path() const {
  return folder_ / (stem_ + ".vtk.series");
}

std::filesystem::path VtkSnapshotSeries::write(const dem::ParticleFrame& frame) {
  std::ostringstream name;
  name << stem_ << '_' << std::setw(6) << std::setfill('0') << entries_.size() << ".vtk";
  const auto path = folder_ / name.str();
  write_vtk_snapshot(frame, path, options_, base_);
  entries_.push_back({name.str(), frame.time});
  write_vtk_series_index(index_path(), entries_);
  return path;
}

}  // namespace chuteflow::pipeline::report
