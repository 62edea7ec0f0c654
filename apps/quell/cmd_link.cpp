// quell link: a collision-free rapid link between two points among fixtures (docs/links.md).

#include <cmath>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/planner/links.hpp"

namespace quell::cli {

namespace {

constexpr const char* kWhere = "quell link";

struct LinkArgs {
  std::vector<std::string> fixtures;  // FILE[:UNIT]
  std::vector<std::string> boxes;     // XMIN:YMIN:XMAX:YMAX, m
  double tool_radius_m = 0.0;
  double clearance_m = 5e-4;
  std::string from, to;  // X,Y, m
  std::optional<std::string> bounds;
  std::string planner = "rrtconnect";
  std::uint32_t seed = 1;
  std::size_t iterations = 20000;
  std::size_t simplify_iterations = 200;
  bool no_straight = false;
  bool json = false;
  std::optional<std::string> svg;
};

geometry::Point parse_point(const std::string& option, const std::string& text) {
  const auto v = parse_fields(kWhere, option, text, 2, 2, "X,Y (m)", ',');
  return {v[0], v[1]};
}

geometry::BoundingBox parse_rectangle(const std::string& option, const std::string& text) {
  const auto v = parse_fields(kWhere, option, text, 4, 4, "XMIN:YMIN:XMAX:YMAX (m)");
  return {{v[0], v[1]}, {v[2], v[3]}};
}

// "FILE" or "FILE:UNIT" with UNIT one of mm, cm, m, in (default mm: STL carries no unit).
planner::Fixture load_fixture(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    const std::string unit = text.substr(colon + 1);
    if (unit == "mm" || unit == "cm" || unit == "m" || unit == "in")
      return planner::load_fixture_mesh(text.substr(0, colon), planner::length_unit_m(unit));
  }
  return planner::load_fixture_mesh(text, kMillimetre);
}

nlohmann::ordered_json xy(const geometry::Point& p) {
  return nlohmann::ordered_json::array({p.x(), p.y()});
}

nlohmann::ordered_json rectangle_json(const geometry::BoundingBox& b) {
  return {{"min", xy(b.min)}, {"max", xy(b.max)}};
}

}  // namespace

// Footprint outlines (planner::footprint_outlines) as one series, polylines separated by gaps.
io::Series fixture_series(const planner::Fixture& f) {
  io::Series s;
  s.label = f.name;
  s.color = "#555555";
  s.width_px = 1.0;
  for (const auto& ring : planner::footprint_outlines(f)) {
    if (!s.x.empty()) {
      s.x.push_back(NAN);
      s.y.push_back(NAN);
    }
    for (const geometry::Point& p : ring) {
      s.x.push_back(p.x());
      s.y.push_back(p.y());
    }
  }
  return s;
}

namespace {

void write_link_svg(const std::string& path, const planner::CollisionWorld& world,
                    const planner::Link& link) {
  std::vector<io::Series> series;
  for (const planner::Fixture& f : world.fixtures()) series.push_back(fixture_series(f));
  io::Series l;
  l.label = "link (" + link.method + ")";
  l.color = "#D55E00";
  l.width_px = 2.0;
  l.markers = true;
  for (const geometry::Point& p : planner::polyline_vertices(link.path)) {
    l.x.push_back(p.x());
    l.y.push_back(p.y());
  }
  series.push_back(std::move(l));
  io::PlotOptions o;
  o.title = "Rapid link, tool radius " + format_number(world.tool_radius_m()) + " m";
  o.x_label = "x_m";
  o.y_label = "y_m";
  o.equal_aspect = true;
  o.legend = false;
  io::write_svg_plot(path, series, o);
}

void run_link(const LinkArgs& a) {
  std::vector<planner::Fixture> fixtures;
  for (const std::string& f : a.fixtures) fixtures.push_back(load_fixture(f));
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    const auto r = parse_rectangle("--box", a.boxes[i]);
    fixtures.push_back(planner::box_fixture("box" + std::to_string(i + 1), r.min, r.max));
  }
  const planner::CollisionWorld world(std::move(fixtures), a.tool_radius_m, a.clearance_m);
  planner::LinkOptions o;
  o.planner = planner::parse_link_planner(a.planner);
  o.seed = a.seed;
  o.max_iterations = a.iterations;
  o.simplify_iterations = a.simplify_iterations;
  o.straight_first = !a.no_straight;
  if (a.bounds) o.bounds = parse_rectangle("--bounds", *a.bounds);
  const geometry::Point from = parse_point("--from", a.from), to = parse_point("--to", a.to);
  const planner::Link link = value_or_fail(planner::plan_link(world, from, to, o));

  if (a.svg) write_link_svg(*a.svg, world, link);
  const auto vertices = planner::polyline_vertices(link.path);
  if (a.json) {
    nlohmann::ordered_json doc;
    doc["schema"] = "quell.link/1";
    doc["method"] = link.method;
    doc["planner"] = planner::link_planner_name(o.planner);
    doc["seed"] = o.seed;
    doc["max_iterations"] = o.max_iterations;
    doc["iterations"] = link.iterations;
    doc["simplify_iterations"] = o.simplify_iterations;
    doc["tool_radius_m"] = world.tool_radius_m();
    doc["clearance_m"] = world.clearance_m();
    doc["from"] = xy(from);
    doc["to"] = xy(to);
    doc["bounds"] = rectangle_json(link.bounds);
    auto& fx = doc["fixtures"] = nlohmann::ordered_json::array();
    for (const planner::Fixture& f : world.fixtures()) {
      const auto* m = std::get_if<planner::TriangleMesh>(&f.shape);
      fx.push_back({{"name", f.name},
                    {"kind", m ? "mesh" : "box"},
                    {"triangles", m ? m->triangles.size() : 0},
                    {"footprint", rectangle_json(planner::footprint_bounds(f))}});
    }
    doc["length_m"] = link.path.length_m();
    doc["raw_vertices"] = link.raw_vertices;
    auto& v = doc["vertices"] = nlohmann::ordered_json::array();
    for (const geometry::Point& p : vertices) v.push_back(xy(p));
    print_json(doc);
    return;
  }
  std::cout << "link: " << link.method << ", " << vertices.size() << " vertices, length "
            << format_number(link.path.length_m()) << " m, " << link.iterations
            << " iterations (seed " << o.seed << ")\n";
  std::cout << "x_m,y_m\n";
  for (const geometry::Point& p : vertices)
    std::cout << format_number(p.x()) << ',' << format_number(p.y()) << '\n';
}

}  // namespace

void add_link_command(CLI::App& app) {
  auto a = std::make_shared<LinkArgs>();
  auto* cmd = app.add_subcommand(
      "link", "plan a collision-free rapid link between two points among fixtures (docs/links.md)");
  cmd->add_option("--fixture", a->fixtures,
                  "mesh fixture FILE[:UNIT] (STL, OBJ, ...; UNIT mm, cm, m or in, default mm); "
                  "repeatable");
  cmd->add_option("--box", a->boxes, "box fixture XMIN:YMIN:XMAX:YMAX, m; repeatable");
  cmd->add_option("--tool-radius", a->tool_radius_m, "tool radius, m (> 0)")->required();
  cmd->add_option("--clearance", a->clearance_m, "extra distance kept from fixtures, m (>= 0)")
      ->capture_default_str();
  cmd->add_option("--from", a->from, "start X,Y of the tool centre, m")->required();
  cmd->add_option("--to", a->to, "goal X,Y of the tool centre, m")->required();
  cmd->add_option("--bounds", a->bounds,
                  "XMIN:YMIN:XMAX:YMAX the tool centre stays in, m (default: fixtures and end "
                  "points, grown)");
  cmd->add_option("--planner", a->planner, "rrtconnect or bitstar")->capture_default_str();
  cmd->add_option("--seed", a->seed, "random seed (>= 1); same seed, same link")
      ->capture_default_str();
  cmd->add_option("--iterations", a->iterations, "planner iteration bound (>= 1)")
      ->capture_default_str();
  cmd->add_option("--simplify-iterations", a->simplify_iterations,
                  "simplifier iteration bound (0: raw planner path)")
      ->capture_default_str();
  cmd->add_flag("--no-straight", a->no_straight,
                "plan even when the straight line is free (default: return it)");
  cmd->add_flag("--json", a->json, "print a quell.link/1 JSON document");
  cmd->add_option("--svg", a->svg, "write the fixtures' footprints and the link to this SVG file");
  cmd->callback([a] { run_link(*a); });
}

}  // namespace quell::cli
