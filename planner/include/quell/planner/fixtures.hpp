#pragma once
/// Fixtures on the machine table: clamp boxes and triangle meshes (STL, OBJ), in metres.
///
/// Model (docs/links.md): the machine is an XY stage; the tool (with its holder and spindle) is
/// an infinitely tall vertical cylinder of radius r standing at its footprint (x, y). It hits a
/// fixture exactly when the disc of radius r around (x, y) meets the fixture's vertical
/// projection onto the table, whatever the heights. Pass only the fixtures the tool cannot pass
/// over at its link height.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "quell/geometry/segment.hpp"

namespace quell::planner {

/// An axis-aligned rectangle on the table, m (min < max on both axes). As a fixture it is an
/// infinitely tall block: only its footprint matters.
struct BoxFootprint {
  geometry::Point min = geometry::Point::Zero();
  geometry::Point max = geometry::Point::Zero();
};

/// A triangle soup in m: vertices and, per triangle, three indices into `vertices`.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// One fixture: a name for messages and reports, and its shape.
struct Fixture {
  std::string name;
  std::variant<BoxFootprint, TriangleMesh> shape;
};

/// A box fixture. Throws std::invalid_argument unless min and max are finite and
/// min < max on both axes (the message names `name`).
Fixture box_fixture(std::string name, const geometry::Point& min, const geometry::Point& max);

/// Checks a fixture: a box as box_fixture() does; a mesh needs at least one triangle, finite
/// vertices and indices below vertices.size(). Throws std::invalid_argument naming `where`, the
/// fixture's name and the rule broken. Every function taking fixtures calls this.
void validate_fixture(std::string_view where, const Fixture& fixture);

/// Metres per unit for a length-unit name: "mm" 0.001, "cm" 0.01, "m" 1, "in" 0.0254.
/// Throws std::invalid_argument for any other name.
double length_unit_m(std::string_view unit);

/// Loads a mesh file (any format assimp 5.2 reads; STL and OBJ are tested) as one triangle soup:
/// polygons are triangulated, identical vertices joined, every mesh of the scene placed by its
/// node transforms and merged. Coordinates are multiplied by unit_m (metres per file unit;
/// STL carries no unit, CAD exports are usually mm: kMillimetre).
/// Throws std::invalid_argument naming the file: unit_m not finite and > 0; assimp cannot read
/// the file (with assimp's reason); the scene is incomplete, has no triangle, has point or line
/// primitives (the count), or a non-finite vertex.
TriangleMesh load_mesh(const std::filesystem::path& path, double unit_m);

/// load_mesh() as a Fixture named after the file (its file name, e.g. "vise.stl").
Fixture load_fixture_mesh(const std::filesystem::path& path, double unit_m);

/// The footprint's bounding rectangle of a fixture (its vertices projected onto the table), m.
/// Precondition: the fixture is valid (validate_fixture).
geometry::BoundingBox footprint_bounds(const Fixture& fixture);

/// The footprint's outline for drawing, m: a box's closed rectangle (5 points); for a mesh, every
/// projected triangle as a closed polyline (4 points). Precondition: the fixture is valid.
std::vector<std::vector<geometry::Point>> footprint_outlines(const Fixture& fixture);

}  // namespace quell::planner
