// Pocket toolpaths: 10 rings of a 500-vertex polygon (the target: <= 100 ms) against
// all rings by CGAL and one CGAL ring of the same polygon; nearest-point queries on a
// 10k-segment path (target >= 5 M points/s) against Path::closest; time_toolpath on the
// planned pocket against sampling it at 1 kHz, and with jerk limits against without.

#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "quell/core/units.hpp"
#include "quell/geometry/path_index.hpp"
#include "quell/geometry/polygon.hpp"
#include "quell/planner/timing.hpp"
#include "ratio.hpp"

namespace {

// A 500-vertex star-shaped polygon about 0.2 m across (radius varies smoothly, so 10 rings of
// 2 mm all exist).
quell::geometry::Polygon star500() {
  quell::geometry::Ring r;
  for (int i = 0; i < 500; ++i) {
    const double a = quell::kTwoPi * i / 500.0;
    const double rho = 0.1 + 0.01 * std::sin(7 * a) + 0.004 * std::cos(23 * a);
    r.emplace_back(rho * std::cos(a), rho * std::sin(a));
  }
  return quell::geometry::Polygon::make(r);
}

void pocket500x10(benchmark::State& state, quell::geometry::PocketRings rings) {
  const auto p = star500();
  quell::geometry::PocketOptions o;
  o.tool_radius_m = 0.003;
  o.stepover_m = 0.002;
  o.max_rings = 10;
  o.rings = rings;
  for (auto _ : state) benchmark::DoNotOptimize(quell::geometry::pocket_toolpath(p, o));
}

// The default: ring 0 with true arcs rebuilt exactly from Clipper's topology, rings 1-9 by
// Clipper (chords within 1 um).
void BM_Pocket500x10(benchmark::State& state) {
  pocket500x10(state, quell::geometry::PocketRings::kArcFinishPolylineInner);
}
BENCHMARK(BM_Pocket500x10)->Unit(benchmark::kMillisecond);

// The previous default: ring 0 by CGAL, rings 1-9 by Clipper.
void BM_Pocket500x10CgalFinish(benchmark::State& state) {
  pocket500x10(state, quell::geometry::PocketRings::kCgalFinishPolylineInner);
}
BENCHMARK(BM_Pocket500x10CgalFinish)->Unit(benchmark::kMillisecond);

// Ring 0 alone (the offset by the tool radius, 3 mm) rebuilt from Clipper's topology: against
// CGAL's ring 0 of the same polygon (BM_Baseline_OneRing500).
void BM_PocketRing0Arcs500(benchmark::State& state) {
  const auto p = star500();
  quell::geometry::PocketOptions o;
  o.tool_radius_m = 0.003;
  o.stepover_m = 0.002;
  o.max_rings = 1;
  for (auto _ : state) benchmark::DoNotOptimize(quell::geometry::pocket_toolpath(p, o));
}
BENCHMARK(BM_PocketRing0Arcs500)->Unit(benchmark::kMillisecond);

// Every ring by Clipper (chords within 1 um).
void BM_Pocket500x10Polylines(benchmark::State& state) {
  pocket500x10(state, quell::geometry::PocketRings::kAllPolylines);
}
BENCHMARK(BM_Pocket500x10Polylines)->Unit(benchmark::kMillisecond);

// Every ring by CGAL with true arcs.
void BM_Baseline_Pocket500x10Arcs(benchmark::State& state) {
  pocket500x10(state, quell::geometry::PocketRings::kAllArcs);
}
BENCHMARK(BM_Baseline_Pocket500x10Arcs)->Unit(benchmark::kMillisecond);

void BM_Baseline_OneRing500(benchmark::State& state) {
  const auto p = star500();
  for (auto _ : state) benchmark::DoNotOptimize(quell::geometry::offset_polygon(p, -0.003));
}
BENCHMARK(BM_Baseline_OneRing500)->Unit(benchmark::kMillisecond);

quell::planner::Toolpath pocket_toolpath() {
  const auto p = star500();
  quell::geometry::PocketOptions o;
  o.tool_radius_m = 0.003;
  o.stepover_m = 0.002;
  o.max_rings = 10;
  quell::planner::Toolpath t(quell::geometry::Point::Zero());
  for (const auto& ring : quell::geometry::pocket_toolpath(p, o))
    for (const auto& loop : ring) t.cut(loop.path, 0.05);
  return t;
}

quell::planner::FeedTiming limits() {
  quell::planner::FeedTiming f;
  f.axes = {{0.25, 3.0, std::nullopt}, {0.2, 2.0, std::nullopt}};
  f.rapid_speed_m_s = 0.25;
  return f;
}

void BM_TimeToolpathPocket(benchmark::State& state) {
  const auto t = pocket_toolpath();
  const auto f = limits();
  for (auto _ : state) benchmark::DoNotOptimize(quell::planner::time_toolpath(t, f));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(t.moves().size()));
}
BENCHMARK(BM_TimeToolpathPocket)->Unit(benchmark::kMillisecond);

// The same with jerk limits (S-curve speed changes, stop corners at curvature steps in kStop;
// here the default junction corners): against the acceleration-limited timing above.
void BM_TimeToolpathPocketJerk(benchmark::State& state) {
  const auto t = pocket_toolpath();
  auto f = limits();
  f.axes[0].j_max_m_s3 = 60.0;
  f.axes[1].j_max_m_s3 = 40.0;
  for (auto _ : state) benchmark::DoNotOptimize(quell::planner::time_toolpath(t, f));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(t.moves().size()));
  // The machining time with jerk limits over the one without (not a speed of the code).
  state.counters["duration_ratio"] = quell::planner::time_toolpath(t, f).duration_s() /
                                     quell::planner::time_toolpath(t, limits()).duration_s();
}
BENCHMARK(BM_TimeToolpathPocketJerk)->Unit(benchmark::kMillisecond);

void BM_Baseline_SamplePocket1kHz(benchmark::State& state) {
  const auto timed = quell::planner::time_toolpath(pocket_toolpath(), limits());
  for (auto _ : state) benchmark::DoNotOptimize(quell::planner::sample(timed, 1000.0));
}
BENCHMARK(BM_Baseline_SamplePocket1kHz)->Unit(benchmark::kMillisecond);

// A 10k-segment toolpath-like path: a spiral of alternating lines and arcs, and query points
// scattered within 0.5 mm of it (contour-error queries).
quell::geometry::Path spiral10k() {
  quell::geometry::PathBuilder b({0.01, 0.0});
  for (int k = 0; k < 5000; ++k) {
    const double a = 0.02 * k;
    const double r = 0.01 + 0.00002 * k;
    b.line_to(b.current() + 0.0002 * quell::geometry::Point(-std::sin(a), std::cos(a)));
    b.arc(b.current() - r * quell::geometry::Point(std::cos(a), std::sin(a)).normalized() * 0.5,
          0.01);
  }
  return b.build();
}

std::vector<quell::geometry::Point> queries(const quell::geometry::Path& p, std::size_t n) {
  std::vector<quell::geometry::Point> q(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(n);
    q[k] = p.point_at(f * p.length_m()) +
           0.0005 * quell::geometry::Point(std::sin(37.0 * k), std::cos(53.0 * k));
  }
  return q;
}

// Queries in path order without a hint (the grid alone).
void BM_PathIndexClosest10k(benchmark::State& state) {
  const auto path = spiral10k();
  const quell::geometry::PathIndex index(path);
  const auto q = queries(path, 10000);
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : q) sum += index.closest(p).distance_m;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(q.size()));
}
BENCHMARK(BM_PathIndexClosest10k)->Unit(benchmark::kMillisecond);

// Queries in path order, each hinted with the previous answer's segment (contour-error
// samples of a response follow the path).
void BM_PathIndexClosestOrdered10k(benchmark::State& state) {
  const auto path = spiral10k();
  const quell::geometry::PathIndex index(path);
  const auto q = queries(path, 10000);
  for (auto _ : state) {
    double sum = 0;
    std::size_t hint = 0;
    for (const auto& p : q) {
      const auto r = index.closest(p, hint);
      hint = r.segment;
      sum += r.distance_m;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(q.size()));
}
BENCHMARK(BM_PathIndexClosestOrdered10k)->Unit(benchmark::kMillisecond);

// Seeded random points within 0.5 mm of random places along the path, no hint (no locality
// between queries).
void BM_PathIndexClosestRandom10k(benchmark::State& state) {
  const auto path = spiral10k();
  const quell::geometry::PathIndex index(path);
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> along(0.0, path.length_m()), off(-0.0005, 0.0005);
  std::vector<quell::geometry::Point> q(10000);
  for (auto& p : q) p = path.point_at(along(rng)) + quell::geometry::Point(off(rng), off(rng));
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : q) sum += index.closest(p).distance_m;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(q.size()));
}
BENCHMARK(BM_PathIndexClosestRandom10k)->Unit(benchmark::kMillisecond);

// Building the index (grid, per-cell bounds and candidate lists) of the same path.
void BM_PathIndexBuild10k(benchmark::State& state) {
  const auto path = spiral10k();
  for (auto _ : state) benchmark::DoNotOptimize(quell::geometry::PathIndex(path));
}
BENCHMARK(BM_PathIndexBuild10k)->Unit(benchmark::kMillisecond);

void BM_Baseline_PathClosest10k(benchmark::State& state) {
  const auto path = spiral10k();
  const auto q = queries(path, 10000);
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : q) sum += path.closest(p).distance_m;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(q.size()));
}
BENCHMARK(BM_Baseline_PathClosest10k)->Unit(benchmark::kMillisecond);

const bool r3 = quell::bench::register_ratio(
    {"BM_PathIndexClosest10k", "BM_Baseline_PathClosest10k",
     "grid-indexed nearest point vs Path::closest over 10k segments (time per item)"});

const bool r4 = quell::bench::register_ratio(
    {"BM_PathIndexClosestOrdered10k", "BM_Baseline_PathClosest10k",
     "hinted grid nearest point (queries in path order) vs Path::closest (time per item)"});
const bool r5 = quell::bench::register_ratio(
    {"BM_PathIndexClosestRandom10k", "BM_Baseline_PathClosest10k",
     "grid nearest point (queries in random order) vs Path::closest (time per item)"});

const bool r11 = quell::bench::register_ratio(
    {"BM_PathIndexBuild10k", "BM_PathIndexClosestRandom10k",
     "building the 10k-segment index vs answering 10k random queries with it"});

const bool r1 = quell::bench::register_ratio(
    {"BM_Pocket500x10", "BM_Baseline_OneRing500", "10 pocket rings vs one ring (500 vertices)"});
const bool r6 = quell::bench::register_ratio(
    {"BM_Pocket500x10", "BM_Baseline_Pocket500x10Arcs",
     "10 pocket rings: arc-exact ring 0 + Clipper rings 1-9 vs all 10 by CGAL"});
const bool r9 = quell::bench::register_ratio(
    {"BM_PocketRing0Arcs500", "BM_Baseline_OneRing500",
     "pocket ring 0 with true arcs: from Clipper's topology vs by CGAL (500 vertices)"});
const bool r10 = quell::bench::register_ratio(
    {"BM_Pocket500x10", "BM_Pocket500x10CgalFinish",
     "10 pocket rings: arc-exact ring 0 vs CGAL ring 0 (rings 1-9 by Clipper in both)"});
const bool r7 =
    quell::bench::register_ratio({"BM_Pocket500x10Polylines", "BM_Baseline_Pocket500x10Arcs",
                                  "10 pocket rings: all by Clipper vs all by CGAL"});
const bool r2 =
    quell::bench::register_ratio({"BM_TimeToolpathPocket", "BM_Baseline_SamplePocket1kHz",
                                  "timing a pocket vs sampling it at 1 kHz"});
const bool r8 = quell::bench::register_ratio(
    {"BM_TimeToolpathPocketJerk", "BM_TimeToolpathPocket",
     "jerk-limited (S-curve) vs acceleration-limited timing of the pocket"});

}  // namespace
