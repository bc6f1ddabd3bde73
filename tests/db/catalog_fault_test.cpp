// Faults of the storage under a catalog: a disk that fills up during a commit, read-only media,
// a damaged page, and the state a checkpoint that ran out of space leaves behind. The mounts are
// real tmpfs file systems (root only; skipped with a message where mounting is not allowed).
#include "db/catalog.h"
#include "db/query.h"
#include "db/sqlite.h"

#include "tests/db/test_support.h"

#include <gtest/gtest.h>

#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace chuteflow::db {
namespace {

namespace fs = std::filesystem;
using testing::file_hash;
using testing::sample_key;
using testing::sample_outputs;
using testing::ScratchDirectory;

/// A tmpfs of `bytes` mounted on a scratch folder, unmounted on destruction.
class Tmpfs {
 public:
  Tmpfs(const std::string& tag, std::size_t bytes) : scratch_(tag) {
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", scratch_.path().c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) why_not_ = std::strerror(errno);
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;
  ~Tmpfs() {
    if (mounted_) ::umount2(scratch_.path().c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why_not() const { return why_not_; }
  const fs::path& path() const { return scratch_.path(); }
  /// False when the kernel refuses (a file still open for writing).
  bool remount_read_only() {
    return ::mount(nullptr, scratch_.path().c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
  std::uint64_t free_bytes() const {
    struct statvfs stats {};
    ::statvfs(scratch_.path().c_str(), &stats);
    return std::uint64_t{stats.f_bavail} * stats.f_frsize;
  }

 private:
  ScratchDirectory scratch_;
  bool mounted_ = false;
  std::string why_not_;
};

#define SKIP_UNLESS_MOUNTED(tmpfs)                                                      \
  if (!(tmpfs).mounted()) {                                                             \
    GTEST_SKIP() << "cannot mount a tmpfs (" << (tmpfs).why_not()                       \
                 << "): run as root with CAP_SYS_ADMIN to test disk-full and read-only " \
                    "media";                                                            \
  }

StageOutputs outputs_for(ExecutionId id, std::size_t series_length) {
  StageOutputs outputs = sample_outputs(series_length);
  outputs.fit->runs = {id};
  outputs.predictions[0].compared_run = id;
  return outputs;
}

/// Writes a file of zeros until `leave` bytes of the file system are free (or it is full).
void fill_disk(const fs::path& filler, std::uint64_t free_now, std::uint64_t leave) {
  std::ofstream out(filler, std::ios::binary);
  const std::vector<char> block(4096, 0);
  for (std::uint64_t written = 0; written + leave < free_now && out; written += block.size()) {
    out.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
}

/// Page size and page count as the main file's header states them.
std::pair<std::uint32_t, std::uint32_t> header_pages(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> header(100);
  in.read(reinterpret_cast<char*>(header.data()), 100);
  const std::uint32_t page_size = (header[16] << 8) | header[17];
  const std::uint32_t count = (std::uint32_t{header[28]} << 24) | (header[29] << 16) |
                              (header[30] << 8) | header[31];
  return {page_size, count};
}

TEST(CatalogFaults, ADiskFullDuringACommitLosesNothingAndARerunCompletes) {
  Tmpfs disk("diskfull", 24u << 20);
  SKIP_UNLESS_MOUNTED(disk);
  const fs::path file = disk.path() / "chuteflow.db";
  const fs::path filler = disk.path() / "filler";
  Catalog::open(file);

  // A writer process: it commits one stage (its rows stay in the -wal, below the automatic
  // checkpoint's 1000 pages), the disk then fills up to 100 KiB free, and its next, larger
  // commit fails. Closing, it tries to checkpoint the -wal into the file and runs out of space.
  const pid_t child = ::fork();
  if (child == 0) {
    int code = 3;
    try {
      Catalog catalog = Catalog::open(file);
      const ExecutionId first = catalog.begin_execution(sample_key("flow", 1));
      catalog.commit_stage(first, outputs_for(first, 12'000));
      const ExecutionId second = catalog.begin_execution(sample_key("report", 2));
      fill_disk(filler, disk.free_bytes(), 100u << 10);
      try {
        catalog.commit_stage(second, outputs_for(second, 60'000));
        code = 2;
      } catch (const DiskFullError& error) {
        code = std::string(error.what()).find("disk full") == 0 ? 0 : 4;
      }
    } catch (...) {
      code = 5;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "2: the commit passed, 4: not 'disk full', 3/5: other";

  // The state the issue met: the header counts more pages than the file holds; the -wal has
  // the rest. It is refused by no one, and readable while the disk is still full.
  const auto [page_size, pages] = header_pages(file);
  EXPECT_LT(fs::file_size(file), std::uintmax_t{page_size} * pages)
      << "the failed checkpoint did not leave the file short (the case to test)";
  EXPECT_GT(fs::file_size(file.string() + "-wal"), 0u);
  std::ostringstream runs;
  run_query(file, "runs", "", QueryFormat::kCsv, runs);
  EXPECT_NE(runs.str().find("flow"), std::string::npos) << runs.str();

  fs::remove(filler);
  Catalog catalog = Catalog::open(file);
  EXPECT_TRUE(catalog.check().ok());
  const std::vector<Execution> stale = catalog.recover_stale();
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].key.stage, "report");
  ASSERT_EQ(catalog.find_execution(sample_key("flow", 1).key_hash())->status, Status::kDone);
  const ExecutionId rerun = catalog.begin_execution(sample_key("report", 2));
  catalog.commit_stage(rerun, outputs_for(rerun, 60'000));
  EXPECT_EQ(catalog.find_execution(sample_key("report", 2).key_hash())->status, Status::kDone);
  EXPECT_EQ(catalog.time_series(rerun, "flow")->columns[0].values.size(), 60'000u);
}

TEST(CatalogFaults, AShortFileWhoseWalHoldsTheRestOpens) {
  // What a checkpoint out of disk space leaves, built without a mount: a snapshot of a catalog
  // whose committed pages are still in its -wal, with page 1 of the file already stating the
  // grown page count.
  ScratchDirectory scratch("shortwal");
  const fs::path live = scratch.path() / "live.db";
  const fs::path file = scratch.path() / "chuteflow.db";
  Catalog::open(live);
  sqlite::Connection writer(live, SQLITE_OPEN_READWRITE, {});
  writer.exec("PRAGMA wal_autocheckpoint = 0");
  writer.query_int("PRAGMA page_count");  // joins the WAL: the last connection to close checkpoints
  {
    Catalog catalog = Catalog::open(live);
    const ExecutionId id = catalog.begin_execution(sample_key("flow"));
    catalog.commit_stage(id, outputs_for(id, 5000));
  }  // not checkpointed on close: `writer` is still connected
  const auto pages = static_cast<std::uint32_t>(writer.query_int("PRAGMA page_count"));
  for (const char* suffix : {"", "-wal"}) {
    fs::copy_file(live.string() + suffix, file.string() + suffix);
  }
  const auto [page_size, stated] = header_pages(file);
  ASSERT_LT(stated, pages) << "the rows were checkpointed; nothing to test";
  {
    std::fstream patch(file, std::ios::in | std::ios::out | std::ios::binary);
    const unsigned char count[4] = {static_cast<unsigned char>(pages >> 24),
                                    static_cast<unsigned char>(pages >> 16),
                                    static_cast<unsigned char>(pages >> 8),
                                    static_cast<unsigned char>(pages)};
    patch.seekp(28);
    patch.write(reinterpret_cast<const char*>(count), 4);
  }
  ASSERT_LT(fs::file_size(file), std::uintmax_t{page_size} * pages);
  Catalog catalog = Catalog::open(file);
  EXPECT_TRUE(catalog.check().ok());
  EXPECT_EQ(catalog.find_execution(sample_key("flow").key_hash())->status, Status::kDone);
}

TEST(CatalogFaults, ReadOnlyMediaAreReadAndWritesSayReadOnly) {
  Tmpfs media("readonly", 16u << 20);
  SKIP_UNLESS_MOUNTED(media);
  const fs::path file = media.path() / "chuteflow.db";
  {
    Catalog catalog = Catalog::open(file);
    const ExecutionId id = catalog.begin_execution(sample_key("sample"));
    catalog.commit_stage(id, outputs_for(id, 100));
  }  // closed: the -wal is checkpointed and removed, as on a copied or archived catalog
  ASSERT_TRUE(media.remount_read_only()) << std::strerror(errno);
  const std::string before = file_hash(file);

  OpenOptions read_only;
  read_only.read_only = true;
  const Catalog catalog = Catalog::open(file, read_only);
  EXPECT_EQ(catalog.find_execution(sample_key("sample").key_hash())->status, Status::kDone);
  std::ostringstream rows;
  run_query(file, "bulk", "theta_deg > 0", QueryFormat::kCsv, rows);
  EXPECT_NE(rows.str().find("26.0"), std::string::npos) << rows.str();

  for (const fs::path& target : {file, media.path() / "new.db"}) {
    try {
      Catalog::open(target);
      FAIL() << "opened " << target << " for writing on read-only media";
    } catch (const ReadOnlyCatalogError& error) {
      const std::string message = error.what();
      EXPECT_EQ(message.find("read-only"), 0u) << message;
      EXPECT_NE(message.find(target.string()), std::string::npos) << message;
    }
  }
  EXPECT_FALSE(fs::exists(media.path() / "new.db"));
  EXPECT_EQ(file_hash(file), before);
}

TEST(CatalogFaults, ACatalogWithADamagedIndexPageIsRefusedBeforeAnyWrite) {
  ScratchDirectory scratch("damaged");
  const fs::path file = scratch.path() / "chuteflow.db";
  {
    Catalog catalog = Catalog::open(file);
    for (int variant = 0; variant < 3; ++variant) {
      const ExecutionId id = catalog.begin_execution(sample_key("sample", variant));
      catalog.commit_stage(id, outputs_for(id, 3000));
    }
  }
  std::int64_t root = 0;
  std::int64_t page_size = 0;
  {
    sqlite::Connection reader(file, SQLITE_OPEN_READONLY, {});
    page_size = reader.query_int("PRAGMA page_size");
    root = reader.query_int(
        "SELECT max(rootpage) FROM sqlite_schema WHERE type = 'index' AND tbl_name = 'execution'");
  }
  ASSERT_GT(root, 1);
  {
    std::fstream patch(file, std::ios::in | std::ios::out | std::ios::binary);
    patch.seekp((root - 1) * page_size);
    const std::string garbage(static_cast<std::size_t>(page_size), '\xa5');
    patch.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const std::string before = file_hash(file);
  try {
    Catalog::open(file);
    FAIL() << "a damaged catalog was opened for writing";
  } catch (const DamagedCatalogError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("is damaged"), std::string::npos) << message;
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  }
  EXPECT_EQ(file_hash(file), before);
}

}  // namespace
}  // namespace chuteflow::db
