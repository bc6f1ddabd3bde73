// The global fit: the laws' parameters fitted so that the profiles predicted from them match
// the DEM profiles of every run at once.
#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "fit/errors.h"
#include "fit/fit.h"
#include "fit/fit_problem.h"

#include "dem/units.h"

namespace chuteflow::fit {
namespace {


using detail::kNone;
using detail::LawBlock;
using detail::scalar_of;
using detail::view_from_blocks;

struct ProfileSample {
  ProfileField field;
  double y;
  double value;
  double error;
};

/// The residuals of one run's profiles against the profiles predicted from the laws. The bulk
/// I* is the chosen root of b(I; p) = 0 (double); I(p) = I* - b(I*; p) / b'(I*) carries the
/// implicit-function derivative dI/dp = -(db/dp) / (db/dI) into the Jets.
struct RunProfileResidual {
  const std::vector<LawBlock>* blocks = nullptr;
  double theta_rad = 0.0;
  double h_min = 0.0;
  double v_slip = 0.0;
  std::vector<ProfileSample> samples;
  PredictOptions predict;

  template <typename T>
  bool operator()(T const* const* p, T* residuals) const {
    std::vector<std::vector<double>> values(blocks->size());
    std::vector<const double*> pointers;
    for (std::size_t b = 0; b < blocks->size(); ++b) {
      for (std::size_t i = 0; i < (*blocks)[b].values.size(); ++i) {
        values[b].push_back(scalar_of(p[b][i]));
      }
      pointers.push_back(values[b].data());
    }
    const auto view_double = view_from_blocks<double>(*blocks, pointers.data());
    // Laws with k(0) <= 0 have no positive pressure at rest: not a state to solve (solve_bulk
    // would throw, and an exception must not cross Ceres).
    if (!(view_double.pressure_factor(0.0) > 0.0)) return false;
    const BulkSolution solution = solve_bulk(view_double, theta_rad, predict);
    if (!solution.inertial) return false;  // no steady flow here: Ceres shrinks its step
    const double root = *solution.inertial;
    const double tan_theta = std::tan(theta_rad);
    const auto view = view_from_blocks<T>(*blocks, p);
    const T inertial =
        T(root) - view.balance(T(root), tan_theta) / view_double.balance_slope(root, tan_theta);
    const BulkState<T> state = bulk_state(view, inertial, theta_rad, h_min, v_slip);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto& s = samples[k];
      residuals[k] = (T(s.value) - profile_value(state, s.field, s.y)) / T(s.error);
    }
    return true;
  }
};
}  // namespace

FitResult fit_profiles(std::span<const RunProfile> runs, const FitOptions& options) {
  options.validate();
  if (options.laws.friction == kNone || options.laws.dilatancy == kNone) {
    throw FitInputError("fit.laws: the profile fit needs a friction and a dilatancy law");
  }
  if (runs.empty()) throw FitInputError("fit_profiles: no runs");
  std::vector<LawBlock> blocks = detail::selected_blocks(options);
  ceres::Problem problem;
  detail::add_blocks(problem, blocks);
  ceres::LossFunction* loss = detail::make_loss(options);
  std::vector<double*> parameter_blocks;
  for (auto& b : blocks) parameter_blocks.push_back(b.values.data());

  std::vector<std::pair<std::string, std::vector<ceres::ResidualBlockId>>> groups;
  for (const auto field : kProfileFields) {
    groups.emplace_back(std::string(profile_field_name(field)),
                        std::vector<ceres::ResidualBlockId>{});
  }
  CalibratedRange range{0.0,
                        0.0,
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  std::set<std::string> run_ids;
  std::size_t samples = 0;
  for (const auto& run : runs) {
    run.validate();
    run_ids.insert(run.run_id);
    range.theta_min_deg = std::min(range.theta_min_deg, run.theta_deg);
    range.theta_max_deg = std::max(range.theta_max_deg, run.theta_deg);
    range.layer_height_min = std::min(*range.layer_height_min, run.h_min);
    range.layer_height_max = std::max(*range.layer_height_max, run.h_min);
    for (std::size_t f = 0; f < std::size(kProfileFields); ++f) {
      const ProfileField field = kProfileFields[f];
      if ((field == ProfileField::kN1 && options.laws.first_normal == kNone) ||
          (field == ProfileField::kN2 && options.laws.second_normal == kNone)) {
        continue;  // without the law, the model says nothing about that field
      }
      const auto& series = run.series(field);
      auto* functor = new RunProfileResidual{
          &blocks, units::radians_from_degrees(run.theta_deg), run.h_min, run.v_slip, {}, options.predict};
      for (std::size_t i = 0; i < series.value.size(); ++i) {
        if (run.y[i] < run.bulk_y_min || run.y[i] > run.bulk_y_max) continue;
        if (!detail::usable_sample(series.value[i], series.error[i])) continue;
        functor->samples.push_back({field, run.y[i], series.value[i], series.error[i]});
      }
      if (functor->samples.empty()) {
        delete functor;
        continue;
      }
      samples += functor->samples.size();
      auto* cost = new ceres::DynamicAutoDiffCostFunction<RunProfileResidual, 4>(functor);
      for (const auto& b : blocks) cost->AddParameterBlock(static_cast<int>(b.values.size()));
      cost->SetNumResiduals(static_cast<int>(functor->samples.size()));
      groups[f].second.push_back(problem.AddResidualBlock(cost, loss, parameter_blocks));
    }
  }
  std::erase_if(groups, [](const auto& g) { return g.second.empty(); });
  detail::check_residuals(samples);

  ceres::Solver::Summary summary;
  ceres::Solve(detail::solver_options(options), &problem, &summary);
  FitResult result = detail::assemble(problem, blocks, groups, summary, options, 0);
  result.method = "profiles";
  result.points = samples;
  result.runs.assign(run_ids.begin(), run_ids.end());

  // The calibrated I range: the bulk I the fitted laws give for the runs.
  std::vector<const double*> pointers;
  for (const auto& b : blocks) pointers.push_back(b.values.data());
  const auto view = view_from_blocks<double>(blocks, pointers.data());
  range.inertial_min = std::numeric_limits<double>::infinity();
  range.inertial_max = -std::numeric_limits<double>::infinity();
  for (const auto& run : runs) {
    const auto solution = solve_bulk(view, units::radians_from_degrees(run.theta_deg), options.predict);
    if (!solution.inertial) continue;
    range.inertial_min = std::min(range.inertial_min, *solution.inertial);
    range.inertial_max = std::max(range.inertial_max, *solution.inertial);
  }
  if (!std::isfinite(range.inertial_min)) range.inertial_min = range.inertial_max = 0.0;
  result.calibrated = range;
  return result;
}
}  // namespace chuteflow::fit
