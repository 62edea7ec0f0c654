// Design time per family over a grid of parameters: median and worst per design (counters,
// microseconds), and each solver family warm-started against the same problems from a cold start.

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

#include <benchmark/benchmark.h>

#include "quell/shaping/band.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/hump_ei.hpp"
#include "quell/shaping/multi_mode.hpp"
#include "quell/shaping/negative.hpp"
#include "quell/shaping/si_table.hpp"
#include "ratio.hpp"

namespace {

using Case = std::function<bool()>;  // one design; returns whether it found a solution

// Times every case (best of 3 repeats each), reports median and worst as counters.
void run_grid(benchmark::State& state, const std::vector<Case>& cases) {
  std::vector<double> us(cases.size(), 1e300);
  std::size_t solved = 0;
  for (auto _ : state) {
    solved = 0;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const bool ok = cases[i]();
      const double dt =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      us[i] = std::min(us[i], dt);
      solved += ok ? 1 : 0;
    }
  }
  std::vector<double> sorted = us;
  std::sort(sorted.begin(), sorted.end());
  state.counters["median_us"] = sorted[sorted.size() / 2];
  state.counters["worst_us"] = sorted.back();
  state.counters["cases"] = static_cast<double>(cases.size());
  state.counters["solved"] = static_cast<double>(solved);
}

quell::shaping::ShaperSpec spec(double f, double z, double v = 0.05, double p = 1.0) {
  quell::shaping::ShaperSpec s;
  s.mode = {f, z};
  s.vtol = v;
  s.peak = p;
  return s;
}

// A band design (solve_si / solve_fs call) as a case that counts its active-set answers.
template <class Design>
Case counted(Design design, int* fast) {
  return [design, fast] {
    const auto r = design();
    if (r && r->active_set) ++*fast;
    return r.has_value();
  };
}

std::vector<Case> closed_form_cases() {
  std::vector<Case> c;
  for (auto fam : {quell::shaping::Family::kZv, quell::shaping::Family::kZvd,
                   quell::shaping::Family::kZvddd, quell::shaping::Family::kMzv})
    for (double z = 0.0; z < 0.3; z += 0.02)
      c.push_back([=] { return quell::shaping::design(fam, spec(1.0, z)).has_value(); });
  return c;
}

std::vector<Case> ei_cases(int humps, quell::shaping::SolverStart start) {
  std::vector<Case> c;
  for (double z = 0.02; z < 0.2; z += 0.03)
    for (double v : {0.02, 0.05, 0.1})
      c.push_back(
          [=] { return quell::shaping::solve_hump_ei(humps, 1.0, z, v, start).has_value(); });
  return c;
}

std::vector<Case> negative_cases(quell::shaping::NegativeKind kind,
                                 quell::shaping::SolverStart start) {
  std::vector<Case> c;
  for (double p : {1.0, 1.5, 2.0, 3.0, 4.0})
    for (double z : {0.0, 0.05, 0.1, 0.2})
      c.push_back(
          [=] { return quell::shaping::solve_negative(kind, 1.0, z, p, 0.05, start).has_value(); });
  return c;
}

std::vector<Case> two_mode_cases() {
  std::vector<Case> c;
  for (double r : {1.2, 1.5, 2.0, 2.5})
    for (double z : {0.0, 0.05, 0.1})
      c.push_back([=] {
        return quell::shaping::solve_two_mode_direct({1.0, z}, {r, z}, 1).has_value();
      });
  return c;
}

// The SI bench grid: (I, zeta, V) at 1 Hz, 30 designs.
template <class Design>
std::vector<Case> on_si_grid(Design design) {
  std::vector<Case> c;
  for (double I : {0.05, 0.2, 0.3, 0.5, 0.8})
    for (double z : {0.0, 0.05, 0.1})
      for (double v : {0.03, 0.05}) c.push_back([=] { return design(I, z, v); });
  return c;
}

// The SI grid with the given solver; *fast counts the designs the active-set path answered.
std::vector<Case> si_cases(quell::shaping::BandSolver solver, int* fast) {
  return on_si_grid([solver, fast](double I, double z, double v) {
    return counted([=] { return quell::shaping::solve_si(1.0, z, v, I, solver); }, fast)();
  });
}

// The FS grid with the given solver; *fast counts the designs the active-set path answered.
std::vector<Case> fs_cases(quell::shaping::BandSolver solver, int* fast) {
  std::vector<Case> c;
  for (double w : {0.1, 0.3, 0.6})
    for (double z : {0.0, 0.1})
      c.push_back(counted(
          [=] { return quell::shaping::solve_fs(1.0 - w / 2, 1.0 + w / 2, z, 0.05, 9, solver); },
          fast));
  return c;
}

std::vector<Case> ls_cases() {
  std::vector<Case> c;
  for (double w : {0.1, 0.3, 0.6})
    for (std::size_t n : {4, 6, 8})
      c.push_back([=] {
        return quell::shaping::solve_ls(1.0 - w / 2, 1.0 + w / 2, 0.05, n, 1.0, 41).has_value();
      });
  return c;
}

// The ls grid as constrained problems: the exact QP (default) or SLSQP (the baseline).
std::vector<Case> ls_qp_cases(bool slsqp) {
  std::vector<Case> c;
  for (double w : {0.1, 0.3, 0.6})
    for (std::size_t n : {4, 6, 8})
      c.push_back([=] {
        quell::shaping::ConstrainedProblem p;
        p.equalities.impulses = n;
        p.equalities.at_model = quell::shaping::ModelCondition::kNone;
        p.positive = true;
        p.objective = quell::shaping::Objective::kLeastSquares;
        p.force_slsqp = slsqp;
        for (int k = 0; k < 41; ++k) p.samples.push_back({1 - w / 2 + w * k / 40.0, 0.05, 1.0});
        quell::shaping::SquareState start;
        for (std::size_t i = 0; i < n; ++i)
          start.impulses.push_back(
              {static_cast<double>(i) / static_cast<double>(n - 1), 1.0 / static_cast<double>(n)});
        return quell::shaping::solve_constrained(p, 1.0, 0.05, start).has_value();
      });
  return c;
}

// Negative shapers of `kind` (P = 1, zeta 0 and 0.05) with (limited) and without a 50% limit
// at 5, 7, 9 Hz; *fast counts the limited designs the fast path answered (SQP, or the
// active-set loop after it), not SLSQP.
std::vector<Case> negative_limited_cases(quell::shaping::NegativeKind kind, bool limited,
                                         quell::shaping::BandSolver solver, int* fast) {
  std::vector<Case> c;
  for (double f_hi : {5.0, 7.0, 9.0})
    for (double z : {0.0, 0.05})
      c.push_back([=] {
        const std::vector<quell::shaping::ModeLimit> lim{{f_hi, 0.0, 0.5}};
        if (!limited) return quell::shaping::solve_negative(kind, 1.0, z, 1.0, 0.05).has_value();
        const auto r = quell::shaping::solve_negative_limited(kind, 1.0, z, 1.0, 0.05, lim, solver);
        if (r && (r->solver == "sqp" || r->solver == "active-set")) ++*fast;
        return r.has_value();
      });
  return c;
}

// The same limited grid's constrained problems solved by one local solver from one start
// (the unlimited shaper): SQP (solve_min_length_sqp, the fast path's solver) or SLSQP
// (solve_constrained), the solvers compared alone, without the fast path's other starts, its
// settling on the active set, or SLSQP's 14 starts.
std::vector<Case> one_start_cases(bool sqp) {
  namespace qs = quell::shaping;
  std::vector<Case> c;
  for (double f_hi : {5.0, 7.0, 9.0})
    for (double z : {0.0, 0.05})
      c.push_back([=] {
        const auto free = qs::solve_negative(qs::NegativeKind::kEi, 1.0, z, 1.0, 0.05);
        if (!free) return false;
        qs::ConstrainedProblem p;
        p.equalities.impulses = free->sequence.size();
        p.equalities.at_model = qs::ModelCondition::kHump;
        p.equalities.free_zeros = 2;
        p.limits = {{f_hi, 0.0, 0.5}};
        p.peak = 1.0;
        p.zeros_around_mode = true;
        qs::SquareState start;
        start.impulses = free->sequence.impulses();
        start.zero_ratios = free->zero_ratios;
        return sqp ? qs::solve_min_length_sqp(p, 1.0, z, start).has_value()
                   : qs::solve_constrained(p, 1.0, z, start).has_value();
      });
  return c;
}

std::vector<Case> three_mode_cases() {
  std::vector<Case> c;
  for (double r : {1.2, 1.35, 1.5})  // closely spaced: where positive direct solutions exist
    for (double z : {0.0, 0.05})
      c.push_back([=] {
        return quell::shaping::solve_multi_mode_direct({{1.0, z}, {r, z}, {r * r, z}}, 1)
            .has_value();
      });
  return c;
}

void BM_Design_ThreeModeZvdDirect(benchmark::State& s) {
  run_grid(s, three_mode_cases());
}

// "fast_share": the fraction of a grid's `cases` designs the fast path answered (`fast`
// counted them over all iterations).
void set_fast_share(benchmark::State& s, int fast, std::size_t cases) {
  s.counters["fast_share"] = static_cast<double>(fast) /
                             (static_cast<double>(cases) * static_cast<double>(s.iterations()));
}

// Default SI (active-set fast path, SLSQP fallback) and the SLSQP-only baseline on the same
// grid, with the fast path's share.
void si_grid(benchmark::State& s, quell::shaping::BandSolver solver) {
  int fast = 0;
  run_grid(s, si_cases(solver, &fast));
  set_fast_share(s, fast, 30);
}
void BM_Design_Si(benchmark::State& s) {
  si_grid(s, quell::shaping::BandSolver::kFast);
}
void BM_Design_Si_Slsqp(benchmark::State& s) {
  si_grid(s, quell::shaping::BandSolver::kSlsqp);
}
// The same grid by the fast path from its cold starts only (si_fast_active_set: no warm-start
// table, no SLSQP fallback; it answers all 30): the baseline of the table's warm starts.
void BM_Design_Si_ColdStart(benchmark::State& s) {
  int fast = 0;
  run_grid(s, on_si_grid([&fast](double I, double z, double v) {
             const bool ok = quell::shaping::si_fast_active_set(z, v, I).has_value();
             fast += ok ? 1 : 0;
             return ok;
           }));
  set_fast_share(s, fast, 30);
}
// "fast_share": the fraction of the 6 designs the active-set path answered (per iteration).
void fs_grid(benchmark::State& s, quell::shaping::BandSolver solver) {
  int fast = 0;
  run_grid(s, fs_cases(solver, &fast));
  set_fast_share(s, fast, 6);
}
void BM_Design_Fs(benchmark::State& s) {
  fs_grid(s, quell::shaping::BandSolver::kFast);
}
void BM_Design_Fs_Slsqp(benchmark::State& s) {
  fs_grid(s, quell::shaping::BandSolver::kSlsqp);
}
// Off the tuning grid: the fast paths' heuristics were tuned on the grids above, so their
// share is also measured on a wider scan that shares no point with them (a change that helps
// the grid and loses here is tuned to the grid). SI: I = 0.07, 0.14, ..., 1.05 x zeta in
// {0, 0.03, 0.07, 0.12, 0.2} x V in {0.02, 0.04, 0.05, 0.1} (300); FS: widths 0.05-0.7 x
// zeta in {0, 0.05, 0.12} x 5, 9, 15 samples at V = 0.05 (54). "fast_share" as above.
void BM_Design_Si_OffGrid(benchmark::State& s) {
  int fast = 0;
  std::vector<Case> c;
  for (int i = 1; i <= 15; ++i)
    for (double z : {0.0, 0.03, 0.07, 0.12, 0.2})
      for (double v : {0.02, 0.04, 0.05, 0.1})
        c.push_back(counted([=] { return quell::shaping::solve_si(1.0, z, v, 0.07 * i); }, &fast));
  run_grid(s, c);
  set_fast_share(s, fast, c.size());
}
void BM_Design_Fs_OffGrid(benchmark::State& s) {
  int fast = 0;
  std::vector<Case> c;
  for (double w : {0.05, 0.15, 0.25, 0.4, 0.55, 0.7})
    for (double z : {0.0, 0.05, 0.12})
      for (std::size_t n : {5, 9, 15})
        c.push_back(counted(
            [=] { return quell::shaping::solve_fs(1 - w / 2, 1 + w / 2, z, 0.05, n); }, &fast));
  run_grid(s, c);
  set_fast_share(s, fast, c.size());
}
void BM_Design_Ls(benchmark::State& s) {
  run_grid(s, ls_cases());
}
void BM_Ls_Qp(benchmark::State& s) {
  run_grid(s, ls_qp_cases(false));
}
void BM_Ls_Slsqp(benchmark::State& s) {
  run_grid(s, ls_qp_cases(true));
}
void negative_limited_grid(benchmark::State& s, quell::shaping::NegativeKind kind, bool limited,
                           quell::shaping::BandSolver solver) {
  int fast = 0;
  run_grid(s, negative_limited_cases(kind, limited, solver, &fast));
  if (limited) set_fast_share(s, fast, 6);
}
void BM_Design_NegEi_Limited_SqpOneStart(benchmark::State& s) {
  run_grid(s, one_start_cases(true));
}
void BM_Design_NegEi_Limited_SlsqpOneStart(benchmark::State& s) {
  run_grid(s, one_start_cases(false));
}

void BM_Design_ClosedForms(benchmark::State& s) {
  run_grid(s, closed_form_cases());
}
void BM_Design_Ei1_Warm(benchmark::State& s) {
  run_grid(s, ei_cases(1, quell::shaping::SolverStart::kWarm));
}
void BM_Design_Ei1_Cold(benchmark::State& s) {
  run_grid(s, ei_cases(1, quell::shaping::SolverStart::kCold));
}
void BM_Design_Ei3_Warm(benchmark::State& s) {
  run_grid(s, ei_cases(3, quell::shaping::SolverStart::kWarm));
}
void BM_Design_Ei3_Cold(benchmark::State& s) {
  run_grid(s, ei_cases(3, quell::shaping::SolverStart::kCold));
}
void BM_Design_NegEi_Warm(benchmark::State& s) {
  run_grid(s,
           negative_cases(quell::shaping::NegativeKind::kEi, quell::shaping::SolverStart::kWarm));
}
void BM_Design_NegEi_Cold(benchmark::State& s) {
  run_grid(s,
           negative_cases(quell::shaping::NegativeKind::kEi, quell::shaping::SolverStart::kCold));
}
void BM_Design_NegZvd_Warm(benchmark::State& s) {
  run_grid(s,
           negative_cases(quell::shaping::NegativeKind::kZvd, quell::shaping::SolverStart::kWarm));
}
void BM_Design_TwoModeZvdDirect(benchmark::State& s) {
  run_grid(s, two_mode_cases());
}

BENCHMARK(BM_Design_ClosedForms)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_Ei1_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_Ei1_Cold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_Ei3_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_Ei3_Cold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_NegZvd_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_NegEi_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_NegEi_Cold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_TwoModeZvdDirect)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_ThreeModeZvdDirect)->Unit(benchmark::kMillisecond);
// Each case's time is its best over the iterations; three give a stable per-case median.
BENCHMARK(BM_Design_Si)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Design_Si_Slsqp)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Design_Si_ColdStart)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Design_Fs)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Design_Fs_Slsqp)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Design_Si_OffGrid)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Design_Fs_OffGrid)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Design_Ls)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ls_Qp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ls_Slsqp)->Unit(benchmark::kMillisecond);
// The negative grids (negative_limited_grid), one registration each: the EI limited under the
// fast path, SLSQP alone and both (thorough), and unlimited; the same limits on the negative
// ZV and ZVD (3 and 5 impulses, no free zeros) under the fast path and SLSQP alone. Names as
// the ratios below use them (iterations > 0 adds "/iterations:N").
const bool negative_grids = [] {
  using quell::shaping::BandSolver;
  using quell::shaping::NegativeKind;
  struct Grid {
    const char* name;
    NegativeKind kind;
    bool limited;
    BandSolver solver;
    int iterations;  // 0: Google Benchmark's own count
  };
  const Grid grids[] = {
      {"BM_Design_NegEi_Limited", NegativeKind::kEi, true, BandSolver::kFast, 3},
      {"BM_Design_NegEi_Limited_Slsqp", NegativeKind::kEi, true, BandSolver::kSlsqp, 1},
      {"BM_Design_NegEi_Limited_Thorough", NegativeKind::kEi, true, BandSolver::kThorough, 1},
      {"BM_Design_NegEi_Unlimited", NegativeKind::kEi, false, BandSolver::kFast, 0},
      {"BM_Design_NegZv_Limited", NegativeKind::kZv, true, BandSolver::kFast, 3},
      {"BM_Design_NegZv_Limited_Slsqp", NegativeKind::kZv, true, BandSolver::kSlsqp, 1},
      {"BM_Design_NegZvd_Limited", NegativeKind::kZvd, true, BandSolver::kFast, 3},
      {"BM_Design_NegZvd_Limited_Slsqp", NegativeKind::kZvd, true, BandSolver::kSlsqp, 1},
  };
  for (const Grid& g : grids) {
    auto* b = benchmark::RegisterBenchmark(g.name, [g](benchmark::State& s) {
      negative_limited_grid(s, g.kind, g.limited, g.solver);
    });
    b->Unit(benchmark::kMillisecond);
    if (g.iterations > 0) b->Iterations(g.iterations);
  }
  return true;
}();
BENCHMARK(BM_Design_NegEi_Limited_SqpOneStart)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Design_NegEi_Limited_SlsqpOneStart)->Unit(benchmark::kMillisecond);

const bool r1 =
    quell::bench::register_ratio({"BM_Design_Ei1_Warm", "BM_Design_Ei1_Cold",
                                  "damped EI grid: warm start vs continuation from zeta = 0"});
const bool r2 = quell::bench::register_ratio(
    {"BM_Design_Ei3_Warm", "BM_Design_Ei3_Cold", "damped 3-hump EI grid: warm vs cold"});
// Ratios match the full benchmark names, "/iterations:N" included (bench_main.cpp).
const bool r7 = quell::bench::register_ratio(
    {"BM_Design_Si/iterations:3", "BM_Design_Si_Slsqp/iterations:3",
     "SI grid: active-set KKT Newton (SLSQP fallback) vs SLSQP only, same problems"});
const bool r4 = quell::bench::register_ratio(
    {"BM_Design_Si/iterations:3", "BM_Design_Ei1_Warm",
     "SI grid (SLSQP + exchange) vs the damped EI grid (square Newton)"});
const bool r5 = quell::bench::register_ratio(
    {"BM_Design_NegEi_Limited/iterations:3", "BM_Design_NegEi_Unlimited",
     "negative EI with a 50% limit at a high mode vs without (same grid)"});
const bool r8 = quell::bench::register_ratio(
    {"BM_Design_Fs/iterations:3", "BM_Design_Fs_Slsqp/iterations:1",
     "FS grid: active set of samples (SLSQP fallback) vs SLSQP only, same problems"});
const bool r9 = quell::bench::register_ratio(
    {"BM_Design_NegEi_Limited/iterations:3", "BM_Design_NegEi_Limited_Slsqp/iterations:1",
     "limited negative EI: fast path (SQP, SLSQP fallback) vs SLSQP only, same problems"});
const bool r10 = quell::bench::register_ratio(
    {"BM_Design_NegEi_Limited_Thorough/iterations:1", "BM_Design_NegEi_Limited/iterations:3",
     "limited negative EI: both solvers, the shorter kept (--solver thorough) vs the fast path"});
const bool r11 = quell::bench::register_ratio(
    {"BM_Design_Si/iterations:3", "BM_Design_Si_ColdStart/iterations:3",
     "SI grid: the fast path from the warm-start table vs from its cold starts, same problems"});
const bool r12 = quell::bench::register_ratio(
    {"BM_Design_NegEi_Limited_SqpOneStart", "BM_Design_NegEi_Limited_SlsqpOneStart",
     "limited negative EI grid, one start each: SQP (exact Hessian, dense QP) vs SLSQP"});
const bool r13 = quell::bench::register_ratio(
    {"BM_Design_NegZv_Limited/iterations:3", "BM_Design_NegZv_Limited_Slsqp/iterations:1",
     "limited negative ZV: fast path vs SLSQP only, same problems"});
const bool r14 = quell::bench::register_ratio(
    {"BM_Design_NegZvd_Limited/iterations:3", "BM_Design_NegZvd_Limited_Slsqp/iterations:1",
     "limited negative ZVD: fast path vs SLSQP only, same problems"});
const bool r6 = quell::bench::register_ratio(
    {"BM_Ls_Qp", "BM_Ls_Slsqp", "ls grid: exact active-set QP vs SLSQP on the same problems"});
const bool r3 =
    quell::bench::register_ratio({"BM_Design_NegEi_Warm", "BM_Design_NegEi_Cold",
                                  "negative EI grid: table/guess start vs homotopy in P"});

}  // namespace
