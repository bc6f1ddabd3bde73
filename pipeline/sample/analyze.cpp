#include "pipeline/sample/analyze.h"

#include "pipeline/sample/errors.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace chuteflow::pipeline::sample {
namespace {

using dem::measure::ProfileFrame;

constexpr std::size_t kMinSpectrumSamples = 16;
constexpr std::size_t kFewBlocks = 10;
constexpr double kCoverageTolerance = 1.0e-9;

std::span<const ProfileFrame> frames_in_window(std::span<const ProfileFrame> frames, double start,
                                               double end) {
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (!(frames[i].time > frames[i - 1].time)) {
      throw DataError("profile frames: time[" + std::to_string(i) +
                      "] = " + std::to_string(frames[i].time) + " must be > the time before it");
    }
  }
  const auto first = std::find_if(frames.begin(), frames.end(),
                                  [start](const ProfileFrame& f) { return f.time >= start; });
  const auto last =
      std::find_if(first, frames.end(), [end](const ProfileFrame& f) { return f.time > end; });
  return {first, last};
}

/// Per-frame bulk observables whose autocorrelation sets the block length.
struct FrameObservables {
  std::vector<double> phi, vx, syy, tau_yx;
};

FrameObservables bulk_observables(std::span<const ProfileFrame> frames, const ProfileSums& sums,
                                  const BulkRegion& bulk) {
  FrameObservables out;
  std::vector<LinearVelocity> mean_velocity(sums.bins.count);
  for (std::size_t b = 0; b < sums.bins.count; ++b) {
    mean_velocity[b] = LinearVelocity::fit(BinMoments::of(sums, b));
  }
  const double bins = static_cast<double>(bulk.last_bin - bulk.first_bin + 1);
  for (const ProfileFrame& frame : frames) {
    double volume = 0.0;
    double mass = 0.0;
    double momentum_x = 0.0;
    Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
    for (std::size_t b = bulk.first_bin; b <= bulk.last_bin; ++b) {
      volume += frame.volume[b];
      mass += frame.mass[b];
      momentum_x += frame.momentum[b].x();
      stress += frame_stress(frame, b, mean_velocity[b]);
    }
    out.phi.push_back(volume / (bins * frame.bin_volume()));
    out.vx.push_back(mass > 0.0 ? momentum_x / mass : 0.0);
    out.syy.push_back(stress(1, 1) / bins);
    out.tau_yx.push_back(stress(1, 0) / bins);
  }
  return out;
}

double largest_autocorrelation_time(const FrameObservables& o) {
  double tau = 1.0;
  for (const auto* series : {&o.phi, &o.vx, &o.syy, &o.tau_yx}) {
    tau = std::max(tau, autocorrelation_time(*series).tau);
  }
  return tau;
}

/// Scalars recomputed for each block as for the whole window.
struct WindowScalars {
  double inertial_number = kNaN, phi = kNaN, friction = kNaN, n1_over_p = kNaN, n2_over_p = kNaN,
         pressure = kNaN, shear_rate = kNaN, slip_velocity = kNaN, free_surface = kNaN;
};

WindowScalars window_scalars(const ProfileColumns& p, const ProfileSums& sums,
                             const BulkRegion& bulk, const SampleConfig& config) {
  const double slip_top = config.base_top + config.slip_layer_thickness;
  return {.inertial_number = bulk_mean(p.inertial_number, bulk),
          .phi = bulk_mean(p.phi, bulk),
          .friction = bulk_mean(p.friction, bulk),
          .n1_over_p = bulk_mean(p.n1_over_p, bulk),
          .n2_over_p = bulk_mean(p.n2_over_p, bulk),
          .pressure = bulk_mean(p.pressure, bulk),
          .shear_rate = bulk_mean(p.shear_rate, bulk),
          .slip_velocity = mean_velocity_in(sums, config.base_top, slip_top).x(),
          .free_surface = free_surface_height(p, config.bulk)};
}

struct WindowValues {
  ProfileColumns profiles;
  WindowScalars scalars;
};

WindowValues window_values(std::span<const ProfileFrame> frames, const BulkRegion& bulk,
                           const SampleConfig& config) {
  const ProfileSums sums = sum_frames(frames);
  WindowValues values;
  values.profiles = derive_profiles(sums, config.shear_rate_half_window);
  values.scalars = window_scalars(values.profiles, sums, bulk, config);
  return values;
}

/// Per bin and column, the standard error of the block values (y keeps the bin centres).
ProfileColumns profile_errors(const ProfileColumns& full, const std::vector<WindowValues>& blocks) {
  ProfileColumns errors = full;
  const auto error_columns = ProfileColumns::column_pointers(errors);
  std::vector<std::vector<const std::vector<double>*>> block_columns;
  for (const auto& block : blocks) {
    block_columns.push_back(ProfileColumns::column_pointers(block.profiles));
  }
  std::vector<double> values(blocks.size());
  for (std::size_t c = 1; c < error_columns.size(); ++c) {
    for (std::size_t b = 0; b < full.size(); ++b) {
      for (std::size_t k = 0; k < blocks.size(); ++k) values[k] = (*block_columns[k][c])[b];
      (*error_columns[c])[b] = standard_error_of_blocks(values);
    }
  }
  return errors;
}

Estimate scalar_estimate(const WindowScalars& full, const std::vector<WindowValues>& blocks,
                         double WindowScalars::*field) {
  std::vector<double> values;
  for (const auto& block : blocks) values.push_back(block.scalars.*field);
  return {full.*field, standard_error_of_blocks(values)};
}

void check_coverage(std::span<const ProfileFrame> frames, std::vector<std::string>& warnings) {
  for (const ProfileFrame& frame : frames) {
    double mass = 0.0;
    for (double m : frame.mass) mass += m;
    if (std::abs(mass - frame.total_mass) > kCoverageTolerance * frame.total_mass) {
      warnings.push_back("frame at t = " + std::to_string(frame.time) + ": bins hold " +
                         std::to_string(mass) + " of total mass " +
                         std::to_string(frame.total_mass) + "; widen the bins");
      return;
    }
  }
}

std::optional<Spectrum> spectrum_of(std::span<const double> time, std::span<const double> value,
                                    const char* name, const SampleConfig& config,
                                    std::vector<std::string>& warnings) {
  if (time.size() < kMinSpectrumSamples) {
    warnings.push_back(
        std::string("spectrum of ") + name + ": " + std::to_string(time.size()) +
        " samples in the steady window, need >= " + std::to_string(kMinSpectrumSamples));
    return std::nullopt;
  }
  return amplitude_spectrum(time, value, config.spectrum_max_frequency);
}

void time_series_results(const TimeSeries& series, const SampleConfig& config,
                         SampleResult& result) {
  const std::size_t begin = series.first_at_or_after(result.window_start);
  const auto tail = [&](const std::vector<double>& column) {
    return std::span<const double>(column).subspan(begin);
  };
  const BlockAverage surface = block_average_auto(tail(series.surface_height));
  result.engine_surface_height = {surface.mean, surface.error};
  result.spectra.y_com =
      spectrum_of(tail(series.time), tail(series.y_com), "y_com", config, result.warnings);
  result.spectra.kinetic_energy =
      spectrum_of(tail(series.time), tail(series.kinetic_energy_per_particle), "kinetic energy",
                  config, result.warnings);
}

void bulk_height_results(const FrameObservables& observables, std::span<const ProfileFrame> window,
                         const SampleConfig& config, SampleResult& result) {
  if (std::isnan(config.settled_height) || std::isnan(config.settled_phi)) {
    result.warnings.push_back("h_bulk: settled_height or settled_phi unknown");
    return;
  }
  const double h0 = config.settled_height * config.settled_phi;
  const Estimate& phi = result.bulk_averages.phi;
  result.h_bulk = {h0 / phi.value, h0 / phi.value * phi.error / phi.value};
  for (std::size_t i = 0; i < window.size(); ++i) {
    result.h_bulk_series.time.push_back(window[i].time);
    result.h_bulk_series.value.push_back(h0 / observables.phi[i]);
  }
  result.spectra.h_bulk = spectrum_of(result.h_bulk_series.time, result.h_bulk_series.value,
                                      "h_bulk", config, result.warnings);
}

}  // namespace

SampleResult analyze(const TimeSeries& series, std::span<const ProfileFrame> frames,
                     const SampleConfig& config) {
  config.validate();
  SampleResult result;
  result.steady = detect_steady_state(series, config.steady);
  if (!frames.empty()) result.theta_rad = frames.front().theta_rad;
  if (result.steady.verdict != FlowVerdict::steady) return result;

  result.window_start = result.steady.onset_time;
  result.window_end = result.steady.end_time;
  const auto window = frames_in_window(frames, result.window_start, result.window_end);
  result.frame_count = window.size();
  if (window.size() < 2) {
    result.warnings.push_back("steady window holds " + std::to_string(window.size()) +
                              " profile frames: no profiles");
    return result;
  }
  check_coverage(window, result.warnings);
  const ProfileSums sums = sum_frames(window);
  const double width = sums.bins.width;
  result.profiles = derive_profiles(sums, config.shear_rate_half_window);
  result.bulk = find_bulk_region(result.profiles, width, config.bulk);
  result.balance = check_momentum_balance(result.profiles, width, sums.theta_rad, result.bulk,
                                          config.balance_tolerance);
  time_series_results(series, config, result);
  if (!result.bulk.found) {
    result.warnings.push_back("no bulk region: phi(y) has no plateau two bins wide");
    result.profile_errors = result.profiles;
    ProfileColumns::for_each(result.profile_errors, [](std::string_view name, auto& column) {
      if (name != "y") std::fill(column.begin(), column.end(), kNaN);
    });
    return result;
  }
  result.rheology_valid = true;

  const FrameObservables observables = bulk_observables(window, sums, result.bulk);
  result.autocorrelation_time_frames = largest_autocorrelation_time(observables);
  result.block_length_frames = block_length_for(result.autocorrelation_time_frames, window.size());
  std::vector<WindowValues> blocks;
  for (const auto& [begin, end] : block_ranges(window.size(), result.block_length_frames)) {
    blocks.push_back(window_values(window.subspan(begin, end - begin), result.bulk, config));
  }
  result.block_count = blocks.size();
  if (result.block_count < kFewBlocks) {
    result.warnings.push_back("only " + std::to_string(result.block_count) +
                              " independent blocks in the steady window: error bars are rough");
  }
  result.profile_errors = profile_errors(result.profiles, blocks);

  const WindowScalars full = window_scalars(result.profiles, sums, result.bulk, config);
  BulkAverages& bulk = result.bulk_averages;
  bulk.inertial_number = scalar_estimate(full, blocks, &WindowScalars::inertial_number);
  bulk.phi = scalar_estimate(full, blocks, &WindowScalars::phi);
  bulk.friction = scalar_estimate(full, blocks, &WindowScalars::friction);
  bulk.n1_over_p = scalar_estimate(full, blocks, &WindowScalars::n1_over_p);
  bulk.n2_over_p = scalar_estimate(full, blocks, &WindowScalars::n2_over_p);
  bulk.pressure = scalar_estimate(full, blocks, &WindowScalars::pressure);
  bulk.shear_rate = scalar_estimate(full, blocks, &WindowScalars::shear_rate);
  result.slip_velocity = scalar_estimate(full, blocks, &WindowScalars::slip_velocity);
  result.free_surface_height = scalar_estimate(full, blocks, &WindowScalars::free_surface);
  bulk_height_results(observables, window, config, result);
  return result;
}

}  // namespace chuteflow::pipeline::sample
