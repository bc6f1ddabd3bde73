#include "pipeline/shard_merge.h"

#include "pipeline/catalog_stack.h"

namespace chuteflow::pipeline {

MergeReport merge_shard(db::Catalog& main, const db::Catalog& shard) {
  MergeReport report;
  for (const db::Execution& execution : shard.executions()) {
    const auto existing = main.find_execution(execution.key_hash);
    if (!has_result(execution.status) || (existing && has_result(existing->status))) {
      ++report.skipped;
      continue;
    }
    const db::ExecutionId id = main.import_execution(shard, execution.id, &main);
    ++report.merged;
    report.messages.push_back(execution.key.stage + " execution " +
                              std::to_string(execution.id.value) + " of " +
                              shard.path().filename().string() + " -> " + std::to_string(id.value));
  }
  return report;
}

}  // namespace chuteflow::pipeline
