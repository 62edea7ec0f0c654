#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "quell/io/file.hpp"
#include "quell_test/message.hpp"

namespace fs = std::filesystem;

namespace {

/// A fresh, empty directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            (std::string("quell-io-test-") + info->test_suite_name() + "-" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t entries_in(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

std::string runtime_message(const auto& f) {
  return quell_test::message_of<std::runtime_error>(f, "<no runtime_error>");
}

TEST(WriteFileAtomic, CreatesAndReplacesContentLeavingNoTemporaryFiles) {
  TempDir dir;
  const fs::path target = dir.path() / "out.csv";
  quell::io::write_file_atomic(target, "first version, rather long\n");
  EXPECT_EQ(read_all(target), "first version, rather long\n");
  quell::io::write_file_atomic(target, "second\n");
  EXPECT_EQ(read_all(target), "second\n");  // replaced, not overwritten in place
  EXPECT_EQ(entries_in(dir.path()), 1u);    // no ".out.csv.tmp-*" left behind
}

TEST(WriteFileAtomic, WritesBinaryAndEmptyContentExactly) {
  TempDir dir;
  const fs::path target = dir.path() / "bytes.bin";
  const std::string bytes("a\0b\r\n\xff", 6);
  quell::io::write_file_atomic(target, bytes);
  EXPECT_EQ(read_all(target), bytes);
  quell::io::write_file_atomic(target, "");
  EXPECT_TRUE(fs::exists(target));
  EXPECT_EQ(fs::file_size(target), 0u);
}

TEST(WriteFileAtomic, KeepsPermissionsOfReplacedFile) {
  TempDir dir;
  const fs::path target = dir.path() / "run.sh";
  quell::io::write_file_atomic(target, "old");
  fs::permissions(target, fs::perms::owner_all, fs::perm_options::replace);
  quell::io::write_file_atomic(target, "new");
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all, fs::perms::owner_all);
}

TEST(WriteFileAtomic, MissingDirectoryThrowsNamingPathAndReason) {
  TempDir dir;
  const fs::path target = dir.path() / "no-such-dir" / "out.svg";
  const std::string msg = runtime_message([&] { quell::io::write_file_atomic(target, "x"); });
  EXPECT_NE(msg.find("quell::io::write_file_atomic"), std::string::npos) << msg;
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(entries_in(dir.path()), 0u);
}

TEST(WriteFileAtomic, TargetThatIsADirectoryThrowsAndLeavesNoTemporary) {
  TempDir dir;
  const fs::path target = dir.path() / "occupied";
  fs::create_directory(target);
  fs::create_directory(target / "child");  // a non-empty directory can never be renamed over
  const std::string msg = runtime_message([&] { quell::io::write_file_atomic(target, "x"); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_directory(target));
  EXPECT_EQ(entries_in(dir.path()), 1u) << "temporary file left behind";
}

TEST(WriteFileAtomic, PathWithoutFileNameIsBadInput) {
  EXPECT_THROW(quell::io::write_file_atomic("", "x"), std::invalid_argument);
  EXPECT_THROW(quell::io::write_file_atomic("some/dir/", "x"), std::invalid_argument);
}

TEST(EnsureDirectory, CreatesNestedDirectoriesAndIsIdempotent) {
  TempDir dir;
  const fs::path nested = dir.path() / "a" / "b" / "c";
  EXPECT_EQ(quell::io::ensure_directory(nested), nested);
  EXPECT_TRUE(fs::is_directory(nested));
  EXPECT_EQ(quell::io::ensure_directory(nested), nested);  // already there: fine
  quell::io::write_file_atomic(quell::io::ensure_directory(nested) / "f.txt", "ok");
  EXPECT_EQ(read_all(nested / "f.txt"), "ok");
}

TEST(EnsureDirectory, ExistingFileThrowsClearly) {
  TempDir dir;
  const fs::path file = dir.path() / "plain.txt";
  quell::io::write_file_atomic(file, "x");
  std::string msg = runtime_message([&] { quell::io::ensure_directory(file); });
  EXPECT_EQ(msg,
            "quell::io::ensure_directory: '" + file.string() + "' exists and is not a directory");
  msg = runtime_message([&] { quell::io::ensure_directory(file / "below"); });
  EXPECT_NE(msg.find("'" + file.string() + "' exists and is not a directory"), std::string::npos)
      << msg;
  EXPECT_THROW(quell::io::ensure_directory(""), std::invalid_argument);
}

}  // namespace
