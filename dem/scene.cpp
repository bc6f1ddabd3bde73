#include "dem/scene.h"

#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

#include "core/config_reader.h"
#include "dem/base.h"
#include "dem/errors.h"
#include "dem/units.h"

namespace chuteflow::dem {
namespace {

using nlohmann::json;

std::string format_value(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

[[noreturn]] void fail(std::string_view path, const std::string& value, std::string_view bound) {
  throw ConfigError(std::string(path) + " = " + value + ": " + std::string(bound));
}

void require(bool ok, std::string_view path, double value, std::string_view bound) {
  if (!ok) fail(path, format_value(value), bound);
}

// A row of base spheres must tile the period: squeezed to fit, the spheres overlap and make a
// smoother base; stretched, they open holes that small grains sink into. Either changes the
// flow (a 15d box of 2d spheres, spaced 1.875d, gave I 11 % below the 20d and 30d bases,
// docs/accuracy.md), so a period that is not a whole number of diameters is refused, with the
// nearest boxes and diameters that tile. Within 1 % the lattice only breathes.
void require_whole_base_rows(std::string_view path, double period, double diameter) {
  const double rows = period / diameter;
  const int whole = base_spheres_along(period, diameter);
  if (std::abs(period / whole - diameter) <= 0.01 * diameter) return;
  const double below = std::max(1.0, std::floor(rows));
  const double above = std::ceil(rows);
  fail(path, format_value(period),
       "must be a whole number of base spheres (" + format_value(rows) + " of diameter " +
           format_value(diameter) + "): use " + std::string(path) + " = " +
           format_value(below * diameter) + " or " + format_value(above * diameter) +
           ", or scene.base.diameter = " + format_value(period / above) + " or " +
           format_value(period / below));
}

constexpr std::array<std::pair<std::string_view, BaseLayout>, 3> kLayouts = {{
    {"square", BaseLayout::kSquare},
    {"hexagonal", BaseLayout::kHexagonal},
    {"disordered", BaseLayout::kDisordered},
}};

constexpr std::array<std::pair<std::string_view, contact::DampingModel>, 2> kDampingModels = {{
    {"calibrated", contact::DampingModel::kCalibrated},
    {"liggghts", contact::DampingModel::kLiggghts},
}};

}  // namespace

std::string_view to_string(BaseLayout layout) {
  return core::choice_name<BaseLayout>(layout, kLayouts);
}

std::string_view to_string(contact::DampingModel damping) {
  return core::choice_name<contact::DampingModel>(damping, kDampingModels);
}

contact::HertzMindlin::Params ContactConfig::law_params() const {
  contact::HertzMindlin::Params params{young_modulus, poisson_ratio, restitution, friction};
  params.damping = damping;
  params.rolling_friction = rolling_friction;
  return params;
}

std::int64_t SceneConfig::insertion_capacity() const {
  const double spacing = insertion.spacing * max_diameter();
  const auto per_row_x = static_cast<std::int64_t>(std::floor(box_x / spacing));
  const auto per_row_z = static_cast<std::int64_t>(std::floor(box_z / spacing));
  // The first layer's centres sit one spacing above the base spheres' tops.
  const double first = base.diameter / 2.0 + spacing;
  const double top_centre = insertion.height - spacing / 2.0;
  if (top_centre < first) return 0;
  const auto layers = static_cast<std::int64_t>(std::floor((top_centre - first) / spacing)) + 1;
  return per_row_x * per_row_z * layers;
}

void SceneConfig::validate() const {
  require(box_x > 0.0, "scene.box_x", box_x, "must be > 0");
  require(box_z > 0.0, "scene.box_z", box_z, "must be > 0");
  require(particle_count > 0, "scene.particle_count", static_cast<double>(particle_count),
          "must be > 0");
  require(particle_count <= std::int64_t{1} << 30, "scene.particle_count",
          static_cast<double>(particle_count), "must be <= 2^30");
  require(polydispersity >= 0.0 && polydispersity < 1.0, "scene.polydispersity", polydispersity,
          "must satisfy 0 <= p < 1 (diameters uniform in [1 - p, 1 + p])");
  require(base.diameter > 0.0, "scene.base.diameter", base.diameter, "must be > 0");

  require(contact.young_modulus > 0.0 &&
              contact.young_modulus <= reference.stress_from_Pa(kMaxYoungModulusPa),
          "scene.contact.young_modulus", contact.young_modulus,
          "must be > 0 (dimensionless) and at most 1e12 Pa in the reference units");
  require(contact.poisson_ratio >= 0.0 && contact.poisson_ratio < 0.5,
          "scene.contact.poisson_ratio", contact.poisson_ratio, "must satisfy 0 <= nu < 0.5");
  require(contact.restitution > 0.0 && contact.restitution <= 1.0, "scene.contact.restitution",
          contact.restitution, "must satisfy 0 < e_n <= 1");
  require(contact.friction >= 0.0 && contact.friction <= kMaxFriction, "scene.contact.friction",
          contact.friction, "must satisfy 0 <= mu <= 10");
  require(contact.rolling_friction >= 0.0 && contact.rolling_friction <= kMaxFriction,
          "scene.contact.rolling_friction", contact.rolling_friction,
          "must satisfy 0 <= mu_r <= 10");
  try {
    contact.law_params().validate();
  } catch (const std::invalid_argument& error) {
    throw ConfigError(std::string("scene.contact: ") + error.what());
  }

  require(reference.diameter_m > 0.0, "scene.reference.diameter_m", reference.diameter_m,
          "must be > 0");
  require(reference.density_kg_m3 > 0.0, "scene.reference.density_kg_m3",
          reference.density_kg_m3, "must be > 0");
  require(reference.gravity_m_s2 > 0.0, "scene.reference.gravity_m_s2", reference.gravity_m_s2,
          "must be > 0");

  if (time_step.dt) {
    require(*time_step.dt > 0.0 && std::isfinite(*time_step.dt), "scene.time_step.dt",
            *time_step.dt, "must be > 0");
  } else if (time_step.adaptive) {
    const AdaptiveTimeStep& rule = *time_step.adaptive;
    require(rule.steps_per_contact >= 30.0 && rule.steps_per_contact <= 1e4,
            "scene.time_step.adaptive.steps_per_contact", rule.steps_per_contact,
            "must satisfy 30 <= steps <= 1e4 (30 keeps e_n within 0.5 %)");
    require(rule.speed_margin >= 1.0 && rule.speed_margin <= 100.0,
            "scene.time_step.adaptive.speed_margin", rule.speed_margin,
            "must satisfy 1 <= margin <= 100");
    require(rule.interval > 0.0 && std::isfinite(rule.interval),
            "scene.time_step.adaptive.interval", rule.interval, "must be > 0");
  } else {
    require(time_step.dt_fraction > 0.0 && time_step.dt_fraction <= 1.0,
            "scene.time_step.dt_fraction", time_step.dt_fraction,
            "must satisfy 0 < dt / t_c <= 1");
  }
  require(neighbor.skin > 0.0 && neighbor.skin <= 5.0, "scene.neighbor.skin", neighbor.skin,
          "must satisfy 0 < skin <= 5");
  // The minimum image convention needs the box to be wider than twice the largest cut-off,
  // that of a particle against a base sphere.
  const double cutoff = max_diameter() / 2.0 + std::max(max_diameter(), base.diameter) / 2.0 +
                        neighbor.skin;
  require(box_x > 2.0 * cutoff, "scene.box_x", box_x,
          "must exceed twice the contact cut-off (" + format_value(2.0 * cutoff) + ")");
  require(box_z > 2.0 * cutoff, "scene.box_z", box_z,
          "must exceed twice the contact cut-off (" + format_value(2.0 * cutoff) + ")");
  if (base.layout == BaseLayout::kHexagonal) {
    require(box_z >= std::sqrt(3.0) * base.diameter, "scene.box_z", box_z,
            "must hold two hexagonal base rows (>= sqrt(3) base.diameter)");
  }
  if (base.layout != BaseLayout::kDisordered) {
    require_whole_base_rows("scene.box_x", box_x, base.diameter);
  }
  if (base.layout == BaseLayout::kSquare) {
    require_whole_base_rows("scene.box_z", box_z, base.diameter);
  }

  require(insertion.spacing >= 1.0 && insertion.spacing <= 3.0, "scene.insertion.spacing",
          insertion.spacing, "must satisfy 1 <= spacing <= 3 (units of the largest diameter)");
  require(insertion.height > 0.0, "scene.insertion.height", insertion.height, "must be > 0");
  const std::int64_t capacity = insertion_capacity();
  if (particle_count > capacity) {
    fail("scene.particle_count", std::to_string(particle_count),
         "does not fit in the insertion region (lattice capacity " + std::to_string(capacity) +
             " below scene.insertion.height = " + format_value(insertion.height) + ")");
  }
  // Above 1 m g d per grain a bed still falling would count as settled.
  require(settle.kinetic_energy_threshold > 0.0 && settle.kinetic_energy_threshold <= 1.0,
          "scene.settle.kinetic_energy_threshold", settle.kinetic_energy_threshold,
          "must satisfy 0 < threshold <= 1 (m g d per grain)");
  require(settle.max_time > 0.0 && settle.max_time <= kMaxDuration, "scene.settle.max_time",
          settle.max_time, "must satisfy 0 < max_time <= 1e6");
}

SceneConfig SceneConfig::from_json(const json& json_config) {
  SceneConfig config;
  core::ConfigReader root(json_config, "scene");
  config.box_x = root.number("box_x", std::nullopt);
  config.box_z = root.number("box_z", std::nullopt);
  config.particle_count = root.integer("particle_count", std::nullopt);
  config.polydispersity = root.number("polydispersity", config.polydispersity);
  config.seed = root.unsigned_integer("seed", config.seed);

  {
    core::ConfigReader base(root.object("base"), root.field_path("base"));
    config.base.diameter = base.number("diameter", config.base.diameter);
    config.base.layout = base.choice<BaseLayout>("layout", config.base.layout, kLayouts);
    base.reject_unknown();
  }
  {
    core::ConfigReader reference(root.object("reference"), root.field_path("reference"));
    config.reference.diameter_m = reference.number("diameter_m", config.reference.diameter_m);
    config.reference.density_kg_m3 =
        reference.number("density_kg_m3", config.reference.density_kg_m3);
    config.reference.gravity_m_s2 =
        reference.number("gravity_m_s2", config.reference.gravity_m_s2);
    reference.reject_unknown();
  }
  {
    core::ConfigReader contact(root.required("contact"), root.field_path("contact"));
    const bool dimensionless = contact.has("young_modulus");
    const bool pascal = contact.has("young_modulus_pa");
    if (dimensionless == pascal) {
      throw ConfigError(contact.field_path("young_modulus") +
                        ": give exactly one of young_modulus (dimensionless) and "
                        "young_modulus_pa");
    }
    if (dimensionless) {
      config.contact.young_modulus = contact.number("young_modulus", std::nullopt);
    } else {
      const double pa = contact.number("young_modulus_pa", std::nullopt);
      require(pa > 0.0 && pa <= kMaxYoungModulusPa, contact.field_path("young_modulus_pa"), pa,
              "must satisfy 0 < E <= 1e12 Pa (diamond: 1.2e12 Pa)");
      config.contact.young_modulus = config.reference.stress_from_Pa(pa);
    }
    config.contact.poisson_ratio = contact.number("poisson_ratio", config.contact.poisson_ratio);
    config.contact.restitution = contact.number("restitution", std::nullopt);
    config.contact.friction = contact.number("friction", std::nullopt);
    config.contact.damping =
        contact.choice<contact::DampingModel>("damping", config.contact.damping, kDampingModels);
    config.contact.rolling_friction =
        contact.number("rolling_friction", config.contact.rolling_friction);
    contact.reject_unknown();
  }
  {
    core::ConfigReader time_step(root.object("time_step"), root.field_path("time_step"));
    const int given = (time_step.has("dt") ? 1 : 0) + (time_step.has("dt_fraction") ? 1 : 0) +
                      (time_step.has("adaptive") ? 1 : 0);
    if (given > 1) {
      throw ConfigError(root.field_path("time_step") +
                        ": give one of dt, dt_fraction and adaptive, not several");
    }
    if (time_step.has("dt")) config.time_step.dt = time_step.number("dt", std::nullopt);
    config.time_step.dt_fraction = time_step.number("dt_fraction", config.time_step.dt_fraction);
    if (time_step.has("adaptive")) {
      core::ConfigReader adaptive(time_step.object("adaptive"), time_step.field_path("adaptive"));
      AdaptiveTimeStep rule;
      rule.steps_per_contact = adaptive.number("steps_per_contact", rule.steps_per_contact);
      rule.speed_margin = adaptive.number("speed_margin", rule.speed_margin);
      rule.interval = adaptive.number("interval", rule.interval);
      adaptive.reject_unknown();
      config.time_step.adaptive = rule;
    }
    time_step.reject_unknown();
  }
  {
    core::ConfigReader neighbor(root.object("neighbor"), root.field_path("neighbor"));
    config.neighbor.skin = neighbor.number("skin", config.neighbor.skin);
    neighbor.reject_unknown();
  }
  {
    core::ConfigReader insertion(root.object("insertion"), root.field_path("insertion"));
    config.insertion.height = insertion.number("height", config.insertion.height);
    config.insertion.spacing = insertion.number("spacing", config.insertion.spacing);
    insertion.reject_unknown();
  }
  {
    core::ConfigReader settle(root.object("settle"), root.field_path("settle"));
    config.settle.kinetic_energy_threshold =
        settle.number("kinetic_energy_threshold", config.settle.kinetic_energy_threshold);
    config.settle.max_time = settle.number("max_time", config.settle.max_time);
    settle.reject_unknown();
  }
  root.reject_unknown();
  config.validate();
  return config;
}

nlohmann::json SceneConfig::to_json() const {
  json time_step_json = json::object();
  if (time_step.dt) {
    time_step_json["dt"] = *time_step.dt;
  } else if (time_step.adaptive) {
    time_step_json["adaptive"] = {{"steps_per_contact", time_step.adaptive->steps_per_contact},
                                  {"speed_margin", time_step.adaptive->speed_margin},
                                  {"interval", time_step.adaptive->interval}};
  } else {
    time_step_json["dt_fraction"] = time_step.dt_fraction;
  }
  return json{
      {"box_x", box_x},
      {"box_z", box_z},
      {"particle_count", particle_count},
      {"polydispersity", polydispersity},
      {"seed", seed},
      {"base", {{"diameter", base.diameter}, {"layout", std::string(to_string(base.layout))}}},
      {"contact",
       {{"young_modulus", contact.young_modulus},
        {"poisson_ratio", contact.poisson_ratio},
        {"restitution", contact.restitution},
        {"friction", contact.friction},
        {"damping", std::string(to_string(contact.damping))},
        {"rolling_friction", contact.rolling_friction}}},
      {"reference",
       {{"diameter_m", reference.diameter_m},
        {"density_kg_m3", reference.density_kg_m3},
        {"gravity_m_s2", reference.gravity_m_s2}}},
      {"time_step", time_step_json},
      {"neighbor", {{"skin", neighbor.skin}}},
      {"insertion", {{"height", insertion.height}, {"spacing", insertion.spacing}}},
      {"settle",
       {{"kinetic_energy_threshold", settle.kinetic_energy_threshold},
        {"max_time", settle.max_time}}},
  };
}

void InstabilityLimits::validate(std::string_view path) const {
  const std::string prefix(path);
  if (max_overlap_fraction) {
    require(*max_overlap_fraction > 0.0 && *max_overlap_fraction <= 1.0,
            prefix + ".max_overlap_fraction", *max_overlap_fraction,
            "must satisfy 0 < overlap / d <= 1");
  }
  require(warn_overlap_fraction > 0.0 &&
              warn_overlap_fraction <= max_overlap_fraction.value_or(1.0),
          prefix + ".warn_overlap_fraction", warn_overlap_fraction,
          "must satisfy 0 < warn_overlap_fraction <= max_overlap_fraction (or 1)");
  require(max_kinetic_energy > 0.0, prefix + ".max_kinetic_energy", max_kinetic_energy,
          "must be > 0");
}

namespace {
// The default stop of former versions: its canonical form without a stop.
constexpr double kFormerDefaultStop = 0.1;
}  // namespace

InstabilityLimits InstabilityLimits::from_json(const json& json_config, std::string_view path) {
  InstabilityLimits limits;
  core::ConfigReader reader(json_config, std::string(path));
  const double level = reader.number("max_overlap_fraction", kFormerDefaultStop);
  const bool stop = reader.boolean("overlap_stop", level != kFormerDefaultStop);
  if (stop) limits.max_overlap_fraction = level;
  limits.warn_overlap_fraction =
      reader.number("warn_overlap_fraction", limits.warn_overlap_fraction);
  limits.max_kinetic_energy = reader.number("max_kinetic_energy", limits.max_kinetic_energy);
  reader.reject_unknown();
  return limits;
}

nlohmann::json InstabilityLimits::to_json() const {
  json canonical{{"max_overlap_fraction", max_overlap_fraction.value_or(kFormerDefaultStop)},
                 {"warn_overlap_fraction", warn_overlap_fraction},
                 {"max_kinetic_energy", max_kinetic_energy}};
  if (max_overlap_fraction == kFormerDefaultStop) canonical["overlap_stop"] = true;
  return canonical;
}

double FlowConfig::theta_rad() const { return units::radians_from_degrees(theta_deg); }

void FlowConfig::validate() const {
  require(theta_deg > 0.0 && theta_deg < kMaxThetaDeg, "flow.theta_deg", theta_deg,
          "must satisfy 0 < theta < 90 degrees");
  require(duration > 0.0 && duration <= kMaxDuration, "flow.duration", duration,
          "must satisfy 0 < duration <= 1e6");
  require(output_interval > 0.0 && output_interval <= kMaxDuration, "flow.output_interval",
          output_interval, "must satisfy 0 < interval <= 1e6");
  require(profile_interval > 0.0 && profile_interval <= kMaxDuration, "flow.profile_interval",
          profile_interval, "must satisfy 0 < interval <= 1e6");
  require(profile_start >= 0.0, "flow.profile_start", profile_start, "must be >= 0");
  require(snapshot.interval >= 0.0, "flow.snapshot.interval", snapshot.interval,
          "must be >= 0 (0: no snapshots)");
  require(snapshot.start >= 0.0, "flow.snapshot.start", snapshot.start, "must be >= 0");
  require(snapshot.end >= snapshot.start, "flow.snapshot.end", snapshot.end,
          "must be >= flow.snapshot.start");
  require(checkpoint_interval >= 0.0 && checkpoint_interval <= kMaxDuration,
          "flow.checkpoint_interval", checkpoint_interval,
          "must satisfy 0 <= interval <= 1e6 (0: no checkpoints)");
  instability.validate("flow.instability");
  require(threads >= 1 && threads <= kMaxThreads, "flow.threads", threads,
          "must satisfy 1 <= n <= 1024");
}

FlowConfig FlowConfig::from_json(const json& json_config) {
  FlowConfig config;
  core::ConfigReader root(json_config, "flow");
  config.theta_deg = root.number("theta_deg", std::nullopt);
  config.duration = root.number("duration", std::nullopt);
  config.output_interval = root.number("output_interval", config.output_interval);
  config.profile_interval = root.number("profile_interval", config.profile_interval);
  config.profile_start = root.number("profile_start", config.profile_start);
  {
    core::ConfigReader snapshot(root.object("snapshot"), root.field_path("snapshot"));
    config.snapshot.start = snapshot.number("start", config.snapshot.start);
    config.snapshot.end = snapshot.number("end", config.snapshot.end);
    config.snapshot.interval = snapshot.number("interval", config.snapshot.interval);
    snapshot.reject_unknown();
  }
  config.checkpoint_interval = root.number("checkpoint_interval", config.checkpoint_interval);
  config.instability =
      InstabilityLimits::from_json(root.object("instability"), root.field_path("instability"));
  config.threads = static_cast<int>(root.integer("threads", config.threads));
  root.reject_unknown();
  config.validate();
  return config;
}

nlohmann::json FlowConfig::to_json() const {
  return json{{"theta_deg", theta_deg},
              {"duration", duration},
              {"output_interval", output_interval},
              {"profile_interval", profile_interval},
              {"profile_start", profile_start},
              {"snapshot",
               {{"start", snapshot.start}, {"end", snapshot.end}, {"interval", snapshot.interval}}},
              {"checkpoint_interval", checkpoint_interval},
              {"instability", instability.to_json()},
              {"threads", threads}};
}

}  // namespace chuteflow::dem
