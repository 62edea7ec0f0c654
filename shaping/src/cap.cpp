#include "quell/shaping/cap.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <random>
#include <string>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::shaping {

namespace {

constexpr const char* kWhere = "shaping::design_cap";
constexpr double kTolerance = 1e-9;  // every returned constraint residual is below this

// The report's minimum-time solutions for m1 = m2 = k = x_d = 1 (u_max = 1, so M = 2,
// w = sqrt(2) rad/s, d = M w^2 x_d / u_max = 4), switch times in s (EI: V = 0.05).
constexpr double kPublishedD = 4.0;
constexpr double kPublishedW = 1.4142135623730951;
const std::vector<double> kPublishedZvd{0, 0.7124, 1.6563, 2.9330, 4.2097, 5.1536, 5.8660};
const std::vector<double> kPublishedEi{0, 0.7188, 1.6731, 2.9465, 4.2199, 5.1742, 5.8930};
constexpr double kPublishedVtol = 0.05;

// The vibration vector sum A_i exp(i w t_i) of the flexible mode (zeta = 0) and w times its
// derivative by w (dimensionless). With t in s and w in rad/s, or t = tau and w = ratio r.
struct Vib {
  std::complex<double> v, dv;
  [[nodiscard]] double mag() const { return std::abs(v); }
  [[nodiscard]] double slope() const {  // w d|v|/dw: zero at a hump
    const double m = mag();
    return m > 0 ? (v.real() * dv.real() + v.imag() * dv.imag()) / m : 0.0;
  }
};

Vib vib(const std::vector<Impulse>& s, double w) {
  Vib out;
  for (const Impulse& i : s) {
    const std::complex<double> e = i.amplitude * std::polar(1.0, w * i.time_s);
    out.v += e;
    out.dv += std::complex<double>(0.0, i.time_s) * e;  // d/dw
  }
  out.dv *= w;
  return out;
}

bool rest(const CapSpec& s) {
  return s.motion == CapMotion::kRestToRest;
}
double omega(const CapSpec& s) {
  return rad_per_s(s.frequency_hz);
}

// The square problem of a spec (continuations move its rigid-body parameter and V).
SquareProblem problem_of(const CapSpec& spec) {
  SquareProblem p;
  p.fixed_amplitudes = cap_amplitudes(spec.family, spec.motion, spec.pulses, spec.humps);
  p.impulses = p.fixed_amplitudes.size();
  p.rigid_body = rest(spec) ? RigidBody::kRestToRest : RigidBody::kConstantVelocity;
  p.rigid_distance = p.rigid_velocity = cap_parameter(spec);
  p.vtol = spec.vtol;
  if (spec.family == CapFamily::kZvd) p.model_derivatives = 1;
  if (spec.family == CapFamily::kEi) {
    const auto q = static_cast<std::size_t>(spec.humps);
    p.at_model = q % 2 == 1 ? ModelCondition::kHump : ModelCondition::kZero;
    p.free_zeros = q % 2 == 1 ? q + 1 : q;
    p.free_humps = q % 2 == 1 ? q - 1 : q;
  }
  return p;
}

// Start in non-dimensional times tau = w t, with zero and hump guesses.
struct Start {
  std::vector<double> tau;
  std::vector<double> zeros, humps;
};

SquareState to_state(const SquareProblem& p, const Start& s, double w) {
  SquareState st;
  for (std::size_t i = 0; i < s.tau.size(); ++i)
    st.impulses.push_back({s.tau[i] / w, p.fixed_amplitudes[i]});
  st.zero_ratios = s.zeros;
  st.hump_ratios = s.humps;
  return st;
}

// Zero and hump guesses for a start: the local minima and maxima of its sensitivity curve
// nearest the mode on each side, in the order the family needs them; nullopt if missing.
std::optional<Start> with_features(const SquareProblem& p, std::vector<double> tau) {
  Start s;
  s.tau = std::move(tau);
  if (p.free_zeros + p.free_humps == 0) return s;
  std::vector<Impulse> imps;
  for (std::size_t i = 0; i < s.tau.size(); ++i) imps.push_back({s.tau[i], p.fixed_amplitudes[i]});
  const std::size_t per_side = (p.free_zeros + p.free_humps) / 2;
  const bool zero_first = p.at_model == ModelCondition::kHump;
  for (double dir : {-1.0, 1.0}) {
    std::size_t found = 0;
    double prev = vib(imps, 1.0).mag(), cur = vib(imps, 1.0 + dir * 1e-3).mag();
    for (double r = 1.0 + 2e-3 * dir; found < per_side && r > 0.2 && r < 3.0; r += 1e-3 * dir) {
      const double next = vib(imps, r).mag();
      const bool want_zero = (found % 2 == 0) == zero_first;
      const double at = r - 1e-3 * dir;
      if (want_zero && cur < prev && cur <= next) {
        s.zeros.push_back(at);
        ++found;
      } else if (!want_zero && cur > prev && cur >= next) {
        s.humps.push_back(at);
        ++found;
      }
      prev = cur;
      cur = next;
    }
    if (found < per_side) return std::nullopt;
  }
  return s;
}

// The shortest rest-to-rest ZV with the report's symmetry (CAPZV.gms: t5 = 2 t3,
// t4 = 2 t3 - t2). With a = tau_3 - tau_2 the vibration vector is
// exp(i tau_3) (2 cos tau_3 - 4 cos a + 2), so cos a = cos^2(tau_3 / 2), i.e.
// a = 2 asin(|sin(tau_3 / 2)| / sqrt 2), and the distance equation reduces to
// g(tau_3) = tau_3^2 - 2 a^2 - d = 0 (g ~ tau_3^4 / 24 - d near 0): its first root.
std::vector<double> zv_rest_closed_form(double d) {
  auto a_of = [](double t3) {
    return 2.0 * std::asin(std::abs(std::sin(0.5 * t3)) / std::sqrt(2.0));
  };
  auto g = [&](double t3) { return t3 * t3 - 2.0 * a_of(t3) * a_of(t3) - d; };
  const double h = 0.05 * std::pow(24.0 * d, 0.25);
  double lo = 0.0, hi = h;
  while (g(hi) <= 0.0) {
    lo = hi;
    hi += h;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? hi : lo) = mid;
  }
  const double t3 = 0.5 * (lo + hi), a = a_of(t3);
  return {0.0, t3 - a, t3, t3 + a, 2.0 * t3};
}

// Constant-velocity on-off ZV: two equal pulses of width v / 2 (the velocity), the second
// starting half a period later, so (1 - e^{i p})(1 + e^{i s}) = 0. Shortest for v < 2 pi only
// (the pulses must not overlap; for longer pushes the search finds shorter unequal pulses).
std::vector<double> zv_cv_on_off_closed_form(double v) {
  const double p = 0.5 * v;
  return {0.0, p, kPi, kPi + p};
}

void add_check(std::vector<ConstraintCheck>& checks, std::string name, double value, double target,
               bool limit = false) {
  const double r = limit ? std::max(0.0, value - target) : std::abs(value - target);
  checks.push_back({std::move(name), value, target, r});
}

// Every constraint in physical terms, with the order, interlacing and band checks; no
// solution if any fails.
Expected<CapShaper> verify(const CapSpec& spec, const SquareProblem& p, const SquareSolution& s,
                           std::string start) {
  const auto& imps = s.state.impulses;
  if (!(imps.front().time_s == 0.0)) return no_solution("solution does not start at t = 0");
  const double tn = imps.back().time_s;
  for (std::size_t i = 1; i < imps.size(); ++i)
    if (!(imps[i].time_s - imps[i - 1].time_s > 1e-9 * tn))
      return no_solution("solution has switch times out of order (a pulse of width " +
                         format_number(imps[i].time_s - imps[i - 1].time_s) + " s)");
  const double w = omega(spec), m = spec.total_mass_kg, u = spec.force_limit_n;
  CapShaper out;
  out.spec = spec;
  out.switches = imps;
  out.move_time_s = tn;
  out.newton_iterations = s.newton_iterations;
  out.start = std::move(start);
  auto& c = out.checks;
  double first = 0, second = 0, gain = 0;
  for (const Impulse& i : imps) {
    first += i.amplitude * i.time_s;
    second += i.amplitude * i.time_s * i.time_s;
    gain += i.amplitude;
  }
  add_check(c, "force ends at 0 (sum of amplitudes)", gain, 0.0);
  const double v_final = -u / m * first;
  if (rest(spec)) {
    // Velocity scaled by move time / distance, distance relative: both dimensionless.
    add_check(c, "final rigid velocity * move time / distance", v_final * tn / spec.distance_m,
              0.0);
    add_check(c, "distance / x_d (Eq. 3)", u / (2 * m) * second / spec.distance_m, 1.0);
  } else {
    add_check(c, "final rigid velocity / v", v_final / spec.velocity_m_s, 1.0);
  }
  const Vib at_mode = vib(imps, w);
  if (p.at_model == ModelCondition::kHump) {
    add_check(c, "vibration at the mode (Eq. 9)", at_mode.mag(), spec.vtol);
    add_check(c, "w d(vibration)/dw at the mode (Eq. 12)", at_mode.slope(), 0.0);
  } else {
    add_check(c, "vibration at the mode (Eq. 4)", at_mode.mag(), 0.0);
  }
  if (p.model_derivatives > 0) {
    double norm = 0;
    std::complex<double> d1;
    for (const Impulse& i : imps) {
      d1 += i.amplitude * (i.time_s / tn) * std::polar(1.0, w * i.time_s);
      norm += std::abs(i.amplitude);
    }
    add_check(c, "derivative of vibration at the mode (Eq. 5) / sum |A|", std::abs(d1) / norm, 0.0);
  }
  std::vector<std::pair<double, bool>> features{{1.0, p.at_model == ModelCondition::kZero}};
  for (double r : s.state.zero_ratios) {
    if (!(r > 0.0)) return no_solution("solution has a zero at a non-positive frequency");
    add_check(c, "vibration at zero " + format_number(r), vib(imps, r * w).mag(), 0.0);
    features.push_back({r, true});
  }
  for (double r : s.state.hump_ratios) {
    if (!(r > 0.0)) return no_solution("solution has a hump at a non-positive frequency");
    const Vib h = vib(imps, r * w);
    add_check(c, "vibration at hump " + format_number(r), h.mag(), spec.vtol);
    add_check(c, "w d(vibration)/dw at hump " + format_number(r), h.slope(), 0.0);
    features.push_back({r, false});
  }
  if (spec.family == CapFamily::kEi) {
    std::sort(features.begin(), features.end());
    for (std::size_t i = 1; i < features.size(); ++i)
      if (!(features[i].first > features[i - 1].first + 1e-6) ||
          features[i].second == features[i - 1].second)
        return no_solution("solution's zeros and humps do not interlace");
    if (!features.front().second || !features.back().second)
      return no_solution("solution's outermost features are not zeros");
    // The humps sit at V by construction; a scan between the outer zeros catches any other
    // peak above V (a wrong root).
    const double lo = features.front().first, hi = features.back().first;
    double worst = 0;
    for (int k = 0; k <= 400; ++k)
      worst = std::max(worst, vib(imps, w * (lo + (hi - lo) * k / 400.0)).mag());
    add_check(c, "largest vibration between the outer zeros", worst, spec.vtol * (1 + 1e-6), true);
  }
  for (const ConstraintCheck& k : c)
    if (!(k.residual <= kTolerance))
      return no_solution("solution breaks '" + k.name + "' by " + format_number(k.residual));
  for (const auto& f : features) (f.second ? out.zero_ratios : out.hump_ratios).push_back(f.first);
  // The model itself is not an off-model feature.
  auto drop_model = [](std::vector<double>& v) {
    std::erase_if(v, [](double r) { return r == 1.0; });
  };
  drop_model(out.zero_ratios);
  drop_model(out.hump_ratios);
  return out;
}

Expected<CapShaper> solve_from(const CapSpec& spec, const SquareProblem& p, const Start& s,
                               std::string label) {
  const auto solved = solve_square(p, spec.frequency_hz, 0.0, to_state(p, s, omega(spec)));
  if (!solved) return no_solution(solved.error().reason);
  return verify(spec, p, *solved, std::move(label));
}

// A solution to continue from: its start, at non-dimensional parameter `param` and `vtol`.
struct Reference {
  Start start;
  double param = 0, vtol = 0;
  std::string label;
};

// The published start of a rest-to-rest family at d = kPublishedD (and V = kPublishedVtol).
std::optional<Reference> published(const CapSpec& spec, const SquareProblem& p) {
  if (!rest(spec)) return std::nullopt;
  std::vector<double> t;
  if (spec.family == CapFamily::kZv)
    return Reference{{zv_rest_closed_form(kPublishedD), {}, {}}, kPublishedD, spec.vtol, "closed"};
  if (spec.family == CapFamily::kZvd) t = kPublishedZvd;
  if (spec.family == CapFamily::kEi && spec.humps == 1) t = kPublishedEi;
  if (t.empty()) return std::nullopt;
  for (double& x : t) x *= kPublishedW;
  SquareProblem at_pub = p;
  at_pub.vtol = kPublishedVtol;
  auto s = with_features(at_pub, t);
  if (!s) return std::nullopt;
  return Reference{*s, kPublishedD, kPublishedVtol, "published"};
}

// The spec moved to non-dimensional parameter `param` (distance or velocity changed).
CapSpec at_parameter(CapSpec spec, double param) {
  const double scale = param / cap_parameter(spec);
  spec.distance_m *= scale;
  spec.velocity_m_s *= scale;
  return spec;
}

// The benchmark's parameter (m1 = m2 = k = 1, u_max = 1; x_d = 1 or CVCAPZV's DESVEL = 1).
double benchmark_parameter(const CapSpec& spec) {
  return rest(spec) ? kPublishedD : 2.0 * kPublishedW;
}

Expected<CapShaper> search(const CapSpec& spec);

// Where to continue from: the published solution, or (without one) the search's at the
// benchmark parameter.
std::optional<Reference> reference(const CapSpec& spec, const SquareProblem& p) {
  if (auto pub = published(spec, p)) return pub;
  const double par = benchmark_parameter(spec);
  const auto found = search(at_parameter(spec, par));
  if (!found) return std::nullopt;
  Reference r{{}, par, spec.vtol, "search"};
  const double w = omega(spec);
  for (const Impulse& i : found->switches) r.start.tau.push_back(w * i.time_s);
  for (double z : found->zero_ratios) r.start.zeros.push_back(z);
  for (double h : found->hump_ratios) r.start.humps.push_back(h);
  return r;
}

// Continuation from a reference: the parameter log-linearly and V linearly to the request.
Expected<CapShaper> continue_from(const CapSpec& spec, const SquareProblem& p,
                                  const Reference& ref) {
  const double d0 = ref.param, d1 = p.rigid_distance, v0 = ref.vtol, v1 = p.vtol;
  const double span = std::max(std::abs(std::log(d1 / d0)), std::abs(v1 - v0) / 0.01);
  const Homotopy path{[&](double lam) {
                        SquareProblem q = p;
                        q.rigid_distance = q.rigid_velocity = d0 * std::pow(d1 / d0, lam);
                        q.vtol = v0 + lam * (v1 - v0);
                        return q;
                      },
                      [](double) { return 0.0; }};
  const double first = span > 0 ? std::min(0.25, 0.5 / span) : 1.0;
  auto solved = continue_along(path, spec.frequency_hz, to_state(p, ref.start, omega(spec)), first,
                               std::min(0.5, 2 * first));
  if (!solved)
    return no_solution("continuation from the " + ref.label + " shaper at parameter " +
                       format_number(d0) + ": " + solved.error().reason);
  return verify(spec, p, *solved, "continuation");
}

// Multi-start Newton: every start's verified result, the shortest kept.
Expected<CapShaper> search(const CapSpec& spec) {
  const SquareProblem p = problem_of(spec);
  const double par = cap_parameter(spec);
  const std::size_t n = p.impulses;
  // Shortest rigid-body motion in tau: bang-bang 2 sqrt(d), or one pulse of width v.
  const double base = rest(spec) ? 2.0 * std::sqrt(par) : par;
  const double extra = kTwoPi * (1.0 + static_cast<double>(spec.humps)) *
                       (spec.family == CapFamily::kZv ? 1.0 : 1.5);
  std::vector<std::vector<double>> starts;
  for (int j = 1; j <= 48; ++j) {
    const double len = base + extra * j / 48.0;
    // Evenly spaced switches, optionally bunched towards the ends (skew > 0) or the middle.
    for (double skew : {0.0, 0.3, -0.3}) {
      std::vector<double> tau(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double x = static_cast<double>(i) / static_cast<double>(n - 1);
        tau[i] = len * (x + skew * std::sin(kTwoPi * x) / kTwoPi);
      }
      starts.push_back(std::move(tau));
    }
    if (!rest(spec)) {
      // Constant velocity: pushing segments of width a alternate with off (or reversed)
      // segments of width b, a chosen so that the final velocity is met exactly.
      const double b = extra * j / 48.0 / static_cast<double>(n);
      const double pos = std::ceil(0.5 * static_cast<double>(n - 1));
      const double neg = std::floor(0.5 * static_cast<double>(n - 1));
      const double a = spec.pulses == CapPulses::kOnOff ? par / pos : (par + neg * b) / pos;
      std::vector<double> tau{0.0};
      for (std::size_t i = 1; i < n; ++i) tau.push_back(tau.back() + (i % 2 == 1 ? a : b));
      starts.push_back(std::move(tau));
    }
  }
  // Seeded random switch times over the same lengths: beyond the end of a symmetric branch
  // the shortest roots are asymmetric (rest-to-rest ZVD past d = 4 pi^2), which the regular
  // patterns above miss.
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const double len = base + extra * unit(rng);
    std::vector<double> tau(n);
    for (std::size_t i = 1; i + 1 < n; ++i) tau[i] = len * unit(rng);
    tau[n - 1] = len;
    std::sort(tau.begin(), tau.end());
    starts.push_back(std::move(tau));
  }
  std::optional<CapShaper> best;
  std::string last = "no start converged";
  for (std::vector<double>& tau : starts) {
    std::optional<Start> s = with_features(p, tau);
    if (!s) {
      // No sensitivity features near the mode: guesses at 6% steps.
      s = Start{tau, {}, {}};
      const std::size_t per_side = (p.free_zeros + p.free_humps) / 2;
      const bool zero_first = p.at_model == ModelCondition::kHump;
      for (double dir : {-1.0, 1.0})
        for (std::size_t k = 0; k < per_side; ++k)
          ((k % 2 == 0) == zero_first ? s->zeros : s->humps)
              .push_back(1.0 + dir * 0.06 * static_cast<double>(k + 1));
    }
    auto got = solve_from(spec, p, *s, "search");
    if (!got) {
      last = got.error().reason;
      continue;
    }
    if (!best || got->move_time_s < best->move_time_s * (1 - 1e-9)) best = std::move(*got);
  }
  if (!best) return no_solution("multi-start search found no verified shaper (last: " + last + ")");
  return *best;
}

}  // namespace

std::string_view to_string(CapFamily family) {
  switch (family) {
    case CapFamily::kZv:
      return "zv";
    case CapFamily::kZvd:
      return "zvd";
    case CapFamily::kEi:
      return "ei";
  }
  return "?";
}

CapFamily parse_cap_family(std::string_view name) {
  for (CapFamily f : {CapFamily::kZv, CapFamily::kZvd, CapFamily::kEi})
    if (name == to_string(f)) return f;
  fail_input("shaping::parse_cap_family",
             "family = '" + std::string(name) + "' must be one of zv, zvd, ei");
}

std::string_view to_string(CapPulses pulses) {
  return pulses == CapPulses::kOnOff ? "on-off" : "bang-bang";
}

CapPulses parse_cap_pulses(std::string_view name) {
  for (CapPulses p : {CapPulses::kOnOff, CapPulses::kBangBang})
    if (name == to_string(p)) return p;
  fail_input("shaping::parse_cap_pulses",
             "pulses = '" + std::string(name) + "' must be on-off or bang-bang");
}

void CapSpec::validate(std::string_view where) const {
  require_positive(where, "frequency_hz", frequency_hz, "Hz");
  require_positive(where, "total_mass_kg", total_mass_kg, "kg");
  require_positive(where, "force_limit_n", force_limit_n, "N");
  if (motion == CapMotion::kRestToRest)
    require_positive(where, "distance_m", distance_m, "m");
  else
    require_positive(where, "velocity_m_s", velocity_m_s, "m/s");
  if (family == CapFamily::kEi) {
    require_in_range(where, "vtol", vtol, 0.0, false, 1.0, false);
    if (humps < 1 || humps > kMaxCapHumps)
      fail_input(where, "humps = " + std::to_string(humps) + " must be in [1, " +
                            std::to_string(kMaxCapHumps) + "]");
  }
}

std::vector<double> cap_amplitudes(CapFamily family, CapMotion motion, CapPulses pulses,
                                   int humps) {
  if (family == CapFamily::kEi && (humps < 1 || humps > kMaxCapHumps))
    fail_input("shaping::cap_amplitudes", "humps = " + std::to_string(humps) + " must be in [1, " +
                                              std::to_string(kMaxCapHumps) + "]");
  const std::size_t rest_n = family == CapFamily::kZv    ? 5
                             : family == CapFamily::kZvd ? 7
                                                         : 2 * static_cast<std::size_t>(humps) + 5;
  const bool r = motion == CapMotion::kRestToRest;
  const std::size_t n = r ? rest_n : rest_n - 1;
  std::vector<double> a(n);
  const double inner = r || pulses == CapPulses::kBangBang ? 2.0 : 1.0;
  for (std::size_t i = 0; i < n; ++i) a[i] = (i % 2 == 0 ? 1.0 : -1.0) * (i == 0 ? 1.0 : inner);
  a.back() = r ? 1.0 : -1.0;
  return a;
}

double cap_parameter(const CapSpec& spec) {
  const double w = omega(spec), m = spec.total_mass_kg, u = spec.force_limit_n;
  return rest(spec) ? m * w * w * spec.distance_m / u : m * w * spec.velocity_m_s / u;
}

Expected<CapShaper> search_cap(const CapSpec& spec) {
  spec.validate("shaping::search_cap");
  return search(spec);
}

Expected<CapShaper> design_cap(const CapSpec& spec, SolverStart start_from) {
  spec.validate(kWhere);
  const SquareProblem p = problem_of(spec);
  const double par = cap_parameter(spec);
  std::string why;
  const std::optional<Reference> pub = published(spec, p);
  if (start_from == SolverStart::kWarm) {
    std::optional<Start> direct;
    std::string label = "closed-form";
    if (rest(spec) && spec.family == CapFamily::kZv) {
      direct = Start{zv_rest_closed_form(par), {}, {}};
    } else if (!rest(spec) && spec.family == CapFamily::kZv && spec.pulses == CapPulses::kOnOff &&
               par < kTwoPi) {
      direct = Start{zv_cv_on_off_closed_form(par), {}, {}};
    } else if (pub && (spec.family != CapFamily::kEi ||
                       std::abs(std::log(p.rigid_distance / pub->param)) <= std::log(2.0))) {
      // Newton straight from the published times. For EI only within a factor 2 of the
      // published distance: measured, it converges there and fails (costing more than the
      // continuation) at x_d = 0.05, 2.5 and 4 on the benchmark plant.
      direct = pub->start;
      label = "published";
    }
    if (direct) {
      auto got = solve_from(spec, p, *direct, label);
      if (got) return got;
      why = got.error().reason;
    }
  }
  auto note = [&why](const std::string& reason) { why += (why.empty() ? "" : "; ") + reason; };
  const bool has_published = pub.has_value();
  if (!has_published) {
    // No published data: the shortest root of the search at the request itself.
    auto got = search(spec);
    if (got) return got;
    note(got.error().reason);
  }
  // Continuation from the published solution, or from the search's at the benchmark.
  if (auto ref = has_published ? pub : reference(spec, p)) {
    auto got = continue_from(spec, p, *ref);
    if (got) return got;
    note(got.error().reason);
  }
  if (has_published) {
    // Beyond the published branch (it ends where a pulse width reaches zero).
    auto got = search(spec);
    if (got) return got;
    note(got.error().reason);
  }
  return no_solution(std::string(to_string(spec.family)) + " CAP shaper for parameter " +
                     format_number(par) + ": " + why);
}

double cap_residual(const std::vector<Impulse>& switches, double frequency_hz) {
  require_positive("shaping::cap_residual", "frequency_hz", frequency_hz, "Hz");
  return vib(switches, rad_per_s(frequency_hz)).mag();
}

Expected<InsensitivityBand> cap_insensitivity(const CapShaper& shaper, double level) {
  constexpr const char* kBand = "shaping::cap_insensitivity";
  require_in_range(kBand, "level", level, 0.0, false, 1.0, false);
  const double w = omega(shaper.spec);
  // The switch amplitudes sum to zero, so ImpulseSequence cannot hold them; the band walk
  // is analysis's, on this residual.
  return band_of([&](double r) { return vib(shaper.switches, r * w).mag(); }, level);
}

}  // namespace quell::shaping
