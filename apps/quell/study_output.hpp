#pragma once
// Output of trajectory-study results: JSON, table rows and SVG plots (used by evaluate and demo).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "quell/evaluation/study.hpp"

namespace quell::cli {

/// One result as JSON (metrics in m; the test conditions with every result).
nlohmann::ordered_json study_result_json(const evaluation::StudyResult& r);

/// Writes the desired shape with each result's response overlaid (equal aspect).
void write_trajectory_svg(const std::string& path, const std::string& title,
                          const std::vector<const evaluation::StudyResult*>& results);

/// Writes contour error against time for each result.
void write_contour_error_svg(const std::string& path, const std::string& title,
                             const std::vector<const evaluation::StudyResult*>& results);

/// The colour a shaper family (or "unshaped") has in every plot.
std::string shaper_color(const std::string& name);

/// A fixed-width table of contour metrics in millimetres, one row per result.
std::string study_table(const std::vector<const evaluation::StudyResult*>& results);

}  // namespace quell::cli
