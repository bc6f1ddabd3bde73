#include "db/errors.h"

#include <cerrno>
#include <cstring>

namespace chuteflow::db {
namespace {

// Built with append(): GCC 12's -Wrestrict misfires on `"'" + std::string` chains.
std::string quoted(const std::filesystem::path& file) {
  std::string text = "'";
  text.append(file.string()).append("'");
  return text;
}

}  // namespace

NotACatalogError::NotACatalogError(const std::filesystem::path& file, const std::string& why)
    : CatalogError(quoted(file) + " is not a chuteflow catalog: " + why), file_(file) {}

SchemaTooNewError::SchemaTooNewError(const std::filesystem::path& file, int file_version,
                                     int known_version)
    : CatalogError("catalog " + quoted(file) + " has schema version " +
                   std::to_string(file_version) + ", newer than version " +
                   std::to_string(known_version) + " that this chuteflow knows; use a newer build"),
      file_version_(file_version) {}

CorruptArtifactError::CorruptArtifactError(const std::filesystem::path& file,
                                           const std::string& expected_hash,
                                           const std::string& actual_hash)
    : CatalogError("artifact file " + quoted(file) + " is damaged: its bytes hash to " +
                   actual_hash + ", the catalog expects " + expected_hash),
      file_(file) {}

DamagedCatalogError::DamagedCatalogError(const std::filesystem::path& file,
                                         const std::string& check_result)
    : CatalogError("catalog " + quoted(file) + " is damaged (SQLite integrity check: " +
                   check_result.substr(0, 200) +
                   "); nothing was written to it. Restore it from a copy, or rebuild it with "
                   "`sqlite3 FILE .recover`"),
      file_(file) {}

void throw_system_error(const std::string& what, int error_number) {
  const std::string reason = std::strerror(error_number);
  switch (error_number) {
    case ENOSPC:
    case EDQUOT:
      throw DiskFullError("disk full: " + what + " (" + reason + ")");
    case EROFS:
    case EACCES:
    case EPERM:
      throw ReadOnlyCatalogError("read-only: " + what + " (" + reason + ")");
    default:
      throw StorageError(what + ": " + reason);
  }
}

}  // namespace chuteflow::db
