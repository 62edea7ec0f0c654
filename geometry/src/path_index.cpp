#include "quell/geometry/path_index.hpp"

#include <algorithm>
#include <array>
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

PathIndex::PathIndex(Path path, double cell_in_segments) : path_(std::move(path)) {
  require_positive("geometry::PathIndex", "cell_in_segments", cell_in_segments);
  const BoundingBox& box = path_.bounding_box();
  const Point size = box.max - box.min;
  const std::size_t segments = path_.segments().size();
  const double n = static_cast<double>(segments);
  const double extent = std::max({size.x(), size.y(), 1e-12});
  cell_m_ = cell_in_segments * path_.length_m() / n;
  cell_m_ = std::max(cell_m_, extent / static_cast<double>(kMaxCellsPerAxis));
  // At most kCellsPerSegment cells per segment (and 4096 in all for short paths).
  const double max_cells = std::max(4096.0, static_cast<double>(kCellsPerSegment) * n);
  cell_m_ = std::max(cell_m_, std::sqrt((size.x() + cell_m_) * (size.y() + cell_m_) / max_cells));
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
  for (std::size_t k = 0; k < segments; ++k) {
    const BoundingBox& b = path_.segments()[k].bounding_box();
    const Item item{b.min.x(), b.min.y(), b.max.x(), b.max.y(), k};
    for_cells(path_.segments()[k], [&](std::size_t c) { items_[fill[c]++] = item; });
  }
  build_lists();
}

namespace {
// A candidate (box or cell) is skipped only if its lower bound exceeds the best distance by
// this relative margin, far above the rounding of the distances compared, so a segment whose
// computed distance ties the best is always evaluated (ties go to the smallest index).
constexpr double kPruneMargin = 1e-9;

// Squared distance from p to the box [x0, x1] x [y0, y1], m^2.
// Measures segment s of path from p and keeps it as best if nearer (ties to the smaller
// index), updating the squared pruning radius. An arc is skipped without its angle when its
// whole circle is beyond the radius (a lower bound).
inline void consider(const Path& path, const Point& p, std::size_t s, PathProjection& best,
                     double& prune2) {
  const Segment& seg = path.segments()[s];
  if (seg.is_arc()) {
    const Arc& a = seg.as_arc();
    const double gap = (p - a.center).norm() - a.radius_m;
    if (gap * gap > prune2) return;
  }
  const SegmentProjection sp = seg.closest(p);
  if (sp.distance_m < best.distance_m || (sp.distance_m == best.distance_m && s < best.segment)) {
    best = {s, path.segment_start_s_m(s) + sp.s_m, sp.point, sp.distance_m};
    prune2 = best.distance_m * best.distance_m * (1.0 + kPruneMargin);
  }
}

// A double as a float no greater (down) or no smaller (up) than it.
inline float down(double v) {
  float f = static_cast<float>(v);
  return static_cast<double>(f) > v ? std::nextafter(f, -std::numeric_limits<float>::infinity())
                                    : f;
}
inline float up(double v) {
  float f = static_cast<float>(v);
  return static_cast<double>(f) < v ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

inline double box_distance2(double px, double py, double x0, double y0, double x1, double y1) {
  const double dx = std::max(std::max(x0 - px, px - x1), 0.0);
  const double dy = std::max(std::max(y0 - py, py - y1), 0.0);
  return dx * dx + dy * dy;
}
}  // namespace

void PathIndex::build_lists() {
  const auto& segs = path_.segments();
  const std::size_t cells = nx_ * ny_;
  list_start_.assign(cells, kNoList);
  list_end_.assign(cells, kNoList);
  list_bound2_.assign(cells, std::numeric_limits<float>::infinity());
  if (segs.size() >= kNoList) return;  // indices must fit a Candidate
  float_boxes_.resize(segs.size());
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const BoundingBox& b = segs[k].bounding_box();
    float_boxes_[k] = {down(b.min.x()), down(b.min.y()), up(b.max.x()), up(b.max.y())};
  }
  auto square = [&](std::size_t i, std::size_t j) {
    const double x0 = origin_.x() + static_cast<double>(i) * cell_m_;
    const double y0 = origin_.y() + static_cast<double>(j) * cell_m_;
    return std::array<double, 4>{x0, y0, x0 + cell_m_, y0 + cell_m_};
  };
  // U[c] >= the distance from any point of cell c to the path: from each segment listed in
  // the cell, its distance to the centre plus the half diagonal; then spread to the other
  // cells (a point of cell B is within the centres' offset of a point of cell A).
  const double half_diagonal = cell_m_ * std::sqrt(0.5);
  std::vector<double> bound(cells, std::numeric_limits<double>::infinity());
  for (std::size_t j = 0; j < ny_; ++j)
    for (std::size_t i = 0; i < nx_; ++i) {
      const std::size_t c = j * nx_ + i;
      const auto q = square(i, j);
      const Point centre(0.5 * (q[0] + q[2]), 0.5 * (q[1] + q[3]));
      for (std::size_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k)
        bound[c] = std::min(bound[c], segs[items_[k].segment].distance(centre) + half_diagonal);
    }
  const double side = cell_m_, diagonal = cell_m_ * std::sqrt(2.0);
  auto relax = [&](std::size_t c, std::ptrdiff_t i, std::ptrdiff_t j, double step) {
    if (i < 0 || j < 0 || i >= static_cast<std::ptrdiff_t>(nx_) ||
        j >= static_cast<std::ptrdiff_t>(ny_))
      return;
    bound[c] = std::min(
        bound[c], bound[static_cast<std::size_t>(j) * nx_ + static_cast<std::size_t>(i)] + step);
  };
  for (std::ptrdiff_t j = 0; j < static_cast<std::ptrdiff_t>(ny_); ++j)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(nx_); ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx_ + static_cast<std::size_t>(i);
      relax(c, i - 1, j, side);
      relax(c, i, j - 1, side);
      relax(c, i - 1, j - 1, diagonal);
      relax(c, i + 1, j - 1, diagonal);
    }
  for (std::ptrdiff_t j = static_cast<std::ptrdiff_t>(ny_) - 1; j >= 0; --j)
    for (std::ptrdiff_t i = static_cast<std::ptrdiff_t>(nx_) - 1; i >= 0; --i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx_ + static_cast<std::size_t>(i);
      relax(c, i + 1, j, side);
      relax(c, i, j + 1, side);
      relax(c, i + 1, j + 1, diagonal);
      relax(c, i - 1, j + 1, diagonal);
    }
  // The candidates of a cell: every segment whose box comes within U of the cell (the nearest
  // segment to any point of the cell is among them), from the cells within ceil(U / side).
  std::vector<std::uint32_t> stamp(segs.size(), kNoList);
  std::vector<Candidate> list;
  for (std::size_t j = 0; j < ny_; ++j)
    for (std::size_t i = 0; i < nx_; ++i) {
      const std::size_t c = j * nx_ + i;
      if (!(bound[c] <= kListRadiusCells * cell_m_)) continue;
      // The tightest bound of this form: the exact distance from the centre (the ring search,
      // which the spread bound keeps within a few rings) plus the half diagonal. Rounding of
      // the bound, the distances and the query's cell: a relative margin far above it.
      const auto q = square(i, j);
      PathProjection none;
      none.distance_m = std::numeric_limits<double>::infinity();
      none.segment = std::numeric_limits<std::size_t>::max();
      const Point centre(0.5 * (q[0] + q[2]), 0.5 * (q[1] + q[3]));
      const double exact = search(centre, none).distance_m + half_diagonal;
      const double u = std::min(bound[c], exact) * (1.0 + 1e-9) + 1e-12 * cell_m_;
      const double u2 = u * u;
      const auto reach = static_cast<std::ptrdiff_t>(std::ceil(u / cell_m_));
      const auto ii = static_cast<std::ptrdiff_t>(i), jj = static_cast<std::ptrdiff_t>(j);
      list.clear();
      bool too_long = false;
      for (std::ptrdiff_t b = std::max<std::ptrdiff_t>(0, jj - reach);
           b <= std::min(static_cast<std::ptrdiff_t>(ny_) - 1, jj + reach) && !too_long; ++b)
        for (std::ptrdiff_t a = std::max<std::ptrdiff_t>(0, ii - reach);
             a <= std::min(static_cast<std::ptrdiff_t>(nx_) - 1, ii + reach) && !too_long; ++a) {
          const std::size_t o = static_cast<std::size_t>(b) * nx_ + static_cast<std::size_t>(a);
          for (std::size_t k = cell_start_[o]; k < cell_start_[o + 1]; ++k) {
            const Item& it = items_[k];
            if (stamp[it.segment] == c) continue;
            stamp[it.segment] = static_cast<std::uint32_t>(c);
            const double dx = std::max({it.x0 - q[2], q[0] - it.x1, 0.0});
            const double dy = std::max({it.y0 - q[3], q[1] - it.y1, 0.0});
            const double lower2 = (dx * dx + dy * dy) * (1.0 - 1e-9);
            if (lower2 > u2) continue;
            list.push_back({down(lower2), static_cast<std::uint32_t>(it.segment)});
            if (list.size() > kMaxListLength) {
              too_long = true;
              break;
            }
          }
        }
      if (too_long) continue;
      std::sort(list.begin(), list.end(), [](const Candidate& x, const Candidate& y) {
        return x.lower2 < y.lower2 || (x.lower2 == y.lower2 && x.segment < y.segment);
      });
      list_start_[c] = static_cast<std::uint32_t>(candidates_.size());
      candidates_.insert(candidates_.end(), list.begin(), list.end());
      list_end_[c] = static_cast<std::uint32_t>(candidates_.size());
      list_bound2_[c] = up(u2);
    }
}

std::size_t PathIndex::list_cell(const Point& p) const {
  const double fx = (p.x() - origin_.x()) / cell_m_;
  const double fy = (p.y() - origin_.y()) / cell_m_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < static_cast<double>(nx_) && fy < static_cast<double>(ny_)))
    return std::numeric_limits<std::size_t>::max();
  const std::size_t c = std::min(static_cast<std::size_t>(fy), ny_ - 1) * nx_ +
                        std::min(static_cast<std::size_t>(fx), nx_ - 1);
  return list_start_[c] == kNoList ? std::numeric_limits<std::size_t>::max() : c;
}

bool PathIndex::answers_from_list(const Point& p) const {
  return list_cell(p) != std::numeric_limits<std::size_t>::max();
}

PathProjection PathIndex::scan(const Point& p, std::size_t cell, PathProjection best) const {
  // Nothing farther than the cell's bound U can be nearest (nor tie).
  double prune2 = std::min(best.distance_m * best.distance_m * (1.0 + kPruneMargin),
                           static_cast<double>(list_bound2_[cell]));
  const double px = p.x(), py = p.y();
  for (std::uint32_t k = list_start_[cell]; k < list_end_[cell]; ++k) {
    const Candidate& cand = candidates_[k];
    // Sorted by the lower bound: no later candidate can tie or beat the best.
    if (static_cast<double>(cand.lower2) > prune2) break;
    const std::size_t s = cand.segment;
    const FloatBox& b = float_boxes_[s];
    if (box_distance2(px, py, b.x0, b.y0, b.x1, b.y1) > prune2) continue;
    consider(path_, p, s, best, prune2);
  }
  return best;
}

PathProjection PathIndex::closest(const Point& p) const {
  PathProjection none;
  none.distance_m = std::numeric_limits<double>::infinity();
  none.segment = std::numeric_limits<std::size_t>::max();
  const std::size_t cell = list_cell(p);
  return cell == std::numeric_limits<std::size_t>::max() ? search(p, none) : scan(p, cell, none);
}

PathProjection PathIndex::closest(const Point& p, std::size_t hint_segment) const {
  // A candidate list needs no hint (its first entries are already near).
  const std::size_t cell = list_cell(p);
  if (cell != std::numeric_limits<std::size_t>::max()) return closest(p);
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
      consider(path_, p, s, best, prune2);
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
