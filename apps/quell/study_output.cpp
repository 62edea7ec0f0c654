#include "study_output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "quell/io/shaper_json.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/shaping/design.hpp"

namespace quell::cli {

namespace {
std::string shaper_name(const evaluation::StudyCase& c) {
  return c.shaper ? std::string(shaping::to_string(*c.shaper)) : "unshaped";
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
      {"residual_m", {{"max", r.residual.max_m}, {"per_axis_max", r.residual.per_axis_max_m}}}};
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

void write_trajectory_svg(const std::string& path, const std::string& title,
                          const std::vector<const evaluation::StudyResult*>& results) {
  if (results.empty()) return;
  std::vector<io::Series> series;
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
  io::PlotOptions o;
  o.title = title;
  o.x_label = "x, m (low mode)";
  o.y_label = "y, m";
  o.equal_aspect = true;
  o.width_px = 560;
  o.height_px = 520;
  io::write_svg_plot(path, series, o);
}

void write_contour_error_svg(const std::string& path, const std::string& title,
                             const std::vector<const evaluation::StudyResult*>& results) {
  std::vector<io::Series> series;
  for (const auto* r : results) {
    io::Series s;
    s.label = shaper_name(r->study);
    s.color = shaper_color(s.label);
    const auto errors = evaluation::contour_errors(r->response, r->desired);
    for (std::size_t k = 0; k < errors.size(); ++k) {
      s.x.push_back(r->response.time_s(k));
      s.y.push_back(errors[k] * 1e3);
    }
    series.push_back(std::move(s));
  }
  io::PlotOptions o;
  o.title = title;
  o.x_label = "time, s";
  o.y_label = "contour error, mm";
  o.width_px = 720;
  o.height_px = 360;
  io::write_svg_plot(path, series, o);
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

}  // namespace quell::cli
