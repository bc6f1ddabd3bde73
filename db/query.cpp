#include "db/query.h"

#include "db/errors.h"
#include "db/schema.h"
#include "db/sqlite.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <variant>

namespace chuteflow::db {
namespace {

using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;

struct ResultTable {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

/// The query's text as quoted in a message: at most 200 characters.
std::string shown(std::string_view where) {
  return where.size() <= 200 ? std::string(where) : std::string(where.substr(0, 200)) + "...";
}

/// Refuses what could end the expression early or start a second statement: an unbalanced
/// parenthesis, ';', or a comment, outside string literals and quoted identifiers.
void check_single_expression(std::string_view where) {
  int depth = 0;
  for (std::size_t i = 0; i < where.size(); ++i) {
    const char c = where[i];
    if (c == '\'' || c == '"' || c == '`' || c == '[') {
      const char close = c == '[' ? ']' : c;
      const auto end = where.find(close, i + 1);
      if (end == std::string_view::npos) {
        throw QueryRefusedError("--where '" + shown(where) + "' refused: unterminated " +
                                std::string(1, c) + " quote");
      }
      i = end;  // a doubled quote ('it''s') is two adjacent literals to this scan: still balanced
      continue;
    }
    const bool comment = (c == '-' && i + 1 < where.size() && where[i + 1] == '-') ||
                         (c == '/' && i + 1 < where.size() && where[i + 1] == '*');
    if (c == ';' || comment) {
      throw QueryRefusedError("--where '" + shown(where) +
                              "' refused: it must be one boolean expression (no ';', no comments)");
    }
    if (c == '(') ++depth;
    if (c == ')' && --depth < 0) {
      throw QueryRefusedError("--where '" + shown(where) +
                              "' refused: a ')' closes more than the expression opened");
    }
  }
  if (depth != 0) {
    throw QueryRefusedError("--where '" + shown(where) + "' refused: unbalanced '('");
  }
}

bool is_query_view(std::string_view name) {
  const auto& views = query_views();
  return std::find(views.begin(), views.end(), name) != views.end();
}

/// Lets a query read the catalog's views and nothing else: no write, no pragma, no attach, and no
/// table read except the columns of a view or the reads a view's own definition makes.
/// A read of no column (column ""), which reveals at most a row count, is let through for the
/// catalog's own tables: SQLite asks it outside the view's context when it flattens a view whose
/// join was narrowed by the --where (`time_series WHERE flow_run_id = 2`).
int authorize(void* /*context*/, int action, const char* table, const char* column,
              const char* /*database*/, const char* inside_view) {
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_FUNCTION:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_READ: {
      if (inside_view != nullptr || (table != nullptr && is_query_view(table))) return SQLITE_OK;
      const bool no_column = column != nullptr && *column == '\0';
      const bool internal = table != nullptr && std::string_view(table).starts_with("sqlite_");
      return no_column && table != nullptr && !internal ? SQLITE_OK : SQLITE_DENY;
    }
    default:
      return SQLITE_DENY;
  }
}

std::string format_real(double value) {
  return nlohmann::json(value).dump();
}

std::string cell_text(const Cell& cell, std::string_view null_text) {
  if (std::holds_alternative<std::monostate>(cell)) return std::string(null_text);
  if (const auto* i = std::get_if<std::int64_t>(&cell)) return std::to_string(*i);
  if (const auto* x = std::get_if<double>(&cell)) return format_real(*x);
  return std::get<std::string>(cell);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

void write_csv(const ResultTable& table, std::ostream& out) {
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    out << (c ? "," : "") << csv_field(table.columns[c]);
  }
  out << "\n";
  for (const auto& row : table.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      out << (c ? "," : "") << csv_field(cell_text(row[c], ""));
    }
    out << "\n";
  }
}

std::vector<nlohmann::ordered_json> json_rows(const ResultTable& table) {
  std::vector<nlohmann::ordered_json> rows;
  rows.reserve(table.rows.size());
  for (const auto& row : table.rows) {
    nlohmann::ordered_json object = nlohmann::ordered_json::object();
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::visit(
          [&](const auto& value) {
            using T = std::decay_t<decltype(value)>;
            if constexpr (std::is_same_v<T, std::monostate>) {
              object[table.columns[c]] = nullptr;
            } else {
              object[table.columns[c]] = value;
            }
          },
          row[c]);
    }
    rows.push_back(std::move(object));
  }
  return rows;
}

void write_json(const ResultTable& table, std::ostream& out) {
  out << nlohmann::ordered_json(json_rows(table)).dump(2) << "\n";
}

void write_table(const ResultTable& table, std::ostream& out) {
  std::vector<std::size_t> width(table.columns.size());
  for (std::size_t c = 0; c < table.columns.size(); ++c) width[c] = table.columns[c].size();
  for (const auto& row : table.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      width[c] = std::max(width[c], cell_text(row[c], "NULL").size());
    }
  }
  const auto line = [&](const std::vector<std::string>& cells, const std::vector<bool>& right) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      out << (c ? "  " : "") << (right[c] ? pad + cells[c] : cells[c] + pad);
    }
    out << "\n";
  };
  line(table.columns, std::vector<bool>(table.columns.size(), false));
  std::vector<std::string> rule;
  for (const std::size_t w : width) rule.emplace_back(w, '-');
  line(rule, std::vector<bool>(width.size(), false));
  for (const auto& row : table.rows) {
    std::vector<std::string> cells;
    std::vector<bool> right;
    for (const Cell& cell : row) {
      cells.push_back(cell_text(cell, "NULL"));
      right.push_back(std::holds_alternative<std::int64_t>(cell) ||
                      std::holds_alternative<double>(cell));
    }
    line(cells, right);
  }
}

/// Stops the running statement (SQLITE_INTERRUPT) once the deadline has passed.
int stop_after_deadline(void* deadline) {
  return std::chrono::steady_clock::now() >
         *static_cast<const std::chrono::steady_clock::time_point*>(deadline);
}

using PreparedStatement = std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)>;

/// `SELECT * FROM view WHERE (where)`, prepared under the authorizer: refused unless it is one
/// read-only expression over the view's columns.
PreparedStatement prepare_where(sqlite::Connection& connection, std::string_view view,
                                std::string_view where) {
  std::string sql = "SELECT * FROM \"" + std::string(view) + "\"";
  if (!where.empty()) sql += " WHERE (" + std::string(where) + ")";
  sqlite3_set_authorizer(connection.handle(), authorize, nullptr);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  const int rc = sqlite3_prepare_v2(connection.handle(), sql.c_str(), static_cast<int>(sql.size()),
                                    &raw, &tail);
  PreparedStatement statement(raw, sqlite3_finalize);
  if (rc != SQLITE_OK) {
    throw QueryRefusedError("query of view '" + std::string(view) + "' with --where '" +
                            shown(where) +
                            "' refused: " + sqlite3_errmsg(connection.handle()));
  }
  const bool trailing = tail != nullptr && std::string_view(tail).find_first_not_of(" \t\r\n") !=
                                               std::string_view::npos;
  if (trailing || !sqlite3_stmt_readonly(statement.get())) {
    throw QueryRefusedError("--where '" + shown(where) +
                            "' refused: it must be one read-only boolean expression");
  }
  return statement;
}

/// SQLite's limit on the length of a string or blob, lowered for one user query and restored.
class LengthLimit {
 public:
  LengthLimit(sqlite3* handle, int limit)
      : handle_(handle), previous_(sqlite3_limit(handle, SQLITE_LIMIT_LENGTH, limit)) {}
  ~LengthLimit() { sqlite3_limit(handle_, SQLITE_LIMIT_LENGTH, previous_); }
  LengthLimit(const LengthLimit&) = delete;
  LengthLimit& operator=(const LengthLimit&) = delete;

 private:
  sqlite3* handle_;
  int previous_;
};

ResultTable select_rows(sqlite::Connection& connection, std::string_view view,
                        std::string_view where, const QueryLimits& limits) {
  const PreparedStatement statement = prepare_where(connection, view, where);
  std::chrono::steady_clock::time_point deadline =
      std::chrono::steady_clock::now() + limits.time_limit;
  // Checked every 10^4 virtual-machine steps: well under a millisecond apart.
  sqlite3_progress_handler(connection.handle(), 10000, stop_after_deadline, &deadline);
  // No value a view holds comes near 64 MiB; a user's randomblob(1e9) would take a gigabyte.
  const LengthLimit length_limit(connection.handle(), 64 << 20);
  ResultTable table;
  const int columns = sqlite3_column_count(statement.get());
  for (int c = 0; c < columns; ++c)
    table.columns.emplace_back(sqlite3_column_name(statement.get(), c));
  for (;;) {
    const int step = sqlite3_step(statement.get());
    if (step == SQLITE_DONE) break;
    // A generic SQL error while stepping comes from evaluating the expression (a refused
    // function, a bad argument); I/O, corruption and busy errors keep their own types.
    const int primary = step & 0xff;
    if (primary == SQLITE_INTERRUPT) {
      sqlite3_progress_handler(connection.handle(), 0, nullptr, nullptr);
      throw QueryTimeLimitError(
          "query of view '" + std::string(view) + "' with --where '" + shown(where) +
          "' stopped: it ran longer than its time limit of " +
          std::to_string(limits.time_limit.count()) +
          " ms (a recursive or cross-joined expression?); nothing was changed");
    }
    if (primary == SQLITE_ERROR || primary == SQLITE_AUTH || primary == SQLITE_READONLY ||
        primary == SQLITE_TOOBIG) {
      throw QueryRefusedError("--where '" + shown(where) +
                              "' refused while running: " + sqlite3_errmsg(connection.handle()));
    }
    if (step != SQLITE_ROW) connection.fail(step, "query of view '" + std::string(view) + "'");
    std::vector<Cell> row;
    for (int c = 0; c < columns; ++c) {
      switch (sqlite3_column_type(statement.get(), c)) {
        case SQLITE_INTEGER:
          row.emplace_back(static_cast<std::int64_t>(sqlite3_column_int64(statement.get(), c)));
          break;
        case SQLITE_FLOAT:
          row.emplace_back(sqlite3_column_double(statement.get(), c));
          break;
        case SQLITE_NULL:
          row.emplace_back(std::monostate{});
          break;
        default: {
          const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement.get(), c));
          row.emplace_back(std::string(text ? text : ""));
        }
      }
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace

QueryFormat query_format_from_string(std::string_view name) {
  if (name == "csv") return QueryFormat::kCsv;
  if (name == "json") return QueryFormat::kJson;
  if (name == "table") return QueryFormat::kTable;
  throw InvalidArgumentError("query format = '" + std::string(name) +
                             "': must be csv, json or table");
}

const std::vector<std::string>& query_views() {
  static const std::vector<std::string> kViews = {"bulk",        "fits",
                                                  "fit_stats",   "covariance",
                                                  "fit_runs",    "runs",
                                                  "time_series", "profiles",
                                                  "spectra",     "spectrum_points",
                                                  "predictions", "prediction_errors",
                                                  "artifacts",   "checkpoints",
                                                  "scalars",     "scenes",
                                                  "lineage"};
  return kViews;
}

namespace {

void require_view(std::string_view view) {
  if (!is_query_view(view)) {
    std::string known;
    for (const auto& name : query_views()) known += (known.empty() ? "" : ", ") + name;
    throw QueryRefusedError("unknown view '" + std::string(view) + "': the views are " + known);
  }
}

ResultTable query_table(const std::filesystem::path& catalog_path, std::string_view view,
                        std::string_view where, const QueryLimits& limits) {
  if (limits.time_limit.count() <= 0) {
    throw InvalidArgumentError("query time limit = " + std::to_string(limits.time_limit.count()) +
                               " ms: must be > 0");
  }
  require_view(view);
  check_single_expression(where);
  std::error_code error;
  if (!std::filesystem::exists(catalog_path, error)) {
    throw NotACatalogError(catalog_path, "the file does not exist");
  }
  schema::check_file_header(catalog_path);
  sqlite::Connection connection(catalog_path, SQLITE_OPEN_READONLY, sqlite::RetryPolicy{});
  schema::inspect(connection);
  connection.exec("PRAGMA query_only = ON");
  return select_rows(connection, view, where, limits);
}

}  // namespace

void check_where(std::string_view view, std::string_view where) {
  require_view(view);
  check_single_expression(where);
  if (where.empty()) return;
  // The views' schema without a catalog file: an empty in-memory database of this version.
  sqlite::Connection connection(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                                sqlite::RetryPolicy{});
  schema::migrate(connection, schema::kVersion);
  prepare_where(connection, view, where);
}

std::vector<nlohmann::ordered_json> query_rows(const std::filesystem::path& catalog_path,
                                               std::string_view view, std::string_view where,
                                               const QueryLimits& limits) {
  return json_rows(query_table(catalog_path, view, where, limits));
}

void run_query(const std::filesystem::path& catalog_path, std::string_view view,
               std::string_view where, QueryFormat format, std::ostream& out,
               const QueryLimits& limits) {
  const ResultTable table = query_table(catalog_path, view, where, limits);
  switch (format) {
    case QueryFormat::kCsv:
      write_csv(table, out);
      break;
    case QueryFormat::kJson:
      write_json(table, out);
      break;
    case QueryFormat::kTable:
      write_table(table, out);
      break;
  }
}

}  // namespace chuteflow::db
