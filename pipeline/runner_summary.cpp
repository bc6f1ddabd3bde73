#include "pipeline/runner_summary.h"

#include "pipeline/report/catalog_loader.h"
#include "pipeline/stages/stage_configs.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace chuteflow::pipeline {

namespace {

/// "0.312 ± 0.004", "—" when unknown.
std::string with_error(const db::Measured& m) {
  if (!std::isfinite(m.value)) return "—";
  char text[64];
  if (std::isfinite(m.err) && m.err > 0.0) {
    std::snprintf(text, sizeof text, "%.4g ± %.2g", m.value, m.err);
  } else {
    std::snprintf(text, sizeof text, "%.4g", m.value);
  }
  return text;
}

/// A cell of `width` display columns (the "±" and "—" are one column, several bytes).
std::string padded(const std::string& text, std::size_t width) {
  std::size_t columns = 0;
  for (const char c : text) columns += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return text + std::string(columns < width ? width - columns : 1, ' ');
}

void print_table(std::ostream& out, const Plan& plan, Resolver& resolver,
                 const db::Catalog& catalog) {
  std::vector<std::string> rows;
  for (const PlanNode& node : plan.nodes) {
    if (node.request.stage != StageKind::sample) continue;
    const Resolution& resolution = resolver.resolve(node.request);
    if (!resolution.existing) continue;
    const db::Execution& e = resolution.existing->execution;
    const std::optional<db::BulkResult> bulk = catalog.bulk(e.id);
    if (!bulk) continue;
    // As the bulk view words it (a catalog before verdicts: from the execution's status).
    std::string verdict = bulk->verdict;
    if (verdict.empty())
      verdict = e.status == db::Status::kDone ? "steady" : std::string(db::to_string(e.status));
    char theta[32];
    std::snprintf(theta, sizeof theta, "%g", bulk->theta_deg.value);
    rows.push_back("  " + padded(theta, 7) + padded(verdict, 16) +
                   padded(with_error(bulk->inertial_number), 18) +
                   padded(with_error(bulk->phi), 18) + padded(with_error(bulk->mu), 18) +
                   node.request.label);
  }
  if (rows.empty()) return;
  out << "results (every column: chuteflow query bulk):\n  " << padded("theta", 7)
      << padded("verdict", 16) << padded("I", 18) << padded("phi", 18) << padded("mu", 18)
      << "scene\n";
  for (const std::string& row : rows) out << row << "\n";
}

// (The causes of unstable results follow in their own list.)
void print_warnings(std::ostream& out, const Plan& plan, Resolver& resolver) {
  int count = 0;
  for (const PlanNode& node : plan.nodes) {
    const Resolution& resolution = resolver.resolve(node.request);
    if (resolution.existing && resolution.existing->execution.status == db::Status::kUnstable)
      continue;
    const std::string warning = stage_warning(resolution);
    if (warning.empty()) continue;
    if (count++ == 0) out << "warnings:\n";
    out << "  " << node.request.title() << ": " << warning << "\n";
  }
}

void print_paths(std::ostream& out, const Plan& plan, Resolver& resolver,
                 const db::Catalog& catalog) {
  out << "catalog: " << std::filesystem::absolute(catalog.path()).string() << "\n";
  for (const PlanNode& node : plan.nodes) {
    if (node.request.stage != StageKind::report || !resolver.resolve(node.request).existing)
      continue;
    const std::filesystem::path page =
        std::filesystem::path(node.request.config.value("output", "report")) / "index.html";
    if (std::filesystem::exists(page)) {
      out << "report:  " << std::filesystem::absolute(page).string() << "\n";
    }
  }
  for (const PlanNode& node : plan.nodes) {
    const Resolution& resolution = resolver.resolve(node.request);
    if (node.request.stage != StageKind::flow || !resolution.existing) continue;
    const VtkSettings vtk = VtkSettings::from_json(node.request.config);
    if (vtk.interval <= 0.0) continue;
    const std::filesystem::path index =
        vtk.run_folder(catalog.path(), resolution.key_hash) / "flow.vtk.series";
    if (std::filesystem::exists(index)) {
      out << "VTK:     " << node.request.title() << ": " << index.string() << "\n";
    }
  }
}

}  // namespace

std::string stage_warning(const Resolution& resolution) {
  return resolution.existing ? report::warning_of(resolution.existing->execution) : std::string();
}

void print_run_results(std::ostream& out, const Plan& plan, Resolver& resolver,
                       const db::Catalog& catalog) {
  print_table(out, plan, resolver, catalog);
  print_warnings(out, plan, resolver);
  print_paths(out, plan, resolver, catalog);
}

}  // namespace chuteflow::pipeline
