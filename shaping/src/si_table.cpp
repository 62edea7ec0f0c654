#include "quell/shaping/si_table.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace quell::shaping {

namespace {

// The table: per node (zeta outermost, then V, then I), the impulse count n (0: no fast-path
// answer, nothing follows), the hump count h, flags (1: the low edge held, 2: the high edge,
// 4: continued from a neighbour), the times t_2..t_n (periods), the amplitudes A_1..A_n and the
// hump ratios (ascending).
#include "si_table_data.inc"

constexpr std::size_t kI = 37, kV = 10, kZ = 8;

struct Axes {
  std::array<double, kI> insensitivity{};
  std::array<double, kV> vtol{};
  std::array<double, kZ> zeta{};
};

const Axes& axes() {
  static const Axes a = [] {
    Axes x;
    for (std::size_t k = 0; k < kI; ++k) x.insensitivity[k] = 0.03 + 0.04 * static_cast<double>(k);
    for (std::size_t k = 0; k < kV; ++k)
      x.vtol[k] = 0.25 * std::pow(0.7, static_cast<double>(kV - 1 - k));
    for (std::size_t k = 0; k < kZ; ++k) x.zeta[k] = 0.04 * static_cast<double>(k);
    return x;
  }();
  return a;
}

// The generated table's shape, checked once against the axes.
constexpr std::size_t kNodes = sizeof(kSiTableOffsets) / sizeof(kSiTableOffsets[0]);
static_assert(kNodes == kI * kV * kZ, "si_table_data.inc does not match the axes: regenerate it");

// The node's record, unpacked (empty: no answer there).
std::optional<SiActiveSet> node(std::size_t i, std::size_t v, std::size_t z) {
  const double* r = kSiTable + kSiTableOffsets[(z * kV + v) * kI + i];
  const auto n = static_cast<std::size_t>(r[0]);
  if (n == 0) return std::nullopt;
  const auto h = static_cast<std::size_t>(r[1]);
  const auto edges = static_cast<int>(r[2]);
  SiActiveSet s;
  s.low_edge = (edges & 1) != 0;
  s.high_edge = (edges & 2) != 0;
  s.continued = (edges & 4) != 0;
  const double* t = r + 3;
  const double* a = t + (n - 1);
  for (std::size_t k = 0; k < n; ++k) s.impulses.push_back({k == 0 ? 0.0 : t[k - 1], a[k]});
  s.humps.assign(a + n, a + n + h);
  return s;
}

// The cell [k, k + 1] of an ascending axis holding x, and x's place in it (0..1); empty
// outside the axis.
std::optional<std::pair<std::size_t, double>> cell(std::span<const double> axis, double x,
                                                   bool log_scale) {
  if (!(x >= axis.front() && x <= axis.back())) return std::nullopt;
  std::size_t k =
      static_cast<std::size_t>(std::upper_bound(axis.begin(), axis.end(), x) - axis.begin());
  k = std::min(k == 0 ? 0 : k - 1, axis.size() - 2);
  const double a = axis[k], b = axis[k + 1];
  const double u = log_scale ? std::log(x / a) / std::log(b / a) : (x - a) / (b - a);
  return std::pair{k, u};
}

}  // namespace

SiTableAxes si_table_axes() {
  const Axes& a = axes();
  return {a.insensitivity, a.vtol, a.zeta};
}

std::optional<SiActiveSet> si_table_node(std::size_t i, std::size_t v, std::size_t z) {
  if (i >= kI || v >= kV || z >= kZ)
    throw std::out_of_range("si_table_node: (" + std::to_string(i) + ", " + std::to_string(v) +
                            ", " + std::to_string(z) + ") outside the " + std::to_string(kI) +
                            " x " + std::to_string(kV) + " x " + std::to_string(kZ) + " grid");
  return node(i, v, z);
}

std::vector<SiActiveSet> si_table_starts(double zeta, double vtol, double insensitivity) {
  const Axes& a = axes();
  const auto ci = cell(a.insensitivity, insensitivity, false);
  const auto cv = cell(a.vtol, vtol, true);
  const auto cz = cell(a.zeta, zeta, false);
  if (!ci || !cv || !cz) return {};
  // The corners and their multilinear weights, grouped by active set.
  struct Group {
    SiActiveSet sum;  // weighted sums of the members' impulses and humps
    double weight = 0.0;
  };
  std::vector<Group> groups;
  for (int k = 0; k < 8; ++k) {
    const std::size_t di = k & 1, dv = (k >> 1) & 1, dz = (k >> 2) & 1;
    const double w = (di ? ci->second : 1.0 - ci->second) * (dv ? cv->second : 1.0 - cv->second) *
                     (dz ? cz->second : 1.0 - cz->second);
    if (!(w > 0.0)) continue;  // a corner off the point's face of the cell
    const std::optional<SiActiveSet> c = node(ci->first + di, cv->first + dv, cz->first + dz);
    if (!c) continue;
    auto g = std::find_if(groups.begin(), groups.end(), [&](const Group& x) {
      return x.sum.impulses.size() == c->impulses.size() && x.sum.humps.size() == c->humps.size() &&
             x.sum.low_edge == c->low_edge && x.sum.high_edge == c->high_edge;
    });
    if (g == groups.end()) {
      Group fresh;
      fresh.sum = *c;
      fresh.sum.continued = false;  // a start, not a node
      for (Impulse& im : fresh.sum.impulses) im = {0.0, 0.0};
      for (double& h : fresh.sum.humps) h = 0.0;
      groups.push_back(std::move(fresh));
      g = groups.end() - 1;
    }
    g->weight += w;
    for (std::size_t j = 0; j < c->impulses.size(); ++j) {
      g->sum.impulses[j].time_s += w * c->impulses[j].time_s;
      g->sum.impulses[j].amplitude += w * c->impulses[j].amplitude;
    }
    for (std::size_t j = 0; j < c->humps.size(); ++j) g->sum.humps[j] += w * c->humps[j];
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& x, const Group& y) { return x.weight > y.weight; });
  std::vector<SiActiveSet> out;
  for (Group& g : groups) {
    for (Impulse& im : g.sum.impulses) im = {im.time_s / g.weight, im.amplitude / g.weight};
    for (double& h : g.sum.humps) h /= g.weight;
    out.push_back(std::move(g.sum));
  }
  return out;
}

}  // namespace quell::shaping
