// The catalog's typed errors. Every error names the file it concerns; none of them is thrown after
// a partial change: a write that fails is rolled back before the exception leaves db/.
#pragma once

#include "core/errors.h"

#include <filesystem>
#include <stdexcept>
#include <string>

namespace chuteflow::db {

/// Base of every error thrown by db/.
class CatalogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration value (OpenOptions, a record) is out of its bounds; the message names the
/// field and the bound.
class InvalidArgumentError : public CatalogError, public core::BadInput {
 public:
  using CatalogError::CatalogError;
};

/// The file exists but is not a chuteflow catalog: not SQLite at all, another application's SQLite
/// database, or a catalog whose file is truncated or malformed.
class NotACatalogError : public CatalogError {
 public:
  NotACatalogError(const std::filesystem::path& file, const std::string& why);
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

/// The catalog was written by a newer chuteflow (schema version above the one this build knows).
class SchemaTooNewError : public CatalogError {
 public:
  SchemaTooNewError(const std::filesystem::path& file, int file_version, int known_version);
  int file_version() const { return file_version_; }

 private:
  int file_version_;
};

/// The catalog has an older schema and was opened read-only, so it cannot be migrated; open it
/// once read-write.
class SchemaMigrationRequiredError : public CatalogError {
 public:
  using CatalogError::CatalogError;
};

/// An artifact's stored bytes do not hash to its content hash (the file was damaged or replaced).
class CorruptArtifactError : public CatalogError {
 public:
  CorruptArtifactError(const std::filesystem::path& file, const std::string& expected_hash,
                       const std::string& actual_hash);
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

/// The catalog holds no trusted record of the requested artifact, or its file is missing.
class ArtifactNotFoundError : public CatalogError {
 public:
  using CatalogError::CatalogError;
};

/// A record that the call refers to (an execution id, a fit id) is not in the catalog, or is in a
/// state that forbids the call (committing an execution that is no longer running).
class RecordStateError : public CatalogError {
 public:
  using CatalogError::CatalogError;
};

/// Another live process is already running the stage execution with the same key.
class ExecutionInProgressError : public CatalogError {
 public:
  using CatalogError::CatalogError;
};

/// The catalog stayed locked by other writers for longer than OpenOptions::busy_retry_limit.
class CatalogBusyError : public CatalogError {
 public:
  using CatalogError::CatalogError;
};

/// An SQLite or file-system operation failed (I/O error, disk full, read-only storage).
class StorageError : public CatalogError {
 public:
  using CatalogError::CatalogError;
};

/// A write found no space left on the catalog's file system. The transaction was rolled back;
/// the catalog is as it was before the write.
class DiskFullError : public StorageError {
 public:
  using StorageError::StorageError;
};

/// A write was asked of a catalog on read-only storage (a read-only mount, no write permission).
/// Reads (`chuteflow query`, `chuteflow status`) still work.
class ReadOnlyCatalogError : public StorageError {
 public:
  using StorageError::StorageError;
};

/// The catalog's SQLite integrity check failed: it is refused before anything is written into it.
class DamagedCatalogError : public CatalogError {
 public:
  DamagedCatalogError(const std::filesystem::path& file, const std::string& check_result);
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

/// run_query refused its arguments: an unknown view, or a --where that is not one boolean
/// expression over the view's columns.
class QueryRefusedError : public CatalogError, public core::BadInput {
 public:
  using CatalogError::CatalogError;
};

/// run_query stopped a query that ran longer than its time limit.
class QueryTimeLimitError : public QueryRefusedError {
 public:
  using QueryRefusedError::QueryRefusedError;
};

/// The typed error for a failed file-system call: DiskFullError for ENOSPC and EDQUOT,
/// ReadOnlyCatalogError for EROFS, EACCES and EPERM, else StorageError. `what` names the
/// operation and the file; the message adds the system's reason.
[[noreturn]] void throw_system_error(const std::string& what, int error_number);

}  // namespace chuteflow::db
