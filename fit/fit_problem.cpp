#include "fit/fit_problem.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <limits>
#include <optional>
#include <sstream>

#include "fit/errors.h"

namespace chuteflow::fit::detail {
namespace {

/// A parameter takes part in the Jacobian's null space when its weight there (the sum of its
/// squared components in the null vectors) exceeds this: any real component lets it move
/// without bound; 1e-6 (a component of 1e-3) only keeps out rounding.
constexpr double kNullSpaceWeight = 1.0e-6;

double chi2_of(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& ids) {
  ceres::Problem::EvaluateOptions eval;
  eval.residual_blocks = ids;
  eval.apply_loss_function = false;
  double cost = 0.0;
  problem.Evaluate(eval, &cost, nullptr, nullptr, nullptr);
  return 2.0 * cost;
}

/// The parameters (flattened over blocks) that the Jacobian's numerical null space involves,
/// from the SVD of the column-normalised Jacobian (scale-free); nullopt where the Jacobian cannot
/// be evaluated at the solution (a profile fit whose laws give some run no steady flow there):
/// then no parameter is determined.
std::optional<std::vector<bool>> null_space_parameters(ceres::Problem& problem,
                                                       const std::vector<LawBlock>& blocks,
                                                       double min_reciprocal_condition_number) {
  ceres::Problem::EvaluateOptions eval;
  for (const auto& b : blocks)
    eval.parameter_blocks.push_back(const_cast<double*>(b.values.data()));
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(eval, nullptr, nullptr, nullptr, &crs)) return std::nullopt;
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jacobian(r, crs.cols[k]) = crs.values[k];
  }
  std::vector<bool> involved(static_cast<std::size_t>(crs.num_cols), false);
  for (int c = 0; c < crs.num_cols; ++c) {
    const double norm = jacobian.col(c).norm();
    if (norm > 0.0) {
      jacobian.col(c) /= norm;
    } else {
      involved[static_cast<std::size_t>(c)] = true;  // the data do not touch it at all
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  const double cut = (s.size() > 0 ? s(0) : 0.0) * std::sqrt(min_reciprocal_condition_number);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(crs.num_cols);
  for (int i = 0; i < crs.num_cols; ++i) {
    const double sigma = i < s.size() ? s(i) : 0.0;
    if (sigma <= cut) weight += svd.matrixV().col(i).cwiseAbs2();
  }
  for (int c = 0; c < crs.num_cols; ++c) {
    if (weight(c) > kNullSpaceWeight) involved[static_cast<std::size_t>(c)] = true;
  }
  return involved;
}

/// Covariance of every parameter (flattened), NaN where it could not be computed. Tries the
/// full-rank computation first (unless the rank test already found a null space); on failure
/// the pseudo-inverse.
Eigen::MatrixXd covariance_of(ceres::Problem& problem, std::vector<LawBlock>& blocks,
                              const FitOptions& options, bool rank_deficient, bool* full_rank) {
  std::size_t total = 0;
  for (const auto& b : blocks) total += b.values.size();
  Eigen::MatrixXd covariance =
      Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(total), static_cast<Eigen::Index>(total),
                                std::numeric_limits<double>::quiet_NaN());
  std::vector<const double*> pointers;
  for (const auto& b : blocks) pointers.push_back(b.values.data());
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t i = 0; i < pointers.size(); ++i) {
    for (std::size_t k = i; k < pointers.size(); ++k) pairs.emplace_back(pointers[i], pointers[k]);
  }
  *full_rank = false;
  for (const int null_space_rank : {0, -1}) {
    if (rank_deficient && null_space_rank == 0) continue;
    ceres::Covariance::Options o;
    o.algorithm_type = ceres::DENSE_SVD;
    o.min_reciprocal_condition_number = options.min_reciprocal_condition_number;
    o.null_space_rank = null_space_rank;
    ceres::Covariance cov(o);
    if (!cov.Compute(pairs, &problem)) continue;
    *full_rank = null_space_rank == 0;
    Eigen::Index row = 0;
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      Eigen::Index col = row;
      for (std::size_t k = i; k < blocks.size(); ++k) {
        const auto ni = static_cast<Eigen::Index>(blocks[i].values.size());
        const auto nk = static_cast<Eigen::Index>(blocks[k].values.size());
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(ni, nk);
        cov.GetCovarianceBlock(pointers[i], pointers[k], block.data());
        covariance.block(row, col, ni, nk) = block;
        covariance.block(col, row, nk, ni) = block.transpose();
        col += nk;
      }
      row += static_cast<Eigen::Index>(blocks[i].values.size());
    }
    break;
  }
  return covariance;
}

/// P(X >= chi2) for X ~ chi^2 with `dof` degrees of freedom.
double chi2_survival(double chi2, double dof) {
  const boost::math::chi_squared_distribution<double> distribution(dof);
  return boost::math::cdf(boost::math::complement(distribution, std::max(chi2, 0.0)));
}

std::string format(double x) {
  std::ostringstream out;
  out.precision(3);
  out << x;
  return out.str();
}

}  // namespace

std::vector<LawBlock> selected_blocks(const FitOptions& options) {
  std::vector<LawBlock> blocks;
  for (const auto& slot : kSlots) {
    const std::string& name = options.laws.*slot.name;
    if (name == kNone) continue;
    LawBlock block{law_from_name(name), {}, {}};
    const auto initial = initial_parameters_of(block.law);
    const auto bounds = bounds_of(block.law);
    for (std::size_t i = 0; i < initial.size(); ++i) {
      const std::string label = block.label(i);
      const auto b = options.bounds.find(label);
      const auto v = options.initial.find(label);
      block.bounds.push_back(b == options.bounds.end() ? bounds[i] : b->second);
      block.values.push_back(v == options.initial.end() ? initial[i] : v->second);
      if (block.values.back() < block.bounds.back().lower ||
          block.values.back() > block.bounds.back().upper) {
        throw FitInputError("fit.initial." + label + " = " + std::to_string(block.values.back()) +
                            ": must lie within its bounds [" +
                            std::to_string(block.bounds.back().lower) + ", " +
                            std::to_string(block.bounds.back().upper) + "]");
      }
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

void add_blocks(ceres::Problem& problem, std::vector<LawBlock>& blocks) {
  for (auto& block : blocks) {
    problem.AddParameterBlock(block.values.data(), static_cast<int>(block.values.size()));
    for (std::size_t i = 0; i < block.values.size(); ++i) {
      problem.SetParameterLowerBound(block.values.data(), static_cast<int>(i),
                                     block.bounds[i].lower);
      problem.SetParameterUpperBound(block.values.data(), static_cast<int>(i),
                                     block.bounds[i].upper);
    }
  }
}

ceres::LossFunction* make_loss(const FitOptions& options) {
  switch (options.loss) {
    case LossKind::kNone:
      return nullptr;
    case LossKind::kHuber:
      return new ceres::HuberLoss(options.loss_scale);
    case LossKind::kCauchy:
      return new ceres::CauchyLoss(options.loss_scale);
  }
  return nullptr;
}
ceres::Solver::Options solver_options(const FitOptions& options) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = options.max_iterations;
  o.function_tolerance = 1.0e-12;
  o.gradient_tolerance = 1.0e-12;
  o.parameter_tolerance = 1.0e-12;
  o.logging_type = ceres::SILENT;
  return o;
}

FitResult assemble(ceres::Problem& problem, std::vector<LawBlock>& blocks,
                   const ResidualGroups& groups, const ceres::Solver::Summary& summary,
                   const FitOptions& options, std::size_t nuisance_parameters) {
  FitResult result;
  result.options = options;
  result.solution_usable = summary.IsSolutionUsable();
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  result.ceres_report = summary.FullReport();

  std::vector<ceres::ResidualBlockId> all;
  for (const auto& [name, ids] : groups) {
    ResidualGroup g{name, chi2_of(problem, ids), 0};
    for (const auto id : ids) {
      g.residuals +=
          static_cast<std::size_t>(problem.GetCostFunctionForResidualBlock(id)->num_residuals());
    }
    result.groups.push_back(g);
    all.insert(all.end(), ids.begin(), ids.end());
  }
  result.chi2 = chi2_of(problem, all);
  for (const auto& g : result.groups) result.residuals += g.residuals;
  result.parameters = nuisance_parameters;
  for (const auto& b : blocks) result.parameters += b.values.size();
  const double n = static_cast<double>(result.residuals);
  const double k = static_cast<double>(result.parameters);
  result.chi2_per_dof = n > k ? result.chi2 / (n - k) : std::nan("");  // null in JSON
  result.aic = result.chi2 + 2.0 * k;
  result.bic = result.chi2 + k * std::log(n);
  result.chi2_p_value = n > k ? chi2_survival(result.chi2, n - k) : std::nan("");
  result.covariance_scale = result.chi2_p_value < options.misspecified_below_p
                                ? result.chi2_per_dof
                                : 1.0;  // a NaN p-value (no dof) compares false: unscaled

  std::size_t total = 0;
  for (const auto& b : blocks) total += b.values.size();
  const std::optional<std::vector<bool>> evaluated =
      null_space_parameters(problem, blocks, options.min_reciprocal_condition_number);
  const std::vector<bool> null_space = evaluated.value_or(std::vector<bool>(total, true));
  const bool rank_deficient =
      std::find(null_space.begin(), null_space.end(), true) != null_space.end();
  bool full_rank = false;
  // Ceres' covariance evaluates the same Jacobian and does not survive its failure (SIGSEGV in
  // the dense SVD): without a Jacobian the covariance stays NaN.
  const auto n_total = static_cast<Eigen::Index>(total);
  const Eigen::MatrixXd covariance =
      evaluated
          ? Eigen::MatrixXd(result.covariance_scale *
                            covariance_of(problem, blocks, options, rank_deficient, &full_rank))
          : Eigen::MatrixXd::Constant(n_total, n_total, std::numeric_limits<double>::quiet_NaN());
  result.covariance_computed = covariance.allFinite() || full_rank;

  std::vector<bool> identifiable;
  std::size_t flat = 0;
  for (const auto& b : blocks) {
    FittedLaw law{std::string(name_of(b.law)),
                  std::string(quantity_name(quantity_of(b.law))),
                  {},
                  std::nullopt,
                  0,
                  std::nullopt,
                  std::nullopt};
    for (std::size_t i = 0; i < b.values.size(); ++i, ++flat) {
      ParameterEstimate e;
      e.name = std::string(parameter_names_of(b.law)[i]);
      const double value = b.values[i];
      if (result.solution_usable) e.estimate = value;
      const double variance =
          covariance(static_cast<Eigen::Index>(flat), static_cast<Eigen::Index>(flat));
      const double std_error = variance >= 0.0 ? std::sqrt(variance) : std::nan("");
      const double bound_tolerance = 1.0e-9 * (1.0 + std::abs(value));
      e.at_bound = std::abs(value - b.bounds[i].lower) < bound_tolerance ||
                   std::abs(value - b.bounds[i].upper) < bound_tolerance;
      const double threshold =
          options.unidentifiable_ratio * std::max(std::abs(value), options.parameter_scale);
      if (!result.solution_usable) {
        e.note = "unidentifiable: no usable solution (" + result.termination + ")";
      } else if (null_space[flat]) {
        e.note = "unidentifiable: in the null space of the Jacobian (rank-deficient)";
      } else if (!std::isfinite(std_error)) {
        e.note = "unidentifiable: covariance not computable";
      } else if (std_error > threshold) {
        e.note = "unidentifiable: std error " + format(std_error) + " > " + format(threshold);
      } else if (e.at_bound) {
        e.note = "at a bound: the data push it past its physical range";
      } else {
        e.identifiable = true;
        e.value = value;
        e.std_error = std_error;
      }
      identifiable.push_back(e.identifiable);
      result.correlation_labels.push_back(b.label(i));
      law.parameters.push_back(std::move(e));
    }
    result.laws.push_back(std::move(law));
  }
  const auto count = identifiable.size();
  result.correlation.assign(count, std::vector<std::optional<double>>(count));
  result.covariance.assign(count * count, std::nan(""));
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t j = 0; j < count; ++j) {
      if (!identifiable[i] || !identifiable[j]) continue;
      const auto ii = static_cast<Eigen::Index>(i);
      const auto jj = static_cast<Eigen::Index>(j);
      result.covariance[i * count + j] = covariance(ii, jj);
      result.correlation[i][j] =
          covariance(ii, jj) / std::sqrt(covariance(ii, ii) * covariance(jj, jj));
    }
  }
  return result;
}

void check_residuals(std::size_t residuals) {
  if (residuals == 0) {
    throw FitInputError(
        "fit: no residual: no point or profile sample has a usable value and error");
  }
}

}  // namespace chuteflow::fit::detail
