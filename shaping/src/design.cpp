#include "quell/shaping/design.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "quell/core/validate.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/band.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/hump_ei.hpp"
#include "quell/shaping/multi_mode.hpp"
#include "quell/shaping/negative.hpp"

namespace quell::shaping {

namespace {
struct Named {
  Family family;
  std::string_view name;
};
constexpr std::array<Named, 15> kNames{{{Family::kZv, "zv"},
                                        {Family::kZvd, "zvd"},
                                        {Family::kZvdd, "zvdd"},
                                        {Family::kZvddd, "zvddd"},
                                        {Family::kMzv, "mzv"},
                                        {Family::kEi, "ei"},
                                        {Family::kEi2, "ei2"},
                                        {Family::kEi3, "ei3"},
                                        {Family::kNegZv, "negzv"},
                                        {Family::kNegZvd, "negzvd"},
                                        {Family::kNegEi, "negei"},
                                        {Family::kUmZv, "umzv"},
                                        {Family::kSi, "si"},
                                        {Family::kFs, "fs"},
                                        {Family::kLs, "ls"}}};

void add(std::vector<ConstraintCheck>& out, std::string name, double value, double target,
         bool limit = false) {
  const double r = limit ? std::max(0.0, value - target) : std::abs(value - target);
  out.push_back({std::move(name), value, target, r});
}

// The fs sample frequencies (Hz), as solve_fs spaces them.
std::vector<double> band_samples(const ShaperSpec& spec) {
  const std::size_t k = spec.samples;
  std::vector<double> out;
  for (std::size_t i = 0; i < k; ++i)
    out.push_back(spec.band_low_hz + (spec.band_high_hz - spec.band_low_hz) *
                                         static_cast<double>(i) / static_cast<double>(k - 1));
  return out;
}

std::vector<ConstraintCheck> checks_for(const Shaper& s, int humps) {
  std::vector<ConstraintCheck> out;
  const double f = s.spec.mode.frequency_hz, z = s.spec.mode.zeta;
  const ImpulseSequence& q = s.sequence;
  add(out, "unity gain", q.gain(), 1.0);
  add(out, "first impulse at t = 0", q[0].time_s, 0.0);
  switch (s.family) {
    case Family::kZv:
    case Family::kZvd:
    case Family::kZvdd:
    case Family::kZvddd:
    case Family::kMzv:
    case Family::kNegZv:
    case Family::kNegZvd:
    case Family::kUmZv: {
      add(out, "residual at the mode", residual_vibration(q, f, z), 0.0);
      const int d = s.family == Family::kZvd || s.family == Family::kNegZvd ? 1
                    : s.family == Family::kZvdd                             ? 2
                    : s.family == Family::kZvddd                            ? 3
                                                                            : 0;
      for (int k = 1; k <= d; ++k)
        add(out, "derivative " + std::to_string(k) + " of the vibration vector at the mode",
            vibration_derivative(q, f, z, k), 0.0);
      break;
    }
    case Family::kEi:
    case Family::kEi2:
    case Family::kEi3:
    case Family::kNegEi: {
      if (humps % 2 == 1) {
        add(out, "residual at the mode = V", residual_vibration(q, f, z), s.spec.vtol);
        add(out, "slope f dV/df at the mode", residual_slope(q, f, z), 0.0);
      } else {
        add(out, "residual at the mode", residual_vibration(q, f, z), 0.0);
      }
      break;
    }
    case Family::kSi:
    case Family::kFs:
    case Family::kLs: {
      double smallest = 1e300;
      for (const Impulse& i : q.impulses()) smallest = std::min(smallest, i.amplitude);
      add(out, "smallest amplitude >= 0", -smallest, 0.0, true);
      if (s.family == Family::kSi) {
        const double lo = (1 - s.spec.insensitivity / 2) * f,
                     hi = (1 + s.spec.insensitivity / 2) * f;
        add(out, "largest residual on the band <= V", band_peak(q, z, lo, hi).residual, s.spec.vtol,
            true);
        if (s.spec.max_length_s)
          add(out, "length <= max_length_s", q.duration_s(), *s.spec.max_length_s, true);
      } else if (s.family == Family::kFs) {
        double worst = 0.0;
        for (const double r : band_samples(s.spec))
          worst = std::max(worst, residual_vibration(q, r, z));
        add(out, "largest residual at the samples <= V", worst, s.spec.vtol, true);
      }
      break;
    }
  }
  for (const ModeLimit& l : s.spec.limits)
    add(out, "residual at " + format_number(l.frequency_hz) + " Hz <= limit",
        residual_vibration(q, l.frequency_hz, l.zeta), l.level, true);
  if (uses_peak(s.family) || s.family == Family::kUmZv) {
    double partial = 0, worst = -1e300;
    for (const Impulse& i : q.impulses()) worst = std::max(worst, partial += i.amplitude);
    add(out, "largest partial sum <= P", worst, s.family == Family::kUmZv ? 1.0 : s.spec.peak,
        true);
    if (s.family != Family::kUmZv) {
      double lowest = 1e300;
      partial = 0;
      for (const Impulse& i : q.impulses()) lowest = std::min(lowest, partial += i.amplitude);
      add(out, "smallest partial sum >= -P", -lowest, s.spec.peak, true);
    }
  }
  return out;
}

// A solver choice (ShaperSpec::solver other than kFast) where there is one solver: `where_not`
// names the request ("not zv", "not to multi = direct ...").
[[noreturn]] void refuse_solver(const char* where, BandSolver solver,
                                const std::string& where_not) {
  fail_input(where, std::string("solver = ") + band_solver_name(solver) +
                        " applies to si, fs and the negative families with limits (the families "
                        "with a fast path and an SLSQP one), " +
                        where_not);
}

}  // namespace

std::string_view to_string(Family family) {
  for (const Named& n : kNames)
    if (n.family == family) return n.name;
  return "?";
}

Family parse_family(std::string_view name) {
  std::string allowed;
  for (const Named& n : kNames) {
    if (n.name == name) return n.family;
    allowed += allowed.empty() ? "" : ", ";
    allowed += n.name;
  }
  fail_input("shaping::parse_family",
             "family = '" + std::string(name) + "' is not one of " + allowed);
}

const std::vector<Family>& all_families() {
  static const std::vector<Family> families = [] {
    std::vector<Family> f;
    for (const Named& n : kNames) f.push_back(n.family);
    return f;
  }();
  return families;
}

bool uses_vtol(Family family) {
  return family == Family::kEi || family == Family::kEi2 || family == Family::kEi3 ||
         family == Family::kNegEi || family == Family::kSi || family == Family::kFs;
}

bool uses_peak(Family family) {
  return family == Family::kNegZv || family == Family::kNegZvd || family == Family::kNegEi;
}

std::string_view to_string(Method method) {
  return method == Method::kClosedForm ? "closed-form"
         : method == Method::kSolved   ? "solver"
                                       : "fit";
}

Expected<Shaper> design(Family family, const ShaperSpec& spec_in) {
  constexpr const char* kWhere = "shaping::design";
  ShaperSpec spec = spec_in;
  const bool band = family == Family::kFs || family == Family::kLs;
  if (band) {
    require_positive(kWhere, "band_low_hz", spec.band_low_hz, "Hz");
    require_positive(kWhere, "band_high_hz", spec.band_high_hz, "Hz");
    if (!(spec.band_high_hz > spec.band_low_hz))
      fail_input(kWhere, "band_high_hz = " + format_number(spec.band_high_hz) +
                             " Hz must be > band_low_hz = " + format_number(spec.band_low_hz) +
                             " Hz");
    spec.mode.frequency_hz = 0.5 * (spec.band_low_hz + spec.band_high_hz);
    if (spec.samples == 1) fail_input(kWhere, "samples = 1 must be >= 2 (or 0 for the default)");
    // Defaults resolved here, so the returned spec says what was designed.
    if (spec.samples == 0) spec.samples = family == Family::kFs ? 9 : 41;
    if (family == Family::kLs && spec.duration_s == 0.0)
      spec.duration_s = 1.0 / spec.mode.frequency_hz;
  }
  if (spec.max_length_s) {
    if (family != Family::kSi)
      fail_input(kWhere,
                 "max_length_s applies to family si only, not " + std::string(to_string(family)));
    require_positive(kWhere, "max_length_s", *spec.max_length_s, "s");
    if (spec.fit) fail_input(kWhere, "max_length_s has no published fit (drop fit)");
  }
  if (!spec.limits.empty() && !uses_peak(family))
    fail_input(kWhere, "limits apply to the negative families (negzv, negzvd, negei), not " +
                           std::string(to_string(family)));
  if (spec.solver != BandSolver::kFast) {
    if (family != Family::kSi && family != Family::kFs && spec.limits.empty())
      refuse_solver(
          kWhere, spec.solver,
          "not " + std::string(to_string(family)) + (uses_peak(family) ? " without limits" : ""));
    if (spec.fit)
      fail_input(kWhere, std::string("solver = ") + band_solver_name(spec.solver) +
                             " has no effect on a published fit (drop fit)");
  }
  const double f = spec.mode.frequency_hz;
  const double z = spec.mode.zeta;
  require_positive(kWhere, "frequency_hz", f, "Hz");
  require_damping(kWhere, "zeta", z);
  if (uses_vtol(family)) require_in_range(kWhere, "vtol", spec.vtol, 0.0, false, 1.0, false);
  if (uses_peak(family)) require_positive(kWhere, "peak", spec.peak);
  int humps = family == Family::kEi2     ? 2
              : family == Family::kEi3   ? 3
              : family == Family::kNegEi ? 1
                                         : 1;
  if (spec.humps) {
    if (family == Family::kEi) {
      humps = *spec.humps;
      if (humps < 1 || humps > kMaxHumps)
        fail_input(kWhere, "humps = " + std::to_string(humps) + " must be in [1, " +
                               std::to_string(kMaxHumps) + "]");
    } else if ((family != Family::kEi2 && family != Family::kEi3) || *spec.humps != humps) {
      fail_input(kWhere, "humps = " + std::to_string(*spec.humps) + " applies to family ei only (" +
                             std::string(to_string(family)) + " has a fixed shape)");
    }
  }
  Shaper out;
  out.family = family;
  out.spec = spec;
  out.modes = {spec.mode};
  if (spec.fit) {
    std::optional<ImpulseSequence> fitted;
    std::string range;
    switch (family) {
      case Family::kEi:
        if (humps == 1) fitted = ei_fit(f, z, spec.vtol);
        range = "ei has the fit Eq. 22 for one hump";
        break;
      case Family::kEi2:
        if (spec.vtol == 0.05) fitted = ei2_fit_v5(f, z);
        range = "ei2's fit Eq. 30 is for vtol = 0.05";
        break;
      case Family::kNegZv:
      case Family::kNegZvd:
      case Family::kNegEi:
        if (spec.limits.empty())
          fitted = negative_table_fit(family == Family::kNegZv    ? NegativeKind::kZv
                                      : family == Family::kNegZvd ? NegativeKind::kZvd
                                                                  : NegativeKind::kEi,
                                      f, z, spec.peak, spec.vtol);
        range = "Tables 1-4 cover P in {1, 2, 3} (negei: vtol 0.05 or 0.1), without limits";
        break;
      case Family::kSi:
        fitted = si_fit(f, z, spec.vtol, spec.insensitivity);
        range = "Eq. 36 covers vtol = 0.05 and the two-impulse range of tree 32";
        break;
      default:
        range = std::string(to_string(family)) + " has no published fit";
        break;
    }
    if (!fitted)
      return no_solution(std::string(to_string(family)) + ": no fit for this request (" + range +
                         ")");
    out.sequence = *fitted;
    out.method = Method::kFit;
    out.checks = checks_for(out, humps);  // how far the fit misses; not enforced
    return out;
  }
  switch (family) {
    case Family::kZv:
      out.sequence = zv(f, z);
      break;
    case Family::kZvd:
      out.sequence = zvd(f, z);
      break;
    case Family::kZvdd:
      out.sequence = zvdd(f, z);
      break;
    case Family::kZvddd:
      out.sequence = zvddd(f, z);
      break;
    case Family::kMzv:
      out.sequence = mzv(f, z);
      break;
    case Family::kEi:
    case Family::kEi2:
    case Family::kEi3: {
      if (z == 0.0) {
        out.sequence = humps == 1   ? ei_undamped(f, spec.vtol)
                       : humps == 2 ? ei2_undamped(f, spec.vtol)
                       : humps == 3 ? ei3_undamped(f, spec.vtol)
                                    : ei_multi_hump_undamped(f, spec.vtol, humps);
      } else {
        auto solved = solve_hump_ei(humps, f, z, spec.vtol);
        if (!solved)
          return no_solution(std::string(to_string(family)) + ": " + solved.error().reason);
        out.sequence = solved->sequence;
        out.method = Method::kSolved;
      }
      break;
    }
    case Family::kNegZv:
    case Family::kNegZvd:
    case Family::kNegEi: {
      const NegativeKind kind = family == Family::kNegZv    ? NegativeKind::kZv
                                : family == Family::kNegZvd ? NegativeKind::kZvd
                                                            : NegativeKind::kEi;
      if (kind == NegativeKind::kZv && spec.peak < 0.5)
        fail_input(kWhere, "peak = " + format_number(spec.peak) + " must be >= 0.5 for negzv");
      if (kind == NegativeKind::kZv && z == 0.0 && spec.limits.empty()) {
        out.sequence = negative_zv_undamped(f, spec.peak);
        break;
      }
      auto solved = spec.limits.empty() ? solve_negative(kind, f, z, spec.peak, spec.vtol)
                                        : solve_negative_limited(kind, f, z, spec.peak, spec.vtol,
                                                                 spec.limits, spec.solver);
      if (!solved)
        return no_solution(std::string(to_string(family)) + ": " + solved.error().reason);
      out.sequence = solved->sequence;
      out.method = Method::kSolved;
      out.solver = solved->solver;
      break;
    }
    case Family::kSi:
    case Family::kFs:
    case Family::kLs: {
      auto solved = family == Family::kSi
                        ? (spec.max_length_s
                               ? solve_si_widest(f, z, spec.vtol, *spec.max_length_s, spec.solver)
                               : solve_si(f, z, spec.vtol, spec.insensitivity, spec.solver))
                    : family == Family::kFs
                        ? solve_fs(spec.band_low_hz, spec.band_high_hz, z, spec.vtol, spec.samples,
                                   spec.solver)
                        : solve_ls(spec.band_low_hz, spec.band_high_hz, z, spec.grid_impulses,
                                   spec.duration_s, spec.samples);
      if (!solved)
        return no_solution(std::string(to_string(family)) + ": " + solved.error().reason);
      out.sequence = solved->sequence;
      out.method = Method::kSolved;
      if (family != Family::kLs) out.solver = solved->active_set ? "active-set" : "slsqp";
      if (family == Family::kSi && spec.max_length_s)
        out.spec.insensitivity = (solved->band_high_hz - solved->band_low_hz) / f;
      break;
    }
    case Family::kUmZv: {
      auto solved = solve_umzv(f, z);
      if (!solved) return no_solution("umzv: " + solved.error().reason);
      out.sequence = solved->sequence;
      out.method = z == 0.0 ? Method::kClosedForm : Method::kSolved;
      break;
    }
  }
  out.checks = checks_for(out, humps);
  for (const ConstraintCheck& c : out.checks)
    if (!(c.residual <= 1e-9))
      return no_solution(std::string(to_string(family)) + ": constraint '" + c.name +
                         "' misses by " + format_number(c.residual));
  return out;
}

MultiMode parse_multi_mode(std::string_view name) {
  if (name == "convolve") return MultiMode::kConvolve;
  if (name == "direct") return MultiMode::kDirect;
  fail_input("shaping::parse_multi_mode",
             "multi = '" + std::string(name) + "' is not one of convolve, direct");
}

Expected<Shaper> design(Family family, const std::vector<Mode>& modes, MultiMode multi,
                        const ShaperSpec& spec) {
  constexpr const char* kWhere = "shaping::design";
  if (modes.empty()) fail_input(kWhere, "modes is empty; give at least 1 mode");
  for (std::size_t i = 0; i < modes.size(); ++i) {
    require_positive(kWhere, "modes[" + std::to_string(i) + "].frequency_hz", modes[i].frequency_hz,
                     "Hz");
    require_damping(kWhere, "modes[" + std::to_string(i) + "].zeta", modes[i].zeta);
  }
  if ((family == Family::kFs || family == Family::kLs) && modes.size() > 1)
    fail_input(kWhere, std::string(to_string(family)) +
                           " designs for a band, not for modes; give one mode (or none)");
  ShaperSpec first = spec;
  first.mode = modes.front();
  if (modes.size() == 1) return design(family, first);
  Shaper out;
  out.family = family;
  out.spec = first;
  out.modes = modes;
  if (multi == MultiMode::kConvolve) {
    out.method = Method::kClosedForm;
    for (std::size_t i = 0; i < modes.size(); ++i) {
      ShaperSpec one = spec;
      one.mode = modes[i];
      auto s = design(family, one);
      if (!s) return no_solution("mode " + std::to_string(i) + ": " + s.error().reason);
      out.sequence = i == 0 ? s->sequence : convolve(out.sequence, s->sequence);
      if (s->method == Method::kFit || out.method == Method::kFit) {
        out.method = Method::kFit;
      } else if (s->method == Method::kSolved) {
        out.method = Method::kSolved;
      }
      for (ConstraintCheck c : s->checks) {
        c.name = "mode " + std::to_string(i) + " (alone): " + c.name;
        out.checks.push_back(c);
      }
    }
  } else {
    if (family != Family::kZv && family != Family::kZvd)
      fail_input(kWhere, "multi = direct applies to families zv and zvd, not " +
                             std::string(to_string(family)));
    if (spec.solver != BandSolver::kFast)
      refuse_solver(kWhere, spec.solver, "not to multi = direct (one solver)");
    if (spec.fit) {
      if (family != Family::kZvd || modes.size() != 2)
        return no_solution(std::string(to_string(family)) + " direct, " +
                           std::to_string(modes.size()) +
                           " modes: no published fit (Eq. 14 is the two-mode zvd fit)");
      out.sequence = two_mode_zvd_fit(modes[0], modes[1]);
      out.method = Method::kFit;
    } else {
      auto solved = solve_multi_mode_direct(modes, family == Family::kZvd ? 1 : 0);
      if (!solved)
        return no_solution(std::string(to_string(family)) + " direct: " + solved.error().reason);
      out.sequence = solved->sequence;
      out.method = modes.size() == 2 && modes[0].zeta == 0.0 && modes[1].zeta == 0.0
                       ? Method::kClosedForm
                       : Method::kSolved;
    }
  }
  // The combined sequence against every mode.
  out.checks.erase(std::remove_if(out.checks.begin(), out.checks.end(),
                                  [](const ConstraintCheck& c) {
                                    return c.name.find("(alone)") == std::string::npos;
                                  }),
                   out.checks.end());
  add(out.checks, "unity gain", out.sequence.gain(), 1.0);
  add(out.checks, "first impulse at t = 0", out.sequence[0].time_s, 0.0);
  const bool zero_type = !uses_vtol(family);
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const double v = residual_vibration(out.sequence, modes[i].frequency_hz, modes[i].zeta);
    if (zero_type) {
      add(out.checks, "residual at mode " + std::to_string(i), v, 0.0);
    } else {
      add(out.checks, "residual at mode " + std::to_string(i) + " <= V", v, spec.vtol, true);
    }
    if (family == Family::kZvd && multi == MultiMode::kDirect)
      add(out.checks, "derivative 1 of the vibration vector at mode " + std::to_string(i),
          vibration_derivative(out.sequence, modes[i].frequency_hz, modes[i].zeta, 1), 0.0);
  }
  if (out.method == Method::kFit) return out;  // the checks say how far the fit misses
  for (const ConstraintCheck& c : out.checks)
    if (!(c.residual <= 1e-9))
      return no_solution(std::string(to_string(family)) + ": constraint '" + c.name +
                         "' misses by " + format_number(c.residual));
  return out;
}

}  // namespace quell::shaping
