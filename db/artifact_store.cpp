#include "db/artifact_store.h"

#include "db/errors.h"
#include "db/sha256.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <utility>

namespace chuteflow::db {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kTemporaryDirectory = "tmp";

[[noreturn]] void fail_io(const std::string& what, const fs::path& file) {
  throw_system_error(what + " '" + file.string() + "'", errno);
}

/// Closes a file descriptor on every path out.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

void fsync_directory(const fs::path& directory) {
  FileDescriptor fd(::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0) fail_io("cannot open directory", directory);
  if (::fsync(fd.get()) != 0) fail_io("cannot fsync directory", directory);
}

/// Creates the directory (and its parent) durably: a new directory entry is fsynced in its parent.
void ensure_directory(const fs::path& directory) {
  if (directory.empty() || fs::is_directory(directory)) return;
  ensure_directory(directory.parent_path());
  std::error_code error;
  if (fs::create_directory(directory, error)) fsync_directory(directory.parent_path());
  if (!fs::is_directory(directory)) {
    throw_system_error("cannot create directory '" + directory.string() + "'", error.value());
  }
}

void write_all(int fd, std::span<const std::byte> bytes, const fs::path& file) {
  const auto* data = reinterpret_cast<const char*>(bytes.data());
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      fail_io("cannot write", file);
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
}

std::vector<std::byte> read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ArtifactNotFoundError("artifact file '" + file.string() + "' cannot be opened");
  std::vector<std::byte> bytes;
  in.seekg(0, std::ios::end);
  bytes.resize(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw StorageError("cannot read artifact file '" + file.string() + "'");
  return bytes;
}

}  // namespace

void check_hash(std::string_view hash) {
  const bool valid =
      hash.size() == 64 && hash.find_first_not_of("0123456789abcdef") == std::string_view::npos;
  if (!valid) {
    throw InvalidArgumentError("artifact hash = '" + std::string(hash.substr(0, 80)) +
                               "': must be 64 lower-case hex digits (a SHA-256)");
  }
}

ArtifactStore::ArtifactStore(fs::path directory) : directory_(std::move(directory)) {}

fs::path ArtifactStore::file_of(std::string_view hash) const {
  check_hash(hash);
  return directory_ / std::string(hash.substr(0, 2)) / std::string(hash.substr(2));
}

ArtifactRef ArtifactStore::write(std::string_view kind, std::span<const std::byte> bytes) const {
  if (kind.empty()) throw InvalidArgumentError("artifact kind is empty: name what it holds");
  ArtifactRef ref{sha256_hex(bytes), std::string(kind), static_cast<std::int64_t>(bytes.size())};
  const fs::path target = file_of(ref.hash);
  if (holds(ref.hash, ref.size) && sha256_hex(read_file(target)) == ref.hash) return ref;

  const fs::path temporary_directory = directory_ / kTemporaryDirectory;
  ensure_directory(temporary_directory);
  ensure_directory(target.parent_path());
  std::string pattern = (temporary_directory / (ref.hash + ".XXXXXX")).string();
  FileDescriptor fd(::mkstemp(pattern.data()));
  const fs::path temporary(pattern);
  if (fd.get() < 0) fail_io("cannot create a temporary file in", temporary_directory);
  try {
    write_all(fd.get(), bytes, temporary);
    if (::fsync(fd.get()) != 0) fail_io("cannot fsync", temporary);
    if (::close(fd.release()) != 0) fail_io("cannot close", temporary);
    if (::rename(temporary.c_str(), target.c_str()) != 0) fail_io("cannot rename into", target);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  fsync_directory(target.parent_path());
  return ref;
}

std::vector<std::byte> ArtifactStore::read_verified(std::string_view hash) const {
  const fs::path file = file_of(hash);
  if (!fs::exists(file)) {
    throw ArtifactNotFoundError("artifact " + std::string(hash) + " is recorded but its file '" +
                                file.string() + "' is missing");
  }
  std::vector<std::byte> bytes = read_file(file);
  const std::string actual = sha256_hex(bytes);
  if (actual != hash) throw CorruptArtifactError(file, std::string(hash), actual);
  return bytes;
}

bool ArtifactStore::holds(std::string_view hash, std::int64_t size) const {
  std::error_code error;
  const auto actual = fs::file_size(file_of(hash), error);
  return !error && static_cast<std::int64_t>(actual) == size;
}

std::vector<ArtifactStore::StoredFile> ArtifactStore::files() const {
  std::vector<StoredFile> found;
  std::error_code error;
  if (!fs::is_directory(directory_, error)) return found;
  for (const auto& entry : fs::recursive_directory_iterator(directory_)) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), directory_);
    const std::string parent = relative.parent_path().string();
    std::string hash =
        parent == kTemporaryDirectory ? std::string() : parent + relative.filename().string();
    found.push_back({entry.path(), std::move(hash), static_cast<std::int64_t>(entry.file_size()),
                     entry.last_write_time()});
  }
  return found;
}

}  // namespace chuteflow::db
