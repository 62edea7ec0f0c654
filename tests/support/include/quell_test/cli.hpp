#pragma once
// Runs the built `quell` binary (QUELL_BINARY, set by the test target) through the shell and
// captures exit code, stdout and stderr: the shared runner of the end-to-end CLI tests.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#ifndef QUELL_BINARY
#error "QUELL_BINARY must name the quell executable (target_compile_definitions)"
#endif

namespace quell_test {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::filesystem::path temp_dir() {
  static const std::filesystem::path dir = [] {
    std::random_device rd;
    auto d = std::filesystem::temp_directory_path() / ("quell-cli-test-" + std::to_string(rd()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `quell <args>` through the shell (args are trusted test strings).
inline CliRun quell(const std::string& args, const std::string& stdin_from = "") {
  static int counter = 0;
  const auto err_file = temp_dir() / ("stderr-" + std::to_string(counter++));
  std::string cmd =
      std::string("'") + QUELL_BINARY + "' " + args + " 2>'" + err_file.string() + "'";
  if (!stdin_from.empty()) cmd = stdin_from + " | " + cmd;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  return r;
}

}  // namespace quell_test
