#include "pipeline/report/catalog_loader.h"

#include "pipeline/report/accuracy_points.h"
#include "pipeline/report/confidence_band.h"

#include "fit/fit.h"
#include "fit/laws.h"
#include "fit/predict.h"
#include "fit/rheology.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>

namespace chuteflow::pipeline::report {
namespace {

double json_number(const nlohmann::json& object, const char* key) {
  if (!object.is_object() || !object.contains(key) || !object.at(key).is_number()) return kMissing;
  return object.at(key).get<double>();
}

Measured measured(const db::Measured& m) {
  return {m.value, m.err};
}

std::optional<db::Measured> scalar(const std::vector<db::NamedValue>& values,
                                   const std::string& name) {
  for (const auto& v : values) {
    if (v.name == name) return v.measured;
  }
  return std::nullopt;
}

const std::vector<double>* column(const db::TimeSeries& series, const std::string& name) {
  for (const auto& c : series.columns) {
    if (c.name == name) return &c.values;
  }
  return nullptr;
}

const std::vector<double>* field(const db::Profile& profile, const std::string& name) {
  for (const auto& f : profile.fields) {
    if (f.name == name) return &f.values;
  }
  return nullptr;
}

std::vector<double> copy_or_missing(const std::vector<double>* values, std::size_t size) {
  return values ? *values : std::vector<double>(size, kMissing);
}

Profile to_report_profile(const db::Profile& stored, RunLabel label, std::string laws = "") {
  const std::size_t n = stored.y.size();
  return {std::move(label),
          stored.y,
          copy_or_missing(field(stored, "vx"), n),
          copy_or_missing(field(stored, "phi"), n),
          copy_or_missing(field(stored, "inertial_number"), n),
          copy_or_missing(field(stored, "pressure"), n),
          copy_or_missing(field(stored, "tau_yx"), n),
          copy_or_missing(field(stored, "n1"), n),
          copy_or_missing(field(stored, "n2"), n),
          std::move(laws)};
}

std::optional<SpectrumQuantity> spectrum_quantity(const std::string& signal) {
  if (signal == "y_com") return SpectrumQuantity::kCentreOfMass;
  if (signal == "h_bulk") return SpectrumQuantity::kBulkHeight;
  if (signal == "ke") return SpectrumQuantity::kKineticEnergy;
  return std::nullopt;
}

std::optional<RheologyQuantity> rheology_quantity(fit::Quantity q) {
  switch (q) {
    case fit::Quantity::kFriction:
      return RheologyQuantity::kFriction;
    case fit::Quantity::kSolidsFraction:
      return RheologyQuantity::kSolidsFraction;
    case fit::Quantity::kFirstNormalStress:
      return RheologyQuantity::kN1OverP;
    case fit::Quantity::kSecondNormalStress:
      return RheologyQuantity::kN2OverP;
  }
  return std::nullopt;
}

// A sample that judged its flow: done (steady or not), accelerating or arrested. Each has a bulk
// row and a sample_result; an unstable one analysed nothing.
bool has_flow_outcome(db::Status status) {
  return status == db::Status::kDone || status == db::Status::kAccelerating ||
         status == db::Status::kArrested;
}

// The steady window a sample analysed (its profiles, bulk averages and spectra are over it), from
// the sample_result artifact: "window": {"start", "end"}, "steady": {"verdict"}.
struct SteadyWindow {
  double from = kMissing;
  double to = kMissing;
  std::string no_window_reason;
};

SteadyWindow steady_window(const db::Catalog& catalog, const db::Execution& sample) {
  SteadyWindow window;
  window.no_window_reason = "its sample stored no steady window";
  for (const auto& a : catalog.artifacts(sample.id)) {
    if (a.role != "sample_result") continue;
    const std::vector<std::byte> bytes = catalog.read_artifact(a.artifact.hash);
    const auto document = nlohmann::json::parse(
        reinterpret_cast<const char*>(bytes.data()),
        reinterpret_cast<const char*>(bytes.data()) + bytes.size(), nullptr, false);
    if (document.is_discarded() || !document.is_object()) return window;
    const auto group = [&](const char* key) {
      const auto it = document.find(key);
      return it != document.end() && it->is_object() ? *it : nlohmann::json::object();
    };
    window.from = json_number(group("window"), "start");
    window.to = json_number(group("window"), "end");
    const nlohmann::json verdict = group("steady").value("verdict", nlohmann::json());
    if (std::isfinite(window.from)) {
      window.no_window_reason.clear();
    } else if (verdict.is_string() && verdict != "steady") {
      window.no_window_reason = "not steady: " + verdict.get<std::string>();
    }
    return window;
  }
  return window;
}

// The catalog's executions, each with the label of the flow it belongs to.
class Runs {
 public:
  Runs(const db::Catalog& catalog, const ReportFilter& filter) : catalog_(catalog) {
    for (auto& e : catalog.executions()) {
      if (!filter.executions.empty() &&
          std::find(filter.executions.begin(), filter.executions.end(), e.id) ==
              filter.executions.end()) {
        continue;
      }
      for (const auto& a : catalog.artifacts(e.id)) producer_[a.artifact.hash] = e.id;
      executions_.push_back(std::move(e));
    }
    for (const auto& e : executions_) {
      if (e.key.stage != "sample" || !has_flow_outcome(e.status)) continue;
      if (const auto bulk = catalog.bulk(e.id)) {
        const RunLabel label{std::to_string(e.id.value), bulk->theta_deg.value,
                             bulk->layer_height.value, bulk->box_x, bulk->box_z};
        labels_[e.id.value] = label;
        if (const auto flow = input_execution(e)) labels_.emplace(flow->value, label);
      }
    }
  }

  const std::vector<db::Execution>& executions() const { return executions_; }

  /// The execution that produced one of e's inputs.
  std::optional<db::ExecutionId> input_execution(const db::Execution& e) const {
    for (const auto& hash : e.key.input_hashes) {
      const auto it = producer_.find(hash);
      if (it != producer_.end()) return it->second;
    }
    return std::nullopt;
  }

  RunLabel label(const db::Execution& e) const {
    const auto it = labels_.find(e.id.value);
    if (it != labels_.end()) return it->second;
    return {std::to_string(e.id.value), json_number(e.key.config, "theta_deg"), kMissing, kMissing,
            kMissing};
  }

 private:
  const db::Catalog& catalog_;
  std::vector<db::Execution> executions_;
  std::map<std::string, db::ExecutionId> producer_;
  std::map<std::int64_t, RunLabel> labels_;
};

// The flow's series that sample `e` read, with the steady window `e` analysed. h_bulk is the
// sample's per-frame series over that window (the flow stage stores none); the flow's surface
// height is another quantity and is not drawn in its place.
void load_series(const db::Catalog& catalog, const Runs& runs, const db::Execution& e,
                 ReportData& data) {
  const auto flow_id = runs.input_execution(e);
  if (!flow_id) return;
  const auto series = catalog.time_series(*flow_id, "flow");
  if (!series) return;
  const auto* t = column(*series, "t");
  if (!t) return;
  FlowSeries flow;
  flow.label = runs.label(e);
  flow.time = *t;
  flow.kinetic_energy = copy_or_missing(column(*series, "ke"), t->size());
  flow.y_com = copy_or_missing(column(*series, "y_com"), t->size());
  flow.bulk_height = copy_or_missing(column(*series, "h_bulk"), t->size());
  const auto sampled = catalog.time_series(e.id, "sample");
  const auto* sampled_t = sampled ? column(*sampled, "t") : nullptr;
  const auto* sampled_h = sampled ? column(*sampled, "h_bulk") : nullptr;
  if (sampled_t && sampled_h) {
    flow.bulk_height_time = *sampled_t;
    flow.bulk_height = *sampled_h;
  }
  const SteadyWindow window = steady_window(catalog, e);
  flow.steady_from = window.from;
  flow.steady_to = window.to;
  flow.no_window_reason = window.no_window_reason;
  data.series.push_back(std::move(flow));
}

void load_sample(const db::Catalog& catalog, const Runs& runs, const db::Execution& e,
                 ReportData& data) {
  const auto bulk = catalog.bulk(e.id);
  if (!bulk) return;
  const RunLabel label = runs.label(e);
  const auto scalars = catalog.scalars(e.id);
  const auto scalar_measured = [&](const char* name) {
    const auto s = scalar(scalars, name);
    return s ? measured(*s) : Measured{};
  };
  const auto t95 = scalar(scalars, "t95");
  data.bulk.push_back({label, measured(bulk->inertial_number), measured(bulk->phi),
                       scalar_measured("h_bulk"), scalar_measured("slip_velocity"),
                       scalar_measured("steady_kinetic_energy"), t95 ? t95->value : kMissing});
  data.rheology.push_back({label, bulk->inertial_number.value, bulk->mu.value, bulk->phi.value,
                           bulk->n1_over_p.value, bulk->n2_over_p.value, bulk->inertial_number.err,
                           bulk->mu.err, bulk->phi.err, bulk->n1_over_p.err, bulk->n2_over_p.err});
  if (const auto profile = catalog.profile(e.id, "steady")) {
    data.profiles.push_back(to_report_profile(*profile, label));
  }
  for (const auto& s : catalog.spectra(e.id)) {
    if (const auto q = spectrum_quantity(s.signal)) {
      data.spectra.push_back({label, *q, s.frequency, s.amplitude, s.dominant_frequency,
                              s.verdict != "no dominant peak"});
    }
  }
  load_series(catalog, runs, e, data);
}

/// The fit stage's scalars out_of_sample.<method>.{chi2_per_sample, rms_bulk_pull,
/// predicted_runs}, one row per method.
void load_out_of_sample(const db::Catalog& catalog, const db::Execution& e, ReportData& data) {
  const std::string fit = e.key.config.value("name", "fit") + "/" + e.key.config.value("model", "");
  for (const char* method : {"points", "profiles"}) {
    OutOfSampleRow row{fit, method};
    const std::string prefix = std::string("out_of_sample.") + method + ".";
    bool any = false;
    for (const auto& s : catalog.scalars(e.id)) {
      if (s.name == prefix + "chi2_per_sample") row.chi2_per_sample = s.measured.value;
      if (s.name == prefix + "rms_bulk_pull") row.rms_bulk_pull = s.measured.value;
      if (s.name == prefix + "predicted_runs") row.predicted_runs = s.measured.value;
      any = any || s.name.starts_with(prefix);
    }
    if (any) data.out_of_sample.push_back(std::move(row));
  }
}

void load_fit(const db::FitRecord& record, const ReportData& data, std::vector<LawFit>& fits) {
  double i_min = 0.02;
  double i_max = 2.2;
  std::vector<double> measured_i;
  for (const auto& p : data.rheology) {
    if (std::isfinite(p.inertial_number) && p.inertial_number > 0.0)
      measured_i.push_back(p.inertial_number);
  }
  if (!measured_i.empty()) {
    // The laws are drawn a little beyond the data they were fitted to, not far beyond.
    i_min = 0.9 * *std::min_element(measured_i.begin(), measured_i.end());
    i_max = 1.1 * *std::max_element(measured_i.begin(), measured_i.end());
    if (!(i_max > i_min)) i_max = i_min + 0.1;
  }
  const auto& result = record.result;
  std::size_t total = 0;
  for (const auto& law : result.laws) total += law.parameters.size();
  const bool have_covariance = result.covariance.size() == total * total;
  std::size_t offset = 0;
  for (const auto& stored : result.laws) {
    const std::size_t n = stored.parameters.size();
    const std::size_t first = offset;
    offset += n;
    fit::Law law;
    try {
      law = fit::law_from_name(stored.model);
    } catch (const std::exception&) {
      continue;  // a law this build does not know cannot be drawn; the tables still list it
    }
    const auto quantity = rheology_quantity(fit::quantity_of(law));
    if (!quantity || fit::parameter_count_of(law) != n) continue;
    LawFit out{stored.model, *quantity, {}, {}};
    std::vector<double> values;
    for (const auto& p : stored.parameters) {
      out.parameters.push_back({p.name, p.value, p.std_err});
      values.push_back(p.value);
    }
    // The law's block of the joint covariance; without one, the diagonal of its standard errors.
    std::vector<double> covariance(n * n, 0.0);
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = 0; b < n; ++b) {
        covariance[a * n + b] = have_covariance ? result.covariance[(first + a) * total + first + b]
                                : a == b        ? std::pow(stored.parameters[a].std_err, 2)
                                                : 0.0;
        if (!std::isfinite(covariance[a * n + b])) covariance[a * n + b] = 0.0;
      }
    }
    const LawFunction f = [law](double i, std::span<const double> p) {
      return fit::evaluate_law(law, i, p.data());
    };
    out.curve = sample_with_band(f, values, covariance, {i_min, i_max, 120, 1.96});
    fits.push_back(std::move(out));
  }
}

void load_predictions(const db::Catalog& catalog, const Runs& runs, const db::Execution& e,
                      ReportData& data) {
  const auto& options = e.key.config.is_object() && e.key.config.contains("options")
                            ? e.key.config.at("options")
                            : nlohmann::json::object();
  const bool with_nsd =
      options.is_object() ? options.value("normal_stress_differences", true) : true;
  for (const auto& p : catalog.predictions(e.id)) {
    std::string model = "mk";
    if (p.fit) {
      if (const auto record = catalog.fit(*p.fit)) {
        for (const auto& law : record->result.laws) {
          if (law.law == "mu") model = law.model;
        }
      }
    }
    const double settled = json_number(p.inputs, "settled_height");
    const std::string laws = e.key.config.is_object() ? e.key.config.value("laws", "") : "";
    // A prediction without a steady flow (below yield, accelerating, unidentifiable laws) stores
    // zeros: it has no values to draw.
    const bool steady = p.outcome == "steady";
    const bool outside = e.message.starts_with("outside the calibrated range");
    data.predictions.push_back({laws, model, with_nsd, p.theta_deg, settled,
                                steady ? p.inertial_number : kMissing, steady ? p.phi : kMissing,
                                steady ? p.flowing_height : kMissing,
                                outside ? e.message : std::string()});
    if (!p.compared_run) continue;
    for (const auto& compared : runs.executions()) {
      if (compared.id != *p.compared_run) continue;
      for (const auto& profile : p.profiles) {
        data.predicted_profiles.push_back(to_report_profile(profile, runs.label(compared), laws));
      }
    }
  }
}

// Laws to predict from: the paper's (when the workflow predicted from them) and every fit.
struct LawSource {
  std::string laws;   // as the predict stage names them: "all/mk", "patro2024"
  std::string model;  // the friction law
  fit::Rheology rheology;
};

std::vector<LawSource> law_sources(const db::Catalog& catalog, const Runs& runs,
                                   const ReportData& data) {
  std::vector<LawSource> sources;
  if (std::any_of(data.predictions.begin(), data.predictions.end(),
                  [](const BulkPrediction& p) { return p.laws == "patro2024"; })) {
    sources.push_back({"patro2024", "mk", fit::patro2024()});
  }
  for (const auto& e : runs.executions()) {
    if (e.key.stage != "fit" || e.status != db::Status::kDone) continue;
    const std::string model = e.key.config.is_object() ? e.key.config.value("model", "") : "";
    // The name the workflow's predictions give these laws, else "<model> fit".
    std::string laws = model + " fit";
    for (const auto& other : runs.executions()) {
      if (other.key.stage == "predict" && runs.input_execution(other) == e.id) {
        laws = other.key.config.value("laws", laws);
      }
    }
    for (const auto& a : catalog.artifacts(e.id)) {
      if (a.role != "fit_result") continue;
      const std::vector<std::byte> bytes = catalog.read_artifact(a.artifact.hash);
      try {
        const auto result =
            nlohmann::json::parse(
                std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()))
                .get<fit::FitResult>();
        sources.push_back({laws, model, fit::rheology_from_fit(result)});
      } catch (const std::exception&) {
        // Unidentifiable or unknown laws predict nothing; the fit tables still show them.
      }
    }
  }
  return sources;
}

// Fig. 14 compares predictions with and without the normal stress differences, from the MK and
// the JFP laws. The workflow records those it asks for; the others are computed here from the same
// laws (fit::predict_bulk, milliseconds each) at the recorded angles and settled heights, with
// no slip (the predict stage's default).
void complete_predictions(const std::vector<LawSource>& sources, ReportData& data) {
  std::vector<std::pair<double, double>> scenes;  // (theta, settled height) of recorded ones
  for (const auto& p : data.predictions) {
    const bool known = std::any_of(scenes.begin(), scenes.end(), [&](const auto& s) {
      return s.first == p.theta_deg &&
             (s.second == p.layer_height || (std::isnan(s.second) && std::isnan(p.layer_height)));
    });
    if (!known && std::isfinite(p.theta_deg)) scenes.emplace_back(p.theta_deg, p.layer_height);
  }
  if (scenes.empty()) return;
  const std::vector<BulkPrediction> recorded = data.predictions;
  for (const LawSource& source : sources) {
    for (const auto& [theta, height] : scenes) {
      for (bool with_nsd : {true, false}) {
        const bool have = std::any_of(recorded.begin(), recorded.end(), [&](const auto& p) {
          return p.laws == source.laws && p.with_normal_stress_differences == with_nsd &&
                 p.theta_deg == theta &&
                 (p.layer_height == height || (std::isnan(p.layer_height) && std::isnan(height)));
        });
        if (have) continue;
        fit::Scene scene;
        scene.theta_deg = theta;
        scene.h_min = std::isfinite(height) ? height : 20.0;  // the predict stage's default
        fit::PredictOptions options;
        options.normal_stress_differences = with_nsd;
        try {
          const fit::BulkPrediction predicted = fit::predict_bulk(source.rheology, scene, options);
          BulkPrediction row{source.laws, source.model, with_nsd, theta, height, kMissing,
                             kMissing,    kMissing,     {}};
          if (!predicted.calibration.inside) row.outside_calibration = predicted.calibration.message;
          if (predicted.state) {
            row.inertial_number = predicted.state->inertial;
            row.solids_fraction = predicted.state->phi;
            row.bulk_height = predicted.state->height;
          }
          data.predictions.push_back(std::move(row));
        } catch (const std::exception&) {
          // Laws that cannot be evaluated here give no line.
        }
      }
    }
  }
}

// The predicted profile of one DEM run from `source`, at the run's θ, settled height and slip
// velocity (as fit::compare_to_dem predicts), on 101 heights from the base to the predicted
// surface; none when the laws give no steady flow there.
std::optional<Profile> predicted_profile(const LawSource& source, const Profile& dem,
                                         double slip_velocity) {
  const fit::Scene scene{dem.label.theta_deg, dem.label.layer_height,
                         std::isfinite(slip_velocity) ? slip_velocity : 0.0};
  fit::BulkPrediction prediction;
  try {
    prediction = fit::predict_bulk(source.rheology, scene, fit::PredictOptions{});
  } catch (const std::exception&) {
    return std::nullopt;  // laws or a scene that cannot be evaluated give no line
  }
  if (!prediction.state) return std::nullopt;
  constexpr int kPoints = 101;
  std::vector<double> y;
  for (int k = 0; k < kPoints; ++k) y.push_back(prediction.state->height * k / (kPoints - 1));
  const fit::ProfilePrediction predicted = fit::predict_profiles(prediction, y);
  // fit gives |tau_yx|; the DEM's tau_yx has the sign of its frame, which the line takes.
  double dem_shear = 0.0;
  for (double tau : dem.shear_stress) {
    if (std::isfinite(tau)) dem_shear += tau;
  }
  std::vector<double> shear = predicted.field(fit::ProfileField::kShearStress);
  if (dem_shear < 0.0) {
    for (double& tau : shear) tau = -tau;
  }
  return Profile{dem.label,
                 predicted.y,
                 predicted.field(fit::ProfileField::kVelocity),
                 predicted.field(fit::ProfileField::kSolidsFraction),
                 predicted.field(fit::ProfileField::kInertial),
                 predicted.field(fit::ProfileField::kPressure),
                 shear,
                 predicted.field(fit::ProfileField::kN1),
                 predicted.field(fit::ProfileField::kN2),
                 source.laws};
}

// Figs. 5-12 draw each DEM profile with the one predicted for it. The predict stage records bulk
// values only, so a run without a recorded predicted profile gets one computed here, from the
// workflow's fitted laws where they give a steady flow, else from the paper's.
void complete_predicted_profiles(const std::vector<LawSource>& sources, ReportData& data) {
  std::vector<const LawSource*> ordered;
  for (const auto& source : sources) {
    if (source.laws != "patro2024") ordered.push_back(&source);
  }
  for (const auto& source : sources) {
    if (source.laws == "patro2024") ordered.push_back(&source);
  }
  for (const Profile& dem : data.profiles) {
    const bool recorded =
        std::any_of(data.predicted_profiles.begin(), data.predicted_profiles.end(),
                    [&](const Profile& p) { return p.label.run_id == dem.label.run_id; });
    if (recorded) continue;
    double slip = kMissing;
    for (const auto& b : data.bulk) {
      if (b.label.run_id == dem.label.run_id) slip = b.slip_velocity.value;
    }
    for (const LawSource* source : ordered) {
      if (auto predicted = predicted_profile(*source, dem, slip)) {
        data.predicted_profiles.push_back(std::move(*predicted));
        break;
      }
    }
  }
}

}  // namespace

std::string warning_of(const db::Execution& e) {
  if (e.status == db::Status::kRunning || e.status == db::Status::kFailed ||
      e.status == db::Status::kCancelled) {
    return {};
  }
  // fit::predict's note for an answer inside the calibrated range (fit/predict.cpp).
  if (e.key.stage == "predict" && e.message.starts_with("answered from fitted laws")) return {};
  return e.message;
}

std::optional<ContactFigures> contact_figures(const std::vector<db::NamedValue>& scalars) {
  const auto max_overlap = scalar(scalars, "max_overlap");
  if (!max_overlap) return std::nullopt;
  const auto value = [&](const char* name) {
    const auto s = scalar(scalars, name);
    return s ? s->value : kMissing;
  };
  ContactFigures figures;
  figures.max_overlap = max_overlap->value;
  figures.above_5_percent = value("overlap_above_5_percent");
  figures.above_10_percent = value("overlap_above_10_percent");
  figures.max_impact_speed = value("max_impact_speed");
  figures.contact_steps = value("contact_steps");
  return figures;
}

ReportData load_report_data(const db::Catalog& catalog, const ReportFilter& filter) {
  ReportData data;
  data.title = filter.title;
  const Runs runs(catalog, filter);
  for (const auto& e : runs.executions()) {
    // Stages that measure no wall time of their own (sample, fit, predict) are timed by the
    // catalog's start and end stamps.
    const double stamped = e.ended_at ? *e.ended_at - e.started_at : kMissing;
    // The label says which flow a record belongs to; the runs table names each execution itself.
    RunLabel label = runs.label(e);
    label.run_id = std::to_string(e.id.value);
    data.runs.push_back({std::move(label), e.key.stage, std::string(db::to_string(e.status)),
                         e.wall_time.value_or(stamped),
                         e.particle_steps_per_second.value_or(kMissing),
                         e.status == db::Status::kFailed ? e.message : warning_of(e)});
    // A run that did not become steady still shows its approach (Fig. 3) and, in Fig. 15, why
    // it has no steady window.
    if (e.key.stage == "sample" && has_flow_outcome(e.status) && e.status != db::Status::kDone) {
      load_series(catalog, runs, e, data);
    }
    if (e.key.stage == "flow") {
      if (auto figures = contact_figures(catalog.scalars(e.id))) {
        figures->label = runs.label(e);
        figures->label.run_id = std::to_string(e.id.value);
        data.contacts.push_back(std::move(*figures));
      }
    }
    if (e.status != db::Status::kDone) continue;
    if (e.key.stage == "sample") load_sample(catalog, runs, e, data);
    if (e.key.stage == "predict") load_predictions(catalog, runs, e, data);
    if (e.key.stage == "fit") load_out_of_sample(catalog, e, data);
  }
  // The latest fit gives every law; older fits add the laws it lacks (e.g. a JFP fit beside an
  // MK one), so that Fig. 4 can compare friction laws.
  auto fits = catalog.fits();
  std::sort(fits.begin(), fits.end(), [](const auto& a, const auto& b) { return a.id > b.id; });
  for (const auto& record : fits) {
    const bool selected =
        filter.executions.empty() || std::find(filter.executions.begin(), filter.executions.end(),
                                               record.execution) != filter.executions.end();
    if (!selected) continue;
    std::vector<LawFit> laws;
    load_fit(record, data, laws);
    for (auto& law : laws) {
      const bool known = std::any_of(data.fits.begin(), data.fits.end(),
                                     [&](const LawFit& f) { return f.law == law.law; });
      if (!known) data.fits.push_back(std::move(law));
    }
  }
  const std::vector<LawSource> sources = law_sources(catalog, runs, data);
  complete_predictions(sources, data);
  complete_predicted_profiles(sources, data);
  if (!filter.accuracy_points.empty() && std::filesystem::exists(filter.accuracy_points)) {
    data.accuracy = read_accuracy_points(filter.accuracy_points);
  }
  return data;
}

}  // namespace chuteflow::pipeline::report
