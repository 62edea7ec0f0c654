#pragma once
/// An accelerated nearest-point query on a Path: a uniform grid over the segments' bounding
/// boxes searched in growing rings around the query point, skipping every cell and every
/// segment box farther than the best distance found so far. Gives exactly Path::closest's
/// answer (same segment, arc length, point and distance; ties to the smallest s).

#include <cstddef>
#include <vector>

#include "quell/geometry/path.hpp"

namespace quell::geometry {

class PathIndex {
 public:
  /// Builds the grid: about segments_per_cell segments per cell on average, at most
  /// kMaxCellsPerAxis cells per axis. O(segments + cells). Throws std::invalid_argument unless
  /// segments_per_cell is finite and > 0.
  explicit PathIndex(Path path, double segments_per_cell = 2.0);

  static constexpr std::size_t kMaxCellsPerAxis = 4096;

  [[nodiscard]] const Path& path() const { return path_; }
  /// The nearest point of the path to p: equal to path().closest(p). Never allocates; cost
  /// grows with the distance of p from the path (a far point visits many empty cells).
  [[nodiscard]] PathProjection closest(const Point& p) const;
  /// The same answer as closest(p), but the search starts from segment hint_segment and the
  /// one after it (for samples taken in order along the path, pass the previous answer's
  /// segment): a near first candidate lets the grid search stop sooner. Any hint gives the
  /// exact answer; a hint >= path().segments().size() is ignored. Never allocates.
  [[nodiscard]] PathProjection closest(const Point& p, std::size_t hint_segment) const;

 private:
  Path path_;
  Point origin_;   // lower-left corner of the grid, m
  double cell_m_;  // cell side, m
  std::size_t nx_, ny_;
  // One entry of a cell: a segment's index and its bounding box (stored inline so a cell's
  // boxes are read without touching the segments).
  struct Item {
    double x0, y0, x1, y1;  // box, m
    std::size_t segment;
  };
  PathProjection search(const Point& p, PathProjection best) const;
  std::vector<std::size_t>
      cell_start_;           // CSR: items of cell c are [cell_start_[c], cell_start_[c+1])
  std::vector<Item> items_;  // in cell order
};

}  // namespace quell::geometry
