#include "pipeline/sample/steady_state.h"

#include "pipeline/errors.h"
#include "pipeline/sample/errors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace chuteflow::pipeline::sample {
namespace {

constexpr std::array<std::pair<FlowVerdict, std::string_view>, 4> kVerdictNames{{
    {FlowVerdict::steady, "steady"},
    {FlowVerdict::accelerating, "accelerating"},
    {FlowVerdict::decelerating, "decelerating"},
    {FlowVerdict::arrested, "arrested"},
}};

constexpr double kT95Fraction = 0.95;

/// Centred moving average over `window` samples (shrinking at the ends).
std::vector<double> moving_average(std::span<const double> x, std::size_t window) {
  const std::size_t half = window / 2;
  std::vector<double> prefix(x.size() + 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) prefix[i + 1] = prefix[i] + x[i];
  std::vector<double> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t lo = i >= half ? i - half : 0;
    const std::size_t hi = std::min(x.size(), i + half + 1);
    out[i] = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  }
  return out;
}

struct Trend {
  bool rising = false;
  bool falling = false;
};

Trend classify_trend(double relative_change, double z, const SteadyStateRule& rule) {
  const bool significant = std::abs(z) > rule.significance;
  return {.rising = significant && relative_change > rule.relative_tolerance,
          .falling = significant && relative_change < -rule.relative_tolerance};
}

}  // namespace

std::string_view to_string(FlowVerdict verdict) {
  for (const auto& [value, name] : kVerdictNames) {
    if (value == verdict) return name;
  }
  return "unknown";
}

FlowVerdict flow_verdict_from_string(std::string_view name) {
  for (const auto& [value, known] : kVerdictNames) {
    if (known == name) return value;
  }
  throw DataError("flow verdict = \"" + std::string(name) +
                  "\": must be one of steady, accelerating, decelerating, arrested");
}

void SteadyStateRule::validate() const {
  require_config(tail_fraction > 0.0 && tail_fraction <= 0.5, "sample.steady.tail_fraction",
                 tail_fraction, "must satisfy 0 < f <= 0.5");
  require_config(relative_tolerance > 0.0 && relative_tolerance < 1.0,
                 "sample.steady.relative_tolerance", relative_tolerance,
                 "must satisfy 0 < tol < 1");
  require_config(significance > 0.0, "sample.steady.significance", significance, "must be > 0");
  require_config(arrest_fraction >= 0.0 && arrest_fraction < 1.0, "sample.steady.arrest_fraction",
                 arrest_fraction, "must satisfy 0 <= f < 1");
  require_config(arrest_floor >= 0.0, "sample.steady.arrest_floor", arrest_floor, "must be >= 0");
}

SteadyState detect_steady_state(const TimeSeries& series, const SteadyStateRule& rule) {
  series.validate();
  rule.validate();
  const std::span<const double> time(series.time);
  const std::span<const double> ke(series.kinetic_energy_per_particle);
  const std::size_t n = ke.size();
  const auto tail_length = static_cast<std::size_t>(std::floor(rule.tail_fraction * n));
  if (tail_length < 8) {
    throw DataError("steady state: the tail holds " + std::to_string(tail_length) + " samples of " +
                    std::to_string(n) + ", need >= 8");
  }
  const std::size_t tail_begin = n - tail_length;
  const std::size_t previous_begin = tail_begin - tail_length;
  const auto tail = ke.subspan(tail_begin);
  const auto previous = ke.subspan(previous_begin, tail_length);
  const auto tail_time = time.subspan(tail_begin);

  SteadyState result;
  result.tail_start_time = time[tail_begin];
  result.end_time = time.back();
  const BlockAverage tail_mean = block_average_auto(tail);
  result.steady_kinetic_energy = {tail_mean.mean, tail_mean.error};

  const AutocorrelationTime tau = autocorrelation_time(tail);
  const std::vector<double> smoothed = moving_average(ke, block_length_for(tau.tau, n));
  const double peak = *std::max_element(smoothed.begin(), smoothed.end());
  if (tail_mean.mean < rule.arrest_floor || tail_mean.mean < rule.arrest_fraction * peak) {
    result.verdict = FlowVerdict::arrested;
    return result;
  }

  const LineFit line = fit_line(tail_time, tail);
  const double slope_error =
      line.slope_error_independent * std::sqrt(autocorrelation_time(line.residuals).tau);
  const double duration = tail_time.back() - tail_time.front();
  result.growth_rate = {line.slope, slope_error};
  result.relative_growth_rate = {line.slope / tail_mean.mean, slope_error / tail_mean.mean};
  const Trend slope_trend =
      classify_trend(line.slope * duration / tail_mean.mean, line.slope / slope_error, rule);

  const BlockAverage previous_mean = block_average_auto(previous);
  const double difference = tail_mean.mean - previous_mean.mean;
  const double difference_error = std::hypot(tail_mean.error, previous_mean.error);
  result.rise_over_previous_window = {difference / tail_mean.mean,
                                      difference_error / tail_mean.mean};
  const Trend block_trend =
      classify_trend(difference / tail_mean.mean, difference / difference_error, rule);

  if (slope_trend.rising || block_trend.rising) {
    result.verdict = FlowVerdict::accelerating;
    return result;
  }
  if (slope_trend.falling || block_trend.falling) {
    result.verdict = FlowVerdict::decelerating;
    return result;
  }
  result.verdict = FlowVerdict::steady;
  const double steady = tail_mean.mean;
  const double tail_spread =
      std::sqrt(variance_of(std::span<const double>(smoothed).subspan(tail_begin)));
  const double band = std::max(rule.relative_tolerance * steady, rule.significance * tail_spread);
  std::size_t onset = n - 1;
  while (onset > 0 && std::abs(smoothed[onset - 1] - steady) <= band) --onset;
  result.onset_time = time[onset];
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(smoothed[i] - steady) <= (1.0 - kT95Fraction) * steady) {
      result.t95 = time[i];
      break;
    }
  }
  return result;
}

}  // namespace chuteflow::pipeline::sample
