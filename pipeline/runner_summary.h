// What `chuteflow run` prints when it ends and `chuteflow status` prints per stage, from the
// catalog: the results of the workflow's samples (θ, verdict, I, φ, μ with their errors), the
// stages' warnings (a prediction outside its laws' calibrated range, unidentifiable laws, a flow
// that came to rest, ...: report::warning_of) and where the catalog, the report and the VTK
// snapshots are.
#pragma once

#include "pipeline/plan.h"
#include "pipeline/resolve.h"

#include "db/catalog.h"

#include <filesystem>
#include <ostream>
#include <string>

namespace chuteflow::pipeline {

/// The warning of a node's recorded result; empty when it has none (or no result).
std::string stage_warning(const Resolution& resolution);

/// The results table, the warnings and the paths, after a run.
void print_run_results(std::ostream& out, const Plan& plan, Resolver& resolver,
                       const db::Catalog& catalog);

}  // namespace chuteflow::pipeline
