#include "study_output.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/file.hpp"
#include "quell/io/shaper_json.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"

namespace quell::cli {

namespace {
std::string shaper_name(const evaluation::StudyCase& c) {
  return c.shaper ? std::string(shaping::to_string(*c.shaper)) : "unshaped";
}
io::PlotOptions trajectory_plot_options(const std::string& title) {
  io::PlotOptions o;
  o.title = title;
  o.x_label = "x, m (low mode)";
  o.y_label = "y, m";
  o.equal_aspect = true;
  o.width_px = 560;
  o.height_px = 520;
  return o;
}
}  // namespace

std::string shaper_color(const std::string& name) {
  // Fixed colours (Okabe-Ito) so a shaper looks the same in every plot.
  if (name == "unshaped") return "#D55E00";
  if (name == "zv") return "#E69F00";
  if (name == "zvd") return "#0072B2";
  if (name == "ei") return "#009E73";
  if (name == "mzv") return "#56B4E9";
  if (name == "ei2") return "#CC79A7";
  if (name == "ei3") return "#000000";
  return "";
}

nlohmann::ordered_json study_result_json(const evaluation::StudyResult& r) {
  const auto& c = r.study;
  nlohmann::ordered_json conditions{
      {"shape", std::string(evaluation::to_string(c.shape))},
      {"size_m", c.size_m},
      {"departure_angle_rad", c.departure_angle_rad},
      {"cycles_per_shape", c.cycles_per_shape},
      {"f1_hz", c.f1_hz},
      {"ratio", c.ratio},
      {"zeta", c.zeta},
      {"mode_form", std::string(dynamics::to_string(c.form))},
      {"timing", c.profiled ? std::string(profiles::to_string(c.profiled->kind))
                            : std::string("constant_speed")},
      {"shaper", shaper_name(c)},
      {"shaper_method", r.shaper_method},
      {"target", c.target == evaluation::ShaperTarget::kPerAxis ? "per_axis" : "low_mode"},
      {"alignment", c.alignment == shaping::DelayAlignment::kCentroid ? "centroid" : "none"},
      {"servo_rate_hz", c.servo_rate_hz},
      {"window", "whole record: start at rest on the path to the end of settling"}};
  if (c.shaper && shaping::uses_vtol(*c.shaper)) conditions["vtol"] = c.vtol;
  nlohmann::ordered_json shapers = nlohmann::ordered_json::array();
  for (const auto& s : r.shapers) shapers.push_back(io::sequence_to_json(s)["impulses"]);
  nlohmann::ordered_json doc{
      {"label", c.label()},
      {"conditions", conditions},
      {"shapers_per_axis", shapers},
      {"traversal_s", r.traversal_s},
      {"rest_s", r.rest_s},
      {"contour_error_m",
       {{"max", r.contour.max_m},
        {"mean", r.contour.mean_m},
        {"rms", r.contour.rms_m},
        {"p99", r.contour.p99_m},
        {"samples", r.contour.samples}}},
      {"residual_m", {{"max", r.residual.max_m}, {"per_axis_max", r.residual.per_axis_max_m}}},
      {"mean_square_split_m2",
       {{"contour", r.split.contour_ms_m2},
        {"shaping", r.split.shaping_ms_m2},
        {"vibration", r.split.vibration_ms_m2}}}};
  if (r.circle) {
    doc["circle_m"] = {{"radius_envelope", r.circle->radius_envelope_m},
                       {"r_min", r.circle->r_min_m},
                       {"r_max", r.circle->r_max_m},
                       {"max_radius_deviation", r.circle->max_radius_deviation_m},
                       {"circular_deviation", r.circle->circular_deviation_m},
                       {"lsq_center", {r.circle->lsq_center_x_m, r.circle->lsq_center_y_m}},
                       {"lsq_radius", r.circle->lsq_radius_m}};
  }
  return doc;
}

std::vector<io::Series> trajectory_series(
    const std::vector<const evaluation::StudyResult*>& results) {
  std::vector<io::Series> series;
  if (results.empty()) return series;
  io::Series desired;
  desired.label = "desired";
  desired.color = "#888888";
  desired.dashed = true;
  const auto& p = results.front()->desired;
  for (int k = 0; k <= 2000; ++k) {
    const auto pt = p.point_at(p.length_m() * k / 2000.0);
    desired.x.push_back(pt.x());
    desired.y.push_back(pt.y());
  }
  series.push_back(desired);
  for (const auto* r : results) {
    io::Series s;
    s.label = shaper_name(r->study);
    s.color = shaper_color(s.label);
    s.x = r->response.axes[0];
    s.y = r->response.axes[1];
    series.push_back(std::move(s));
  }
  return series;
}

void write_trajectory_svg(const std::string& path, const std::string& title,
                          const std::vector<const evaluation::StudyResult*>& results) {
  if (results.empty()) return;
  io::write_svg_plot(path, trajectory_series(results), trajectory_plot_options(title));
}

std::string study_table(const std::vector<const evaluation::StudyResult*>& results) {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %5s %-9s %-11s %10s %10s %10s %10s %11s %11s\n", "shape",
                "r", "shaper", "method", "max_mm", "mean_mm", "rms_mm", "p99_mm", "envelope_mm",
                "residual_mm");
  os << line;
  for (const auto* r : results) {
    const auto& c = r->study;
    char envelope[32] = "-";
    if (r->circle)
      std::snprintf(envelope, sizeof envelope, "%.3f", r->circle->radius_envelope_m * 1e3);
    std::snprintf(
        line, sizeof line, "%-8s %5.2f %-9s %-11s %10.3f %10.3f %10.3f %10.3f %11s %11.3f\n",
        std::string(evaluation::to_string(c.shape)).c_str(), c.ratio, shaper_name(c).c_str(),
        r->shaper_method.c_str(), r->contour.max_m * 1e3, r->contour.mean_m * 1e3,
        r->contour.rms_m * 1e3, r->contour.p99_m * 1e3, envelope, r->residual.max_m * 1e3);
    os << line;
  }
  return os.str();
}

// ------------------------------------------------------------------------ the HTML report

namespace {

using evaluation::StudyCase;
using evaluation::StudyShape;
using evaluation::SweepParameter;
using evaluation::SweepRow;

struct Metric {
  std::string key, label;
  double (*get)(const evaluation::StudyScores&);
};

std::vector<Metric> metrics_for(StudyShape shape) {
  if (shape == StudyShape::kCircle)
    return {{"envelope", "radius envelope, mm",
             [](const evaluation::StudyScores& s) { return s.circle->radius_envelope_m * 1e3; }},
            {"G", "circular deviation G, mm",
             [](const evaluation::StudyScores& s) { return s.circle->circular_deviation_m * 1e3; }},
            {"mean", "mean contour error, mm",
             [](const evaluation::StudyScores& s) { return s.contour.mean_m * 1e3; }}};
  if (shape == StudyShape::kSquare)
    return {{"mean", "mean contour error, mm",
             [](const evaluation::StudyScores& s) { return s.contour.mean_m * 1e3; }},
            {"max", "max contour error, mm",
             [](const evaluation::StudyScores& s) { return s.contour.max_m * 1e3; }},
            {"rms", "RMS contour error, mm",
             [](const evaluation::StudyScores& s) { return s.contour.rms_m * 1e3; }}};
  return {{"scan_rms", "RMS vibration on the scan lines, mm",
           [](const evaluation::StudyScores& s) { return s.scan->rms_m * 1e3; }},
          {"scan_max", "max vibration on the scan lines, mm",
           [](const evaluation::StudyScores& s) { return s.scan->max_m * 1e3; }}};
}

std::string fmt(double v, int digits = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// Index of the value of `axis` nearest `value` (numeric) or equal to it; 0 if none is.
std::size_t value_index(const evaluation::SweepAxis& axis, const std::string& value) {
  if (!evaluation::is_numeric(axis.parameter)) {
    for (std::size_t i = 0; i < axis.values.size(); ++i)
      if (axis.values[i] == value) return i;
    return 0;
  }
  const double b = parse_number("quell study", "base", value);
  std::size_t best = 0;
  for (std::size_t i = 1; i < axis.numbers.size(); ++i)
    if (std::abs(axis.numbers[i] - b) < std::abs(axis.numbers[best] - b)) best = i;
  return best;
}

// Index of the value of `axis` nearest the base case's value (numeric) or equal to it.
std::size_t base_index(const evaluation::SweepAxis& axis, const StudyCase& base) {
  return value_index(axis, evaluation::parameter_value(base, axis.parameter));
}

std::string series_color(const std::string& shaper) {
  return shaper_color(shaper == "none" ? "unshaped" : shaper);
}

std::string conditions_text(const StudyCase& c) {
  return "f1 = " + format_number(c.f1_hz) + " Hz, r = " + format_number(c.ratio) +
         ", zeta = " + format_number(c.zeta) + ", " + format_number(c.cycles_per_shape) +
         " cycles per shape, size " + format_number(c.size_m) + " m, servo rate " +
         format_number(c.servo_rate_hz) + " Hz, " + std::string(dynamics::to_string(c.form)) +
         " modes, per-axis shapers aligned on their centroids";
}

std::vector<SweepRow> run_with_progress(const evaluation::StudyGrid& grid, std::size_t threads,
                                        const std::string& what) {
  evaluation::SweepOptions so;
  so.threads = threads;
  so.progress = [what](std::size_t d, std::size_t t) {
    std::cerr << "\r" << what << ": " << d << "/" << t << " cases" << (d == t ? "\n" : "")
              << std::flush;
  };
  return evaluation::run_sweep(grid, so);
}

// The sweep table (CSV + JSON), every case with its conditions.
void write_sweep_files(Report& rep, const std::string& prefix, const evaluation::StudyGrid& grid,
                       const std::vector<SweepRow>& rows) {
  std::vector<std::string> header{"index"};
  for (const auto& ax : grid.axes) header.emplace_back(evaluation::to_string(ax.parameter));
  for (const char* h :
       {"contour_max_m", "contour_mean_m", "contour_rms_m", "contour_p99_m", "tracking_max_m",
        "tracking_rms_m", "residual_max_m", "envelope_m", "circular_deviation_m", "scan_rms_m",
        "contour_ms_m2", "shaping_ms_m2", "vibration_ms_m2", "no_solution"})
    header.emplace_back(h);
  std::vector<std::vector<std::string>> table;
  nlohmann::ordered_json jrows = nlohmann::ordered_json::array();
  for (const SweepRow& r : rows) {
    std::vector<std::string> line{std::to_string(r.index)};
    nlohmann::ordered_json jr{{"index", r.index}, {"label", r.study.label()}};
    for (const auto& ax : grid.axes) {
      line.push_back(evaluation::parameter_value(r.study, ax.parameter));
      jr[std::string(evaluation::to_string(ax.parameter))] = line.back();
    }
    if (r.scores) {
      const auto& s = *r.scores;
      for (double v : {s.contour.max_m, s.contour.mean_m, s.contour.rms_m, s.contour.p99_m,
                       s.tracking.max_m, s.tracking.rms_m, s.residual.max_m})
        line.push_back(format_number(v));
      line.push_back(s.circle ? format_number(s.circle->radius_envelope_m) : "");
      line.push_back(s.circle ? format_number(s.circle->circular_deviation_m) : "");
      line.push_back(s.scan ? format_number(s.scan->rms_m) : "");
      for (double v : {s.split.contour_ms_m2, s.split.shaping_ms_m2, s.split.vibration_ms_m2})
        line.push_back(format_number(v));
      line.emplace_back("");
      jr["contour_error_m"] = {{"max", s.contour.max_m},
                               {"mean", s.contour.mean_m},
                               {"rms", s.contour.rms_m},
                               {"p99", s.contour.p99_m}};
      jr["tracking_m"] = {{"max", s.tracking.max_m}, {"rms", s.tracking.rms_m}};
      jr["residual_max_m"] = s.residual.max_m;
      jr["mean_square_split_m2"] = {{"contour", s.split.contour_ms_m2},
                                    {"shaping", s.split.shaping_ms_m2},
                                    {"vibration", s.split.vibration_ms_m2}};
      if (s.circle)
        jr["circle_m"] = {{"envelope", s.circle->radius_envelope_m},
                          {"circular_deviation", s.circle->circular_deviation_m},
                          {"lsq_radius", s.circle->lsq_radius_m}};
      if (s.scan) jr["scan_m"] = {{"rms", s.scan->rms_m}, {"max", s.scan->max_m}};
    } else {
      for (std::size_t i = line.size(); i + 1 < header.size(); ++i) line.emplace_back("");
      line.push_back(r.no_solution);
      jr["no_solution"] = r.no_solution;
    }
    table.push_back(std::move(line));
    jrows.push_back(std::move(jr));
  }
  const std::string csv = prefix + "sweep.csv", json = prefix + "sweep.json";
  io::write_file_atomic(rep.dir / csv, io::format_csv_text(header, table));
  nlohmann::ordered_json axes = nlohmann::ordered_json::array();
  for (const auto& ax : grid.axes)
    axes.push_back(
        {{"parameter", std::string(evaluation::to_string(ax.parameter))}, {"values", ax.values}});
  nlohmann::ordered_json sweep{
      {"schema", "quell.sweep/1"},
      {"shape", std::string(evaluation::to_string(grid.base.shape))},
      {"base", conditions_text(grid.base)},
      {"frequency_error", "freq = f_true / f_model (plant / model)"},
      {"mean_square_split",
       "contour_ms = mean d(response, shape)^2; shaping_ms = mean d(shaped command, shape)^2 "
       "(a rigid stage's error); vibration_ms = mean |response - shaped command|^2"},
      {"axes", axes},
      {"rows", jrows}};
  io::write_file_atomic(rep.dir / json, sweep.dump(1) + "\n");
  rep.files.insert(rep.files.end(), {csv, json});
}

RobustnessSummary summarize(const std::vector<SweepRow>& rows) {
  RobustnessSummary s;
  for (std::size_t i = 0; i + 1 < rows.size(); i += 2) {
    if (!rows[i].scores || !rows[i + 1].scores) continue;
    const evaluation::ErrorSplit* p[2] = {&rows[i].scores->split, &rows[i + 1].scores->split};
    ++s.pairs;
    s.ei_total_lower += p[1]->contour_ms_m2 < p[0]->contour_ms_m2;
    s.ei_shaping_lower += p[1]->shaping_ms_m2 < p[0]->shaping_ms_m2;
    s.ei_vibration_lower += p[1]->vibration_ms_m2 < p[0]->vibration_ms_m2;
    for (int k = 0; k < 2; ++k) {
      s.total_m2[k] += p[k]->contour_ms_m2;
      s.shaping_m2[k] += p[k]->shaping_ms_m2;
      s.vibration_m2[k] += p[k]->vibration_ms_m2;
    }
  }
  return s;
}

// EI vs ZVD under +-20 % frequency error over the report's parameters: the whole-record mean
// square error and its split, one row per condition.
void add_robustness_table(Report& rep, const std::string& prefix, StudySection& sec,
                          std::size_t threads) {
  const StudyShape shape = sec.grid.base.shape;
  evaluation::StudyGrid g = evaluation::robustness_grid(shape);
  g.base.servo_rate_hz = sec.grid.base.servo_rate_hz;
  sec.robustness = run_with_progress(g, threads, "quell study (EI vs ZVD split)");
  sec.robustness_summary = summarize(sec.robustness);
  std::vector<std::vector<std::string>> t;
  for (std::size_t i = 0; i + 1 < sec.robustness.size(); i += 2) {
    const SweepRow& z = sec.robustness[i];
    const SweepRow& e = sec.robustness[i + 1];
    std::vector<std::string> line;
    for (std::size_t a = 0; a + 1 < g.axes.size(); ++a)
      line.push_back(evaluation::parameter_value(z.study, g.axes[a].parameter));
    if (!z.scores || !e.scores) continue;
    const auto& sz = z.scores->split;
    const auto& se = e.scores->split;
    for (double v : {sz.contour_ms_m2, se.contour_ms_m2, sz.shaping_ms_m2, se.shaping_ms_m2,
                     sz.vibration_ms_m2, se.vibration_ms_m2})
      line.push_back(fmt(v * 1e6));
    line.push_back(se.contour_ms_m2 < sz.contour_ms_m2 ? "ei" : "zvd");
    line.push_back(se.vibration_ms_m2 < sz.vibration_ms_m2 ? "ei" : "zvd");
    t.push_back(std::move(line));
  }
  const RobustnessSummary& s = sec.robustness_summary;
  rep.page.paragraph(
      "EI vs ZVD under 20 % frequency error (freq = 0.8 and 1.2) over the report's parameters "
      "(f1 = 1 Hz, r = 1 and 1.5, zeta = 0 and 0.05, 15 and 17 cycles per shape, departure "
      "angle 0 and 30 deg; " +
      std::to_string(s.pairs) +
      " conditions). The mean square contour error over the whole record is split into the "
      "shaping part (the shaped command's own distance from the " +
      std::string(evaluation::to_string(shape)) +
      ": what a rigid stage would show) and the vibration part (response about the shaped "
      "command). EI's vibration part is below ZVD's in " +
      std::to_string(s.ei_vibration_lower) + " of " + std::to_string(s.pairs) +
      " conditions (sum " + fmt(s.vibration_m2[1] * 1e6) + " vs " + fmt(s.vibration_m2[0] * 1e6) +
      " mm^2); its shaping part is below ZVD's in " + std::to_string(s.ei_shaping_lower) +
      " (sum " + fmt(s.shaping_m2[1] * 1e6) + " vs " + fmt(s.shaping_m2[0] * 1e6) +
      " mm^2); its whole-record mean square error is below ZVD's in " +
      std::to_string(s.ei_total_lower) + " (sum " + fmt(s.total_m2[1] * 1e6) + " vs " +
      fmt(s.total_m2[0] * 1e6) + " mm^2).");
  add_table(
      rep, prefix + "table-ei-vs-zvd-split",
      "EI vs ZVD at 20 % frequency error: mean square contour error over the whole "
      "record and its split, mm^2",
      {"ratio", "zeta", "cycles", "angle", "freq", "zvd_ms_mm2", "ei_ms_mm2", "zvd_shaping_mm2",
       "ei_shaping_mm2", "zvd_vibration_mm2", "ei_vibration_mm2", "lower_total", "lower_vibration"},
      t);
}

}  // namespace

void ReportOptions::add_to(CLI::App& cmd, const std::string& json_help) {
  cmd.add_option("--out", out, "output folder (index.html, CSV, JSON)")->capture_default_str();
  cmd.add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str();
  cmd.add_flag("--json", json, json_help);
}

void add_plot(Report& rep, const std::string& id, const std::vector<io::Series>& series,
              const io::PlotOptions& o, const std::string& caption) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.x.size(); ++k)
      rows.push_back(
          {s.label.empty() ? "series" : s.label, format_number(s.x[k]), format_number(s.y[k])});
  const std::string csv = id + ".csv";
  io::write_file_atomic(rep.dir / csv, io::format_csv_text({"series", "x", "y"}, rows));
  rep.files.push_back(csv);
  rep.page.figure(id, io::render_svg_plot(series, o), caption, {csv});
}

void add_table(Report& rep, const std::string& id, const std::string& caption,
               const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows) {
  const std::string csv = id + ".csv";
  io::write_file_atomic(rep.dir / csv, io::format_csv_text(header, rows));
  rep.files.push_back(csv);
  rep.page.table(id, caption + " (data: " + csv + ")", header, rows);
}

nlohmann::ordered_json finish_report(Report& rep, nlohmann::ordered_json extra) {
  std::string list;
  for (const auto& f : rep.files) list += (list.empty() ? "" : ", ") + f;
  rep.page.paragraph("Files: " + list);
  io::write_file_atomic(rep.dir / "index.html", rep.page.render());
  rep.files.push_back("index.html");
  nlohmann::ordered_json manifest{{"schema", "quell.study/1"}};
  for (auto& [k, v] : extra.items()) manifest[k] = v;
  manifest["plots"] = rep.page.figure_ids();
  manifest["tables"] = rep.page.table_ids();
  manifest["files"] = rep.files;
  io::write_file_atomic(rep.dir / "report.json", manifest.dump(2) + "\n");
  return manifest;
}

std::vector<std::string> default_grid(StudyShape shape) {
  if (shape == StudyShape::kScan)
    return {"cycles=1:8:8", "zeta=0,0.05", "freq=0.8:1.2:5", "shaper=none,zv,zvd,ei"};
  return {"cycles=2,3,4,6,8,10,15,20", "zeta=0,0.05", "angle=0:90:4", "freq=0.8:1.2:9",
          "shaper=none,zv,zvd,ei"};
}

const SweepRow* StudySection::find(
    const std::vector<std::pair<SweepParameter, std::string>>& values) const {
  std::size_t idx = 0;
  for (const auto& ax : grid.axes) {
    std::size_t k = base_index(ax, grid.base);
    for (const auto& [p, v] : values)
      if (p == ax.parameter) k = value_index(ax, v);
    idx = idx * ax.values.size() + k;
  }
  const SweepRow& r = rows.at(idx);
  return r.scores ? &r : nullptr;
}

StudySection add_study(Report& rep, const StudySpec& spec) {
  const std::string& p = spec.prefix;
  const int h = spec.heading_level;
  const StudyShape shape = spec.base.shape;
  const std::string shape_name(evaluation::to_string(shape));
  StudySection sec;
  sec.grid.base = spec.base;
  for (const auto& g : spec.grid.empty() ? default_grid(shape) : spec.grid)
    sec.grid.axes.push_back(evaluation::parse_sweep_axis(g));
  bool has_shaper_axis = false;
  for (const auto& ax : sec.grid.axes) has_shaper_axis |= ax.parameter == SweepParameter::kShaper;
  if (!has_shaper_axis) sec.grid.axes.push_back(evaluation::parse_sweep_axis("shaper=none,zvd,ei"));
  const evaluation::StudyGrid& grid = sec.grid;
  const std::size_t total = grid.size();
  sec.rows = run_with_progress(grid, spec.threads, "quell study " + shape_name);
  const std::vector<SweepRow>& rows = sec.rows;
  write_sweep_files(rep, p, grid, rows);

  // ---- section header.
  rep.page.paragraph("Base conditions: " + conditions_text(grid.base) +
                     ". Contour error = distance of each response sample to the nearest point "
                     "of the desired shape, over the whole record (start at rest on the path "
                     "through settling) unless a lead-in is used. Frequency error: freq = "
                     "f_true / f_model; shapers, speed and compensation use the model.");
  rep.page.paragraph(std::to_string(total) + " cases: " +
                     [&] {
                       std::string s;
                       for (const auto& ax : grid.axes)
                         s += std::string(s.empty() ? "" : " x ") +
                              std::string(evaluation::to_string(ax.parameter)) + " (" +
                              std::to_string(ax.values.size()) + ")";
                       return s;
                     }() +
                     "; all in " + p + "sweep.csv / " + p + "sweep.json.");

  // ---- metric vs parameter (FIGS. 49-51, 54-57): one plot per numeric axis and metric, one
  // curve per shaper (and per damping, dashed for the second), other axes at the base.
  const auto metrics = metrics_for(shape);
  std::vector<std::size_t> base_k(grid.axes.size());
  for (std::size_t i = 0; i < grid.axes.size(); ++i)
    base_k[i] = base_index(grid.axes[i], grid.base);
  auto row_at = [&](const std::vector<std::size_t>& k) -> const SweepRow& {
    std::size_t idx = 0;
    for (std::size_t i = 0; i < grid.axes.size(); ++i)
      idx = idx * grid.axes[i].values.size() + k[i];
    return rows[idx];
  };
  std::size_t shaper_axis = 0, zeta_axis = grid.axes.size();
  for (std::size_t i = 0; i < grid.axes.size(); ++i) {
    if (grid.axes[i].parameter == SweepParameter::kShaper) shaper_axis = i;
    if (grid.axes[i].parameter == SweepParameter::kZeta) zeta_axis = i;
  }
  rep.page.heading("Metrics against each swept parameter", h);
  for (std::size_t xa = 0; xa < grid.axes.size(); ++xa) {
    const auto& ax = grid.axes[xa];
    if (!evaluation::is_numeric(ax.parameter) || ax.values.size() < 2) continue;
    for (const Metric& m : metrics) {
      std::vector<io::Series> series;
      const std::size_t nz =
          zeta_axis < grid.axes.size() && zeta_axis != xa ? grid.axes[zeta_axis].values.size() : 1;
      for (std::size_t si = 0; si < grid.axes[shaper_axis].values.size(); ++si)
        for (std::size_t zi = 0; zi < nz; ++zi) {
          io::Series s;
          const std::string& sh = grid.axes[shaper_axis].values[si];
          s.label = (sh == "none" ? "unshaped" : sh);
          if (nz > 1) s.label += " zeta=" + grid.axes[zeta_axis].values[zi];
          s.color = series_color(sh);
          s.dashed = zi > 0;
          s.markers = true;
          for (std::size_t xi = 0; xi < ax.values.size(); ++xi) {
            std::vector<std::size_t> k = base_k;
            k[xa] = xi;
            k[shaper_axis] = si;
            if (nz > 1) k[zeta_axis] = zi;
            const SweepRow& r = row_at(k);
            if (!r.scores) continue;
            s.x.push_back(ax.numbers[xi]);
            s.y.push_back(m.get(*r.scores));
          }
          if (!s.x.empty()) series.push_back(std::move(s));
        }
      if (series.empty()) continue;
      io::PlotOptions o;
      o.title = m.label + " vs " + std::string(evaluation::to_string(ax.parameter));
      o.x_label = std::string(evaluation::to_string(ax.parameter)) +
                  (ax.parameter == SweepParameter::kTrueOverModel ? " (f_true / f_model)" : "");
      o.y_label = m.label;
      o.width_px = 560;
      o.height_px = 380;
      add_plot(rep, p + "plot-" + m.key + "-vs-" + std::string(evaluation::to_string(ax.parameter)),
               series, o,
               m.label + " against " + std::string(evaluation::to_string(ax.parameter)) +
                   "; other parameters at the base.");
    }
  }

  // ---- detail runs at the base, one per shaper: trajectories and error over time.
  rep.page.heading("Trajectories at the base conditions", h);
  for (const auto& sh : grid.axes[shaper_axis].values) {
    StudyCase c = grid.base;
    evaluation::apply_parameter(c, SweepParameter::kShaper, sh);
    for (std::size_t i = 0; i < grid.axes.size(); ++i)
      if (i != shaper_axis)
        evaluation::apply_parameter(c, grid.axes[i].parameter, grid.axes[i].values[base_k[i]]);
    auto r = evaluation::run_study_case(c);
    if (r) sec.details.push_back(*std::move(r));
  }
  std::vector<const evaluation::StudyResult*> ptrs;
  for (const auto& d : sec.details) ptrs.push_back(&d);
  add_plot(
      rep, p + "plot-trajectories", trajectory_series(ptrs),
      trajectory_plot_options("Response over the desired " + shape_name + " (FIGS. 47, 52, 55)"),
      "Desired shape (dashed) and responses.");
  {
    std::vector<io::Series> series;
    for (const auto* r : ptrs) {
      io::Series s;
      s.label = shaper_name(r->study);
      s.color = shaper_color(s.label);
      const auto e = evaluation::tracking_errors(*r);
      const auto [first, last] = evaluation::window_range(r->response, r->window);
      for (std::size_t k = first; k < last; ++k) {
        s.x.push_back(r->response.time_s(k));
        s.y.push_back(e[k - first] * 1e3);
      }
      series.push_back(std::move(s));
    }
    io::PlotOptions o;
    o.title = "Tracking error over time (FIG. 59)";
    o.x_label = "time, s";
    o.y_label = "|response(t) - reference(t - delay)|, mm";
    o.width_px = 720;
    o.height_px = 360;
    add_plot(rep, p + "plot-tracking-error", series, o,
             "Tracking error against the planned command delayed by the shaper's centroid.");
  }

  // ---- shape-specific tables.
  if (shape == StudyShape::kCircle) {
    // FIG. 58: larger radius and lead-in, and the ISO 230-4 table with its conditions.
    rep.page.heading("Larger radius and transient allowance (FIG. 58); ISO 230-4 metrics", h);
    std::vector<std::vector<std::string>> fig58, iso;
    std::vector<io::Series> traj;
    for (const auto* d : ptrs) {
      const std::string name = shaper_name(d->study);
      for (const auto comp :
           {evaluation::RadiusCompensation::kNone, evaluation::RadiusCompensation::kShaper,
            evaluation::RadiusCompensation::kShaperAndStage})
        for (const double lead : {0.0, 2.0}) {
          StudyCase c = d->study;
          const bool compensated = comp != evaluation::RadiusCompensation::kNone;
          if (compensated && !c.shaper) continue;
          c.compensation = comp;
          c.lead_in_periods = lead;
          auto r = evaluation::run_study_case(c);
          if (!r) continue;
          const Fig58Row row{name,
                             std::string(evaluation::to_string(comp)),
                             lead,
                             r->circle->radius_envelope_m,
                             r->circle->circular_deviation_m,
                             r->circle->lsq_radius_m - c.size_m,
                             r->contour.max_m};
          sec.fig58.push_back(row);
          fig58.push_back({name, row.compensation, format_number(lead), fmt(row.envelope_m * 1e3),
                           fmt(row.circular_deviation_m * 1e3), fmt(row.lsq_radius_error_m * 1e3),
                           fmt(row.contour_max_m * 1e3)});
          const bool drawn =
              lead > 0.0 &&
              (compensated ? comp == evaluation::RadiusCompensation::kShaper : !c.shaper);
          if (!drawn) continue;
          io::Series s;
          s.label = name + (compensated ? " larger radius + lead-in" : " lead-in");
          s.color = shaper_color(name);
          const auto [first, last] = evaluation::window_range(r->response, r->window);
          s.x.assign(r->response.axes[0].begin() + first, r->response.axes[0].begin() + last);
          s.y.assign(r->response.axes[1].begin() + first, r->response.axes[1].begin() + last);
          traj.push_back(std::move(s));
          StudyCase cw = c;
          cw.direction = geometry::Direction::kClockwise;
          auto rcw = evaluation::run_study_case(cw);
          if (rcw) {
            const auto b = evaluation::bidirectional_circle_metrics(
                r->response, r->window, rcw->response, rcw->window, geometry::Point(0, 0),
                c.size_m);
            iso.push_back(
                {name, row.compensation, format_number(c.size_m), fmt(r->speed_m_s * 1e3 * 60.0),
                 format_number(c.servo_rate_hz), fmt(b.ccw.circular_deviation_m * 1e6),
                 fmt(b.cw.circular_deviation_m * 1e6), fmt(b.circular_deviation_m * 1e6),
                 fmt(b.ccw.radial_deviation_min_m * 1e6), fmt(b.ccw.radial_deviation_max_m * 1e6),
                 fmt(b.lsq_center_x_m * 1e6) + ", " + fmt(b.lsq_center_y_m * 1e6),
                 fmt(b.mean_radial_deviation_m * 1e6)});
          }
        }
    }
    io::PlotOptions o = trajectory_plot_options(
        "Measured revolution with the larger radius and a 2-period lead-in (FIG. 58)");
    o.x_label = "x, m";
    add_plot(rep, p + "plot-fig58", traj, o,
             "Only the measured revolution (window) is drawn; the lead-in keeps the start and "
             "stop transients outside it.");
    add_table(rep, p + "table-fig58",
              "Larger radius (command radius / |S(i w_c)| per axis, or / |S(i w_c)| |H(i w_c)| "
              "with shaper+stage) and lead-in (2 low-mode periods before and after), mm",
              {"shaper", "compensation", "lead-in periods", "envelope_mm", "G_mm",
               "lsq_radius - R_mm", "contour_max_mm"},
              fig58);
    add_table(rep, p + "table-iso230-4",
              "ISO 230-4 circular test (measured revolution, lead-in 2 periods), micrometres; "
              "G about the least-squares centre per direction and bidirectional G(b), radial "
              "deviation F about the nominal centre (ccw)",
              {"shaper", "compensation", "radius_m", "feed_mm_per_min", "sample_rate_hz",
               "G_ccw_um", "G_cw_um", "G_b_um", "F_min_ccw_um", "F_max_ccw_um", "lsq_centre_um",
               "mean_radial_dev_um"},
              iso);
  } else if (shape == StudyShape::kSquare) {
    std::vector<std::vector<std::string>> t;
    for (const auto* d : ptrs) {
      const auto& c = d->square->corner_peak_m;
      t.push_back({shaper_name(d->study), fmt(c[0] * 1e3), fmt(c[1] * 1e3), fmt(c[2] * 1e3),
                   fmt(c[3] * 1e3), fmt(d->contour.mean_m * 1e3), fmt(d->contour.max_m * 1e3),
                   fmt(d->contour.rms_m * 1e3), fmt(d->tracking.rms_m * 1e3)});
    }
    add_table(rep, p + "table-corners",
              "Corner-by-corner peak contour error at the base conditions, mm (corner 0 is "
              "the start/end)",
              {"shaper", "corner0_mm", "corner1_mm", "corner2_mm", "corner3_mm", "mean_mm",
               "max_mm", "rms_mm", "tracking_rms_mm"},
              t);
  } else {
    std::vector<std::vector<std::string>> t;
    std::vector<std::string> hd{"shaper"};
    for (std::size_t i = 0; i < ptrs.front()->scan->line_rms_m.size(); ++i)
      hd.push_back("line" + std::to_string(i) + "_rms_mm");
    hd.push_back("overall_rms_mm");
    hd.push_back("overall_max_mm");
    for (const auto* d : ptrs) {
      std::vector<std::string> line{shaper_name(d->study)};
      for (double v : d->scan->line_rms_m) line.push_back(fmt(v * 1e3));
      line.push_back(fmt(d->scan->rms_m * 1e3));
      line.push_back(fmt(d->scan->max_m * 1e3));
      t.push_back(std::move(line));
    }
    add_table(rep, p + "table-scan-lines",
              "Vibration per scan line at the base conditions (contour error of the samples "
              "nearest each scan line), mm",
              hd, t);
  }

  // ---- EI vs ZVD off frequency: the mean square error split (circles and squares).
  if (shape != StudyShape::kScan) {
    rep.page.heading("EI vs ZVD off frequency: shaping part and vibration part", h);
    add_robustness_table(rep, p, sec, spec.threads);
  }

  // ---- sensitivity curves of the shapers (x axis).
  {
    std::vector<io::Series> series;
    for (const auto* d : ptrs) {
      io::Series s;
      s.label = shaper_name(d->study);
      s.color = shaper_color(s.label);
      for (const auto& pt : shaping::sensitivity_curve(
               d->shapers[0], d->study.zeta, 0.3 * d->study.f1_hz, 1.7 * d->study.f1_hz, 400)) {
        s.x.push_back(pt.frequency_hz / d->study.f1_hz);
        s.y.push_back(pt.residual * 100.0);
      }
      series.push_back(std::move(s));
    }
    io::PlotOptions o;
    o.title = "Sensitivity of the x-axis shapers";
    o.x_label = "f_true / f_model";
    o.y_label = "residual vibration, % of unshaped";
    o.y_reference_lines = {5.0};
    o.width_px = 560;
    o.height_px = 380;
    add_plot(rep, p + "plot-sensitivity", series, o, "Residual vibration against frequency error.");
  }

  // ---- the base table of every detail run.
  {
    std::vector<std::vector<std::string>> t;
    for (const auto* d : ptrs)
      t.push_back({d->study.label(), d->shaper_method, fmt(d->contour.max_m * 1e3),
                   fmt(d->contour.mean_m * 1e3), fmt(d->contour.rms_m * 1e3),
                   fmt(d->tracking.max_m * 1e3), fmt(d->residual.max_m * 1e3),
                   fmt(d->split.shaping_ms_m2 * 1e6), fmt(d->split.vibration_ms_m2 * 1e6)});
    add_table(rep, p + "table-base", "Scores at the base conditions, mm",
              {"case", "method", "max_mm", "mean_mm", "rms_mm", "tracking_max_mm", "residual_mm",
               "shaping_ms_mm2", "vibration_ms_mm2"},
              t);
  }
  return sec;
}

}  // namespace quell::cli
