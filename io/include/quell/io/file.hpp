#pragma once
/// Whole-or-nothing file output and directory preparation.
///
/// Every writer in quell::io goes through write_file_atomic, so a reader (or a later run)
/// sees either the previous file or the complete new one, never a partial file.

#include <filesystem>
#include <string_view>

namespace quell::io {

/// Writes `content` (bytes, unchanged) to `path` atomically: the bytes go to a new temporary
/// file `.<name>.tmp-<random>` in the same directory, which is then renamed over `path`.
/// An existing target keeps its permission bits.
///
/// Preconditions: `path` names a file (it has a file name part); its directory exists.
/// Throws std::invalid_argument if `path` is empty or ends in a separator.
/// Throws std::runtime_error naming `path` and the operating-system reason if the temporary
/// file cannot be created, written or closed, or the rename fails (for example the directory
/// does not exist, is not writable, the disk is full, or `path` is a directory); the temporary
/// file is removed first and the previous content of `path`, if any, is untouched.
///
/// Atomic with respect to readers and to a crash of this process. The data is not fsync'ed,
/// so durability across a power loss is left to the file system.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Creates the directory `path` and any missing parents; does nothing if it already exists.
/// Returns `path` unchanged, so calls can be chained: `write_csv(ensure_directory(d) / "x.csv")`.
///
/// Throws std::invalid_argument if `path` is empty.
/// Throws std::runtime_error naming the path if it (or a parent) exists but is not a
/// directory, or if the directories cannot be created (with the operating-system reason).
std::filesystem::path ensure_directory(const std::filesystem::path& path);

}  // namespace quell::io
