#pragma once
/// Parameter sweeps of the trajectory study: any Cartesian grid of StudyCase parameters around
/// a base case, run in parallel on every core (oneTBB), results in a deterministic order.
///
///   StudyGrid g{base, {parse_sweep_axis("cycles=2:20:10"),
///   parse_sweep_axis("shaper=none,zvd,ei")}}; std::vector<SweepRow> rows = run_sweep(g);  // 30
///   rows, cycles slowest, shaper fastest

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quell/evaluation/study.hpp"

namespace quell::evaluation {

/// A parameter a sweep can vary (its grid name in quotes).
enum class SweepParameter {
  kCycles,         ///< "cycles": low-mode periods per shape (per line for scans)
  kZeta,           ///< "zeta": damping of both modes (two-mode stage)
  kRatio,          ///< "ratio": r = f2 / f1 (two-mode stage)
  kF1,             ///< "f1": low-mode frequency, Hz (two-mode stage)
  kDepartureDeg,   ///< "angle": departure angle, degrees
  kTrueOverModel,  ///< "freq": true / modelled frequency
  kShaper,         ///< "shaper": none or a family name (zv, zvd, ei, ...)
  kVtol,           ///< "vtol": EI vibration limit
  kProfile,        ///< "profile": constant, trapezoidal, scurve, parabolic
  kCompensation,   ///< "comp": none, shaper, shaper+stage
  kLeadIn,         ///< "lead": lead-in, low-mode periods
  kDirection,      ///< "direction": ccw, cw
  kSize,           ///< "size": radius, side or line length, m
};

/// The grid name ("cycles", "zeta", ...).
std::string_view to_string(SweepParameter parameter);
/// Parses a grid name; throws std::invalid_argument listing the names otherwise.
SweepParameter parse_sweep_parameter(std::string_view name);
/// Every parameter, in declaration order.
const std::vector<SweepParameter>& all_sweep_parameters();
/// Whether the values are numbers (plotted on a numeric axis).
bool is_numeric(SweepParameter parameter);
/// The parameter's value in a case, as a grid value ("0.05", "zvd", "none", "ccw", ...).
std::string parameter_value(const StudyCase& study, SweepParameter parameter);

/// One dimension of a grid.
struct SweepAxis {
  SweepParameter parameter = SweepParameter::kCycles;
  std::vector<std::string> values;  ///< grid values in order (numbers formatted shortest)
  std::vector<double> numbers;      ///< numeric parameters: the values as numbers
};

/// Parses "name=v1,v2,..." or, for numeric parameters, "name=lo:hi:count" (count >= 1 evenly
/// spaced values from lo to hi inclusive) or a mix ("cycles=1,2:10:5"). Every value is checked
/// by applying it to a default case. Throws std::invalid_argument naming the text and the rule.
SweepAxis parse_sweep_axis(std::string_view text);

/// Sets one parameter of a case from a grid value. Throws std::invalid_argument for a value the
/// parameter does not take.
void apply_parameter(StudyCase& study, SweepParameter parameter, const std::string& value);

/// A Cartesian grid of cases around a base case. Case i has coordinates (c_0, ..., c_m-1), the
/// last axis varying fastest.
struct StudyGrid {
  StudyCase base;
  std::vector<SweepAxis> axes;

  /// Product of the axes' sizes (1 with no axes). Throws std::invalid_argument if an axis is
  /// empty, a parameter appears twice or the product exceeds 10^8.
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::vector<std::size_t> coordinates(std::size_t index) const;
  /// The base case with every axis's value at `index` applied.
  [[nodiscard]] StudyCase at(std::size_t index) const;
};

struct SweepRow {
  std::size_t index = 0;
  std::vector<std::size_t> coordinates;
  StudyCase study;
  std::optional<StudyScores> scores;  ///< empty when the case has no solution
  std::string no_solution;            ///< why (a shaper that cannot be designed, ...)
};

struct SweepOptions {
  /// Worker threads; 0 = one per core.
  std::size_t threads = 0;
  /// Called with (cases done, total) at most about 100 times, never concurrently, and once at
  /// the end with done == total. May be empty.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Runs every case of the grid in parallel (one StudyWorkspace per worker thread) and returns
/// the rows in index order: the output does not depend on the thread count or scheduling.
/// Throws std::invalid_argument for bad input in any case, naming the lowest such case.
std::vector<SweepRow> run_sweep(const StudyGrid& grid, const SweepOptions& options = {});

/// The report's parameters for the frequency-robustness comparison of ZVD and EI (FIGS. 51,
/// 57; issue 7): base f1 = 1 Hz, axes ratio = 1, 1.5; zeta = 0, 0.05; cycles = 15, 17 (the
/// cycles per square of FIGS. 52-57; the same for circles); angle = 0, 30 deg;
/// freq = 0.8, 1.2 (20 % frequency error either way); shaper = zvd, ei (fastest). 64 cases.
StudyGrid robustness_grid(StudyShape shape);

}  // namespace quell::evaluation
