#include "quell/io/file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>

#include "quell/core/validate.hpp"

namespace quell::io {
namespace {

constexpr std::string_view kWriteWhere = "quell::io::write_file_atomic";
constexpr std::string_view kDirWhere = "quell::io::ensure_directory";

std::string quoted(const std::filesystem::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

std::string os_reason(int err) {
  return std::generic_category().message(err);
}

[[noreturn]] void fail_os(std::string_view where, const std::string& what) {
  throw std::runtime_error(std::string(where) + ": " + what);
}

/// A hex token that differs between calls, threads and processes.
std::string random_token() {
  static const std::uint64_t seed = [] {
    std::random_device rd;
    return (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  }();
  static std::atomic<std::uint64_t> counter{0};
  // splitmix64 of seed + counter: distinct for every call of this process.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (counter.fetch_add(1) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, z >>= 4) s[static_cast<std::size_t>(i)] = kHex[z & 0xF];
  return s;
}

/// Removes the temporary file, ignoring errors (it may not exist).
void remove_quietly(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  if (path.empty()) fail_input(kWriteWhere, "path is empty; it must name a file");
  if (!path.has_filename())
    fail_input(kWriteWhere, "path " + quoted(path) + " has no file name; it must name a file");

  const std::filesystem::path dir = path.parent_path();
  const std::string base = path.filename().string();

  // Create the temporary exclusively ("x"): never reuse or clobber somebody else's file.
  std::filesystem::path tmp;
  std::FILE* f = nullptr;
  int err = 0;
  for (int attempt = 0; attempt < 16 && f == nullptr; ++attempt) {
    tmp = dir / ("." + base + ".tmp-" + random_token());
    errno = 0;
    f = std::fopen(tmp.c_str(), "wbx");
    err = errno;
    if (f == nullptr && err != EEXIST) break;
  }
  if (f == nullptr) {
    const std::string where_dir = dir.empty() ? std::string("'.'") : quoted(dir);
    fail_os(kWriteWhere, "cannot write " + quoted(path) + ": cannot create a temporary file in " +
                             where_dir + ": " + os_reason(err));
  }

  errno = 0;
  const std::size_t written =
      content.empty() ? 0 : std::fwrite(content.data(), 1, content.size(), f);
  int write_err = written == content.size() ? 0 : (errno != 0 ? errno : EIO);
  if (write_err == 0 && std::fflush(f) != 0) write_err = errno != 0 ? errno : EIO;
  errno = 0;
  const bool closed = std::fclose(f) == 0;
  if (write_err == 0 && !closed) write_err = errno != 0 ? errno : EIO;
  if (write_err != 0) {
    remove_quietly(tmp);
    fail_os(kWriteWhere, "cannot write " + quoted(path) + ": writing the temporary file " +
                             quoted(tmp) + " failed: " + os_reason(write_err));
  }

  // Keep the permission bits of a file being replaced (best effort).
  std::error_code ec;
  const auto target_status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_regular_file(target_status))
    std::filesystem::permissions(tmp, target_status.permissions(),
                                 std::filesystem::perm_options::replace, ec);

  ec.clear();
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    remove_quietly(tmp);
    fail_os(kWriteWhere, "cannot write " + quoted(path) + ": renaming the temporary file " +
                             quoted(tmp) + " over it failed: " + ec.message());
  }
}

std::filesystem::path ensure_directory(const std::filesystem::path& path) {
  if (path.empty()) fail_input(kDirWhere, "path is empty; it must name a directory");
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st)) return path;
  if (std::filesystem::exists(st))
    fail_os(kDirWhere, quoted(path) + " exists and is not a directory");
  ec.clear();
  std::filesystem::create_directories(path, ec);
  if (ec) {
    // Name the parent that blocks the way when one of them is a file.
    for (auto p = path.parent_path(); !p.empty() && p != p.parent_path(); p = p.parent_path()) {
      std::error_code ec2;
      const auto pst = std::filesystem::status(p, ec2);
      if (std::filesystem::exists(pst) && !std::filesystem::is_directory(pst))
        fail_os(kDirWhere, "cannot create directory " + quoted(path) + ": " + quoted(p) +
                               " exists and is not a directory");
      if (std::filesystem::exists(pst)) break;
    }
    fail_os(kDirWhere, "cannot create directory " + quoted(path) + ": " + ec.message());
  }
  return path;
}

}  // namespace quell::io
