// What the report draws: plain value types, filled from the catalog by load_report_data
// (catalog_loader.h) or built directly in tests. All quantities are dimensionless in the units of
// dem/units.h (lengths d, times sqrt(d/g), stresses m g / d^2, energies m g d), except the
// computer's measures in RunRecord (wall seconds).
//
// A missing measurement is NaN; figures leave it out.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace chuteflow::pipeline::report {

inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

/// Which flow a record belongs to: its inclination, settled layer height and base size.
struct RunLabel {
  std::string run_id;  // the catalog's key for the flow run
  double theta_deg = kMissing;
  double layer_height = kMissing;  // settled layer height L_y at t = 0 [d]
  double box_x = kMissing;         // base length along the flow [d]
  double box_z = kMissing;         // base width along the vorticity direction [d]
};

/// One stage execution as the run table shows it.
struct RunRecord {
  RunLabel label;
  std::string stage;   // settle, flow, sample, ...
  std::string status;  // done, failed, running, ...
  double wall_time_s = kMissing;
  double particle_steps_per_s = kMissing;
  std::string message;  // the execution's message: why it failed, or a warning
};

/// Time series of one flow run, with the steady window its sample analysed.
struct FlowSeries {
  RunLabel label;
  std::vector<double> time;            // [sqrt(d/g)]
  std::vector<double> kinetic_energy;  // mean per particle [m g d]
  std::vector<double> y_com;           // centre of mass height [d]
  std::vector<double> bulk_height;     // bulk flowing layer height h_bulk [d]
  double steady_from = kMissing;       // start of the steady window t0 [sqrt(d/g)]
  double steady_to = kMissing;         // its end; NaN: the end of the series
  /// Why there is no steady window (e.g. "accelerating"), when steady_from is NaN.
  std::string no_window_reason;
  /// The times of bulk_height when it was measured apart from the rest (the sample's profile
  /// frames); empty: bulk_height is sampled at `time`.
  std::vector<double> bulk_height_time;
};

/// The accuracy figures of one flow's contacts (the flow stage's scalars): how far the grains
/// overlapped, which says how much its results depend on the contact stiffness.
struct ContactFigures {
  RunLabel label;                          // run_id: the flow's execution
  double max_overlap = kMissing;           // the deepest overlap [d]
  double above_5_percent = kMissing;       // share of contact-steps overlapping more than 0.05 d
  double above_10_percent = kMissing;      // more than 0.1 d
  double max_impact_speed = kMissing;      // fastest normal impact [sqrt(g d)]
  double contact_steps = kMissing;         // contact evaluations the shares are of
};

/// A value with its standard error (NaN when unknown).
struct Measured {
  double value = kMissing;
  double error = kMissing;
};

/// Steady-state bulk averages of one run (the sample stage's verdict).
struct BulkRow {
  RunLabel label;
  Measured inertial_number;
  Measured solids_fraction;
  Measured bulk_height;     // [d]
  Measured slip_velocity;   // [sqrt(g d)]
  Measured kinetic_energy;  // steady mean per particle [m g d]
  double t95 = kMissing;    // time to reach 95 % of the steady kinetic energy [sqrt(d/g)]
};

/// One local rheology measurement (a bin of a steady profile or a run's bulk average).
struct RheologyPoint {
  RunLabel label;
  double inertial_number = kMissing;
  double mu = kMissing;  // |tau_yx| / P
  double solids_fraction = kMissing;
  double n1_over_p = kMissing;  // (sigma_xx - sigma_yy) / P
  double n2_over_p = kMissing;  // (sigma_yy - sigma_zz) / P
  // Standard errors of the bulk averages (the same order as above).
  double inertial_number_err = kMissing;
  double mu_err = kMissing;
  double solids_fraction_err = kMissing;
  double n1_over_p_err = kMissing;
  double n2_over_p_err = kMissing;
};

enum class RheologyQuantity { kFriction, kSolidsFraction, kN1OverP, kN2OverP };

struct FittedParameter {
  std::string name;  // mu_s, c1, c2, I0, phi_max, a, alpha, A, B, F, G, H, ...
  double value = kMissing;
  double std_error = kMissing;
};

/// A law evaluated on a grid of I with its confidence band (see confidence_band.h).
struct LawCurve {
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> lower;
  std::vector<double> upper;
};

/// A fitted rheology law: "mk", "jfp", "phi_power", "n1_linear", "n2_quadratic".
struct LawFit {
  std::string law;
  RheologyQuantity quantity = RheologyQuantity::kFriction;
  std::vector<FittedParameter> parameters;
  LawCurve curve;
};

/// Steady profiles across the layer of one run, DEM or predicted, on the grid y.
struct Profile {
  RunLabel label;
  std::vector<double> y;           // [d]
  std::vector<double> velocity_x;  // [sqrt(g d)]
  std::vector<double> solids_fraction;
  std::vector<double> inertial_number;
  std::vector<double> pressure;      // P = tr(sigma)/3 [m g / d^2]
  std::vector<double> shear_stress;  // tau_yx [m g / d^2]
  std::vector<double> n1;            // sigma_xx - sigma_yy [m g / d^2]
  std::vector<double> n2;            // sigma_yy - sigma_zz [m g / d^2]
  std::string laws;                  // a predicted profile's laws ("all/mk", "patro2024")
};

/// A steady bulk flow predicted from fitted laws at one inclination.
struct BulkPrediction {
  std::string laws;   // where the laws came from: a fit ("all/mk") or built in ("patro2024")
  std::string model;  // the friction law: "mk" or "jfp"
  bool with_normal_stress_differences = true;
  double theta_deg = kMissing;
  double layer_height = kMissing;  // settled layer height the prediction is for [d]
  double inertial_number = kMissing;
  double solids_fraction = kMissing;
  double bulk_height = kMissing;  // [d]
  /// Empty inside the range the laws were calibrated on; else why not (the predict stage's
  /// "outside the calibrated range (...)").
  std::string outside_calibration;
};

enum class SpectrumQuantity { kCentreOfMass, kBulkHeight, kKineticEnergy };

/// Amplitude spectrum of a steady time series.
struct Spectrum {
  RunLabel label;
  SpectrumQuantity quantity = SpectrumQuantity::kCentreOfMass;
  std::vector<double> frequency;  // [1 / sqrt(d/g)]
  std::vector<double> amplitude;  // in the unit of the quantity
  double dominant_frequency = kMissing;
  bool dominant = true;  // false: the sample's verdict was "no dominant peak"
};

/// One configuration of the speed-accuracy study: its cost and its error for one quantity.
struct AccuracyPoint {
  std::string quantity;              // e.g. "I", "phi", "v_x"
  std::string configuration;         // e.g. "dt=tc/25, 4000 particles"
  double cost_s = kMissing;          // CPU seconds of the configuration's flow to its steady result
  double relative_error = kMissing;  // |x - x_ref| / |x_ref| (absolute |x - x_ref| for N1/P, N2/P)
  double z = kMissing;  // |x - x_ref| / sqrt(s^2 + s_ref^2): within its statistical error if <= 2
};

/// A fit judged out of sample (fit/out_of_sample.h): each run left out in turn, predicted by
/// the laws that `method` fits to the others.
struct OutOfSampleRow {
  std::string fit;     // the fit's name/model
  std::string method;  // "points" or "profiles"
  double chi2_per_sample = kMissing;
  double rms_bulk_pull = kMissing;
  double predicted_runs = kMissing;
};

struct ReportData {
  std::string title = "chuteflow report";
  std::vector<OutOfSampleRow> out_of_sample;
  std::vector<RunRecord> runs;
  std::vector<FlowSeries> series;
  std::vector<ContactFigures> contacts;  // one per flow that stored them
  std::vector<BulkRow> bulk;
  std::vector<RheologyPoint> rheology;
  std::vector<LawFit> fits;
  std::vector<Profile> profiles;            // DEM
  std::vector<Profile> predicted_profiles;  // matched to DEM by label.run_id
  std::vector<BulkPrediction> predictions;
  std::vector<Spectrum> spectra;
  std::vector<AccuracyPoint> accuracy;
};

}  // namespace chuteflow::pipeline::report
