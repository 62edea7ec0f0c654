#include "quell/shaping/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "quell/core/search.hpp"
#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

void validate_mode(const char* where, double frequency_hz, double zeta) {
  require_positive(where, "frequency_hz", frequency_hz, "Hz");
  require_damping(where, "zeta", zeta);
}

// |v| as sqrt(Re^2 + Im^2): the vibration sums are O(1) (|v| <= sum |A_i|), so hypot's
// overflow guard (std::abs of a complex) buys nothing and cost as much as a short sum.
double magnitude(std::complex<double> v) {
  return std::sqrt(std::norm(v));
}

// exp(-zeta w t_n) |sum A_i exp(zeta w t_i) exp(i w_d t_i)| for w in rad/s.
double unnormalised_residual(const ImpulseSequence& seq, double w, double zeta) {
  return magnitude(vibration_vector(seq.impulses(), w / kTwoPi, zeta, seq.last_time_s()));
}

}  // namespace

std::complex<double> vibration_vector(std::span<const Impulse> impulses, double frequency_hz,
                                      double zeta, double t_ref_s) {
  // The exponent is referred to t_ref so that it never overflows for long sequences or high
  // damping (every t_i <= t_ref in use).
  const double w = rad_per_s(frequency_hz);
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  double c = 0.0;
  double s = 0.0;
  for (const Impulse& imp : impulses) {
    const double decay = std::exp(-zeta * w * (t_ref_s - imp.time_s));
    c += imp.amplitude * decay * std::cos(wd * imp.time_s);
    s += imp.amplitude * decay * std::sin(wd * imp.time_s);
  }
  return {c, s};
}

double residual_vibration(const ImpulseSequence& seq, double frequency_hz, double zeta) {
  validate_mode("shaping::residual_vibration", frequency_hz, zeta);
  return unnormalised_residual(seq, rad_per_s(frequency_hz), zeta) / std::abs(seq.gain());
}

double residual_slope(const ImpulseSequence& seq, double frequency_hz, double zeta) {
  validate_mode("shaping::residual_slope", frequency_hz, zeta);
  const double w = rad_per_s(frequency_hz);
  const double q = std::sqrt(1.0 - zeta * zeta);
  const double tn = seq.last_time_s();
  double c = 0, s = 0, dc = 0, ds = 0;
  for (const Impulse& imp : seq.impulses()) {
    const double e = imp.amplitude * std::exp(-zeta * w * (tn - imp.time_s));
    const double cs = std::cos(w * q * imp.time_s), sn = std::sin(w * q * imp.time_s);
    c += e * cs;
    s += e * sn;
    dc += e * (-zeta * (tn - imp.time_s) * cs - q * imp.time_s * sn);
    ds += e * (-zeta * (tn - imp.time_s) * sn + q * imp.time_s * cs);
  }
  const double mag = magnitude({c, s});
  if (mag == 0.0) return 0.0;
  return w * (c * dc + s * ds) / (mag * std::abs(seq.gain()));
}

double vibration_derivative(const ImpulseSequence& seq, double frequency_hz, double zeta,
                            int order) {
  validate_mode("shaping::vibration_derivative", frequency_hz, zeta);
  if (order < 1 || order > 8)
    fail_input("shaping::vibration_derivative",
               "order = " + std::to_string(order) + " must be in [1, 8]");
  const double w = rad_per_s(frequency_hz), q = std::sqrt(1.0 - zeta * zeta);
  const double tn = seq.last_time_s();
  if (tn == 0.0) return 0.0;
  double c = 0, s = 0, norm = 0;
  for (const Impulse& imp : seq.impulses()) {
    const double x =
        imp.amplitude * std::pow(imp.time_s / tn, order) * std::exp(-zeta * w * (tn - imp.time_s));
    c += x * std::cos(w * q * imp.time_s);
    s += x * std::sin(w * q * imp.time_s);
    norm += std::abs(imp.amplitude);
  }
  return std::hypot(c, s) / norm;
}

void residual_vibration(const ImpulseSequence& seq, const double* frequency_hz, std::size_t count,
                        double zeta, double* residual_out) {
  require_damping("shaping::residual_vibration", "zeta", zeta);
  const double g = std::abs(seq.gain());
  for (std::size_t k = 0; k < count; ++k) {
    require_positive("shaping::residual_vibration", "frequency_hz", frequency_hz[k], "Hz");
    residual_out[k] = unnormalised_residual(seq, rad_per_s(frequency_hz[k]), zeta) / g;
  }
}

void residual_vibration_grid(const ImpulseSequence& seq, double f_lo_hz, double f_hi_hz,
                             std::size_t count, double zeta, double* residual_out) {
  constexpr const char* kWhere = "shaping::residual_vibration_grid";
  // Validates the band and count the same way as every curve.
  (void)curve_frequencies(kWhere, f_lo_hz, f_hi_hz, 2);
  require_count_at_least(kWhere, "count", count, 2);
  require_damping(kWhere, "zeta", zeta);
  const std::span<const Impulse> imps = seq.impulses();
  const double tn = seq.last_time_s();
  const double g = std::abs(seq.gain());
  const double q = std::sqrt(1.0 - zeta * zeta);
  const double dw = rad_per_s((f_hi_hz - f_lo_hz) / static_cast<double>(count - 1));
  // term_i(w) = A_i exp(-zeta w (t_n - t_i)) exp(i q w t_i): geometric in w on the grid.
  std::vector<std::complex<double>> term(imps.size()), step(imps.size());
  for (std::size_t i = 0; i < imps.size(); ++i)
    step[i] =
        std::exp(std::complex<double>(-zeta * dw * (tn - imps[i].time_s), q * dw * imps[i].time_s));
  constexpr std::size_t kAnchor = 32;
  for (std::size_t k = 0; k < count; ++k) {
    if (k % kAnchor == 0) {
      const double w = rad_per_s(f_lo_hz + (f_hi_hz - f_lo_hz) * static_cast<double>(k) /
                                               static_cast<double>(count - 1));
      for (std::size_t i = 0; i < imps.size(); ++i)
        term[i] =
            imps[i].amplitude * std::exp(std::complex<double>(-zeta * w * (tn - imps[i].time_s),
                                                              q * w * imps[i].time_s));
    }
    std::complex<double> sum = 0.0;
    for (std::size_t i = 0; i < imps.size(); ++i) {
      sum += term[i];
      term[i] *= step[i];
    }
    residual_out[k] = magnitude(sum) / g;
  }
}

std::vector<double> curve_frequencies(const char* where, double f_lo_hz, double f_hi_hz,
                                      std::size_t count) {
  require_positive(where, "f_lo_hz", f_lo_hz, "Hz");
  require_positive(where, "f_hi_hz", f_hi_hz, "Hz");
  if (!(f_hi_hz > f_lo_hz))
    fail_input(where, "f_hi_hz = " + format_number(f_hi_hz) +
                          " Hz must be > f_lo_hz = " + format_number(f_lo_hz) + " Hz");
  require_count_at_least(where, "count", count, 2);
  std::vector<double> f(count);
  for (std::size_t k = 0; k < count; ++k)
    f[k] = f_lo_hz + (f_hi_hz - f_lo_hz) * static_cast<double>(k) / static_cast<double>(count - 1);
  return f;
}

std::vector<SensitivityPoint> sensitivity_curve(const ImpulseSequence& seq, double zeta,
                                                double f_lo_hz, double f_hi_hz, std::size_t count) {
  constexpr const char* kWhere = "shaping::sensitivity_curve";
  const std::vector<double> freqs = curve_frequencies(kWhere, f_lo_hz, f_hi_hz, count);
  require_damping(kWhere, "zeta", zeta);
  std::vector<double> residual(count);
  residual_vibration_grid(seq, f_lo_hz, f_hi_hz, count, zeta, residual.data());
  std::vector<SensitivityPoint> out(count);
  for (std::size_t k = 0; k < count; ++k) out[k] = {freqs[k], residual[k]};
  return out;
}

BandPeak band_peak(const ImpulseSequence& seq, double zeta, double f_lo_hz, double f_hi_hz,
                   std::size_t scan_points) {
  constexpr const char* kWhere = "shaping::band_peak";
  require_count_at_least(kWhere, "scan_points", scan_points, 3);
  const std::vector<SensitivityPoint> scan =
      sensitivity_curve(seq, zeta, f_lo_hz, f_hi_hz, scan_points);
  const double g = std::abs(seq.gain());
  const auto at = [&](double f) { return unnormalised_residual(seq, rad_per_s(f), zeta) / g; };
  BandPeak out;
  out.residual = -1.0;
  const std::size_t last = scan.size() - 1;
  for (std::size_t k = 0; k <= last; ++k) {
    const double left = k == 0 ? -1.0 : scan[k - 1].residual;
    const double right = k == last ? -1.0 : scan[k + 1].residual;
    if (!(scan[k].residual >= left && scan[k].residual >= right)) continue;
    // Golden-section search on the bracket around the sampled maximum.
    const double a = scan[k == 0 ? 0 : k - 1].frequency_hz;
    const double b = scan[k == last ? last : k + 1].frequency_hz;
    const double top = golden_section_min([&](double f) { return -at(f); }, a, b, 1e-12);
    SensitivityPoint best = scan[k];
    const double ft = at(top);
    if (ft > best.residual) best = {top, ft};
    out.maxima.push_back(best);
    if (best.residual > out.residual) {
      out.residual = best.residual;
      out.frequency_hz = best.frequency_hz;
    }
  }
  return out;
}

BandBound band_bound(const ImpulseSequence& seq, double zeta, double f_lo_hz, double f_hi_hz,
                     double level, std::size_t max_evaluations) {
  constexpr const char* kWhere = "shaping::band_bound";
  validate_mode(kWhere, f_lo_hz, zeta);
  validate_mode(kWhere, f_hi_hz, zeta);
  if (!(f_hi_hz > f_lo_hz))
    fail_input(kWhere, "f_hi_hz = " + format_number(f_hi_hz) +
                           " Hz must be > f_lo_hz = " + format_number(f_lo_hz) + " Hz");
  require_positive(kWhere, "level", level);
  require_count_at_least(kWhere, "max_evaluations", max_evaluations, 1);
  using Cx = std::complex<double>;
  // C + iS = sum A_i exp(w lambda_i), lambda_i = -zeta (t_n - t_i) + i sqrt(1 - zeta^2) t_i
  // (vibration_vector's sum as a function of w); Re lambda_i <= 0 so |exp(w lambda_i)| <= 1.
  const double q = std::sqrt(1.0 - zeta * zeta), tn = seq.last_time_s();
  const std::size_t n = seq.size();
  std::vector<Cx> lam(n);
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lam[i] = Cx(-zeta * (tn - seq[i].time_s), q * seq[i].time_s);
    const double a = std::abs(seq[i].amplitude), l = std::abs(lam[i]);
    s0 += a;
    s1 += a * l;
    s2 += a * l * l;
    s3 += a * l * l * l;
  }
  const double g3 = 2.0 * (s0 * s3 + 3.0 * s1 * s2);
  const double gain = std::abs(seq.gain());
  const double limit = level * level * gain * gain;
  BandBound out;
  out.holds = true;
  double peak2 = 0.0, bound2 = 0.0;
  struct Piece {
    double c, d;
  };
  std::vector<Piece> stack;
  const double w_lo = rad_per_s(f_lo_hz), w_hi = rad_per_s(f_hi_hz);
  // First pieces about a radian of the fastest exponent wide (fewer only split again).
  const double pieces = std::clamp(std::ceil((w_hi - w_lo) * std::max(tn, 1e-300)), 1.0, 64.0);
  const auto first = static_cast<std::size_t>(pieces);
  const double d0 = 0.5 * (w_hi - w_lo) / pieces;
  for (std::size_t k = first; k-- > 0;)
    stack.push_back({w_lo + (2.0 * static_cast<double>(k) + 1.0) * d0, d0});
  // g and its first two derivatives at w, and the Taylor bound of g over |s| <= d about w:
  // max of g + g1 s + k s^2 / 2 with k = g2 + G3 d / 3 (the remainder, the third derivative
  // at some point times s^3 / 6, is at most G3 d s^2 / 6; the vertex when concave and
  // inside). (G3 d, as first written, is three times the remainder: 40 % more evaluations.)
  struct Taylor {
    double g, g1, g2, up;
  };
  auto taylor = [&](double w, double d) {
    ++out.evaluations;
    Cx f = 0, f1 = 0, f2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Cx e = seq[i].amplitude * std::exp(w * lam[i]);
      f += e;
      f1 += lam[i] * e;
      f2 += lam[i] * lam[i] * e;
    }
    Taylor t{};
    t.g = std::norm(f);
    t.g1 = 2.0 * (std::conj(f) * f1).real();
    t.g2 = 2.0 * (std::norm(f1) + (std::conj(f) * f2).real());
    const double k = t.g2 + g3 * d / 3.0, a = std::abs(t.g1);
    t.up = k < 0.0 && a < -k * d ? t.g + a * a / (-2.0 * k) : t.g + a * d + 0.5 * k * d * d;
    peak2 = std::max(peak2, t.g);
    return t;
  };
  while (!stack.empty()) {
    const Piece p = stack.back();
    stack.pop_back();
    if (out.evaluations >= max_evaluations) {
      out.holds = false;
      break;
    }
    const Taylor t = taylor(p.c, p.d);
    if (t.g > limit) {
      out.holds = false;
      break;
    }
    if (t.up <= limit) {
      bound2 = std::max(bound2, t.up);
      continue;
    }
    // Monotone on the piece (|g'| >= |g1| - (|g2| + G3 d) d > 0 throughout): its maximum is
    // g at the end g rises towards, evaluated exactly. Next to a band edge at the level, where
    // the Taylor bound alone halved the piece some 15 times, this ends it at once.
    if (std::abs(t.g1) > (std::abs(t.g2) + g3 * p.d) * p.d && out.evaluations < max_evaluations) {
      const Taylor e = taylor(p.c + (t.g1 > 0.0 ? p.d : -p.d), 0.0);
      if (e.g > limit) {
        out.holds = false;
        break;
      }
      bound2 = std::max(bound2, e.g);
      continue;
    }
    stack.push_back({p.c + 0.5 * p.d, 0.5 * p.d});
    stack.push_back({p.c - 0.5 * p.d, 0.5 * p.d});
  }
  out.peak = std::sqrt(peak2) / gain;
  out.bound = out.holds ? std::sqrt(bound2) / gain : 0.0;
  return out;
}

Expected<InsensitivityBand> insensitivity(const ImpulseSequence& seq, double frequency_hz,
                                          double zeta, double level) {
  constexpr const char* kWhere = "shaping::insensitivity";
  validate_mode(kWhere, frequency_hz, zeta);
  require_in_range(kWhere, "level", level, 0.0, false, 1.0, false);
  const double w = rad_per_s(frequency_hz);
  const double g = std::abs(seq.gain());
  return band_of([&](double ratio) { return unnormalised_residual(seq, w * ratio, zeta) / g; },
                 level);
}

Expected<InsensitivityBand> band_of(const std::function<double(double)>& residual_at_ratio,
                                    double level) {
  constexpr double kSlack = 1e-9;
  constexpr double kStep = 1e-3;
  constexpr double kMaxRatio = 100.0;
  auto inside = [&](double ratio) { return residual_at_ratio(ratio) <= level + kSlack; };
  if (!inside(1.0))
    return no_solution("residual vibration at the modelling frequency is " +
                       format_number(residual_at_ratio(1.0)) + ", above the level " +
                       format_number(level) + ": there is no band");
  // Finds the edge between an inside ratio `in` and an outside ratio `out` by bisection.
  auto bisect = [&](double in, double out) {
    for (int it = 0; it < 200 && std::abs(out - in) > 1e-12; ++it) {
      const double mid = 0.5 * (in + out);
      (inside(mid) ? in : out) = mid;
    }
    return 0.5 * (in + out);
  };
  double lo = 1.0;
  while (true) {
    const double next = lo - kStep;
    if (next <= 0.0) {
      lo = bisect(lo, 0.0);  // the band cannot reach zero frequency
      break;
    }
    if (!inside(next)) {
      lo = bisect(lo, next);
      break;
    }
    lo = next;
  }
  double hi = 1.0;
  while (true) {
    const double next = hi + kStep;
    if (next > kMaxRatio)
      return no_solution("the band at level " + format_number(level) +
                         " is not bounded below 100 times the modelling frequency");
    if (!inside(next)) {
      hi = bisect(hi, next);
      break;
    }
    hi = next;
  }
  return InsensitivityBand{level, lo, hi, hi - lo};
}

VectorDiagram vector_diagram(const ImpulseSequence& seq, double frequency_hz, double zeta) {
  validate_mode("shaping::vector_diagram", frequency_hz, zeta);
  const double w = rad_per_s(frequency_hz);
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  VectorDiagram d;
  d.frequency_hz = frequency_hz;
  d.zeta = zeta;
  for (const Impulse& imp : seq.impulses()) {
    DiagramVector v;
    v.time_s = imp.time_s;
    v.amplitude = imp.amplitude;
    v.angle_rad = wd * imp.time_s;
    v.effective_amplitude = imp.amplitude * std::exp(zeta * w * imp.time_s);
    v.x = v.effective_amplitude * std::cos(v.angle_rad);
    v.y = v.effective_amplitude * std::sin(v.angle_rad);
    d.resultant_x += v.x;
    d.resultant_y += v.y;
    d.vectors.push_back(v);
  }
  d.residual = std::exp(-zeta * w * seq.last_time_s()) * std::hypot(d.resultant_x, d.resultant_y) /
               std::abs(seq.gain());
  return d;
}

std::complex<double> frequency_response(const ImpulseSequence& seq, double frequency_hz) {
  require_finite("shaping::frequency_response", "frequency_hz", frequency_hz, "Hz");
  const double w = rad_per_s(frequency_hz);
  std::complex<double> s{0.0, 0.0};
  for (const Impulse& imp : seq.impulses()) s += imp.amplitude * std::polar(1.0, -w * imp.time_s);
  return s;
}

}  // namespace quell::shaping
