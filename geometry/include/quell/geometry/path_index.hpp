#pragma once
/// An accelerated nearest-point query on a Path: a uniform grid over the segments' bounding
/// boxes. Every cell near the path holds a precomputed candidate list: the segments that can
/// be nearest to some point of the cell (those within U of the cell, where U bounds the
/// distance from any point of the cell to the path), sorted by their distance to the cell, so
/// a query inside the grid reads one short list and stops at the first candidate that cannot
/// beat the best. Points outside the grid, or in cells far from the path, fall back to a
/// search in growing rings of cells. Gives exactly Path::closest's answer (same segment, arc
/// length, point and distance; ties to the smallest s).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "quell/geometry/path.hpp"

namespace quell::geometry {

class PathIndex {
 public:
  /// Builds the grid with square cells of side cell_in_segments times the mean segment length
  /// (at least the box's extent / kMaxCellsPerAxis, and no more than kCellsPerSegment cells
  /// per segment in all), then the candidate lists of the cells within kListRadiusCells cells
  /// of the path. O(segments + cells). Throws std::invalid_argument unless cell_in_segments is
  /// finite and > 0.
  explicit PathIndex(Path path, double cell_in_segments = 2.0);

  static constexpr std::size_t kMaxCellsPerAxis = 4096;
  static constexpr std::size_t kCellsPerSegment = 32;
  /// A cell gets a candidate list when its bound U is at most this many cell sides and the
  /// list has at most kMaxListLength segments; other cells use the ring search.
  static constexpr double kListRadiusCells = 4.0;
  static constexpr std::size_t kMaxListLength = 64;

  [[nodiscard]] const Path& path() const { return path_; }
  /// The cells' side, m, and the grid's lower-left corner (the path's box minimum).
  [[nodiscard]] double cell_m() const { return cell_m_; }
  [[nodiscard]] const Point& origin() const { return origin_; }
  /// True when a query at p reads its cell's candidate list, false when it takes the ring
  /// search (p outside the grid or in a cell far from the path). Both give the same answer.
  [[nodiscard]] bool answers_from_list(const Point& p) const;
  /// The nearest point of the path to p: equal to path().closest(p). Never allocates. Near the
  /// path it reads one candidate list; elsewhere its cost grows with the distance of p from
  /// the path (a far point visits many empty cells).
  [[nodiscard]] PathProjection closest(const Point& p) const;
  /// The same answer as closest(p), but where p's cell has no candidate list the ring search
  /// starts from segment hint_segment and the one after it (for samples taken in order along
  /// the path, pass the previous answer's segment): a near first candidate lets it stop
  /// sooner. Any hint gives the exact answer; a hint >= path().segments().size() is ignored.
  /// Never allocates.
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
  // One entry of a candidate list: a lower bound on the squared distance from any point of
  // the cell to the segment (rounded down) and the segment's index.
  struct Candidate {
    float lower2;
    std::uint32_t segment;
  };
  // A segment's box as floats rounded outwards (compact: the candidates read it at random).
  struct FloatBox {
    float x0, y0, x1, y1;
  };
  PathProjection search(const Point& p, PathProjection best) const;
  // The cell whose candidate list answers p, or npos (outside the grid, or no list).
  [[nodiscard]] std::size_t list_cell(const Point& p) const;
  PathProjection scan(const Point& p, std::size_t cell, PathProjection best) const;
  void build_lists();
  std::vector<std::size_t>
      cell_start_;           // CSR: items of cell c are [cell_start_[c], cell_start_[c+1])
  std::vector<Item> items_;  // in cell order
  static constexpr std::uint32_t kNoList = 0xffffffffu;
  // CSR: cell c's candidates are [list_start_[c], list_end_[c]) (list_start_[c] = kNoList:
  // no list).
  std::vector<std::uint32_t> list_start_, list_end_;
  // Per cell with a list: the square of its bound U (rounded up), a first pruning radius.
  std::vector<float> list_bound2_;
  std::vector<Candidate> candidates_;
  std::vector<FloatBox> float_boxes_;  // per segment
};

}  // namespace quell::geometry
