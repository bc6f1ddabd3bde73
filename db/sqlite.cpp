#include "db/sqlite.h"

#include "db/errors.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <random>
#include <thread>
#include <utility>

namespace chuteflow::db::sqlite {
namespace {

bool is_busy(int result_code) {
  const int primary = result_code & 0xff;
  return primary == SQLITE_BUSY || primary == SQLITE_LOCKED;
}

/// True when new files can be made beside `file` (its -shm and -wal).
bool writable_folder(const std::filesystem::path& file) {
  const std::filesystem::path folder =
      file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  return ::access(folder.c_str(), W_OK) == 0;
}

/// `file:PATH?immutable=1`, PATH percent-encoded (RFC 3986 unreserved characters and '/' kept).
std::string immutable_uri(const std::filesystem::path& file) {
  std::string uri = "file:";
  for (const unsigned char c : std::filesystem::absolute(file).string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '.' || c == '_' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      constexpr char kHex[] = "0123456789ABCDEF";
      uri += '%';
      uri += kHex[c >> 4];
      uri += kHex[c & 0xf];
    }
  }
  return uri + "?immutable=1";
}

}  // namespace

Connection::Connection(const std::filesystem::path& file, int flags, const RetryPolicy& retry)
    : file_(file), retry_(retry) {
  // A WAL-mode database opened read-only still needs its -shm file; on read-only storage without
  // one (and without a -wal, whose frames it would have to read) it is opened immutable: nothing
  // can change it there.
  const bool immutable = (flags & SQLITE_OPEN_READONLY) != 0 && !writable_folder(file) &&
                         !std::filesystem::exists(file.string() + "-shm") &&
                         !std::filesystem::exists(file.string() + "-wal");
  const std::string name = immutable ? immutable_uri(file) : file.string();
  if (immutable) flags |= SQLITE_OPEN_URI;
  const int rc = sqlite3_open_v2(name.c_str(), &handle_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = handle_ ? sqlite3_errmsg(handle_) : sqlite3_errstr(rc);
    const int system_errno = handle_ ? sqlite3_system_errno(handle_) : 0;
    sqlite3_close_v2(handle_);
    handle_ = nullptr;
    if (system_errno == ENOSPC || system_errno == EROFS || system_errno == EACCES) {
      throw_system_error("cannot open catalog '" + file.string() + "'", system_errno);
    }
    throw StorageError("cannot open catalog '" + file.string() + "': " + message);
  }
  sqlite3_extended_result_codes(handle_, 1);
  sqlite3_busy_timeout(handle_, static_cast<int>(retry.busy_timeout.count()));
}

Connection::Connection(Connection&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)),
      file_(std::move(other.file_)),
      retry_(other.retry_) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(handle_);
    handle_ = std::exchange(other.handle_, nullptr);
    file_ = std::move(other.file_);
    retry_ = other.retry_;
  }
  return *this;
}

Connection::~Connection() {
  sqlite3_close_v2(handle_);
}

void Connection::fail(int result_code, std::string_view context) const {
  const std::string detail =
      std::string(context) + ": " + sqlite3_errmsg(handle_) + " (in '" + file_.string() + "')";
  const int primary = result_code & 0xff;
  if (is_busy(result_code)) throw CatalogBusyError("catalog busy: " + detail);
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT) {
    throw NotACatalogError(file_, std::string(context) + ": " + sqlite3_errmsg(handle_));
  }
  const int system_errno = sqlite3_system_errno(handle_);
  if (primary == SQLITE_FULL || (primary == SQLITE_IOERR && system_errno == ENOSPC)) {
    throw DiskFullError("disk full: catalog '" + file_.string() + "': " + std::string(context) +
                        " found no space left on its file system; the transaction was rolled "
                        "back. Free space and rerun");
  }
  if (primary == SQLITE_READONLY || (primary == SQLITE_IOERR && system_errno == EROFS)) {
    throw ReadOnlyCatalogError("read-only: catalog '" + file_.string() + "' cannot be written (" +
                               std::string(context) +
                               "): its file or folder is on read-only storage or not writable. "
                               "`chuteflow query` and `chuteflow status` can still read it");
  }
  throw StorageError(detail);
}

void Connection::exec(std::string_view sql) {
  const std::string text(sql);
  const int rc = sqlite3_exec(handle_, text.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) fail(rc, text.substr(0, 80));
}

std::int64_t Connection::query_int(std::string_view sql) {
  Statement statement(*this, sql);
  if (!statement.step()) fail(SQLITE_ERROR, std::string(sql) + " returned no row");
  return statement.integer(0);
}

void Connection::write_transaction(const std::function<void()>& body) {
  const auto deadline = std::chrono::steady_clock::now() + retry_.retry_limit;
  std::minstd_rand jitter(
      static_cast<unsigned>(::getpid()) ^
      static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::uniform_real_distribution<double> factor(0.5, 1.5);
  std::chrono::duration<double, std::milli> backoff{2.0};
  constexpr std::chrono::duration<double, std::milli> kMaxBackoff{250.0};
  for (;;) {
    try {
      exec("BEGIN IMMEDIATE");
      try {
        body();
        exec("COMMIT");
        return;
      } catch (...) {
        sqlite3_exec(handle_, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
      }
    } catch (const CatalogBusyError&) {
      if (std::chrono::steady_clock::now() >= deadline) {
        throw CatalogBusyError("catalog '" + file_.string() +
                               "' stayed locked by other writers for " +
                               std::to_string(retry_.retry_limit.count()) + " ms");
      }
      std::this_thread::sleep_for(backoff * factor(jitter));
      backoff = std::min(backoff * 2.0, kMaxBackoff);
    }
  }
}

void Connection::read_transaction(const std::function<void()>& body) {
  exec("BEGIN DEFERRED");
  try {
    body();
  } catch (...) {
    sqlite3_exec(handle_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  exec("COMMIT");
}

Statement::Statement(Connection& connection, std::string_view sql) : connection_(connection) {
  const int rc = sqlite3_prepare_v2(connection.handle(), sql.data(), static_cast<int>(sql.size()),
                                    &statement_, nullptr);
  if (rc != SQLITE_OK) connection.fail(rc, "prepare '" + std::string(sql.substr(0, 80)) + "'");
}

Statement::~Statement() {
  sqlite3_finalize(statement_);
}

void Statement::bind(int index, double value) {
  const int rc = std::isnan(value) ? sqlite3_bind_null(statement_, index)
                                   : sqlite3_bind_double(statement_, index, value);
  if (rc != SQLITE_OK) connection_.fail(rc, "bind");
}

void Statement::bind(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(statement_, index, value);
  if (rc != SQLITE_OK) connection_.fail(rc, "bind");
}

void Statement::bind(int index, std::string_view value) {
  const int rc = sqlite3_bind_text64(statement_, index, value.data(), value.size(),
                                     SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK) connection_.fail(rc, "bind");
}

void Statement::bind(int index, std::nullopt_t) {
  const int rc = sqlite3_bind_null(statement_, index);
  if (rc != SQLITE_OK) connection_.fail(rc, "bind");
}

bool Statement::step() {
  const int rc = sqlite3_step(statement_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  connection_.fail(
      rc, std::string("step '") + std::string(sqlite3_sql(statement_)).substr(0, 80) + "'");
}

void Statement::run() {
  while (step()) {
  }
}

bool Statement::is_null(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}

double Statement::real(int column) const {
  return is_null(column) ? std::nan("") : sqlite3_column_double(statement_, column);
}

std::optional<double> Statement::optional_real(int column) const {
  if (is_null(column)) return std::nullopt;
  return sqlite3_column_double(statement_, column);
}

std::int64_t Statement::integer(int column) const {
  return sqlite3_column_int64(statement_, column);
}

std::optional<std::int64_t> Statement::optional_integer(int column) const {
  if (is_null(column)) return std::nullopt;
  return integer(column);
}

std::string Statement::text(int column) const {
  const auto* data = sqlite3_column_text(statement_, column);
  const int size = sqlite3_column_bytes(statement_, column);
  return data ? std::string(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size))
              : std::string();
}

std::optional<std::string> Statement::optional_text(int column) const {
  if (is_null(column)) return std::nullopt;
  return text(column);
}

std::int64_t last_insert_id(const Connection& connection) {
  return sqlite3_last_insert_rowid(connection.handle());
}

}  // namespace chuteflow::db::sqlite
