#include "quell/planner/fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "text.hpp"

namespace quell::planner {

namespace {

using detail::point_text;

void validate_box(std::string_view where, const std::string& name, const BoxFootprint& b) {
  const bool finite = b.min.allFinite() && b.max.allFinite();
  if (!finite || !(b.min.x() < b.max.x()) || !(b.min.y() < b.max.y()))
    fail_input(where, "box fixture '" + name + "': min = " + point_text(b.min) + " m, max = " +
                          point_text(b.max) + " m must be finite with min < max on both axes");
}

void validate_mesh(std::string_view where, const std::string& name, const TriangleMesh& m) {
  const std::string what = "mesh fixture '" + name + "'";
  if (m.triangles.empty()) fail_input(where, what + " has no triangle; it needs at least 1");
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (!m.vertices[i].allFinite())
      fail_input(where, what + ": vertex " + std::to_string(i) + " is not finite");
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (const std::uint32_t v : m.triangles[t])
      if (v >= m.vertices.size())
        fail_input(where, what + ": triangle " + std::to_string(t) + " refers to vertex " +
                              std::to_string(v) + ", but there are " +
                              std::to_string(m.vertices.size()) + " vertices");
}

}  // namespace

Fixture box_fixture(std::string name, const geometry::Point& min, const geometry::Point& max) {
  Fixture f{std::move(name), BoxFootprint{min, max}};
  validate_fixture("planner::box_fixture", f);
  return f;
}

void validate_fixture(std::string_view where, const Fixture& fixture) {
  if (const auto* b = std::get_if<BoxFootprint>(&fixture.shape))
    validate_box(where, fixture.name, *b);
  else
    validate_mesh(where, fixture.name, std::get<TriangleMesh>(fixture.shape));
}

double length_unit_m(std::string_view unit) {
  if (unit == "mm") return kMillimetre;
  if (unit == "cm") return 10.0 * kMillimetre;
  if (unit == "m") return 1.0;
  if (unit == "in") return 25.4 * kMillimetre;
  fail_input("planner::length_unit_m",
             "unit = '" + std::string(unit) + "' is not one of mm, cm, m, in");
}

geometry::BoundingBox footprint_bounds(const Fixture& fixture) {
  if (const auto* b = std::get_if<BoxFootprint>(&fixture.shape)) return {b->min, b->max};
  const auto& mesh = std::get<TriangleMesh>(fixture.shape);
  geometry::BoundingBox box{mesh.vertices.front().head<2>(), mesh.vertices.front().head<2>()};
  for (const Eigen::Vector3d& v : mesh.vertices) {
    box.min = box.min.cwiseMin(v.head<2>());
    box.max = box.max.cwiseMax(v.head<2>());
  }
  return box;
}

std::vector<std::vector<geometry::Point>> footprint_outlines(const Fixture& fixture) {
  if (const auto* b = std::get_if<BoxFootprint>(&fixture.shape))
    return {{b->min, geometry::Point(b->max.x(), b->min.y()), b->max,
             geometry::Point(b->min.x(), b->max.y()), b->min}};
  const auto& mesh = std::get<TriangleMesh>(fixture.shape);
  std::vector<std::vector<geometry::Point>> out;
  out.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    std::vector<geometry::Point>& ring = out.emplace_back();
    for (const int k : {0, 1, 2, 0}) ring.push_back(mesh.vertices[t[k]].head<2>());
  }
  return out;
}

}  // namespace quell::planner
