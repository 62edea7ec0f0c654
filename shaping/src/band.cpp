#include "quell/shaping/band.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/si_table.hpp"

namespace quell::shaping {

namespace {

double cubic(double a, double b, double c, double d, double z) {
  return a + z * (b + z * (c + z * d));
}

// The undamped shaper with the largest insensitivity for n impulses: ZV (n = 2) or the
// (n - 2)-hump EI. The SI and FS starts are these, stretched to the band.
ImpulseSequence widest(std::size_t n, double frequency_hz, double vtol) {
  if (n == 2) return zv(frequency_hz, 0.0);
  const int humps = static_cast<int>(n) - 2;
  return humps == 1 ? ei_undamped(frequency_hz, vtol)
                    : ei_multi_hump_undamped(frequency_hz, vtol, humps);
}

// The edge of the band around ratio 1 of the undamped sequence s (designed at 1 Hz, so
// frequencies are ratios) on one side (dir -1: low, +1: high), at level vtol (+1e-9, as
// insensitivity()): walked in strides of 0.05 from `from` (1, or a ratio known to lie inside
// the band: the widest shapers' humps touch vtol and the curve leaves the band once, over a
// range far wider than a stride), then Newton on V - vtol (residual_slope) kept inside the
// bracket by bisection.
double widest_edge(const ImpulseSequence& s, double vtol, double dir, double from = 1.0) {
  const double level = vtol + 1e-9;
  auto excess = [&](double r) { return residual_vibration(s, r, 0.0) - level; };
  double in = from != 1.0 && excess(from) <= 0.0 ? from : 1.0, out = in;
  while (true) {
    out = in + 0.05 * dir;
    if (out <= 1e-3) return in;  // does not happen for the widest shapers (bands < 1.6)
    if (excess(out) > 0.0) break;
    in = out;
  }
  double r = 0.5 * (in + out);
  for (int it = 0; it < 60 && std::abs(out - in) > 1e-13; ++it) {
    const double e = excess(r);
    (e <= 0.0 ? in : out) = r;
    const double slope = residual_slope(s, r, 0.0) / r;  // dV/dr
    double next = slope != 0.0 ? r - e / slope : 0.5 * (in + out);
    if (!(std::min(in, out) < next && next < std::max(in, out))) next = 0.5 * (in + out);
    if (std::abs(next - r) < 1e-15) break;
    r = next;
  }
  return r;
}

// The widest undamped n-impulse shapers (n = 2..8, widest()) at level vtol and their bands
// [low, high] (ratios), each computed on first use and kept for one design: the impulse rule,
// the starts and the narrow-band test ask for the same few. Bands by widest_edge (fast: the
// active-set paths; the walk starts at the (n - 1)-impulse band's edge when that is known, the
// bands nest), or by insensitivity()'s walk in strides of 1e-3 (the SLSQP paths' starts; the
// two agree to 1e-12, but SLSQP's answer on degenerate problems moves with its start at that
// level, so those starts stay as they were).
class WidestBands {
 public:
  WidestBands(double vtol, bool fast) : vtol_(vtol), fast_(fast) {}
  [[nodiscard]] double vtol() const { return vtol_; }
  [[nodiscard]] bool fast() const { return fast_; }
  // The shaper designed at 1 Hz (times in s = periods).
  const ImpulseSequence& shaper(std::size_t n) {
    auto& e = at(n);
    if (!e.shaper) e.shaper = widest(n, 1.0, vtol_);
    return *e.shaper;
  }
  const InsensitivityBand& band(std::size_t n) {
    auto& e = at(n);
    if (e.band) return *e.band;
    const ImpulseSequence& s = shaper(n);
    if (fast_ && n == 2) {
      // Undamped ZV: V(r) = |cos(pi r / 2)|, so the edges solve cos(pi r / 2) = level.
      const double low = 2.0 / kPi * std::acos(vtol_ + 1e-9);
      e.band = InsensitivityBand{vtol_, low, 2.0 - low, 2.0 - 2.0 * low};
    } else if (fast_) {
      const Entry* prev = n > 2 ? &entries_[n - 3] : nullptr;
      const bool nested = prev != nullptr && prev->band.has_value();
      const double low = widest_edge(s, vtol_, -1.0, nested ? prev->band->low : 1.0);
      const double high = widest_edge(s, vtol_, 1.0, nested ? prev->band->high : 1.0);
      e.band = InsensitivityBand{vtol_, low, high, high - low};
    } else {
      auto b = insensitivity(s, 1.0, 0.0, vtol_);
      e.band = b ? *b : InsensitivityBand{vtol_, 1.0, 1.0, 0.0};
    }
    return *e.band;
  }

 private:
  struct Entry {
    std::optional<ImpulseSequence> shaper;
    std::optional<InsensitivityBand> band;
  };
  Entry& at(std::size_t n) {
    if (n < 2 || n > 8) throw std::logic_error("WidestBands: n outside 2..8");
    return entries_[n - 2];
  }
  double vtol_;
  bool fast_;
  std::array<Entry, 7> entries_{};
};

// Whether a band of `width` is narrow for n impulses: within a quarter of the way from the
// widest (n - 1)-impulse shaper's width to the n-impulse one's, where the optimum has no
// active hump and the spread start (spread_start) is the nearer one.
bool narrow_band(std::size_t n, double width, WidestBands& bands) {
  if (n <= 2) return false;
  const double w1 = bands.band(n - 1).width, w2 = bands.band(n).width;
  return width < w1 + 0.25 * (w2 - w1);
}

// Fewest impulses whose widest undamped shaper reaches width I at level vtol.
int impulse_rule(double insensitivity, WidestBands& bands) {
  for (std::size_t n = 2; n <= 8; ++n)
    if (bands.band(n).width >= insensitivity) return static_cast<int>(n);
  return 8;
}

// The widest n-impulse shaper for f_m (Hz) with its times scaled so its band covers [lo, hi]
// (ratios to f_m), as short as that allows: a start for the constrained designer.
SquareState stretched_start(std::size_t n, double f_m, double lo, double hi, WidestBands& bands) {
  const InsensitivityBand b = bands.band(n);
  // Times multiplied by s map the band [l, h] to [l / s, h / s]; the shaper at 1 Hz has times
  // in periods, so f_m's times are those divided by f_m.
  double s = b.low / lo;
  if (b.high / s < hi) s = 0.5 * (b.low + b.high) / (0.5 * (lo + hi));
  SquareState st;
  if (bands.fast()) {
    for (const Impulse& i : bands.shaper(n).impulses())
      st.impulses.push_back({i.time_s / f_m * s, i.amplitude});
  } else {  // designed at f_m, as the SLSQP paths always started (see WidestBands)
    const ImpulseSequence base = widest(n, f_m, bands.vtol());
    for (const Impulse& i : base.impulses()) st.impulses.push_back({i.time_s * s, i.amplitude});
  }
  return st;
}

// Starts for n impulses: the widest n-impulse shaper stretched to the band, and (n > 2) the
// widest (n - 1)-impulse shaper stretched, its largest impulse split in two: the better
// start when the band is just beyond what n - 1 impulses reach.
std::vector<SquareState> starts(std::size_t n, double f_m, double lo, double hi,
                                WidestBands& bands) {
  std::vector<SquareState> out{stretched_start(n, f_m, lo, hi, bands)};
  if (n > 2) {
    SquareState s = stretched_start(n - 1, f_m, lo, hi, bands);
    auto big = std::max_element(
        s.impulses.begin(), s.impulses.end(),
        [](const Impulse& a, const Impulse& b) { return a.amplitude < b.amplitude; });
    const double dt = 0.01 * s.impulses.back().time_s;
    Impulse second{big->time_s + dt, 0.5 * big->amplitude};
    big->amplitude *= 0.5;
    if (big != s.impulses.begin()) big->time_s -= dt;
    s.impulses.insert(big + 1, second);
    out.push_back(std::move(s));
  }
  return out;
}

// A sequence from a solved state, without impulses the positivity bound drove to zero.
ImpulseSequence sequence_of(const SquareState& st) {
  std::vector<Impulse> kept;
  for (const Impulse& i : st.impulses)
    if (std::abs(i.amplitude) > 1e-13) kept.push_back(i);
  return ImpulseSequence(std::move(kept));
}

std::vector<VibrationLimit> grid(double lo, double hi, double zeta, double level,
                                 std::size_t count) {
  std::vector<VibrationLimit> out;
  for (std::size_t k = 0; k < count; ++k)
    out.push_back(
        {lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(count - 1), zeta, level});
  return out;
}

ConstrainedProblem band_problem(std::size_t n, std::vector<VibrationLimit> limits) {
  ConstrainedProblem p;
  p.equalities.impulses = n;
  p.equalities.at_model = ModelCondition::kNone;
  p.limits = std::move(limits);
  p.positive = true;
  return p;
}

void check_band(const char* where, double f_lo_hz, double f_hi_hz) {
  require_positive(where, "f_lo_hz", f_lo_hz, "Hz");
  require_positive(where, "f_hi_hz", f_hi_hz, "Hz");
  if (!(f_hi_hz > f_lo_hz))
    fail_input(where, "f_hi_hz = " + format_number(f_hi_hz) +
                          " Hz must be > f_lo_hz = " + format_number(f_lo_hz) + " Hz");
}

// SI for one impulse count: sampled limits, then exchange rounds adding the curve's local
// maxima until the whole band holds.
Expected<BandShaper> si_with(std::size_t n, double f_m, double zeta, double vtol, double lo,
                             double hi, bool long_budget, WidestBands& bands) {
  constexpr double kSlack = 1e-11;
  ConstrainedProblem p = band_problem(n, grid(lo, hi, zeta, vtol, 4 * n + 4));
  const std::size_t base = p.limits.size();
  SquareState state;
  {
    // The first round from every start; the exchange continues from the shortest.
    // A small evaluation budget first; a large one only if no start converged in it
    // (degenerate optima next to the reach of n - 1 impulses).
    std::optional<ConstrainedSolution> first;
    std::string reason;
    for (const int budget : {400, 6000}) {
      if (budget > 400 && !long_budget) break;
      p.max_evaluations = budget;
      for (const SquareState& s : starts(n, f_m, lo, hi, bands)) {
        auto sol = solve_constrained(p, f_m, zeta, s);
        if (!sol) {
          reason = sol.error().reason;
        } else if (!first || sol->objective < first->objective) {
          first = std::move(*sol);
        }
      }
      if (first) break;
    }
    if (!first) return no_solution(std::to_string(n) + " impulses: " + reason);
    state = first->state;
  }
  BandShaper out;
  for (int round = 0; round < 12; ++round) {
    if (round > 0) {
      auto sol = solve_constrained(p, f_m, zeta, state);
      if (!sol) return no_solution(std::to_string(n) + " impulses: " + sol.error().reason);
      state = sol->state;
    }
    const ImpulseSequence seq = sequence_of(state);
    const BandPeak peak = band_peak(seq, zeta, lo * f_m, hi * f_m, 201);
    out.exchange_rounds = round + 1;
    if (peak.residual <= vtol + kSlack) {
      out.sequence = seq;
      out.peak_in_band = peak.residual;
      out.objective = seq.duration_s();
      return out;
    }
    p.limits.resize(base);
    for (const SensitivityPoint& m : peak.maxima)
      if (m.residual > vtol - 1e-4) p.limits.push_back({m.frequency_hz / f_m, zeta, vtol});
  }
  return no_solution(std::to_string(n) + " impulses: the band still exceeds V after 12 rounds");
}

// n impulses 1/n of a damped period apart with amplitudes K^i, K = exp(-2 pi zeta /
// (n sqrt(1 - zeta^2))): V = 0 at f_m with a dip between the band edges, the shape of the
// narrow-band optima (SI, FS) where no hump is active.
SquareState spread_start(std::size_t n, double f_m, double zeta) {
  SquareState st;
  const double period = damped_period_s(f_m, zeta);
  const double k = std::exp(-kTwoPi * zeta / (static_cast<double>(n) * std::sqrt(1 - zeta * zeta)));
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += std::pow(k, static_cast<double>(i));
  for (std::size_t i = 0; i < n; ++i)
    st.impulses.push_back({period * static_cast<double>(i) / static_cast<double>(n),
                           std::pow(k, static_cast<double>(i)) / sum});
  return st;
}

// Positive amplitudes and strictly increasing times: what the active set leaves out.
bool positive_and_ordered(const SquareState& st) {
  for (std::size_t i = 0; i < st.impulses.size(); ++i) {
    if (!(st.impulses[i].amplitude > 0.0)) return false;
    if (i > 0 && !(st.impulses[i].time_s > st.impulses[i - 1].time_s)) return false;
  }
  return true;
}

// First-order check that no further impulse shortens an SI found by the active-set solver:
// an impulse of amplitude a >= 0 added at t in [0, t_n] changes the Lagrangian by
// a p(t), p(t) = mu_gain + sum over level rows mu_j d g_j / d a (edges: g = V^2 / vtol^2 - 1,
// humps: g = V^2 - vtol^2; the humps' slope rows have mu = 0 at an optimum), so the shaper is
// a KKT point for any number of impulses only if p(t) >= 0 on [0, t_n] (p = 0 at its own
// impulses). Checked on 64 times.
bool no_impulse_helps(const ImpulseSequence& seq, const ActiveSetSolution& sol,
                      const std::vector<VibrationLimit>& edges, double f_m, double zeta,
                      double vtol) {
  const double t_n = seq.duration_s();
  std::vector<std::pair<std::complex<double>, double>> rows;  // (vibration vector, weight)
  const std::size_t h = sol.state.hump_ratios.size();
  for (std::size_t j = 0; j < h; ++j)
    rows.push_back({vibration_vector(seq.impulses(), sol.state.hump_ratios[j] * f_m, zeta, t_n),
                    2.0 * sol.multipliers[1 + 2 * j]});
  for (std::size_t e = 0; e < edges.size(); ++e)
    rows.push_back({vibration_vector(seq.impulses(), edges[e].ratio * f_m, zeta, t_n),
                    2.0 * sol.multipliers[1 + 2 * h + e] / (vtol * vtol)});
  std::vector<double> freqs;
  for (std::size_t j = 0; j < h; ++j) freqs.push_back(sol.state.hump_ratios[j] * f_m);
  for (const VibrationLimit& e : edges) freqs.push_back(e.ratio * f_m);
  constexpr int kTimes = 64;
  // The unit impulse's vector at t_i = i t_n / 64 for each row: vibration_vector at t = 0,
  // then times q = (its vector at t_n / 64) / (its vector at 0) per step, since the vector
  // of a unit impulse at t is exp(-zeta w (t_n - t)) exp(i w_d t).
  std::vector<std::complex<double>> d(rows.size()), q(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const Impulse first{0.0, 1.0}, second{t_n / kTimes, 1.0};
    d[r] = vibration_vector(std::span<const Impulse>(&first, 1), freqs[r], zeta, t_n);
    q[r] = vibration_vector(std::span<const Impulse>(&second, 1), freqs[r], zeta, t_n) / d[r];
  }
  for (int i = 0; i <= kTimes; ++i) {
    double p = sol.multipliers[0];
    for (std::size_t r = 0; r < rows.size(); ++r) {
      p += rows[r].second *
           (rows[r].first.real() * d[r].real() + rows[r].first.imag() * d[r].imag());
      d[r] *= q[r];
    }
    if (p < -1e-9) return false;
  }
  return true;
}

// The state without the impulse an active-set solve drove to vanish: one of |amplitude| <=
// 1e-6 (dropped), else the most negative one (its positivity bound binds: A = 0, dropped),
// else one within 1e-9 of the length of its neighbour (the two merged at their
// amplitude-weighted time); times shifted so the first is 0 (the solver restores unity gain).
// Empty when there is none, or when what is left is not positive.
std::optional<SquareState> without_vanishing(const SquareState& st) {
  std::vector<Impulse> im = st.impulses;
  const double span = im.back().time_s;
  bool changed = false;
  for (std::size_t i = 0; i < im.size() && !changed; ++i)
    if (std::abs(im[i].amplitude) <= 1e-6) {
      im.erase(im.begin() + static_cast<std::ptrdiff_t>(i));
      changed = true;
    }
  if (!changed) {
    const auto neg = std::min_element(im.begin(), im.end(), [](const Impulse& a, const Impulse& b) {
      return a.amplitude < b.amplitude;
    });
    if (neg->amplitude < 0.0) {
      im.erase(neg);
      changed = true;
    }
  }
  for (std::size_t i = 1; i < im.size() && !changed; ++i)
    if (im[i].time_s - im[i - 1].time_s <= 1e-9 * span) {
      const double a = im[i - 1].amplitude + im[i].amplitude;
      im[i - 1].time_s =
          (im[i - 1].amplitude * im[i - 1].time_s + im[i].amplitude * im[i].time_s) / a;
      im[i - 1].amplitude = a;
      im.erase(im.begin() + static_cast<std::ptrdiff_t>(i));
      changed = true;
    }
  if (!changed || im.size() < 2) return std::nullopt;
  const double t0 = im.front().time_s;
  for (Impulse& i : im) {
    if (!(i.amplitude > 0.0)) return std::nullopt;
    i.time_s -= t0;
  }
  SquareState out = st;
  out.impulses = std::move(im);
  return out;
}

// The SI fast path for n impulses: KKT Newton (solve_min_length_active) on a guessed active
// set -- unity gain, V = vtol at both band edges, each interior hump at vtol with zero slope
// (report Eqs. 33-34, the hump ratios free) -- from the stretched widest shaper, whose interior
// maxima are the first humps. After each solve the set changes as an active-set method's
// does: the row whose multiplier pulls the wrong way (mu < 0: the hump or edge would rather
// sit below vtol) leaves; a maximum of the curve above vtol that no row holds joins. Empty
// when it does not settle on a verified shaper (positive amplitudes, ordered times, the whole
// band within vtol); the caller then falls back to SLSQP. `given`: the start's humps (a warm
// start's, si_table.hpp) instead of the guess from its curve. `record`: on success, the set
// settled on (at 1 Hz).
std::optional<BandShaper> si_active_from(std::size_t n, double f_m, double zeta, double vtol,
                                         double lo, double hi, SquareState state, bool low_edge,
                                         bool high_edge, const std::vector<double>* given = nullptr,
                                         SiActiveSet* record = nullptr) {
  constexpr double kSlack = 1e-11;
  // The start's humps: a guess (interior local maxima of 41 samples; the solver places them).
  std::vector<double> humps;
  if (given != nullptr) {
    humps = *given;
  } else {
    const std::vector<SensitivityPoint> c =
        sensitivity_curve(sequence_of(state), zeta, lo * f_m, hi * f_m, 41);
    for (std::size_t k = 1; k + 1 < c.size(); ++k)
      if (c[k].residual > c[k - 1].residual && c[k].residual >= c[k + 1].residual)
        humps.push_back(c[k].frequency_hz / f_m);
  }
  // Fewer rows than unknowns: without room for the humps, the edge the start is furthest
  // below leaves.
  if (2 * n - 1 <= 1 + humps.size() + (low_edge ? 1 : 0) + (high_edge ? 1 : 0) && low_edge &&
      high_edge) {
    const ImpulseSequence seq = sequence_of(state);
    (residual_vibration(seq, lo * f_m, zeta) < residual_vibration(seq, hi * f_m, zeta)
         ? low_edge
         : high_edge) = false;
  }
  std::vector<std::vector<double>> seen;  // active sets tried: a repeat is a cycle
  double joined = -1.0;                   // the hump ratio the last round added (-1: none)
  for (int round = 0; round < 8; ++round) {
    std::vector<double> key = humps;
    std::sort(key.begin(), key.end());
    for (double& r : key) r = std::round(r * 1e3);
    key.push_back(low_edge ? 1.0 : 0.0);
    key.push_back(high_edge ? 1.0 : 0.0);
    key.push_back(static_cast<double>(n));
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) return std::nullopt;
    seen.push_back(key);
    ActiveSetProblem p;
    p.equalities.impulses = n;
    p.equalities.at_model = ModelCondition::kNone;
    p.equalities.vtol = vtol;
    p.equalities.free_humps = humps.size();
    if (low_edge) p.at_level.push_back({lo, zeta, vtol});
    if (high_edge) p.at_level.push_back({hi, zeta, vtol});
    // The edges not held are watched: the descent stops where it would take one above vtol,
    // and that edge joins the set (from that point).
    if (!low_edge) p.watch.push_back({lo, zeta, vtol});
    if (!high_edge) p.watch.push_back({hi, zeta, vtol});
    // And the band's quarter points away from the held humps: a descent that lifts the curve
    // above vtol there is on a set without a hump it needs, which joins at that ratio. (Seven
    // points instead of three: 2 more of the 330 scan designs on the fast path, the bench
    // grid's median design 3 % dearer.)
    for (int j = 1; j < 4; ++j) {
      const double r = lo + (hi - lo) * j / 4.0;
      if (std::none_of(humps.begin(), humps.end(),
                       [&](double h) { return std::abs(h - r) < (hi - lo) / 8.0; }))
        p.watch.push_back({r, zeta, vtol});
    }
    // A first set of both edges and one hump is often one edge too many (the hump guessed
    // from the start holds that side): the restore then stalls off the rows, and KKT Newton
    // from there spent 300-2000 evaluations before failing. The next set is tried instead.
    // (Also skipping KKT Newton after a stalled descent here lost 2 of the 300 off-grid
    // designs to SLSQP.)
    p.newton_off_rows =
        given != nullptr || !(round == 0 && low_edge && high_edge && humps.size() == 1);
    // From a warm start KKT Newton at once: the interpolated start is near the KKT point but
    // off the rows, and the restore crawled onto them (I 0.8 / zeta 0 / V 0.05: 78 row
    // evaluations and still off, against 8 for KKT Newton; the bench grid's median design
    // 806k -> 600k instructions with no restore, 650k with 3 steps).
    if (given != nullptr && round == 0) p.restore_steps = 0;
    // As many rows as unknowns is a vertex (solve_active_set: Newton on the rows); the
    // (n - 1)-impulse sets below reach it (two impulses, both edges).
    if (equation_count(p.equalities) + p.at_level.size() > unknown_count(p.equalities))
      return std::nullopt;
    state.zero_ratios.clear();
    state.hump_ratios = humps;
    auto sol = solve_active_set(p, f_m, zeta, state);
    // An impulse the solve drove to vanish (amplitude to 0, slightly negative, or onto its
    // neighbour) marks an optimum of fewer impulses: the band needs n - 1 (the count rule
    // reads undamped bands). The same set is solved again with that impulse gone, so the
    // answer carries no near-zero impulse, and no_impulse_helps still proves that no extra
    // one would shorten it. (12 scan designs that went to SLSQP now settle here, 2 more
    // since a negative amplitude also leaves; 10 fast answers lost an impulse of amplitude
    // <= 5.5e-8, at the same length.)
    if (sol && n > 2) {
      if (auto fewer = without_vanishing(sol->state)) {
        state = std::move(*fewer);
        humps = state.hump_ratios;
        --n;
        joined = -1.0;
        continue;
      }
    }
    if (!sol || !positive_and_ordered(sol->state)) {
      // A hump that joined both edges can leave no shaper of n impulses holding all three
      // at vtol (damped bands: the optimum holds the hump and one edge, the other edge below
      // vtol). The edge nearer the new hump leaves, and the set is solved again from the
      // same point. (26 of the 330 scan designs that went to SLSQP now settle here, each at
      // SLSQP's length.)
      if (joined > 0.0 && low_edge && high_edge) {
        (std::abs(joined - lo) < std::abs(joined - hi) ? low_edge : high_edge) = false;
        joined = -1.0;
        continue;
      }
      return std::nullopt;
    }
    joined = -1.0;
    state = sol->state;
    humps = state.hump_ratios;
    if (sol->blocked >= 0) {
      const double r = p.watch[static_cast<std::size_t>(sol->blocked)].ratio;
      if (r == lo) {
        low_edge = true;
      } else if (r == hi) {
        high_edge = true;
      } else {
        humps.push_back(r);
        joined = r;
      }
      continue;
    }
    // A hump row stands for an interior maximum: one the solver moved out of the band holds
    // the curve at vtol where nothing asks for it (a KKT point longer than the optimum). It
    // leaves, and the edge it crossed joins.
    {
      const auto outside = std::find_if(humps.begin(), humps.end(),
                                        [lo, hi](double r) { return !(r > lo && r < hi); });
      if (outside != humps.end()) {
        (*outside <= lo ? low_edge : high_edge) = true;
        humps.erase(outside);
        continue;
      }
    }
    // Rows: unity gain, (level, slope) per hump, then the edges.
    double worst = -1e-9;
    int drop = -1;  // hump index, or humps.size() + edge position
    for (std::size_t j = 0; j < humps.size(); ++j)
      if (sol->multipliers[1 + 2 * j] < worst) {
        worst = sol->multipliers[1 + 2 * j];
        drop = static_cast<int>(j);
      }
    for (std::size_t e = 0; e < p.at_level.size(); ++e)
      if (sol->multipliers[1 + 2 * humps.size() + e] < worst) {
        worst = sol->multipliers[1 + 2 * humps.size() + e];
        drop = static_cast<int>(humps.size() + e);
      }
    if (drop >= 0) {
      const auto d = static_cast<std::size_t>(drop);
      if (d < humps.size()) {
        humps.erase(humps.begin() + drop);
      } else if (p.at_level[d - humps.size()].ratio == lo) {
        low_edge = false;
      } else {
        high_edge = false;
      }
      continue;
    }
    const ImpulseSequence seq = sequence_of(state);
    // The band proven within vtol (band_bound: Taylor bounds, not samples); when it is not,
    // the sampled curve's maxima above vtol join the set (a curve within vtol at every sample
    // but not proven is left to SLSQP).
    const BandBound proof = band_bound(seq, zeta, lo * f_m, hi * f_m, vtol + kSlack);
    if (proof.holds) {
      if (!no_impulse_helps(seq, *sol, p.at_level, f_m, zeta, vtol)) return std::nullopt;
      BandShaper out;
      out.sequence = seq;
      out.peak_in_band = proof.peak;
      out.objective = seq.duration_s();
      out.exchange_rounds = round + 1;
      out.active_set = true;
      if (record != nullptr) {
        record->impulses = state.impulses;
        for (Impulse& i : record->impulses) i.time_s *= f_m;
        record->humps = humps;
        std::sort(record->humps.begin(), record->humps.end());
        record->low_edge = low_edge;
        record->high_edge = high_edge;
      }
      return out;
    }
    const BandPeak peak = band_peak(seq, zeta, lo * f_m, hi * f_m, 201);
    if (peak.residual <= vtol + kSlack) return std::nullopt;
    bool added = false;
    for (const SensitivityPoint& m : peak.maxima) {
      if (!(m.residual > vtol + kSlack)) continue;
      const double r = m.frequency_hz / f_m;
      if (r <= lo + 1e-6) {
        added = added || !low_edge;
        low_edge = true;
      } else if (r >= hi - 1e-6) {
        added = added || !high_edge;
        high_edge = true;
      } else if (std::none_of(humps.begin(), humps.end(),
                              [r](double h) { return std::abs(h - r) < 1e-4; })) {
        humps.push_back(r);
        joined = r;
        added = true;
      }
    }
    if (!added) return std::nullopt;
  }
  return std::nullopt;
}

// si_active_from the stretched widest shaper, first with the edges its curve reaches
// (>= 0.9 vtol; both when neither), then with the other edge sets; narrow bands start from
// evenly spaced impulses first. (The SLSQP path's second start, the (n - 1)-impulse shaper
// with an impulse split, rescued none of the bench grid's failures and only made them
// dearer.) Each failed attempt costs a KKT Newton run (0.1-1 ms), far less than SLSQP.
std::optional<BandShaper> si_active(std::size_t n, double f_m, double zeta, double vtol, double lo,
                                    double hi, WidestBands& bands, SiActiveSet* record) {
  // Narrow bands (narrow_band) try the spread start first, the shape of the optimum when no
  // hump is active, which the stretched widest shaper (built around humps) is far from; other
  // bands try it last.
  const SquareState equal = spread_start(n, f_m, zeta);
  const bool narrow = narrow_band(n, hi - lo, bands);
  const SquareState st = stretched_start(n, f_m, lo, hi, bands);
  const ImpulseSequence start = sequence_of(st);
  bool low = residual_vibration(start, lo * f_m, zeta) >= 0.9 * vtol;
  bool high = residual_vibration(start, hi * f_m, zeta) >= 0.9 * vtol;
  if (!low && !high) low = high = true;
  struct Attempt {
    const SquareState* start;
    bool low, high;
  };
  std::vector<Attempt> attempts;
  if (narrow) attempts.push_back({&equal, true, true});
  attempts.push_back({&st, low, high});
  // The other edge sets from the same start: a hump guessed from the start can make the edge
  // it pulls below vtol look active (I = 0.2, V = 0.03: the high edge is not).
  for (const auto& [l, h] : {std::pair{true, true}, std::pair{true, false}, std::pair{false, true}})
    if (l != low || h != high) attempts.push_back({&st, l, h});
  if (!narrow) attempts.push_back({&equal, true, true});
  for (const Attempt& a : attempts)
    if (auto r =
            si_active_from(n, f_m, zeta, vtol, lo, hi, *a.start, a.low, a.high, nullptr, record))
      return r;
  return std::nullopt;
}

// The FS fast path for n impulses from `state`: the samples are finitely many constraints, so
// an active set of them (V = vtol, held as equations with unity gain) fixes the optimum; with
// as many rows as unknowns it is a vertex (solve_active_set). First rows: the two band edges
// and (`humps`) the local maxima of the start's sampled curve that reach vtol / 2 (the largest
// when they are too many). Then as an active-set method: the row with a negative multiplier
// (that sample would rather sit below vtol) leaves, the most violated sample joins, until every
// sample holds (<= vtol + 1e-11) with positive amplitudes, ordered times, every multiplier
// >= 0 and no extra impulse that would shorten it (no_impulse_helps, the samples as edge
// rows). Empty when it does not settle so (a repeated set, a failed solve, more rows than
// unknowns); the caller then falls back to SLSQP.
std::optional<BandShaper> fs_active_from(std::size_t n, double f_m, double zeta, double vtol,
                                         const std::vector<VibrationLimit>& samples,
                                         SquareState state, bool humps, bool* had_humps) {
  constexpr double kSlack = 1e-11;
  std::vector<double> v(samples.size());
  auto curve = [&](const ImpulseSequence& seq) {
    for (std::size_t k = 0; k < samples.size(); ++k)
      v[k] = residual_vibration(seq, samples[k].ratio * f_m, zeta);
  };
  curve(sequence_of(state));
  std::size_t cap = 2 * n - 2;  // sample rows beside unity gain: at most unknowns - 1
  std::vector<std::size_t> active{0, v.size() - 1};  // the band edges, and the humps
  for (std::size_t k = 1; k + 1 < v.size() && humps; ++k)
    if (v[k] >= 0.5 * vtol && v[k] >= v[k - 1] && v[k] >= v[k + 1]) active.push_back(k);
  if (had_humps != nullptr) *had_humps = active.size() > 2;
  if (active.size() > cap) {
    std::sort(active.begin(), active.end(),
              [&](std::size_t a, std::size_t b) { return v[a] > v[b]; });
    active.resize(cap);
  }
  std::vector<std::vector<std::size_t>> seen;  // active sets tried: a repeat is a cycle
  for (int round = 0; round < 16; ++round) {
    std::sort(active.begin(), active.end());
    std::vector<std::size_t> key = active;
    key.push_back(n);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) return std::nullopt;
    seen.push_back(key);
    ActiveSetProblem p;
    p.equalities.impulses = n;
    p.equalities.at_model = ModelCondition::kNone;
    for (const std::size_t k : active) p.at_level.push_back(samples[k]);
    p.max_iterations = 20;
    // Eight restore steps, then KKT Newton: the bench grid's median design (width 0.1,
    // undamped) spent 127 row evaluations in a 20-step restore that stalled at |g| 0.44, then
    // 18 in KKT Newton. Over the 54 off-grid designs, the 6 of the grid and 150 random ones,
    // 7 to 20 steps give the same lengths and fast answers (8: one more); 5 or fewer lose up
    // to 54 fast answers. Grid median 890k -> 647k instructions (7: 756k, 9: 688k).
    p.restore_steps = 8;
    auto sol = solve_active_set(p, f_m, zeta, state);
    // A vanishing impulse leaves, as in si_active_from (4 of the 54 scan designs that went
    // to SLSQP settle here, at SLSQP's length).
    if (sol && n > 2) {
      if (auto fewer = without_vanishing(sol->state)) {
        state = std::move(*fewer);
        --n;
        cap = 2 * n - 2;
        if (active.size() > cap) return std::nullopt;
        continue;
      }
    }
    if (!sol || !positive_and_ordered(sol->state)) return std::nullopt;
    state = sol->state;
    // Rows: unity gain, then the active samples.
    double worst = -1e-9;
    std::size_t drop = active.size();
    for (std::size_t j = 0; j < active.size(); ++j)
      if (sol->multipliers[1 + j] < worst) {
        worst = sol->multipliers[1 + j];
        drop = j;
      }
    if (drop < active.size()) {
      active.erase(active.begin() + static_cast<std::ptrdiff_t>(drop));
      continue;
    }
    const ImpulseSequence seq = sequence_of(state);
    curve(seq);
    std::size_t add = v.size();
    for (std::size_t k = 0; k < v.size(); ++k)
      if (v[k] > vtol + kSlack && (add == v.size() || v[k] > v[add])) add = k;
    if (add == v.size()) {
      if (!no_impulse_helps(seq, *sol, p.at_level, f_m, zeta, vtol)) return std::nullopt;
      BandShaper out;
      out.sequence = seq;
      out.peak_in_band = *std::max_element(v.begin(), v.end());
      out.objective = seq.duration_s();
      out.exchange_rounds = round + 1;
      out.active_set = true;
      return out;
    }
    if (active.size() >= cap) return std::nullopt;
    active.push_back(add);
  }
  return std::nullopt;
}

// fs_active_from each of the SLSQP path's starts for n impulses (starts()) and the spread
// start, first with the edges and the start's humps as the first rows, then (when the start
// had humps) with the edges only; the first that settles wins.
std::optional<BandShaper> fs_active(std::size_t n, double f_m, double zeta, double vtol,
                                    const std::vector<VibrationLimit>& samples,
                                    WidestBands& bands) {
  const double lo = samples.front().ratio, hi = samples.back().ratio;
  std::vector<SquareState> from = starts(n, f_m, lo, hi, bands);
  // Narrow bands (narrow_band, as in si_active) start from the spread impulses first, others
  // last.
  from.insert(narrow_band(n, hi - lo, bands) ? from.begin() : from.end(),
              spread_start(n, f_m, zeta));
  for (const SquareState& s : from) {
    bool had_humps = false;
    if (auto r = fs_active_from(n, f_m, zeta, vtol, samples, s, true, &had_humps)) return r;
    if (!had_humps) continue;  // the edges-only set was that one
    if (auto r = fs_active_from(n, f_m, zeta, vtol, samples, s, false, nullptr)) return r;
  }
  return std::nullopt;
}

}  // namespace

int si_tree_humps(double insensitivity, double zeta) {
  if (insensitivity < cubic(0.2218, 0.3143, 0.1819, 0.4934, zeta)) return 0;
  if (insensitivity < cubic(0.5916, 0.7647, 0.60, 0.3708, zeta)) return 1;
  if (insensitivity < cubic(0.8737, 1.0616, -0.2847, 3.2461, zeta)) return 2;
  return 3;
}

int si_tree_impulses(double insensitivity, double zeta) {
  if (insensitivity < cubic(0.06363, 0.01044, 0.07064, 0.40815, zeta)) return 2;
  if (insensitivity < cubic(0.3991, 0.6313, 0.3559, 2.3052, zeta)) return 3;
  return 4;
}

std::optional<ImpulseSequence> si_fit(double frequency_hz, double zeta, double vtol,
                                      double insensitivity) {
  constexpr const char* kWhere = "shaping::si_fit";
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  require_in_range(kWhere, "insensitivity", insensitivity, 0.0, false, 1.5, true);
  if (vtol != 0.05 || si_tree_impulses(insensitivity, zeta) != 2) return std::nullopt;
  const double I = insensitivity;
  const double a1 = cubic(0.5, 0.7623, -0.0320, -0.2550, zeta);
  const double t2 = cubic(0.4839 + 0.2522 * I, -0.0253 - 0.0066 * I, -0.02519 + 0.03407 * I,
                          -0.09932 - 0.0665 * I, zeta);
  return ImpulseSequence({{0.0, a1}, {t2 * damped_period_s(frequency_hz, zeta), 1.0 - a1}});
}

const char* band_solver_name(BandSolver solver) {
  return solver == BandSolver::kFast ? "fast" : solver == BandSolver::kSlsqp ? "slsqp" : "thorough";
}

BandSolver parse_band_solver(std::string_view name) {
  for (const BandSolver s : {BandSolver::kFast, BandSolver::kSlsqp, BandSolver::kThorough})
    if (name == band_solver_name(s)) return s;
  fail_input("shaping::parse_band_solver",
             "solver = '" + std::string(name) + "' is not one of fast, slsqp, thorough");
}

namespace {

// The SI checks of solve_si and the si_table.hpp entries.
void check_si(const char* where, double zeta, double vtol, double insensitivity) {
  require_damping(where, "zeta", zeta);
  require_in_range(where, "vtol", vtol, 0.0, false, 0.25, true);
  require_in_range(where, "insensitivity", insensitivity, 0.0, false, 1.5, true);
}

// The SI band [lo, hi] as ratios to f_m: (1 -+ I / 2), the report's convention.
std::pair<double, double> si_band(double insensitivity) {
  return {1.0 - insensitivity / 2, 1.0 + insensitivity / 2};
}

// The first impulse count tried: the report's tree (Eq. 32), which holds for V = 0.05 and
// gives 4 for every I beyond three impulses; the EI-count rule extends it (and is the rule
// for other V).
int si_first_count(double insensitivity, double zeta, double vtol, WidestBands& bands) {
  const int tree = si_tree_impulses(insensitivity, zeta);
  return vtol == 0.05 && tree < 4 ? tree : impulse_rule(insensitivity, bands);
}

// The SI fast path from its cold starts: the first impulse count of the SLSQP path, then one
// fewer. The count rule reads the widest undamped multi-hump EI, and the optimum of wide or
// damped bands often has one impulse less (SLSQP's answers there carry an impulse of zero
// amplitude, or two at one time); from the rule's count the active-set descent finds no set
// that settles (20 of the 330 scan designs, the bench grid's last SLSQP one among them).
// Instead of also trying one more impulse, the multipliers show that none would help
// (no_impulse_helps), which also holds an answer with fewer impulses to the optimum of any
// count.
std::optional<BandShaper> si_fast_cold(double f_m, double zeta, double vtol, double lo, double hi,
                                       int first, WidestBands& bands, SiActiveSet* record) {
  for (int n = first; n >= std::max(2, first - 1); --n)
    if (auto r = si_active(static_cast<std::size_t>(n), f_m, zeta, vtol, lo, hi, bands, record))
      return r;
  return std::nullopt;
}

// The SI fast path from a settled set (si_table.hpp: impulses at 1 Hz) for f_m: the same
// active-set solve and checks as from the cold starts, KKT Newton at once (the start is near
// the KKT point, off the rows).
std::optional<BandShaper> si_from_set(const SiActiveSet& w, double f_m, double zeta, double vtol,
                                      double lo, double hi, SiActiveSet* record) {
  SquareState st;
  st.impulses = w.impulses;
  for (Impulse& i : st.impulses) i.time_s /= f_m;
  const std::size_t n = st.impulses.size();
  return si_active_from(n, f_m, zeta, vtol, lo, hi, std::move(st), w.low_edge, w.high_edge,
                        &w.humps, record);
}

// The SI fast path from the table's warm starts (si_table.hpp), when the table has some here:
// from the start of the heaviest set among the cell's corners, then from the next set's (a
// cell the set changes across: the bench grid's I 0.05 / V 0.03 designs lie between a two-
// and a three-impulse node, the heavier one the two-impulse).
std::optional<BandShaper> si_fast_warm(double f_m, double zeta, double vtol, double insensitivity,
                                       double lo, double hi) {
  const std::vector<SiActiveSet> starts = si_table_starts(zeta, vtol, insensitivity);
  for (std::size_t k = 0; k < std::min<std::size_t>(starts.size(), 2); ++k)
    if (auto r = si_from_set(starts[k], f_m, zeta, vtol, lo, hi, nullptr)) {
      r->warm_start = true;
      return r;
    }
  return std::nullopt;
}

}  // namespace

int si_first_impulses(double insensitivity, double zeta, double vtol) {
  check_si("shaping::si_first_impulses", zeta, vtol, insensitivity);
  WidestBands bands(vtol, true);
  return si_first_count(insensitivity, zeta, vtol, bands);
}

std::optional<SiActiveSet> si_fast_active_set(double zeta, double vtol, double insensitivity) {
  check_si("shaping::si_fast_active_set", zeta, vtol, insensitivity);
  WidestBands bands(vtol, true);
  const int first = si_first_count(insensitivity, zeta, vtol, bands);
  SiActiveSet record;
  const auto [lo, hi] = si_band(insensitivity);
  if (!si_fast_cold(1.0, zeta, vtol, lo, hi, first, bands, &record)) return std::nullopt;
  return record;
}

std::optional<SiActiveSet> si_fast_active_set_from(const SiActiveSet& start, double zeta,
                                                   double vtol, double insensitivity) {
  constexpr const char* kWhere = "shaping::si_fast_active_set_from";
  check_si(kWhere, zeta, vtol, insensitivity);
  if (start.impulses.size() < 2 || start.impulses.size() > 8)
    fail_input(kWhere, "start.impulses has " + std::to_string(start.impulses.size()) +
                           " impulses; a start needs 2..8");
  SiActiveSet record;
  const auto [lo, hi] = si_band(insensitivity);
  if (!si_from_set(start, 1.0, zeta, vtol, lo, hi, &record)) return std::nullopt;
  return record;
}

Expected<BandShaper> solve_si(double frequency_hz, double zeta, double vtol, double insensitivity,
                              BandSolver solver) {
  constexpr const char* kWhere = "shaping::solve_si";
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  check_si(kWhere, zeta, vtol, insensitivity);
  const auto [lo, hi] = si_band(insensitivity);
  WidestBands bands(vtol, true), slsqp_bands(vtol, false);
  std::optional<BandShaper> best;
  std::string reasons;
  // The table's warm start first: it needs no impulse count (the count rule's widest bands
  // cost a fifth of the bench grid's median design at V != 0.05, 115k instructions).
  if (solver != BandSolver::kSlsqp)
    best = si_fast_warm(frequency_hz, zeta, vtol, insensitivity, lo, hi);
  // Else from the cold starts at the first count; when neither finds a verified shaper the
  // whole design goes to SLSQP.
  int first = 0;
  if (!best || solver == BandSolver::kThorough)
    first = si_first_count(insensitivity, zeta, vtol, bands);
  if (solver != BandSolver::kSlsqp && !best)
    best = si_fast_cold(frequency_hz, zeta, vtol, lo, hi, first, bands, nullptr);
  const bool slsqp = !best || solver == BandSolver::kThorough;
  std::optional<BandShaper> found;  // SLSQP's
  for (int n = first; n <= 8 && slsqp; ++n) {
    // The extra impulse after a success is a cheap try (small budget): its optimum is often
    // the n-impulse one with an impulse vanishing, where SLSQP converges slowly.
    auto r =
        si_with(static_cast<std::size_t>(n), frequency_hz, zeta, vtol, lo, hi, !found, slsqp_bands);
    if (r) {
      if (!found || r->objective < found->objective - 1e-12) found = std::move(*r);
      if (n >= first + 1) break;  // one more impulse than the first success is tried
    } else {
      reasons += (reasons.empty() ? "" : "; ") + r.error().reason;
    }
  }
  if (found && (!best || found->objective < best->objective - 1e-12)) best = std::move(found);
  if (!best)
    return no_solution("si: no shaper with up to 8 impulses keeps V <= " + format_number(vtol) +
                       " on a band of width " + format_number(insensitivity) + " (" + reasons +
                       ")");
  best->band_low_hz = lo * frequency_hz;
  best->band_high_hz = hi * frequency_hz;
  return std::move(*best);
}

Expected<BandShaper> solve_si_widest(double frequency_hz, double zeta, double vtol,
                                     double max_length_s, BandSolver solver) {
  constexpr const char* kWhere = "shaping::solve_si_widest";
  require_positive(kWhere, "frequency_hz", frequency_hz, "Hz");
  require_damping(kWhere, "zeta", zeta);
  require_in_range(kWhere, "vtol", vtol, 0.0, false, 0.25, true);
  require_positive(kWhere, "max_length_s", max_length_s, "s");
  constexpr double kNarrowest = 1e-3, kWidest = 1.5, kTolerance = 1e-5;
  // A design at I that fits the length; a solver failure at I (degenerate optimum next to
  // the reach of fewer impulses) is retried a little narrower before counting as too long.
  auto fits = [&](double I) -> std::optional<BandShaper> {
    for (const double d : {0.0, -2e-6, -5e-6}) {
      auto r = solve_si(frequency_hz, zeta, vtol, I + d, solver);
      if (r) {
        if (r->sequence.duration_s() <= max_length_s) return std::move(*r);
        return std::nullopt;
      }
    }
    return std::nullopt;
  };
  auto best = fits(kNarrowest);
  if (!best) {
    auto narrow = solve_si(frequency_hz, zeta, vtol, kNarrowest, solver);
    return no_solution("si: even the narrowest band (I = " + format_number(kNarrowest) +
                       ") needs " +
                       (narrow ? format_number(narrow->sequence.duration_s()) + " s"
                               : std::string("a shaper the solver did not find")) +
                       ", longer than max_length_s = " + format_number(max_length_s) + " s");
  }
  if (auto widest = fits(kWidest)) return std::move(*widest);
  double lo = kNarrowest, hi = kWidest;
  while (hi - lo > kTolerance) {
    const double mid = 0.5 * (lo + hi);
    if (auto r = fits(mid)) {
      best = std::move(r);
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::move(*best);
}

Expected<BandShaper> solve_fs(double f_lo_hz, double f_hi_hz, double zeta, double vtol,
                              std::size_t samples, BandSolver solver) {
  constexpr const char* kWhere = "shaping::solve_fs";
  check_band(kWhere, f_lo_hz, f_hi_hz);
  require_damping(kWhere, "zeta", zeta);
  require_in_range(kWhere, "vtol", vtol, 0.0, false, 1.0, false);
  require_count_at_least(kWhere, "samples", samples, 2);
  const double f_m = 0.5 * (f_lo_hz + f_hi_hz);
  const double lo = f_lo_hz / f_m, hi = f_hi_hz / f_m;
  WidestBands bands(vtol, true), slsqp_bands(vtol, false);
  const int first = impulse_rule(hi - lo, bands);
  std::optional<BandShaper> best;
  std::string reasons;
  if (solver != BandSolver::kSlsqp) {
    // The active-set path at the rule's impulse count; instead of also trying one impulse
    // fewer and one more, the multipliers show that no extra impulse would help
    // (no_impulse_helps). When it finds nothing verified the whole design goes to SLSQP.
    if (auto r = fs_active(static_cast<std::size_t>(first), f_m, zeta, vtol,
                           grid(lo, hi, zeta, vtol, samples), bands)) {
      best = std::move(*r);
    }
  }
  const bool slsqp = !best || solver == BandSolver::kThorough;
  for (int n = std::max(2, first - 1); n <= std::min(8, first + 1) && slsqp; ++n) {
    const ConstrainedProblem p =
        band_problem(static_cast<std::size_t>(n), grid(lo, hi, zeta, vtol, samples));
    std::optional<ConstrainedSolution> found;
    for (const SquareState& s : starts(static_cast<std::size_t>(n), f_m, lo, hi, slsqp_bands)) {
      auto one = solve_constrained(p, f_m, zeta, s);
      if (one && (!found || one->objective < found->objective)) found = std::move(*one);
    }
    auto sol = found ? Expected<ConstrainedSolution>(std::move(*found))
                     : no_solution("no start reached a point meeting every sample");
    if (!sol) {
      reasons +=
          (reasons.empty() ? "" : "; ") + std::to_string(n) + " impulses: " + sol.error().reason;
      continue;
    }
    BandShaper b;
    b.sequence = sequence_of(sol->state);
    b.objective = b.sequence.duration_s();
    for (const VibrationLimit& l : p.limits)
      b.peak_in_band =
          std::max(b.peak_in_band, residual_vibration(b.sequence, l.ratio * f_m, zeta));
    if (!best || b.objective < best->objective - 1e-12) best = std::move(b);
  }
  if (!best) return no_solution("fs: " + reasons);
  best->band_low_hz = f_lo_hz;
  best->band_high_hz = f_hi_hz;
  return std::move(*best);
}

Expected<BandShaper> solve_ls(double f_lo_hz, double f_hi_hz, double zeta, std::size_t impulses,
                              double duration_s, std::size_t samples) {
  constexpr const char* kWhere = "shaping::solve_ls";
  check_band(kWhere, f_lo_hz, f_hi_hz);
  require_damping(kWhere, "zeta", zeta);
  require_count_at_least(kWhere, "impulses", impulses, 2);
  require_positive(kWhere, "duration_s", duration_s, "s");
  require_count_at_least(kWhere, "samples", samples, 2);
  const double f_m = 0.5 * (f_lo_hz + f_hi_hz);
  ConstrainedProblem p = band_problem(impulses, {});
  p.objective = Objective::kLeastSquares;
  p.samples = grid(f_lo_hz / f_m, f_hi_hz / f_m, zeta, 1.0, samples);
  SquareState start;
  for (std::size_t i = 0; i < impulses; ++i)
    start.impulses.push_back(
        {duration_s * static_cast<double>(i) / static_cast<double>(impulses - 1),
         1.0 / static_cast<double>(impulses)});
  auto sol = solve_constrained(p, f_m, zeta, start);
  if (!sol) return no_solution("ls: " + sol.error().reason);
  BandShaper b;
  b.sequence = sequence_of(sol->state);
  b.objective = sol->objective;
  b.band_low_hz = f_lo_hz;
  b.band_high_hz = f_hi_hz;
  for (const VibrationLimit& l : p.samples)
    b.peak_in_band = std::max(b.peak_in_band, residual_vibration(b.sequence, l.ratio * f_m, zeta));
  return b;
}

}  // namespace quell::shaping
