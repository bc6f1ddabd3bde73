// What the stage executables' options fill in (each stage adds its own: the registry's
// add_options), and the lookups their request functions share: an upstream execution named on
// the command line by id or key hash, and the request that produced a recorded execution.
#pragma once

#include "pipeline/catalog_stack.h"
#include "pipeline/stage_request.h"

#include <optional>
#include <string>

namespace chuteflow::pipeline {

struct StageDeclaration;

struct StageFlags {
  std::string config_file;
  std::string settled;  // flow: execution id or key hash of the settle
  std::optional<double> theta_deg;
  std::optional<double> duration;
  std::optional<double> checkpoint_interval;
  std::string flow;  // sample: execution id or key hash of the flow
  std::string where;
  std::string model = "mk";
  std::string method = "auto";
  std::string name = "manual";
  std::string laws = "patro2024";
  std::optional<double> settled_height;
  bool json = false;
};

/// The execution `reference` (an id or a key hash; `option` names the flag in messages) of
/// `consumer`'s upstream stage. Throws InputError when there is none, it is of another stage or
/// has no result yet; BlockedError when it ended with a result `consumer` cannot take.
FoundExecution require_input(const StageDeclaration& consumer, const CatalogStack& catalogs,
                             const std::string& reference, const std::string& option);

/// The request that produced a recorded execution: its inputs are followed through the key's
/// input hashes (each input contributes its key hash, then its artifacts' hashes, which never
/// name an execution).
StageRequest request_of(const CatalogStack& catalogs, const FoundExecution& found);

}  // namespace chuteflow::pipeline
