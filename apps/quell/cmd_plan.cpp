// quell plan JOB.json: shape -> toolpath (pocket, contour, raster, or a G-code file) ->
// timed under the machine's per-axis limits -> sampled at the servo rate -> shaped per axis.
// Writes toolpath.nc, setpoints.csv, summary.json and toolpath.svg (docs/planner.md).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "common.hpp"
#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/geometry/polygon.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/file.hpp"
#include "quell/io/gcode.hpp"
#include "quell/io/svg_path.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/planner/fixtures.hpp"
#include "quell/planner/link_rapids.hpp"
#include "quell/planner/timing.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"

namespace quell::cli {

namespace {

using Json = nlohmann::ordered_json;
constexpr const char* kWhere = "quell plan";
constexpr double kMm = 1e-3;

void check_keys(const Json& obj, const std::string& at, const std::set<std::string>& known) {
  if (!obj.is_object()) fail_input(kWhere, at + " must be a JSON object");
  for (const auto& [k, v] : obj.items()) {
    if (!known.count(k)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      fail_input(kWhere, at + ": unknown key '" + k + "' (known: " + list + ")");
    }
  }
}

double number(const Json& obj, const std::string& at, const std::string& key) {
  if (!obj.contains(key)) fail_input(kWhere, at + "." + key + " is required");
  const Json& v = obj[key];
  if (!v.is_number()) fail_input(kWhere, at + "." + key + " = " + v.dump() + " must be a number");
  return v.get<double>();
}

double number_or(const Json& obj, const std::string& at, const std::string& key, double fallback) {
  return obj.contains(key) ? number(obj, at, key) : fallback;
}

std::string text(const Json& obj, const std::string& at, const std::string& key,
                 const std::string& fallback) {
  if (!obj.contains(key)) return fallback;
  if (!obj[key].is_string()) fail_input(kWhere, at + "." + key + " must be a string");
  return obj[key].get<std::string>();
}

geometry::Point point_mm(const Json& v, const std::string& at) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    fail_input(kWhere, at + " = " + v.dump() + " must be [x, y] (mm)");
  return {v[0].get<double>() * kMm, v[1].get<double>() * kMm};
}

geometry::Ring ring_mm(const Json& v, const std::string& at) {
  if (!v.is_array()) fail_input(kWhere, at + " must be an array of [x, y] points (mm)");
  geometry::Ring r;
  for (std::size_t i = 0; i < v.size(); ++i)
    r.push_back(point_mm(v[i], at + "[" + std::to_string(i) + "]"));
  return r;
}

planner::AxisLimits axis_limits(const Json& machine, const std::string& axis) {
  const std::string at = "job.machine." + axis;
  if (!machine.contains(axis)) fail_input(kWhere, at + " is required");
  check_keys(machine[axis], at, {"v_max_m_s", "a_max_m_s2", "j_max_m_s3"});
  planner::AxisLimits l{number(machine[axis], at, "v_max_m_s"),
                        number(machine[axis], at, "a_max_m_s2"), std::nullopt};
  if (machine[axis].contains("j_max_m_s3")) l.j_max_m_s3 = number(machine[axis], at, "j_max_m_s3");
  return l;
}

shaping::ImpulseSequence axis_shaper(const Json& shapers, const std::string& axis, Json& report) {
  if (!shapers.contains(axis)) {
    report = {{"family", "none"}};
    return {};
  }
  const std::string at = "job.shapers." + axis;
  const Json& s = shapers[axis];
  check_keys(s, at, {"family", "frequency_hz", "zeta", "vtol", "peak"});
  const std::string fam = text(s, at, "family", "");
  if (fam.empty()) fail_input(kWhere, at + ".family is required (\"none\", \"zv\", \"zvd\", ...)");
  if (fam == "none") {
    report = {{"family", "none"}};
    return {};
  }
  shaping::ShaperSpec spec;
  spec.mode = {number(s, at, "frequency_hz"), number_or(s, at, "zeta", 0.0)};
  spec.vtol = number_or(s, at, "vtol", 0.05);
  spec.peak = number_or(s, at, "peak", 1.0);
  const shaping::Shaper d = value_or_fail(shaping::design(shaping::parse_family(fam), spec));
  Json imp = Json::array();
  for (const auto& i : d.sequence.impulses())
    imp.push_back({{"time_s", i.time_s}, {"amplitude", i.amplitude}});
  report = {{"family", fam},
            {"frequency_hz", spec.mode.frequency_hz},
            {"zeta", spec.mode.zeta},
            {"method", std::string(shaping::to_string(d.method))},
            {"duration_s", d.sequence.last_time_s()},
            {"impulses", imp}};
  return d.sequence;
}

// Points along a path for plotting, mm.
void sample_path_mm(const geometry::Path& p, std::vector<double>& x, std::vector<double>& y) {
  for (const geometry::Segment& s : p.segments()) {
    const int n = s.is_arc() ? 48 : 1;
    for (int k = (x.empty() ? 0 : 1); k <= n; ++k) {
      const geometry::Point q = s.point_at(std::min(s.length_m(), s.length_m() * k / n));
      x.push_back(q.x() / kMm);
      y.push_back(q.y() / kMm);
    }
  }
}

// job.fixtures: [{"box_mm": {"min": [x, y], "max": [x, y]}, "name": ...},
//                {"mesh": "file.stl", "unit": "mm", "at_mm": [x, y], "name": ...}]
std::vector<planner::Fixture> read_fixtures(const Json& job, const std::filesystem::path& dir) {
  std::vector<planner::Fixture> out;
  if (!job.contains("fixtures")) return out;
  const Json& list = job["fixtures"];
  if (!list.is_array()) fail_input(kWhere, "job.fixtures must be an array of fixtures");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = "job.fixtures[" + std::to_string(i) + "]";
    const Json& f = list[i];
    check_keys(f, at, {"name", "box_mm", "mesh", "unit", "at_mm"});
    if (f.contains("box_mm") == f.contains("mesh"))
      fail_input(kWhere, at + " must have exactly one of box_mm, mesh");
    if (f.contains("box_mm")) {
      if (f.contains("unit") || f.contains("at_mm"))
        fail_input(kWhere, at + ": unit and at_mm apply to meshes (a box is given in mm)");
      const Json& b = f["box_mm"];
      check_keys(b, at + ".box_mm", {"min", "max"});
      if (!b.contains("min") || !b.contains("max"))
        fail_input(kWhere, at + ".box_mm needs min and max ([x, y], mm)");
      out.push_back(planner::box_fixture(text(f, at, "name", "box" + std::to_string(i + 1)),
                                         point_mm(b["min"], at + ".box_mm.min"),
                                         point_mm(b["max"], at + ".box_mm.max")));
    } else {
      const std::filesystem::path file = dir / text(f, at, "mesh", "");
      planner::Fixture fx =
          planner::load_fixture_mesh(file, planner::length_unit_m(text(f, at, "unit", "mm")));
      if (f.contains("name")) fx.name = text(f, at, "name", "");
      if (f.contains("at_mm")) {
        const geometry::Point shift = point_mm(f["at_mm"], at + ".at_mm");
        for (Eigen::Vector3d& v : std::get<planner::TriangleMesh>(fx.shape).vertices)
          v.head<2>() += shift;
      }
      out.push_back(std::move(fx));
    }
  }
  return out;
}

struct LinkSettings {
  std::string mode;  // "rapid" or "planned"
  double clearance_m = 5e-4;
  planner::LinkOptions options;
};

// job.links: {"mode": "rapid" | "planned", "planner", "clearance_mm", "seed", "max_iterations",
// "simplify_iterations"}; the mode defaults to "planned" with fixtures, "rapid" without.
LinkSettings read_links(const Json& job, bool have_fixtures) {
  LinkSettings out;
  out.mode = have_fixtures ? "planned" : "rapid";
  if (!job.contains("links")) return out;
  const Json& l = job["links"];
  check_keys(l, "job.links",
             {"mode", "planner", "clearance_mm", "seed", "max_iterations", "simplify_iterations"});
  out.mode = text(l, "job.links", "mode", out.mode);
  if (out.mode != "rapid" && out.mode != "planned")
    fail_input(kWhere, "job.links.mode = \"" + out.mode +
                           "\" must be \"rapid\" (straight G0 moves) or \"planned\" (around "
                           "the fixtures)");
  if (!have_fixtures && l.size() > 1)
    fail_input(kWhere,
               "job.links: planner settings need job.fixtures (without fixtures every "
               "rapid is a straight G0)");
  out.options.planner = planner::parse_link_planner(text(l, "job.links", "planner", "rrtconnect"));
  out.clearance_m = number_or(l, "job.links", "clearance_mm", 0.5) * kMm;
  auto count = [&](const std::string& key, double fallback, double lo, double hi) {
    const double v = number_or(l, "job.links", key, fallback);
    if (!(v >= lo && v <= hi && v == std::floor(v)))
      fail_input(kWhere, "job.links." + key + " = " + format_number(v) +
                             " must be an integer in [" + format_number(lo) + ", " +
                             format_number(hi) + "]");
    return v;
  };
  out.options.seed = static_cast<std::uint32_t>(count("seed", 1, 1, 4294967295.0));
  out.options.max_iterations = static_cast<std::size_t>(count("max_iterations", 20000, 1, 1e9));
  out.options.simplify_iterations =
      static_cast<std::size_t>(count("simplify_iterations", 200, 0, 1e9));
  return out;
}

Json fixtures_report(const std::optional<planner::CollisionWorld>& world) {
  Json out = Json::array();
  if (!world) return out;
  for (const planner::Fixture& f : world->fixtures()) {
    const geometry::BoundingBox b = planner::footprint_bounds(f);
    out.push_back(
        {{"name", f.name},
         {"kind", std::holds_alternative<planner::BoxFootprint>(f.shape) ? "box" : "mesh"},
         {"footprint_min_m", {b.min.x(), b.min.y()}},
         {"footprint_max_m", {b.max.x(), b.max.y()}}});
  }
  return out;
}

struct PlanArgs {
  std::string job;
  std::string out = "quell-plan";
  bool json = false;
};

int run_plan(const PlanArgs& a) {
  std::ifstream in(a.job);
  if (!in) fail_input(kWhere, "cannot read job file '" + a.job + "'");
  Json job;
  try {
    job = Json::parse(in);
  } catch (const Json::parse_error& e) {
    fail_input(kWhere, a.job + ": not valid JSON: " + e.what());
  }
  check_keys(job, "job",
             {"schema", "shape", "operation", "tool", "feed_mm_min", "machine", "corners",
              "servo_rate_hz", "shapers", "alignment", "start_mm", "end_mm", "fixtures", "links"});
  if (text(job, "job", "schema", "quell.plan-job/1") != "quell.plan-job/1")
    fail_input(kWhere, "job.schema = " + job["schema"].dump() + " must be \"quell.plan-job/1\"");
  const std::filesystem::path job_dir = std::filesystem::path(a.job).parent_path();
  std::vector<planner::Fixture> fixtures = read_fixtures(job, job_dir);
  const LinkSettings links = read_links(job, !fixtures.empty());
  // The tool: required for cutting operations, and for the collision checks of fixtures.
  std::optional<double> tool_radius;
  if (job.contains("tool")) {
    check_keys(job["tool"], "job.tool", {"diameter_mm"});
    const double d_mm = number(job["tool"], "job.tool", "diameter_mm");
    require_positive(kWhere, "job.tool.diameter_mm", d_mm, "mm");
    tool_radius = 0.5 * d_mm * kMm;
  }

  // --- the toolpath ---
  if (!job.contains("shape")) fail_input(kWhere, "job.shape is required");
  const Json& shape = job["shape"];
  check_keys(shape, "job.shape", {"polygon_mm", "svg_path_mm", "gcode"});
  if (shape.size() != 1)
    fail_input(kWhere, "job.shape must have exactly one of polygon_mm, svg_path_mm, gcode");
  const geometry::Point start = job.contains("start_mm") ? point_mm(job["start_mm"], "job.start_mm")
                                                         : geometry::Point::Zero();
  std::optional<geometry::Polygon> polygon;
  planner::Toolpath toolpath(start);
  Json op_report;
  if (shape.contains("gcode")) {
    if (job.contains("operation") || job.contains("feed_mm_min"))
      fail_input(kWhere,
                 "job.operation and job.feed_mm_min do not apply to a G-code shape (the "
                 "program carries its own moves and feeds)");
    if (tool_radius && fixtures.empty())
      fail_input(kWhere,
                 "job.tool does not apply to a G-code shape without fixtures (the program "
                 "carries the tool centre's path; the tool is only used to check fixtures)");
    const std::filesystem::path file = job_dir / text(shape, "job.shape", "gcode", "");
    io::GcodeReadOptions ro;
    ro.start = start;
    toolpath = io::read_gcode(file, ro);
    op_report = {{"type", "gcode"}, {"file", file.string()}};
  } else {
    if (shape.contains("polygon_mm")) {
      const Json& p = shape["polygon_mm"];
      check_keys(p, "job.shape.polygon_mm", {"outer", "holes"});
      if (!p.contains("outer")) fail_input(kWhere, "job.shape.polygon_mm.outer is required");
      std::vector<geometry::Ring> holes;
      if (p.contains("holes")) {
        if (!p["holes"].is_array())
          fail_input(kWhere, "job.shape.polygon_mm.holes must be an array of rings");
        for (std::size_t h = 0; h < p["holes"].size(); ++h)
          holes.push_back(
              ring_mm(p["holes"][h], "job.shape.polygon_mm.holes[" + std::to_string(h) + "]"));
      }
      polygon = geometry::Polygon::make(ring_mm(p["outer"], "job.shape.polygon_mm.outer"),
                                        std::move(holes), "quell plan: job.shape.polygon_mm");
    } else {
      polygon = io::polygon_from_svg_path(text(shape, "job.shape", "svg_path_mm", ""), kMm,
                                          "job.shape.svg_path_mm");
    }
    if (!tool_radius) fail_input(kWhere, "job.tool is required");
    const double radius = *tool_radius;
    const double feed = number(job, "job", "feed_mm_min") * kMm / 60.0;
    require_positive(kWhere, "job.feed_mm_min", feed * 60.0 / kMm, "mm/min");
    if (!job.contains("operation")) fail_input(kWhere, "job.operation is required");
    const Json& op = job["operation"];
    const std::string type = text(op, "job.operation", "type", "");
    // Optional lead arcs on closed cuts: on the cleared side (left of a pocket ring or an
    // inside contour, right of an outside contour).
    const double lead = number_or(op, "job.operation", "lead_mm", 0.0) * kMm;
    if (op.contains("lead_mm")) require_positive(kWhere, "job.operation.lead_mm", lead / kMm, "mm");
    auto cut = [&](const geometry::Path& path, bool left) {
      if (lead > 0.0)
        toolpath.cut(path, feed, planner::LeadArcs{lead, left});
      else
        toolpath.cut(path, feed);
    };
    if (type == "pocket") {
      check_keys(op, "job.operation", {"type", "stepover_mm", "max_rings", "lead_mm", "rings"});
      geometry::PocketOptions po;
      const std::string ring_kind = text(op, "job.operation", "rings", "arc_finish");
      if (ring_kind == "arc_finish")
        po.rings = geometry::PocketRings::kArcFinishPolylineInner;
      else if (ring_kind == "cgal_finish")
        po.rings = geometry::PocketRings::kCgalFinishPolylineInner;
      else if (ring_kind == "arcs")
        po.rings = geometry::PocketRings::kAllArcs;
      else if (ring_kind == "polylines")
        po.rings = geometry::PocketRings::kAllPolylines;
      else
        fail_input(kWhere, "job.operation.rings = '" + ring_kind +
                               "' must be 'arc_finish', 'cgal_finish', 'arcs' or 'polylines'");
      po.tool_radius_m = radius;
      po.stepover_m = number(op, "job.operation", "stepover_mm") * kMm;
      const double rings = number_or(op, "job.operation", "max_rings", 1000);
      if (!(rings >= 1 && rings <= 100000 && rings == std::floor(rings)))
        fail_input(kWhere, "job.operation.max_rings = " + format_number(rings) +
                               " must be an integer in [1, 100000]");
      po.max_rings = static_cast<std::size_t>(rings);
      const auto pocket = geometry::pocket_toolpath(*polygon, po);
      if (pocket.empty())
        throw NoSolutionError{"the tool (diameter " + format_number(2 * radius / kMm) +
                              " mm) does not fit in the pocket"};
      // Clear from the innermost ring outwards; ring 0 (along the walls) last.
      for (std::size_t k = pocket.size(); k-- > 0;)
        for (const auto& loop : pocket[k]) cut(loop.path, true);
      op_report = {{"type", "pocket"},
                   {"rings", pocket.size()},
                   {"ring_kind", ring_kind},
                   {"stepover_m", po.stepover_m},
                   {"tool_radius_m", radius}};
    } else if (type == "contour") {
      check_keys(op, "job.operation", {"type", "side", "lead_mm"});
      const std::string side = text(op, "job.operation", "side", "outside");
      if (side != "outside" && side != "inside")
        fail_input(kWhere,
                   "job.operation.side = \"" + side + "\" must be \"outside\" or \"inside\"");
      const auto loops = geometry::contour_toolpath(
          *polygon, radius,
          side == "outside" ? geometry::ContourSide::kOutside : geometry::ContourSide::kInside);
      if (loops.empty()) throw NoSolutionError{"the tool does not fit inside the contour"};
      for (const auto& loop : loops) cut(loop.path, side == "inside");
      op_report = {
          {"type", "contour"}, {"side", side}, {"loops", loops.size()}, {"tool_radius_m", radius}};
    } else if (type == "raster") {
      check_keys(op, "job.operation", {"type", "pitch_mm", "angle_deg", "finish"});
      geometry::RasterOptions ro;
      ro.tool_radius_m = radius;
      ro.pitch_m = number(op, "job.operation", "pitch_mm") * kMm;
      ro.angle_rad = number_or(op, "job.operation", "angle_deg", 0.0) * kPi / 180.0;
      const auto lines = geometry::raster_toolpath(*polygon, ro);
      if (lines.empty()) throw NoSolutionError{"the tool does not fit in the region"};
      for (const auto& l : lines) toolpath.cut(l, feed);
      const bool finish = op.contains("finish") ? op["finish"].get<bool>() : true;
      if (finish)
        for (const auto& loop : geometry::offset_polygon(*polygon, -radius))
          toolpath.cut(loop.path, feed);
      op_report = {{"type", "raster"},          {"lines", lines.size()}, {"pitch_m", ro.pitch_m},
                   {"angle_rad", ro.angle_rad}, {"finish", finish},      {"tool_radius_m", radius}};
    } else {
      fail_input(kWhere, "job.operation.type = \"" + type +
                             "\" must be \"pocket\", \"contour\" or \"raster\"");
    }
  }
  if (toolpath.moves().empty()) throw NoSolutionError{"the toolpath has no move"};
  if (job.contains("end_mm")) {
    const geometry::Point end = point_mm(job["end_mm"], "job.end_mm");
    if ((end - toolpath.current()).norm() > 0.0) toolpath.rapid_to(end);
  }

  // --- fixtures and links ---
  std::optional<planner::CollisionWorld> world;
  Json links_report = {{"mode", links.mode}};
  if (!fixtures.empty()) {
    if (!tool_radius)
      fail_input(kWhere,
                 "job.tool is required with fixtures (its diameter is checked against them)");
    world.emplace(std::move(fixtures), *tool_radius, links.clearance_m);
    const planner::LinkedToolpath linked = value_or_fail(planner::link_rapids(
        toolpath, *world, links.options,
        links.mode == "planned" ? planner::BlockedRapids::kPlan : planner::BlockedRapids::kReject));
    toolpath = linked.toolpath;
    links_report["planner"] = std::string(planner::link_planner_name(links.options.planner));
    links_report["seed"] = links.options.seed;
    links_report["max_iterations"] = links.options.max_iterations;
    links_report["clearance_m"] = links.clearance_m;
    links_report["tool_radius_m"] = *tool_radius;
    links_report["rapids_straight"] = linked.rapids_straight;
    links_report["rapids_planned"] = linked.rapids_planned;
    links_report["planner_iterations"] = linked.link_iterations;
    links_report["check"] =
        "cutting lines and every rapid line clear each fixture by tool radius + clearance (FCL "
        "swept disc); cutting arcs as chords of sagitta <= clearance / 2";
  }

  // --- timing ---
  if (!job.contains("machine")) fail_input(kWhere, "job.machine is required");
  const Json& m = job["machine"];
  check_keys(m, "job.machine", {"x", "y", "rapid_m_s"});
  planner::FeedTiming ft;
  ft.axes = {axis_limits(m, "x"), axis_limits(m, "y")};
  ft.rapid_speed_m_s = number(m, "job.machine", "rapid_m_s");
  std::string corner_mode = "junction";
  if (job.contains("corners")) {
    const Json& c = job["corners"];
    check_keys(c, "job.corners", {"mode", "deviation_mm", "tolerance_mm"});
    corner_mode = text(c, "job.corners", "mode", "junction");
    if (corner_mode == "stop") {
      ft.corners = planner::CornerMode::kStop;
    } else if (corner_mode == "junction") {
      ft.corners = planner::CornerMode::kJunctionDeviation;
    } else if (corner_mode == "blend") {
      ft.corners = planner::CornerMode::kBlend;
    } else {
      fail_input(kWhere, "job.corners.mode = \"" + corner_mode +
                             "\" must be \"stop\", \"junction\" or \"blend\"");
    }
    ft.junction_deviation_m = number_or(c, "job.corners", "deviation_mm", 0.01) * kMm;
    ft.blend_tolerance_m = number_or(c, "job.corners", "tolerance_mm", 0.01) * kMm;
  } else {
    ft.junction_deviation_m = 0.01 * kMm;
  }
  const planner::TimedPath timed = planner::time_toolpath(toolpath, ft);
  const double rate = number(job, "job", "servo_rate_hz");
  const Trajectory command = planner::sample(timed, rate);

  // --- shaping ---
  const Json shapers_json = job.contains("shapers") ? job["shapers"] : Json::object();
  check_keys(shapers_json, "job.shapers", {"x", "y"});
  Json sx, sy;
  const std::vector<shaping::ImpulseSequence> shapers = {axis_shaper(shapers_json, "x", sx),
                                                         axis_shaper(shapers_json, "y", sy)};
  const std::string align = text(job, "job", "alignment", "centroid");
  if (align != "centroid" && align != "none")
    fail_input(kWhere, "job.alignment = \"" + align + "\" must be \"centroid\" or \"none\"");
  const Trajectory shaped = shaping::apply(
      shapers, command,
      align == "centroid" ? shaping::DelayAlignment::kCentroid : shaping::DelayAlignment::kNone);
  const auto peak = planner::peak_rates(command);
  const auto shaped_peak = planner::peak_rates(shaped);

  // --- outputs ---
  const std::filesystem::path dir = io::ensure_directory(a.out);
  io::write_gcode(dir / "toolpath.nc", toolpath);
  std::vector<double> t(shaped.size()), ux(shaped.size()), uy(shaped.size());
  for (std::size_t k = 0; k < shaped.size(); ++k) {
    t[k] = shaped.time_s(k);
    const std::size_t j = std::min(k, command.size() - 1);
    ux[k] = command.axes[0][j];
    uy[k] = command.axes[1][j];
  }
  io::write_csv(dir / "setpoints.csv", {"t_s", "x_m", "y_m", "x_unshaped_m", "y_unshaped_m"},
                {t, shaped.axes[0], shaped.axes[1], ux, uy});
  std::vector<io::Series> series;
  if (polygon) {
    bool first = true;
    for (const geometry::Path& b : polygon->boundary_paths()) {
      io::Series s{first ? "part boundary" : "", {}, {}, "black", 1.5};
      sample_path_mm(b, s.x, s.y);
      series.push_back(std::move(s));
      first = false;
    }
  }
  if (world) {
    for (const planner::Fixture& f : world->fixtures()) {
      io::Series fs = fixture_series(f);
      for (double& v : fs.x) v /= kMm;
      for (double& v : fs.y) v /= kMm;
      fs.label = "fixture " + fs.label;
      series.push_back(std::move(fs));
    }
  }
  {
    io::Series cut{"cut (G1/G2/G3)", {}, {}, "#0072B2", 1.2};
    io::Series rapid{"rapid (G0)", {}, {}, "#999999", 0.8, true};
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const planner::ToolpathMove& mv : toolpath.moves()) {
      io::Series& s = mv.kind == planner::MoveKind::kRapid ? rapid : cut;
      if (!s.x.empty()) {
        s.x.push_back(nan);
        s.y.push_back(nan);
      }
      std::vector<double> x, y;
      sample_path_mm(geometry::Path::from_segments({mv.segment}), x, y);
      s.x.insert(s.x.end(), x.begin(), x.end());
      s.y.insert(s.y.end(), y.begin(), y.end());
    }
    if (!rapid.x.empty()) series.push_back(std::move(rapid));
    series.push_back(std::move(cut));
  }
  io::PlotOptions po;
  po.title = "quell plan: " + std::filesystem::path(a.job).filename().string();
  po.x_label = "x_mm";
  po.y_label = "y_mm";
  po.equal_aspect = true;
  io::write_svg_plot(dir / "toolpath.svg", series, po);

  std::size_t arcs = 0, rapids = 0;
  for (const auto& mv : toolpath.moves()) {
    arcs += mv.segment.is_arc() ? 1 : 0;
    rapids += mv.kind == planner::MoveKind::kRapid ? 1 : 0;
  }
  const bool accel_checked = ft.corners != planner::CornerMode::kJunctionDeviation;
  const bool jerk_limited = ft.axes[0].j_max_m_s3.has_value();
  const bool jerk_checked = jerk_limited && ft.corners == planner::CornerMode::kStop;
  Json axes = Json::array();
  bool v_ok = true, a_ok = true, j_ok = true;
  constexpr double kTol = 1e-6;
  // Third differences carry about 8 eps |x| / dt^3 of rounding (positions up to |x| m).
  double x_abs = 1.0;
  for (const auto& x : command.axes)
    for (double xk : x) x_abs = std::max(x_abs, std::abs(xk));
  const double j_rounding = 8 * 1.2e-16 * x_abs * rate * rate * rate;
  for (std::size_t i = 0; i < 2; ++i) {
    const bool vi = peak[i].v_m_s <= ft.axes[i].v_max_m_s * (1 + kTol);
    const bool ai = peak[i].a_m_s2 <= ft.axes[i].a_max_m_s2 * (1 + kTol);
    const bool ji =
        !jerk_limited || peak[i].j_m_s3 <= *ft.axes[i].j_max_m_s3 * (1 + kTol) + j_rounding;
    v_ok = v_ok && vi;
    a_ok = a_ok && ai;
    j_ok = j_ok && ji;
    axes.push_back({{"axis", i == 0 ? "x" : "y"},
                    {"v_max_m_s", ft.axes[i].v_max_m_s},
                    {"a_max_m_s2", ft.axes[i].a_max_m_s2},
                    {"j_max_m_s3", jerk_limited ? Json(*ft.axes[i].j_max_m_s3) : Json(nullptr)},
                    {"peak_v_m_s", peak[i].v_m_s},
                    {"peak_a_m_s2", peak[i].a_m_s2},
                    {"peak_j_m_s3", peak[i].j_m_s3},
                    {"shaped_peak_v_m_s", shaped_peak[i].v_m_s},
                    {"shaped_peak_a_m_s2", shaped_peak[i].a_m_s2},
                    {"shaped_peak_j_m_s3", shaped_peak[i].j_m_s3},
                    {"shaper", i == 0 ? sx : sy}});
  }
  Json summary = {
      {"schema", "quell.plan/1"},
      {"job", a.job},
      {"operation", op_report},
      {"toolpath",
       {{"moves", toolpath.moves().size()},
        {"rapid_moves", rapids},
        {"arcs", arcs},
        {"dwells", toolpath.dwells().size()},
        {"feed_length_m", toolpath.feed_length_m()},
        {"rapid_length_m", toolpath.rapid_length_m()}}},
      {"timing",
       {{"corners", corner_mode},
        {"junction_deviation_m", ft.junction_deviation_m},
        {"blend_tolerance_m", ft.blend_tolerance_m},
        {"jerk_limited", jerk_limited},
        {"jerk_note", jerk_limited
                          ? "S-curve speed changes within j_max_m_s3; corners.mode stop also "
                            "stops where the curvature steps"
                          : "no j_max_m_s3: acceleration-limited (trapezoidal) timing, "
                            "jerk not limited"},
        {"duration_s", timed.duration_s()},
        {"servo_rate_hz", rate},
        {"samples", command.size()},
        {"shaped_samples", shaped.size()},
        {"alignment", align}}},
      {"fixtures", fixtures_report(world)},
      {"links", links_report},
      {"axes", axes},
      {"limits_check",
       {{"method", "finite differences of the sampled unshaped command, tolerance 1e-6 relative"},
        {"velocity_within", v_ok},
        {"acceleration_within", accel_checked ? Json(a_ok) : Json(nullptr)},
        {"acceleration_note", accel_checked
                                  ? ""
                                  : "junction corners change the velocity's direction at once (not "
                                    "bounded by design); use corners.mode stop or blend"},
        {"jerk_within", jerk_checked ? Json(j_ok) : Json(nullptr)},
        {"jerk_note",
         jerk_checked   ? "third differences; allowance 1e-6 relative + 8 eps max(1 m, max |x|) "
                          "servo_rate_hz^3 for rounding"
         : jerk_limited ? "junction corners and blend mode's line-arc joins step the velocity "
                          "direction or the curvature: jerk not bounded there; use corners.mode "
                          "stop"
                        : "no jerk limit given"}}},
      {"files",
       {{"gcode", (dir / "toolpath.nc").string()},
        {"csv", (dir / "setpoints.csv").string()},
        {"summary", (dir / "summary.json").string()},
        {"svg", (dir / "toolpath.svg").string()}}}};
  io::write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
  if (a.json) {
    print_json(summary);
  } else {
    std::cout << "quell plan: " << op_report["type"].get<std::string>() << ", "
              << toolpath.moves().size() << " moves (" << arcs << " arcs, " << rapids
              << " rapids), " << format_number(toolpath.feed_length_m()) << " m cut, "
              << format_number(timed.duration_s()) << " s at corners=" << corner_mode << "\n";
    for (const auto& ax : axes)
      std::cout << "  " << ax["axis"].get<std::string>() << ": peak v "
                << format_number(ax["peak_v_m_s"].get<double>()) << " / "
                << format_number(ax["v_max_m_s"].get<double>()) << " m/s, peak a "
                << format_number(ax["peak_a_m_s2"].get<double>()) << " / "
                << format_number(ax["a_max_m_s2"].get<double>()) << " m/s^2, shaper "
                << ax["shaper"]["family"].get<std::string>() << "\n";
    std::cout << "  wrote " << dir.string()
              << "/{toolpath.nc,setpoints.csv,summary.json,toolpath.svg}\n";
  }
  return kOk;
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  auto* cmd = app.add_subcommand(
      "plan",
      "plan a job: toolpath (pocket, contour, raster or G-code), timing under per-axis "
      "limits, per-axis shaping; writes G-code, CSV, JSON and SVG (docs/planner.md)");
  cmd->add_option("job", args->job, "job file (JSON, schema quell.plan-job/1)")->required();
  cmd->add_option("--out", args->out, "output directory (created if missing)");
  cmd->add_flag("--json", args->json, "print the summary (quell.plan/1) as JSON");
  cmd->callback([args] {
    const int code = run_plan(*args);
    if (code != kOk) throw CLI::RuntimeError(code);
  });
}

}  // namespace quell::cli
