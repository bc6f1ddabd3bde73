// The read-only query behind `chuteflow query VIEW [--where EXPR] [--format csv|json|table]`.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::db {

enum class QueryFormat { kCsv, kJson, kTable };

/// "csv", "json" or "table"; throws InvalidArgumentError otherwise.
QueryFormat query_format_from_string(std::string_view name);

/// The views a user may query (documented in docs/catalog.md).
const std::vector<std::string>& query_views();

/// Bounds on one query.
struct QueryLimits {
  /// A query still running after this long is stopped (QueryTimeLimitError).
  std::chrono::milliseconds time_limit{std::chrono::seconds(60)};
};

/// Checks `where` as run_query would, against the views' schema and without a catalog (a plan
/// checks a fit's `where` before any run exists). Throws QueryRefusedError naming the reason.
void check_where(std::string_view view, std::string_view where);

/// Writes the rows of `view` matching the boolean SQL expression `where` (empty: all rows) to
/// `out`. The catalog is opened read-only (SQLITE_OPEN_READONLY and PRAGMA query_only); the
/// expression must be one expression over the view's columns (no second statement, no
/// unbalanced parenthesis, no access to tables other than the views). Throws QueryRefusedError
/// for an unknown view or a refused expression, QueryTimeLimitError for a query that runs past
/// limits.time_limit, NotACatalogError for a file that is no catalog.
void run_query(const std::filesystem::path& catalog_path, std::string_view view,
               std::string_view where, QueryFormat format, std::ostream& out,
               const QueryLimits& limits = {});

/// The same rows as objects (column -> value, NULL as null), in the view's column order; the
/// same checks and errors as run_query.
std::vector<nlohmann::ordered_json> query_rows(const std::filesystem::path& catalog_path,
                                               std::string_view view, std::string_view where,
                                               const QueryLimits& limits = {});

}  // namespace chuteflow::db
