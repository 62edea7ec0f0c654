// Constant-amplitude (bang-bang) shapers: the report's switch times and Table 6, solved and
// then cross-checked by simulating the two-mass system of FIG. 25 in closed form.
#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "quell/core/units.hpp"
#include "quell/dynamics/two_mass.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/cap.hpp"
#include "quell/shaping/design.hpp"

using namespace quell;
using namespace quell::shaping;
using ::testing::HasSubstr;

namespace {

// The report's benchmark, m1 = m2 = k = x_d = 1, u_max = 1.
CapSpec benchmark(CapFamily family) {
  const dynamics::TwoMassModel m;
  CapSpec s;
  s.family = family;
  s.frequency_hz = m.flexible_frequency_hz();
  s.total_mass_kg = m.total_mass_kg();
  return s;
}

dynamics::ForceHistory force_of(const CapShaper& s) {
  dynamics::ForceHistory f;
  double level = 0;
  for (const Impulse& i : s.switches) {
    level += i.amplitude;
    f.switches.push_back({i.time_s, level * s.spec.force_limit_n});
  }
  return f;
}

struct Simulated {
  dynamics::TwoMassState end;
  double residual = 0;  // stretch amplitude after the last switch / a step's
};

Simulated simulate(const dynamics::TwoMassModel& m, const CapShaper& s) {
  Simulated out;
  out.end = dynamics::simulate_to(m, force_of(s), s.move_time_s);
  out.residual =
      dynamics::stretch_amplitude_m(m, out.end, 0.0) / m.step_vibration_m(s.spec.force_limit_n);
  return out;
}

double max_residual(const CapShaper& s) {
  double worst = 0;
  for (const auto& c : s.checks) worst = std::max(worst, c.residual);
  return worst;
}

void expect_times(const CapShaper& s, const std::vector<double>& report, double tol) {
  ASSERT_EQ(s.switches.size(), report.size());
  for (std::size_t i = 0; i < report.size(); ++i)
    EXPECT_NEAR(s.switches[i].time_s, report[i], tol) << "switch " << i + 1;
}

// A solved shaper reaches x_d at rest, both masses, with the vibration the solver promised.
void expect_simulation_agrees(const dynamics::TwoMassModel& m, const CapShaper& s) {
  const Simulated sim = simulate(m, s);
  const double scale = s.spec.motion == CapMotion::kRestToRest ? s.spec.distance_m : 1.0;
  const double vib = cap_residual(s.switches, s.spec.frequency_hz);
  EXPECT_NEAR(sim.residual, vib, 1e-9);
  // Each mass is off the centre of mass by at most its share of the ringing stretch.
  const double ring = vib * m.step_vibration_m(s.spec.force_limit_n);
  if (s.spec.motion == CapMotion::kRestToRest) {
    EXPECT_NEAR(sim.end.x1_m, s.spec.distance_m, ring + 1e-9 * scale);
    EXPECT_NEAR(sim.end.x2_m, s.spec.distance_m, ring + 1e-9 * scale);
    const double xc = (m.m1_kg * sim.end.x1_m + m.m2_kg * sim.end.x2_m) / m.total_mass_kg();
    EXPECT_NEAR(xc, s.spec.distance_m, 1e-9 * scale);
    const double vc = (m.m1_kg * sim.end.v1_m_s + m.m2_kg * sim.end.v2_m_s) / m.total_mass_kg();
    EXPECT_NEAR(vc * s.move_time_s, 0.0, 1e-9 * scale);
  } else {
    const double vc = (m.m1_kg * sim.end.v1_m_s + m.m2_kg * sim.end.v2_m_s) / m.total_mass_kg();
    EXPECT_NEAR(vc, s.spec.velocity_m_s, 1e-9 * s.spec.velocity_m_s);
  }
  if (vib < 1e-9) {
    EXPECT_NEAR(sim.end.v1_m_s, sim.end.v2_m_s, 1e-8 * (1 + std::abs(sim.end.v1_m_s)));
    EXPECT_NEAR(sim.end.x1_m, sim.end.x2_m, 1e-8 * (1 + std::abs(sim.end.x1_m)));
  }
}

}  // namespace

// Report: ZV [0, 1.00268, 2.10893, 3.21518, 4.21786] (Liu and Wie). Solved to 1e-15 the last
// two are 3.2151881 and 4.2178665: the printed digits are truncated, not rounded, so the
// tolerance is one unit of the last printed place.
TEST(Cap, ZvRestToRestReproducesTheReport) {
  const auto s = design_cap(benchmark(CapFamily::kZv));
  ASSERT_TRUE(s) << s.error().reason;
  expect_times(*s, {0, 1.00268, 2.10893, 3.21518, 4.21786}, 1e-5);
  EXPECT_EQ(s->switches[1].amplitude, -2.0);
  EXPECT_LE(max_residual(*s), 1e-9);
  expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
  EXPECT_NEAR(s->move_time_s, 4.218, 5e-4);  // "4.218 sec."
}

// Report: ZVD [0, 0.7124, 1.6563, 2.9330, 4.2097, 5.1536, 5.8660]. Solved: t5 = 4.2096133
// (= t7 - t3 by symmetry, 5.8659584 - 1.6563451), so the printed 4.2097 is one unit off in
// the last place; the other six agree to the printed rounding (5e-5).
TEST(Cap, ZvdRestToRestReproducesTheReport) {
  const auto s = design_cap(benchmark(CapFamily::kZvd));
  ASSERT_TRUE(s) << s.error().reason;
  expect_times(*s, {0, 0.7124, 1.6563, 2.9330, 4.2096, 5.1536, 5.8660}, 5e-5);
  EXPECT_NEAR(s->switches[4].time_s, 4.2097, 1e-4);  // the report's value, one unit off
  EXPECT_LE(max_residual(*s), 1e-9);
  expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
}

// Report: EI (V = 5%) [0, 0.7188, 1.6731, 2.9465, 4.2199, 5.1742, 5.8930]: all seven agree
// to the printed rounding; V = 0.05 exactly at the mode with zero slope, zeros either side.
TEST(Cap, EiRestToRestReproducesTheReport) {
  const auto s = design_cap(benchmark(CapFamily::kEi));
  ASSERT_TRUE(s) << s.error().reason;
  expect_times(*s, {0, 0.7188, 1.6731, 2.9465, 4.2199, 5.1742, 5.8930}, 5e-5);
  EXPECT_LE(max_residual(*s), 1e-9);
  ASSERT_EQ(s->zero_ratios.size(), 2u);
  EXPECT_LT(s->zero_ratios[0], 1.0);
  EXPECT_GT(s->zero_ratios[1], 1.0);
  EXPECT_NEAR(cap_residual(s->switches, s->spec.frequency_hz), 0.05, 1e-12);
  expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
  const Simulated sim = simulate(dynamics::TwoMassModel{}, *s);
  EXPECT_NEAR(sim.residual, 0.05, 1e-9);  // the simulated ringing is the designed 5%
}

// Table 6, 5% insensitivity of the constant-magnitude shapers: report 0.0191, 0.1505, 0.2118.
//   ZV:  0.018832 (0.99044 to 1.00927); the report's band 0.9903 to 1.0094 is wider at both
//        edges by 1.4e-4, and the published times give the same 0.01884: not reproduced.
//   ZVD: 0.15094 (0.91931 to 1.07025) for the exact shaper; the report's 0.1505
//        (0.9195 to 1.0700) is what its times rounded to 4 decimals give (0.15048).
//   EI:  0.21185 (0.88387 to 1.09573): the report's 0.2118 (0.8839 to 1.0957) to all digits.
TEST(Cap, Table6Insensitivity) {
  auto band = [](CapFamily f) {
    const auto s = design_cap(benchmark(f));
    EXPECT_TRUE(s);
    return *cap_insensitivity(*s, 0.05);
  };
  const InsensitivityBand zv = band(CapFamily::kZv), zvd = band(CapFamily::kZvd),
                          ei = band(CapFamily::kEi);
  EXPECT_NEAR(zv.width, 0.018832, 1e-6);
  EXPECT_NEAR(zv.width, 0.0191, 3e-4);  // the report's value, 1.4% wider
  EXPECT_NEAR(zvd.width, 0.15094, 1e-5);
  EXPECT_NEAR(ei.width, 0.2118, 1e-4);
  EXPECT_NEAR(ei.low, 0.8839, 5e-5);
  EXPECT_NEAR(ei.high, 1.0957, 5e-5);
  // The report's ZVD number from its own rounded times.
  CapShaper rounded = *design_cap(benchmark(CapFamily::kZvd));
  const std::vector<double> t{0, 0.7124, 1.6563, 2.9330, 4.2097, 5.1536, 5.8660};
  for (std::size_t i = 0; i < t.size(); ++i) rounded.switches[i].time_s = t[i];
  const auto r = cap_insensitivity(rounded, 0.05);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->width, 0.1505, 5e-5);  // 0.150476
  EXPECT_NEAR(r->low, 0.9195, 1e-4);    // 0.919559: the report truncates
  EXPECT_NEAR(r->high, 1.0700, 5e-5);   // 1.070035
  // The report's ranking: EI 1.4 times ZVD and 11.1 times ZV (ZVD 7.9 times ZV); with the
  // exact ZV the ratios are 11.2 and 8.0.
  EXPECT_NEAR(ei.width / zvd.width, 1.4, 0.05);
  EXPECT_NEAR(ei.width / zv.width, 11.25, 0.05);
}

// Table 6's first column, variable-magnitude shapers (report 0.065, 0.287, 0.399) from the
// existing closed forms, and the "reduction in insensitivity" column (71%, 48%, 47%).
TEST(Cap, Table6VariableMagnitudeComparison) {
  auto width = [](Family f) {
    ShaperSpec spec;
    spec.mode = {1.0, 0.0};
    const auto s = design(f, spec);
    EXPECT_TRUE(s);
    return insensitivity(s->sequence, 1.0, 0.0, 0.05)->width;
  };
  const double zv = width(Family::kZv), zvd = width(Family::kZvd), ei = width(Family::kEi);
  // ZV: 4 asin(0.05) / pi = 0.0637; the report prints 0.065.
  EXPECT_NEAR(zv, 4 * std::asin(0.05) / kPi, 1e-8);  // band edges found to 1e-9
  EXPECT_NEAR(zvd, 0.287, 3e-3);
  EXPECT_NEAR(ei, 0.399, 3e-3);
  const auto cap = [](CapFamily f) {
    return cap_insensitivity(*design_cap(benchmark(f)), 0.05)->width;
  };
  EXPECT_NEAR(1 - cap(CapFamily::kZv) / zv, 0.71, 0.02);
  EXPECT_NEAR(1 - cap(CapFamily::kZvd) / zvd, 0.48, 0.01);
  EXPECT_NEAR(1 - cap(CapFamily::kEi) / ei, 0.47, 0.01);
}

// Undamped rest-to-rest shapers are symmetric in time (t_i + t_(n+1-i) = t_n): the solver
// imposes this only for ZV's closed form, so it is an independent check for ZVD and EI.
TEST(Cap, RestToRestShapersAreTimeSymmetric) {
  for (CapFamily f : {CapFamily::kZv, CapFamily::kZvd, CapFamily::kEi}) {
    for (double x : {0.1, 1.0, 3.0}) {
      CapSpec spec = benchmark(f);
      spec.distance_m = x;
      const auto s = design_cap(spec);
      ASSERT_TRUE(s) << s.error().reason;
      const auto& sw = s->switches;
      for (std::size_t i = 0; i < sw.size(); ++i)
        EXPECT_NEAR(sw[i].time_s + sw[sw.size() - 1 - i].time_s, s->move_time_s, 1e-9);
    }
  }
}

// Warm (closed form / published start), cold (continuation in distance) and the multi-start
// search without published data find the same shaper: the continued branch is the shortest
// root the search finds, the numerical stand-in for the report's minimisation (Eq. 6).
TEST(Cap, WarmColdAndSearchAgree) {
  for (CapFamily f : {CapFamily::kZv, CapFamily::kZvd, CapFamily::kEi}) {
    for (double x : {0.01, 0.1, 0.5, 1.0, 3.0}) {
      SCOPED_TRACE(std::string(to_string(f)) + " x_d " + std::to_string(x));
      CapSpec spec = benchmark(f);
      spec.distance_m = x;
      const auto warm = design_cap(spec, SolverStart::kWarm);
      const auto cold = design_cap(spec, SolverStart::kCold);
      const auto found = search_cap(spec);
      ASSERT_TRUE(warm && cold && found);
      EXPECT_NE(warm->start, "search");
      EXPECT_NEAR(warm->move_time_s, cold->move_time_s, 1e-9);
      EXPECT_NEAR(warm->move_time_s, found->move_time_s, 1e-9);
      for (std::size_t i = 0; i < warm->switches.size(); ++i)
        EXPECT_NEAR(warm->switches[i].time_s, found->switches[i].time_s, 1e-8);
    }
  }
}

// The ZVD branch ends at d = 4 pi^2 (x_d = pi^2 here): the inner pulses shrink to zero width
// and the shaper becomes the plain bang-bang with one flexible period per pulse (its
// vibration vector (1 - e^{i w T})^2 has a double zero). Beyond it the search answers with an
// asymmetric shaper (9.9944 s at x_d = 1.01 pi^2; the same length was the best of 20,000
// random starts in a separate run), whose mirror image in time is a shaper too.
TEST(Cap, ZvdBranchEndsAtThePlainBangBang) {
  CapSpec spec = benchmark(CapFamily::kZvd);
  spec.distance_m = kPi * kPi * (1 - 1e-4);
  const auto s = design_cap(spec, SolverStart::kCold);
  ASSERT_TRUE(s) << s.error().reason;
  EXPECT_EQ(s->start, "continuation");
  const double period = 1.0 / spec.frequency_hz;
  EXPECT_NEAR(s->move_time_s, 2 * period, 1e-3 * period);
  EXPECT_LT(s->switches[2].time_s - s->switches[1].time_s, 1e-2 * period);
  spec.distance_m = kPi * kPi * 1.01;
  const auto beyond = design_cap(spec);
  ASSERT_TRUE(beyond) << beyond.error().reason;
  EXPECT_EQ(beyond->start, "search");
  EXPECT_NEAR(beyond->move_time_s, 9.9944, 1e-4);
  EXPECT_LE(max_residual(*beyond), 1e-9);
  expect_simulation_agrees(dynamics::TwoMassModel{}, *beyond);
  // Asymmetric; reversed in time (amplitudes are symmetric) it meets the same constraints.
  const auto& sw = beyond->switches;
  EXPECT_GT(std::abs(sw[1].time_s + sw[5].time_s - beyond->move_time_s), 0.1);
  CapShaper mirror = *beyond;
  for (std::size_t i = 0; i < sw.size(); ++i)
    mirror.switches[i].time_s = beyond->move_time_s - sw[sw.size() - 1 - i].time_s;
  EXPECT_LT(cap_residual(mirror.switches, spec.frequency_hz), 1e-9);
  expect_simulation_agrees(dynamics::TwoMassModel{}, mirror);
}

// Seeded random plants and moves: every returned shaper meets every constraint, and the
// closed-form simulation of the plant ends where the solver says.
TEST(Cap, RandomPlantsMeetEveryConstraintAndSimulationAgrees) {
  const unsigned seed = 4242;
  std::mt19937 rng(seed);
  // d (rest to rest) and v (constant velocity) log-uniform in [0.05, 20]: inside and beyond
  // the published branches.
  std::uniform_real_distribution<double> mass(0.2, 5.0), stiff(0.2, 50.0), force(0.5, 3.0),
      log_d(std::log(0.05), std::log(20.0)), log_v(std::log(0.05), std::log(20.0));
  for (int c = 0; c < 12; ++c) {
    const dynamics::TwoMassModel m{mass(rng), mass(rng), stiff(rng)};
    const double umax = force(rng), d_rest = std::exp(log_d(rng)), d_cv = std::exp(log_v(rng));
    for (CapFamily f : {CapFamily::kZv, CapFamily::kZvd, CapFamily::kEi}) {
      for (CapMotion motion : {CapMotion::kRestToRest, CapMotion::kConstantVelocity}) {
        const double d = motion == CapMotion::kRestToRest ? d_rest : d_cv;
        SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(c) + " " +
                     std::string(to_string(f)) + (motion == CapMotion::kRestToRest ? "" : " cv"));
        CapSpec spec;
        spec.family = f;
        spec.motion = motion;
        spec.frequency_hz = m.flexible_frequency_hz();
        spec.total_mass_kg = m.total_mass_kg();
        spec.force_limit_n = umax;
        const double w = m.flexible_omega_rad_s();
        // The distance / velocity that gives the drawn non-dimensional parameter.
        spec.distance_m = d * umax / (m.total_mass_kg() * w * w);
        spec.velocity_m_s = d * umax / (m.total_mass_kg() * w);
        EXPECT_NEAR(cap_parameter(spec), d, 1e-12 * d);
        const auto s = design_cap(spec);
        ASSERT_TRUE(s) << s.error().reason;
        EXPECT_LE(max_residual(*s), 1e-9);
        EXPECT_DOUBLE_EQ(s->switches.front().time_s, 0.0);
        for (std::size_t i = 1; i < s->switches.size(); ++i)
          EXPECT_GT(s->switches[i].time_s, s->switches[i - 1].time_s);
        expect_simulation_agrees(m, *s);
      }
    }
  }
}

// Constant velocity, on-off (CVCAPZV.gms, amplitudes [1, -1, 1, -1]): the closed form (two
// equal pulses half a period apart) is also the shortest root of the search.
TEST(Cap, ConstantVelocityOnOffZv) {
  CapSpec spec = benchmark(CapFamily::kZv);
  spec.motion = CapMotion::kConstantVelocity;
  spec.velocity_m_s = 1.0;  // DESVEL = 1 of CVCAPZV.gms
  const auto s = design_cap(spec);
  ASSERT_TRUE(s) << s.error().reason;
  EXPECT_EQ(s->start, "closed-form");
  const double w = std::sqrt(2.0);
  // Pulses of width M v / (2 u) = 1 s, the second starting half a period (pi / w) later.
  expect_times(*s, {0.0, 1.0, kPi / w, kPi / w + 1.0}, 1e-12);
  const auto found = search_cap(spec);
  ASSERT_TRUE(found);
  EXPECT_NEAR(found->move_time_s, s->move_time_s, 1e-9);
  expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
  for (const Impulse& i : s->switches) EXPECT_EQ(std::abs(i.amplitude), 1.0);
}

TEST(Cap, ConstantVelocityBangBangAndHigherFamilies) {
  for (CapPulses pulses : {CapPulses::kOnOff, CapPulses::kBangBang}) {
    for (CapFamily f : {CapFamily::kZv, CapFamily::kZvd, CapFamily::kEi}) {
      CapSpec spec = benchmark(f);
      spec.motion = CapMotion::kConstantVelocity;
      spec.pulses = pulses;
      const auto s = design_cap(spec);
      ASSERT_TRUE(s) << s.error().reason;
      EXPECT_LE(max_residual(*s), 1e-9);
      EXPECT_EQ(s->switches.back().amplitude, -1.0);
      expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
      // The force never leaves its levels: {0, u} on-off, {-u, 0, u} bang-bang.
      double level = 0;
      for (const Impulse& i : s->switches) {
        level += i.amplitude;
        EXPECT_TRUE(level == 1.0 || level == 0.0 ||
                    (pulses == CapPulses::kBangBang && level == -1.0));
      }
    }
  }
}

// Multi-hump CAP EI (CV2HMPEI's constraint set, rest to rest): 2Q + 5 switches, humps at V,
// zeros between and outside; insensitivity grows with Q.
TEST(Cap, MultiHumpEi) {
  double previous = 0;
  for (int q = 1; q <= kMaxCapHumps; ++q) {
    SCOPED_TRACE("humps " + std::to_string(q));
    CapSpec spec = benchmark(CapFamily::kEi);
    spec.humps = q;
    const auto s = design_cap(spec);
    ASSERT_TRUE(s) << s.error().reason;
    EXPECT_EQ(s->switches.size(), static_cast<std::size_t>(2 * q + 5));
    EXPECT_LE(max_residual(*s), 1e-9);
    EXPECT_EQ(s->zero_ratios.size() + s->hump_ratios.size(), static_cast<std::size_t>(2 * q));
    const auto band = cap_insensitivity(*s, 0.05);
    ASSERT_TRUE(band);
    EXPECT_GT(band->width, previous * 1.3);
    previous = band->width;
    expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
  }
  // Measured: 0.2118, 0.4768, 0.7107.
  EXPECT_NEAR(previous, 0.7107, 1e-3);
}

// FIG. 28: ZVD and EI shapers for k = 1 run on plants with k = 1.0, 0.9, 0.8, 0.7. The report
// says the EI envelope on the residual vibration is 32% lower; simulated, the largest residual
// (at k = 0.7) is 24.9% lower (0.0454 m vs 0.0604 m for x2). The sensitivity curves cross at
// 0.9450 w and 1.0500 w (report: ZVD better only from 0.945 w to 1.050 w).
TEST(Cap, Fig28EnvelopeEiVersusZvd) {
  const auto zvd = design_cap(benchmark(CapFamily::kZvd));
  const auto ei = design_cap(benchmark(CapFamily::kEi));
  ASSERT_TRUE(zvd && ei);
  auto envelope = [](const CapShaper& s) {
    double worst = 0;
    for (double k : {1.0, 0.9, 0.8, 0.7}) {
      const dynamics::TwoMassModel m{1.0, 1.0, k};
      const auto end = dynamics::simulate_to(m, force_of(s), s.move_time_s);
      // x2 rings about the centre of mass with (m1 / M) of the stretch.
      worst = std::max(worst, 0.5 * dynamics::stretch_amplitude_m(m, end, 0.0));
    }
    return worst;
  };
  const double e_zvd = envelope(*zvd), e_ei = envelope(*ei);
  EXPECT_NEAR(e_zvd, 0.0604, 1e-4);
  EXPECT_NEAR(e_ei, 0.0454, 1e-4);
  EXPECT_NEAR(1 - e_ei / e_zvd, 0.249, 2e-3);
  // Crossings of the two sensitivity curves.
  const double f = zvd->spec.frequency_hz;
  auto diff = [&](double r) {
    return cap_residual(ei->switches, r * f) - cap_residual(zvd->switches, r * f);
  };
  auto cross = [&](double lo, double hi) {
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((diff(mid) > 0) == (diff(lo) > 0) ? lo : hi) = mid;
    }
    return lo;
  };
  EXPECT_NEAR(cross(0.90, 0.99), 0.945, 1e-4);
  EXPECT_NEAR(cross(1.01, 1.08), 1.050, 1e-4);
}

TEST(Cap, RejectsBadInputNamingTheParameter) {
  CapSpec spec = benchmark(CapFamily::kEi);
  spec.distance_m = -1.0;
  try {
    (void)design_cap(spec);
    FAIL() << "negative distance accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("distance_m = -1 m must be finite and > 0"));
  }
  spec = benchmark(CapFamily::kEi);
  spec.vtol = 1.5;
  EXPECT_THROW((void)design_cap(spec), std::invalid_argument);
  spec = benchmark(CapFamily::kEi);
  spec.humps = 4;
  try {
    (void)design_cap(spec);
    FAIL() << "humps = 4 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("humps = 4 must be in [1, 3]"));
  }
  spec = benchmark(CapFamily::kZv);
  spec.force_limit_n = NAN;
  EXPECT_THROW((void)design_cap(spec), std::invalid_argument);
  EXPECT_THROW(parse_cap_family("zvdd"), std::invalid_argument);
  EXPECT_EQ(parse_cap_family("ei"), CapFamily::kEi);
  EXPECT_EQ(parse_cap_pulses("bang-bang"), CapPulses::kBangBang);
  EXPECT_EQ(cap_amplitudes(CapFamily::kZvd, CapMotion::kRestToRest, CapPulses::kOnOff),
            (std::vector<double>{1, -2, 2, -2, 2, -2, 1}));
  EXPECT_EQ(cap_amplitudes(CapFamily::kZv, CapMotion::kConstantVelocity, CapPulses::kOnOff),
            (std::vector<double>{1, -1, 1, -1}));
  EXPECT_EQ(cap_amplitudes(CapFamily::kZv, CapMotion::kConstantVelocity, CapPulses::kBangBang),
            (std::vector<double>{1, -2, 2, -1}));
}

// EI for other vibration limits (continued in V from the published V = 5% shaper or solved
// straight from it): vibration V at the mode, zeros either side, band at level V widening
// with V.
TEST(Cap, EiOtherVibrationLimits) {
  double previous = 0;
  for (double v : {0.02, 0.05, 0.1, 0.2}) {
    SCOPED_TRACE("V " + std::to_string(v));
    CapSpec spec = benchmark(CapFamily::kEi);
    spec.vtol = v;
    for (SolverStart start : {SolverStart::kWarm, SolverStart::kCold}) {
      const auto s = design_cap(spec, start);
      ASSERT_TRUE(s) << s.error().reason;
      EXPECT_LE(max_residual(*s), 1e-9);
      EXPECT_NEAR(cap_residual(s->switches, spec.frequency_hz), v, 1e-12);
      EXPECT_NEAR(simulate(dynamics::TwoMassModel{}, *s).residual, v, 1e-9);
      const auto band = cap_insensitivity(*s, v);
      ASSERT_TRUE(band) << band.error().reason;
      EXPECT_GT(band->width, previous);
      if (start == SolverStart::kCold) previous = band->width;
    }
  }
  // Below the mode's own vibration there is no band, and the reason says so.
  const auto s = design_cap(benchmark(CapFamily::kEi));
  const auto none = cap_insensitivity(*s, 0.04);
  ASSERT_FALSE(none);
  EXPECT_THAT(none.error().reason, HasSubstr("above the level 0.04"));
}

// CV2HMPEI.gms's family: two-hump EI accelerating to a constant velocity (2Q + 4 = 8
// switches), both pulse patterns; measured 5% insensitivity 0.524 (on-off), 0.500 (bang-bang).
TEST(Cap, ConstantVelocityTwoHumpEi) {
  for (CapPulses pulses : {CapPulses::kOnOff, CapPulses::kBangBang}) {
    CapSpec spec = benchmark(CapFamily::kEi);
    spec.motion = CapMotion::kConstantVelocity;
    spec.pulses = pulses;
    spec.humps = 2;
    const auto s = design_cap(spec);
    ASSERT_TRUE(s) << s.error().reason;
    EXPECT_EQ(s->switches.size(), 8u);
    EXPECT_LE(max_residual(*s), 1e-9);
    EXPECT_EQ(s->zero_ratios.size(), 2u);
    EXPECT_EQ(s->hump_ratios.size(), 2u);
    expect_simulation_agrees(dynamics::TwoMassModel{}, *s);
    const auto band = cap_insensitivity(*s, 0.05);
    ASSERT_TRUE(band);
    EXPECT_NEAR(band->width, pulses == CapPulses::kOnOff ? 0.524 : 0.500, 1e-3);
  }
}

// CAPEI.gms (Appendix A): WDH = 2 Hz, V = 0.05, FINPOS = 0.07032 (OCR ",07032"), and initial
// guesses T = [0, 0.179, 0.236, 0.441, 0.646, 0.703, 0.882] (s), zero guesses 0.95 and 1.05 w.
// The guesses are the solution for FINPOS = (1/4) sum A_i t_i^2, i.e. x_d = FINPOS with
// M / u_max = 2 (the benchmark's masses): solved, they agree to their 3 printed decimals.
TEST(Cap, CapeiScriptCase) {
  const double w = 4 * kPi;  // 2 Hz
  const dynamics::TwoMassModel m{1.0, 1.0, 0.5 * w * w};
  CapSpec spec;
  spec.family = CapFamily::kEi;
  spec.frequency_hz = m.flexible_frequency_hz();
  spec.total_mass_kg = m.total_mass_kg();
  spec.distance_m = 0.07032;
  EXPECT_NEAR(spec.frequency_hz, 2.0, 1e-12);
  const auto s = design_cap(spec);
  ASSERT_TRUE(s) << s.error().reason;
  expect_times(*s, {0, 0.179, 0.236, 0.441, 0.646, 0.703, 0.882}, 1e-3);
  ASSERT_EQ(s->zero_ratios.size(), 2u);
  EXPECT_NEAR(s->zero_ratios[0], 0.95, 0.015);
  EXPECT_NEAR(s->zero_ratios[1], 1.05, 0.015);
  EXPECT_LE(max_residual(*s), 1e-9);
  expect_simulation_agrees(m, *s);
}
