// Merging a cluster job's catalog shard into the main catalog. Only the runner calls it (the
// single writer of the main catalog): jobs never write the main SQLite file, which may sit on
// NFS. Each finished execution of the shard goes through db::Catalog::import_execution: its
// artifacts re-hashed when read from the shard and checked when stored, its record and all its
// outputs written in one transaction. Executions without a result (failed, cancelled, still
// running) are left out, so a job that did not succeed leaves the main catalog as it was.
#pragma once

#include "db/catalog.h"

#include <string>
#include <vector>

namespace chuteflow::pipeline {

struct MergeReport {
  int merged = 0;   // executions imported
  int skipped = 0;  // already in the main catalog, or without a result
  std::vector<std::string> messages;
};

/// Ids inside the shard's outputs (a fit's runs, a prediction's fit) are those of `main`: the
/// runner submits fit and predict only once their inputs are merged, and they read them there.
/// Throws db::CorruptArtifactError when a shard artifact does not hash to its name, and
/// db::RecordStateError when an output refers to a run `main` does not hold.
MergeReport merge_shard(db::Catalog& main, const db::Catalog& shard);

}  // namespace chuteflow::pipeline
