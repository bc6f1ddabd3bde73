// Runs one stage execution: resolve the request (execution key from canonical config, input
// hashes and engine version), skip when a result with that key exists, else begin_execution,
// compute, and commit every output in ONE transaction (db::Catalog::commit_stage). An unstable
// simulation is recorded as `unstable` with the engine's message; any other error marks the
// execution failed and is rethrown. Bad input is reported before the catalog is written.
#pragma once

#include "pipeline/catalog_stack.h"
#include "pipeline/resolve.h"
#include "pipeline/stage_request.h"

#include "db/records.h"

#include <any>
#include <ostream>
#include <string>
#include <string_view>

namespace chuteflow::pipeline {

struct StageContext {
  CatalogStack& catalogs;
  int threads = 1;
  std::ostream& log;
  bool terminal = false;  // draw a progress bar (else periodic lines)
};

struct StageReport {
  db::ExecutionId execution;
  db::Status status = db::Status::kDone;
  bool up_to_date = false;  // nothing ran: the result was already in the catalog
  std::string key_hash;
  std::string message;
};

StageReport run_stage(const StageRequest& request, StageContext& context);

/// What a stage body gets: the request, its resolution (inputs found, typed config), its
/// running execution.
struct StageWork {
  const StageRequest& request;
  const Resolution& resolution;
  db::ExecutionId execution;
  StageContext& context;
  Resolver& resolver;

  /// The request's config as the registry parsed it (Config: the stage's config type).
  template <class Config>
  const Config& config() const {
    return std::any_cast<const Config&>(resolution.config);
  }
};

/// The verdict of a sampled run whose bulk row carries rheology.
inline constexpr std::string_view kSteadyVerdict = "steady";

/// Whether a sampled run feeds a fit: it is done and its bulk row is steady. A row without a
/// verdict was written before schema 3, when only steady runs had rows. (The catalog's `bulk`
/// view states the same rule in SQL as its status column.)
bool feeds_fit(const FoundExecution& sampled);

/// What the flow and sample stages read of a settled bed: its layer height and the bulk phi of
/// its bed, NaN where unknown (a bed too thin for a bulk slab reports phi = 0).
struct SettledBed {
  double height = 0.0;
  double phi = 0.0;
};
SettledBed settled_bed(const FoundExecution& settled);

/// The bytes of the output artifact `role` of an input execution; throws InputError if absent.
std::vector<std::byte> read_input_artifact(const FoundExecution& input, const std::string& role);

/// Stores a text (JSON, HTML) as an artifact of `kind` in `catalog`.
db::ArtifactRef store_text_artifact(db::Catalog& catalog, std::string_view kind,
                                    std::string_view text);

}  // namespace chuteflow::pipeline
