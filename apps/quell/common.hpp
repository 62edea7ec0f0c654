#pragma once
// Shared pieces of the `quell` command line: exit codes, output helpers, option groups.

#include <cstddef>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "quell/core/expected.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/planner/fixtures.hpp"

namespace quell::cli {

/// Exit codes: 0 ok, 1 valid input without a solution, 2 bad input (or a file that cannot
/// be written/read).
enum ExitCode : int { kOk = 0, kNoSolution = 1, kBadInput = 2 };

/// Thrown by a command for valid input with no solution; main() maps it to exit 1.
struct NoSolutionError {
  std::string reason;
};

template <class T>
T value_or_fail(Expected<T> e) {
  if (!e) throw NoSolutionError{e.error().reason};
  return std::move(*e);
}

inline void print_json(const nlohmann::ordered_json& doc) {
  std::cout << doc.dump(2) << '\n';
}

/// Mode options shared by several commands: --freq or --damped-freq (repeatable, one per
/// mode), and --zeta (once for all modes, or once per mode).
struct ModeOptions {
  std::vector<double> freq_hz;
  std::vector<double> damped_freq_hz;
  std::vector<double> zeta;
  void add_to(CLI::App& app);
  /// Every mode given, converting --damped-freq with its --zeta; throws std::invalid_argument
  /// if no frequency is given, both kinds are mixed, or the --zeta count does not fit.
  [[nodiscard]] std::vector<std::pair<double, double>> modes() const;
  /// The single mode's undamped frequency; throws if more than one mode is given.
  [[nodiscard]] double frequency_hz() const;
  [[nodiscard]] double zeta_of_first() const;
};

/// Splits "a:b[:c...]" (fields between `separator`s) into numbers, naming `option` in errors;
/// throws std::invalid_argument "<where>: <option> = '<text>' must be <form>" unless there are
/// min_fields to max_fields of them.
std::vector<double> parse_fields(const char* where, const std::string& option,
                                 const std::string& text, std::size_t min_fields,
                                 std::size_t max_fields, const std::string& form,
                                 char separator = ':');

/// A fixture's footprint outline as one plot series (cmd_link.cpp; used by quell plan too).
io::Series fixture_series(const planner::Fixture& fixture);

/// Registers each command's subcommands on `app`; each sets its own callback.
void add_shaper_commands(CLI::App& app);
void add_cap_command(CLI::App& app);
void add_digital_command(CLI::App& app);  // after add_shaper_commands
void add_stream_command(CLI::App& app);
void add_profile_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_identify_commands(CLI::App& app);  // quell identify, quell recommend
void add_plan_command(CLI::App& app);
void add_study_command(CLI::App& app);
void add_link_command(CLI::App& app);

}  // namespace quell::cli
