#pragma once
// Output of trajectory-study results: JSON, table rows, SVG plots (quell evaluate) and the
// HTML study report (quell study writes one study per page, quell demo all three on one page).

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "quell/evaluation/study.hpp"
#include "quell/evaluation/sweep.hpp"
#include "quell/io/html.hpp"
#include "quell/io/svg_plot.hpp"

namespace quell::cli {

/// One result as JSON (metrics in m; the test conditions with every result).
nlohmann::ordered_json study_result_json(const evaluation::StudyResult& r);

/// The desired shape (dashed, grey) and each result's response: the series of a trajectory plot.
std::vector<io::Series> trajectory_series(
    const std::vector<const evaluation::StudyResult*>& results);

/// Writes the desired shape with each result's response overlaid (equal aspect).
void write_trajectory_svg(const std::string& path, const std::string& title,
                          const std::vector<const evaluation::StudyResult*>& results);

/// The colour a shaper family (or "unshaped") has in every plot.
std::string shaper_color(const std::string& name);

/// A fixed-width table of contour metrics in millimetres, one row per result.
std::string study_table(const std::vector<const evaluation::StudyResult*>& results);

// ------------------------------------------------------------------------ the HTML report

/// Options every report command takes (quell study, quell demo).
struct ReportOptions {
  std::string out;
  std::size_t threads = 0;
  bool json = false;
  /// Registers --out (default: the current value), --threads and --json on `cmd`.
  void add_to(CLI::App& cmd, const std::string& json_help);
};

/// An HTML page being written into `dir`, with the data files written so far.
struct Report {
  io::HtmlPage page;
  std::filesystem::path dir;
  std::vector<std::string> files;
};

/// A plot inline in the page, with its data (long format: series,x,y) in `<id>.csv` beside it.
void add_plot(Report& rep, const std::string& id, const std::vector<io::Series>& series,
              const io::PlotOptions& o, const std::string& caption);
/// A table in the page, with its cells in `<id>.csv` beside it.
void add_table(Report& rep, const std::string& id, const std::string& caption,
               const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows);
/// Lists the files in a paragraph, writes index.html and report.json (quell.study/1 with
/// `extra` merged in) and returns the manifest.
nlohmann::ordered_json finish_report(Report& rep, nlohmann::ordered_json extra);

/// What one study puts on a page.
struct StudySpec {
  evaluation::StudyCase base;     ///< shape and base values (ratio, zeta, cycles, f1, rate)
  std::vector<std::string> grid;  ///< --grid texts; empty: default_grid(base.shape)
  std::size_t threads = 0;        ///< 0: all cores
  /// Prefixed to every plot and table id and every file name ("" for quell study, "circle-"
  /// when several studies share a page).
  std::string prefix;
  int heading_level = 2;  ///< of the study's section headings
};

/// The report's figures as a grid (FIGS. 49-51 / 54-57; scans: cycles per line).
std::vector<std::string> default_grid(evaluation::StudyShape shape);

/// The larger-radius / lead-in variants of FIG. 58 at the base (circles).
struct Fig58Row {
  std::string shaper, compensation;
  double lead_in_periods = 0.0;
  double envelope_m = 0.0, circular_deviation_m = 0.0, lsq_radius_error_m = 0.0,
         contour_max_m = 0.0;
};

/// EI vs ZVD over evaluation::robustness_grid: the whole-record mean square contour error and
/// its split (shaping part, vibration part), counted over the case pairs.
struct RobustnessSummary {
  std::size_t pairs = 0;
  std::size_t ei_total_lower = 0, ei_vibration_lower = 0, ei_shaping_lower = 0;
  /// Sums over the pairs, m^2: [0] ZVD, [1] EI.
  double total_m2[2] = {0, 0}, shaping_m2[2] = {0, 0}, vibration_m2[2] = {0, 0};
};

/// What a study computed (for the demo's findings).
struct StudySection {
  evaluation::StudyGrid grid;
  std::vector<evaluation::SweepRow> rows;
  std::vector<evaluation::StudyResult> details;  ///< at the base, one per shaper
  std::vector<Fig58Row> fig58;                   ///< circles
  std::vector<evaluation::SweepRow> robustness;  ///< circles and squares: zvd, ei pairs
  RobustnessSummary robustness_summary;

  /// The row with `values` set (numeric axes: the nearest value) and every other axis at the
  /// base; nullptr if it has no solution.
  [[nodiscard]] const evaluation::SweepRow* find(
      const std::vector<std::pair<evaluation::SweepParameter, std::string>>& values) const;
};

/// Runs one study (sweep, detail runs, FIG. 58 variants, the EI-vs-ZVD split) and adds its
/// sections to the page and its files (sweep.csv / sweep.json, one CSV per plot and table,
/// all with spec.prefix) to rep.dir. Progress on stderr.
StudySection add_study(Report& rep, const StudySpec& spec);

}  // namespace quell::cli
