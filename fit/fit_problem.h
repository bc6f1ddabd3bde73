// Internal to fit/: what the point-wise and the profile fit share. The selected laws'
// parameter blocks with their bounds, the solver set-up, and the assembly of a FitResult
// (covariance, identifiability, chi^2, information criteria) once Ceres has run.
#pragma once

#include <ceres/ceres.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "fit/bulk_model.h"
#include "fit/fit.h"

namespace chuteflow::fit::detail {

inline constexpr const char* kNone = "none";

inline double scalar_of(double x) {
  return x;
}
template <typename T, int N>
double scalar_of(const ceres::Jet<T, N>& x) {
  return scalar_of(x.a);
}

/// One selected law with its parameter block (values, bounds).
struct LawBlock {
  Law law;
  std::vector<double> values;
  std::vector<Bounds> bounds;

  std::string label(std::size_t i) const {
    return std::string(name_of(law)) + "." + std::string(parameter_names_of(law)[i]);
  }
};

/// The slots of a rheology in order, with the quantity each must describe.
struct Slot {
  const std::string LawSelection::*name;
  Quantity quantity;
  const char* field;
};
inline constexpr Slot kSlots[] = {
    {&LawSelection::friction, Quantity::kFriction, "fit.laws.friction"},
    {&LawSelection::dilatancy, Quantity::kSolidsFraction, "fit.laws.dilatancy"},
    {&LawSelection::first_normal, Quantity::kFirstNormalStress, "fit.laws.first_normal"},
    {&LawSelection::second_normal, Quantity::kSecondNormalStress, "fit.laws.second_normal"}};

inline bool usable_sample(double value, double error) {
  return std::isfinite(value) && std::isfinite(error) && error > 0.0;
}
/// A view of the rheology held by the parameter blocks `p` (slot order as in `blocks`).
template <typename T>
RheologyView<T> view_from_blocks(const std::vector<LawBlock>& blocks, T const* const* p) {
  RheologyView<T> view;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    view[quantity_of(blocks[b].law)] = {&blocks[b].law, p[b]};
  }
  return view;
}
using ResidualGroups = std::vector<std::pair<std::string, std::vector<ceres::ResidualBlockId>>>;

/// The selected laws in slot order, each with start values and bounds from the options.
std::vector<LawBlock> selected_blocks(const FitOptions& options);
void add_blocks(ceres::Problem& problem, std::vector<LawBlock>& blocks);
/// The robust loss of the options (nullptr for none); the problem takes ownership.
ceres::LossFunction* make_loss(const FitOptions& options);
ceres::Solver::Options solver_options(const FitOptions& options);

/// Everything a fit reports once Ceres has run: estimates, identifiability, correlations,
/// chi^2 and information criteria. `nuisance_parameters` (latent I) count in dof, AIC and BIC.
FitResult assemble(ceres::Problem& problem, std::vector<LawBlock>& blocks,
                   const ResidualGroups& groups, const ceres::Solver::Summary& summary,
                   const FitOptions& options, std::size_t nuisance_parameters);

/// Fewer residuals than parameters is allowed: the rank test then reports the parameters the
/// data leave open as unidentifiable. No residual at all is an input error.
void check_residuals(std::size_t residuals);

}  // namespace chuteflow::fit::detail
