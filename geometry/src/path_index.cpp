#include "quell/geometry/path_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quell/core/validate.hpp"

namespace quell::geometry {

namespace {
std::size_t clamp_cell(double v, std::size_t n) {
  if (!(v > 0.0)) return 0;
  const double c = std::floor(v);
  return c >= static_cast<double>(n) ? n - 1 : static_cast<std::size_t>(c);
}
}  // namespace

PathIndex::PathIndex(Path path, double segments_per_cell) : path_(std::move(path)) {
  require_positive("geometry::PathIndex", "segments_per_cell", segments_per_cell);
  const BoundingBox& box = path_.bounding_box();
  const Point size = box.max - box.min;
  const double n = static_cast<double>(path_.segments().size());
  const double extent = std::max({size.x(), size.y(), 1e-12});
  // Square cells with about segments_per_cell segments each over the box's area (a thin box
  // is treated as extent x extent / n).
  const double area = std::max(size.x() * size.y(), extent * extent / n);
  cell_m_ = std::sqrt(area * segments_per_cell / n);
  cell_m_ = std::max(cell_m_, extent / static_cast<double>(kMaxCellsPerAxis));
  origin_ = box.min;
  nx_ = std::min(kMaxCellsPerAxis, static_cast<std::size_t>(size.x() / cell_m_) + 1);
  ny_ = std::min(kMaxCellsPerAxis, static_cast<std::size_t>(size.y() / cell_m_) + 1);
  std::vector<std::size_t> count(nx_ * ny_ + 1, 0);
  auto for_cells = [&](const Segment& s, auto&& f) {
    const BoundingBox& b = s.bounding_box();
    const std::size_t i0 = clamp_cell((b.min.x() - origin_.x()) / cell_m_, nx_);
    const std::size_t i1 = clamp_cell((b.max.x() - origin_.x()) / cell_m_, nx_);
    const std::size_t j0 = clamp_cell((b.min.y() - origin_.y()) / cell_m_, ny_);
    const std::size_t j1 = clamp_cell((b.max.y() - origin_.y()) / cell_m_, ny_);
    for (std::size_t j = j0; j <= j1; ++j)
      for (std::size_t i = i0; i <= i1; ++i) f(j * nx_ + i);
  };
  for (const Segment& s : path_.segments()) for_cells(s, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 0; c < nx_ * ny_; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  items_.resize(cell_start_.back());
  std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < path_.segments().size(); ++k) {
    const BoundingBox& b = path_.segments()[k].bounding_box();
    const Item item{b.min.x(), b.min.y(), b.max.x(), b.max.y(), k};
    for_cells(path_.segments()[k], [&](std::size_t c) { items_[fill[c]++] = item; });
  }
}

namespace {
// A candidate (box or cell) is skipped only if its lower bound exceeds the best distance by
// this relative margin, far above the rounding of the distances compared, so a segment whose
// computed distance ties the best is always evaluated (ties go to the smallest index).
constexpr double kPruneMargin = 1e-9;

// Squared distance from p to the box [x0, x1] x [y0, y1], m^2.
inline double box_distance2(double px, double py, double x0, double y0, double x1, double y1) {
  const double dx = std::max(std::max(x0 - px, px - x1), 0.0);
  const double dy = std::max(std::max(y0 - py, py - y1), 0.0);
  return dx * dx + dy * dy;
}
}  // namespace

PathProjection PathIndex::closest(const Point& p) const {
  PathProjection none;
  none.distance_m = std::numeric_limits<double>::infinity();
  none.segment = std::numeric_limits<std::size_t>::max();
  return search(p, none);
}

PathProjection PathIndex::closest(const Point& p, std::size_t hint_segment) const {
  const auto& segs = path_.segments();
  PathProjection best;
  best.distance_m = std::numeric_limits<double>::infinity();
  best.segment = std::numeric_limits<std::size_t>::max();
  if (hint_segment < segs.size()) {
    // The hint and the segment after it (samples in order move forward along the path).
    const std::size_t lo = hint_segment;
    const std::size_t hi = std::min(segs.size() - 1, hint_segment + 1);
    for (std::size_t s = lo; s <= hi; ++s) {
      const SegmentProjection sp = segs[s].closest(p);
      if (sp.distance_m < best.distance_m)
        best = {s, path_.segment_start_s_m(s) + sp.s_m, sp.point, sp.distance_m};
    }
  }
  return search(p, best);
}

PathProjection PathIndex::search(const Point& p, PathProjection best) const {
  const auto& segs = path_.segments();
  // Squared pruning radius: candidates beyond it cannot tie or beat the best.
  double prune2 = best.distance_m * best.distance_m * (1.0 + kPruneMargin);
  const double px = p.x(), py = p.y();
  const double fx = (px - origin_.x()) / cell_m_;
  const double fy = (py - origin_.y()) / cell_m_;
  const auto ci = static_cast<std::ptrdiff_t>(clamp_cell(fx, nx_));
  const auto cj = static_cast<std::ptrdiff_t>(clamp_cell(fy, ny_));
  const auto nx = static_cast<std::ptrdiff_t>(nx_), ny = static_cast<std::ptrdiff_t>(ny_);
  // The last few segments evaluated (a segment is listed in every cell its box touches).
  std::size_t recent[4] = {best.segment, best.segment, best.segment, best.segment};
  std::size_t next_recent = 0;
  auto visit = [&](std::ptrdiff_t i, std::ptrdiff_t j) {
    // The cell's square (the border cells extend to infinity: the grid covers the path's box,
    // and a point outside it belongs to the nearest border cell).
    const double x0 = i == 0 ? -std::numeric_limits<double>::infinity()
                             : origin_.x() + static_cast<double>(i) * cell_m_;
    const double x1 = i == nx - 1 ? std::numeric_limits<double>::infinity()
                                  : origin_.x() + static_cast<double>(i + 1) * cell_m_;
    const double y0 = j == 0 ? -std::numeric_limits<double>::infinity()
                             : origin_.y() + static_cast<double>(j) * cell_m_;
    const double y1 = j == ny - 1 ? std::numeric_limits<double>::infinity()
                                  : origin_.y() + static_cast<double>(j + 1) * cell_m_;
    if (box_distance2(px, py, x0, y0, x1, y1) > prune2) return;
    const std::size_t c = static_cast<std::size_t>(j * nx + i);
    for (std::size_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const Item& it = items_[k];
      if (box_distance2(px, py, it.x0, it.y0, it.x1, it.y1) > prune2) continue;
      const std::size_t s = it.segment;
      if (s == recent[0] || s == recent[1] || s == recent[2] || s == recent[3]) continue;
      recent[next_recent++ & 3u] = s;
      const Segment& seg = segs[s];
      if (seg.is_arc()) {
        // Distance to the whole circle, a lower bound that needs no angle.
        const Arc& a = seg.as_arc();
        const double gap = (p - a.center).norm() - a.radius_m;
        if (gap * gap > prune2) continue;
      }
      const SegmentProjection sp = seg.closest(p);
      if (sp.distance_m < best.distance_m ||
          (sp.distance_m == best.distance_m && s < best.segment)) {
        best = {s, path_.segment_start_s_m(s) + sp.s_m, sp.point, sp.distance_m};
        prune2 = best.distance_m * best.distance_m * (1.0 + kPruneMargin);
      }
    }
  };
  for (std::ptrdiff_t r = 0;; ++r) {
    const std::ptrdiff_t i0 = ci - r, i1 = ci + r, j0 = cj - r, j1 = cj + r;
    for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(j0, 0); j <= std::min(j1, ny - 1); ++j) {
      const bool edge_row = j == j0 || j == j1;
      for (std::ptrdiff_t i = std::max<std::ptrdiff_t>(i0, 0); i <= std::min(i1, nx - 1);
           i += (edge_row || i == i1) ? 1 : std::max<std::ptrdiff_t>(1, i1 - i)) {
        visit(i, j);
      }
    }
    if (i0 <= 0 && j0 <= 0 && i1 >= nx - 1 && j1 >= ny - 1) break;  // every cell visited
    // Every unvisited cell lies outside the square of cells [i0, i1] x [j0, j1]: its points
    // are at least the distance from p to the nearest side of the square that has cells
    // beyond it (sides at the grid's border have none).
    double bound = std::numeric_limits<double>::infinity();
    if (i0 > 0) bound = std::min(bound, fx - static_cast<double>(i0));
    if (i1 < nx - 1) bound = std::min(bound, static_cast<double>(i1 + 1) - fx);
    if (j0 > 0) bound = std::min(bound, fy - static_cast<double>(j0));
    if (j1 < ny - 1) bound = std::min(bound, static_cast<double>(j1 + 1) - fy);
    if (best.distance_m * (1.0 + kPruneMargin) < bound * cell_m_) break;
  }
  return best;
}

}  // namespace quell::geometry
