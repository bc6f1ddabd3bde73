// Scene and flow configs: field-by-field validation naming the path and bound, canonical form.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dem/errors.h"
#include "dem/scene.h"

namespace chuteflow::dem {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

json paper_scene_json() {
  return {{"box_x", 20},
          {"box_z", 20},
          {"particle_count", 8000},
          {"contact",
           {{"young_modulus_pa", 1e7}, {"restitution", 0.5}, {"friction", 0.5}}}};
}

std::string scene_error(const json& config) {
  try {
    SceneConfig::from_json(config);
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "no error";
}

TEST(SceneConfig, PaperSceneFillsDefaultsAndConvertsPascal) {
  const SceneConfig scene = SceneConfig::from_json(paper_scene_json());
  // E = 1e7 Pa over m g / d^2 = 2500 pi/6 1e-9 kg 9.81 m/s^2 / 1e-6 m^2 = 12.84 Pa; the notes
  // quote 7.79e5, to the three digits checked here.
  EXPECT_NEAR(scene.contact.young_modulus, 7.79e5, 0.005e5);
  EXPECT_DOUBLE_EQ(scene.polydispersity, 0.05);
  EXPECT_DOUBLE_EQ(scene.base.diameter, 2.0);
  EXPECT_DOUBLE_EQ(scene.contact.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(scene.time_step.dt_fraction, 0.02);
  EXPECT_FALSE(scene.time_step.dt.has_value());
}

TEST(SceneConfig, CanonicalFormRoundTripsAndIsStable) {
  const SceneConfig scene = SceneConfig::from_json(paper_scene_json());
  const json canonical = scene.to_json();
  EXPECT_TRUE(canonical["contact"].contains("young_modulus"));
  EXPECT_FALSE(canonical["contact"].contains("young_modulus_pa"));
  EXPECT_EQ(SceneConfig::from_json(canonical).to_json().dump(), canonical.dump());
  json explicit_dt = paper_scene_json();
  explicit_dt["time_step"] = {{"dt", 3e-4}};
  EXPECT_EQ(SceneConfig::from_json(explicit_dt).to_json()["time_step"], json({{"dt", 3e-4}}));
}

TEST(SceneConfig, ErrorsNameTheFieldPathAndBound) {
  json config = paper_scene_json();
  config["contact"]["restitution"] = 1.3;
  EXPECT_THAT(scene_error(config),
              HasSubstr("scene.contact.restitution = 1.3: must satisfy 0 < e_n <= 1"));

  config = paper_scene_json();
  config["contact"]["poisson_ratio"] = 0.7;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.contact.poisson_ratio = 0.7"));

  config = paper_scene_json();
  config["polydispersity"] = 1.0;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.polydispersity = 1"));

  config = paper_scene_json();
  config["base"] = {{"diameter", -2}};
  EXPECT_THAT(scene_error(config), HasSubstr("scene.base.diameter = -2: must be > 0"));

  config = paper_scene_json();
  config["box_x"] = -5;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.box_x = -5"));

  config = paper_scene_json();
  config["particle_count"] = 100000;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.particle_count = 100000: does not fit"));

  config = paper_scene_json();
  config["base"] = {{"layout", "triangular"}};
  EXPECT_THAT(scene_error(config), HasSubstr("scene.base.layout = \"triangular\""));
}

TEST(SceneConfig, APeriodThatIsNotAWholeNumberOfBaseSpheresIsRefusedWithTheNearestFits) {
  // 15d of 2d spheres (7.5) would be squeezed to 8 overlapping spheres 1.875d apart, a
  // smoother base (I -11 % in docs/accuracy.md); the message names the boxes and diameters
  // that tile instead.
  json config = paper_scene_json();
  config["box_x"] = 15;
  EXPECT_THAT(scene_error(config),
              HasSubstr("scene.box_x = 15: must be a whole number of base spheres (7.5 of "
                        "diameter 2): use scene.box_x = 14 or 16, or scene.base.diameter = "
                        "1.875 or 2.14286"));
  config = paper_scene_json();
  config["box_z"] = 15;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.box_z = 15: must be a whole number"));
  config = paper_scene_json();
  config["box_x"] = 15;
  config["box_z"] = 15;
  config["base"] = {{"diameter", 1.875}};
  EXPECT_EQ(scene_error(config), "no error");
  // Within 1 % the lattice only breathes: 20.1d holds ten spheres 2.01d apart.
  config = paper_scene_json();
  config["box_x"] = 20.1;
  EXPECT_EQ(scene_error(config), "no error");
  config["box_x"] = 20.3;  // 1.5 % stretched
  EXPECT_THAT(scene_error(config), HasSubstr("scene.box_x = 20.3: must be a whole number"));
  // A hexagonal base's rows are spaced box_z / n_z by design; only its rows along x must tile.
  config = paper_scene_json();
  config["base"] = {{"layout", "hexagonal"}};
  EXPECT_EQ(scene_error(config), "no error");
}

TEST(SceneConfig, RefusesFiniteButAbsurdMaterialsAndSettleLimits) {
  json config = paper_scene_json();
  config["contact"]["young_modulus_pa"] = 1e308;
  EXPECT_THAT(scene_error(config),
              HasSubstr("scene.contact.young_modulus_pa = 1e+308: must satisfy 0 < E <= 1e12 Pa"));
  config = paper_scene_json();
  config["contact"]["friction"] = 1e308;
  EXPECT_THAT(scene_error(config),
              HasSubstr("scene.contact.friction = 1e+308: must satisfy 0 <= mu <= 10"));
  config = paper_scene_json();
  config["settle"] = {{"max_time", 1e308}};
  EXPECT_THAT(scene_error(config), HasSubstr("scene.settle.max_time = 1e+308"));
  config = paper_scene_json();
  config["settle"] = {{"kinetic_energy_threshold", 1e308}};
  EXPECT_THAT(scene_error(config), HasSubstr("scene.settle.kinetic_energy_threshold = 1e+308"));
  // The bounds leave every real material in: steel's 2e11 Pa and a friction of 1.
  config = paper_scene_json();
  config["contact"]["young_modulus_pa"] = 2e11;
  config["contact"]["friction"] = 1.0;
  EXPECT_EQ(scene_error(config), "no error");
}

TEST(SceneConfig, RejectsUnknownMissingAndMistypedFields) {
  json config = paper_scene_json();
  config["contact"]["frition"] = 0.5;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.contact.frition: unknown key"));

  config = paper_scene_json();
  config["neighbour"] = {{"skin", 0.5}};
  EXPECT_THAT(scene_error(config), HasSubstr("scene.neighbour: unknown key"));

  config = paper_scene_json();
  config["contact"].erase("friction");
  EXPECT_THAT(scene_error(config), HasSubstr("scene.contact.friction: required field is missing"));

  config = paper_scene_json();
  config.erase("box_z");
  EXPECT_THAT(scene_error(config), HasSubstr("scene.box_z: required field is missing"));

  config = paper_scene_json();
  config["particle_count"] = 80.5;
  EXPECT_THAT(scene_error(config), HasSubstr("scene.particle_count = 80.5: must be an integer"));

  config = paper_scene_json();
  config["contact"]["young_modulus"] = 7.79e5;  // as well as young_modulus_pa
  EXPECT_THAT(scene_error(config), HasSubstr("give exactly one of young_modulus"));

  config = paper_scene_json();
  config["time_step"] = {{"dt", 1e-4}, {"dt_fraction", 0.02}};
  EXPECT_THAT(scene_error(config), HasSubstr("scene.time_step: give one of dt, dt_fraction and adaptive"));
}

std::string flow_error(const json& config) {
  try {
    FlowConfig::from_json(config);
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "no error";
}

TEST(FlowConfig, ValidatesInclinationAndIntervals) {
  const json good = {{"theta_deg", 26}, {"duration", 100}};
  const FlowConfig flow = FlowConfig::from_json(good);
  EXPECT_DOUBLE_EQ(flow.theta_deg, 26.0);
  EXPECT_EQ(FlowConfig::from_json(flow.to_json()).to_json(), flow.to_json());

  EXPECT_THAT(flow_error({{"theta_deg", 90}, {"duration", 100}}),
              HasSubstr("flow.theta_deg = 90: must satisfy 0 < theta < 90 degrees"));
  EXPECT_THAT(flow_error({{"theta_deg", 0}, {"duration", 100}}), HasSubstr("flow.theta_deg = 0"));
  EXPECT_THAT(flow_error({{"theta_deg", 26}, {"duration", 100}, {"output_interval", 0}}),
              HasSubstr("flow.output_interval = 0: must satisfy 0 < interval <= 1e6"));
  EXPECT_THAT(flow_error({{"theta_deg", 26},
                          {"duration", 100},
                          {"instability", {{"max_overlap_fraction", 2}}}}),
              HasSubstr("flow.instability.max_overlap_fraction = 2"));
  EXPECT_THAT(flow_error({{"theta_deg", 26}, {"duration", 100}, {"thread", 2}}),
              HasSubstr("flow.thread: unknown key"));
  EXPECT_THAT(flow_error({{"theta_deg", 26}}), HasSubstr("flow.duration: required field"));
}

// Finite but absurd values are refused with the field and its bound: 1e308 is a number, but
// as an interval it means no output, and as E some 10^60 times the steps.
TEST(FlowConfig, RefusesAbsurdlyLargeTimesAndIntervals) {
  for (const char* key : {"duration", "output_interval", "profile_interval", "checkpoint_interval"}) {
    json config = {{"theta_deg", 26}, {"duration", 100}};
    config[key] = 1e308;
    EXPECT_THAT(flow_error(config), HasSubstr(std::string("flow.") + key + " = 1e+308: must satisfy"))
        << key;
  }
}

}  // namespace
}  // namespace chuteflow::dem
