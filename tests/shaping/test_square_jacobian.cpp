// Newton with the square solver's analytic Jacobian: from perturbed good starts it converges
// quadratically, so each problem class reaches the 1e-12 target in a handful of iterations.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "quell/shaping/cap.hpp"
#include "quell/shaping/hump_ei.hpp"
#include "quell/shaping/multi_mode.hpp"
#include "quell/shaping/negative.hpp"
#include "quell/shaping/square_solver.hpp"

using namespace quell::shaping;

namespace {

constexpr int kMaxIterations = 6;  // 4-5 measured from the 2e-3 perturbations

// Relative perturbation of every unknown (amplitudes only when they are free; t_1 stays 0).
SquareState perturbed(const SquareProblem& p, SquareState s, double size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-size, size);
  for (std::size_t i = 0; i < s.impulses.size(); ++i) {
    if (p.fixed_amplitudes.empty()) s.impulses[i].amplitude *= 1.0 + u(rng);
    if (i > 0) s.impulses[i].time_s *= 1.0 + u(rng);
  }
  for (double& r : s.zero_ratios) r *= 1.0 + u(rng);
  for (double& r : s.hump_ratios) r *= 1.0 + u(rng);
  return s;
}

// Solves from several perturbations of `exact` and checks fast convergence back to it.
void expect_fast_convergence(const SquareProblem& p, double f, double zeta,
                             const SquareState& exact, double size = 2e-3) {
  const double t_end = exact.impulses.back().time_s;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto solved = solve_square(p, f, zeta, perturbed(p, exact, size, seed));
    ASSERT_TRUE(solved) << solved.error().reason;
    EXPECT_LT(solved->max_equation_error, 1e-12);
    EXPECT_LE(solved->newton_iterations, kMaxIterations);
    const SquareState& st = solved->state;
    ASSERT_EQ(st.impulses.size(), exact.impulses.size());
    for (std::size_t i = 0; i < st.impulses.size(); ++i) {
      EXPECT_NEAR(st.impulses[i].time_s, exact.impulses[i].time_s, 1e-8 * t_end);
      EXPECT_NEAR(st.impulses[i].amplitude, exact.impulses[i].amplitude, 1e-8);
    }
    for (std::size_t j = 0; j < st.zero_ratios.size(); ++j)
      EXPECT_NEAR(st.zero_ratios[j], exact.zero_ratios[j], 1e-8);
    for (std::size_t j = 0; j < st.hump_ratios.size(); ++j)
      EXPECT_NEAR(st.hump_ratios[j], exact.hump_ratios[j], 1e-8);
  }
}

// The square problem solve_hump_ei builds, and its verified solution as a state.
void check_hump_ei(int humps, double f, double zeta, double vtol) {
  SCOPED_TRACE("humps " + std::to_string(humps) + ", zeta " + std::to_string(zeta));
  const auto ref = solve_hump_ei(humps, f, zeta, vtol);
  ASSERT_TRUE(ref) << ref.error().reason;
  SquareProblem p;
  p.impulses = static_cast<std::size_t>(humps) + 2;
  p.at_model = humps % 2 == 0 ? ModelCondition::kZero : ModelCondition::kHump;
  p.vtol = vtol;
  p.free_zeros = ref->zero_ratios.size();
  p.free_humps = ref->hump_ratios.size();
  const SquareState exact{ref->sequence.impulses(), ref->zero_ratios, ref->hump_ratios};
  expect_fast_convergence(p, f, zeta, exact);
}

// Packed unknowns of p at a random point: amplitudes in [-0.5, 1] (when free), increasing
// times with gaps in [0.3, 2], free zero and hump ratios in [0.6, 1.6].
std::vector<double> random_unknowns(const SquareProblem& p, std::mt19937& rng) {
  std::uniform_real_distribution<double> amp(-0.5, 1.0), gap(0.3, 2.0), ratio(0.6, 1.6);
  std::vector<double> z(unknown_count(p));
  std::size_t k = 0;
  if (p.fixed_amplitudes.empty())
    for (std::size_t i = 0; i < p.impulses; ++i) z[k++] = amp(rng);
  double t = 0.0;
  for (std::size_t i = 1; i < p.impulses; ++i) z[k++] = (t += gap(rng));
  for (; k < z.size(); ++k) z[k] = ratio(rng);
  return z;
}

}  // namespace

TEST(SquareJacobian, FreeAmplitudesHumpAtModelWithFreeZerosAndHumps) {
  check_hump_ei(1, 2.0, 0.1, 0.05);
  check_hump_ei(3, 2.0, 0.1, 0.05);
  check_hump_ei(3, 1.5, 0.2, 0.05);
  check_hump_ei(3, 1.0, 0.0, 0.05);
}

TEST(SquareJacobian, FreeAmplitudesZeroAtModelWithFreeZerosAndHumps) {
  check_hump_ei(2, 3.0, 0.15, 0.05);
  check_hump_ei(4, 1.0, 0.1, 0.05);
}

TEST(SquareJacobian, FixedAmplitudesZeroWithDerivative) {
  // Negative ZVD: [P, -2P, 2P, -2P, P+1], zero vibration and zero derivative at the mode.
  for (double peak : {1.0, 2.0, 1.5}) {
    for (double zeta : {0.0, 0.1, 0.2}) {
      SCOPED_TRACE("peak " + std::to_string(peak) + ", zeta " + std::to_string(zeta));
      const auto ref = solve_negative(NegativeKind::kZvd, 2.0, zeta, peak);
      ASSERT_TRUE(ref) << ref.error().reason;
      SquareProblem p;
      p.fixed_amplitudes = negative_amplitudes(NegativeKind::kZvd, peak);
      ASSERT_EQ(p.fixed_amplitudes,
                (std::vector<double>{peak, -2 * peak, 2 * peak, -2 * peak, peak + 1}));
      p.impulses = p.fixed_amplitudes.size();
      p.model_derivatives = 1;
      expect_fast_convergence(p, 2.0, zeta, {ref->sequence.impulses(), {}, {}});
    }
  }
}

TEST(SquareJacobian, FixedAmplitudesHumpAtModelWithTwoFreeZeros) {
  // Negative EI: hump at the mode, zeros at one lower and one higher frequency.
  for (double peak : {1.0, 2.0}) {
    for (double zeta : {0.0, 0.1}) {
      SCOPED_TRACE("peak " + std::to_string(peak) + ", zeta " + std::to_string(zeta));
      const auto ref = solve_negative(NegativeKind::kEi, 1.0, zeta, peak, 0.05);
      ASSERT_TRUE(ref) << ref.error().reason;
      SquareProblem p;
      p.fixed_amplitudes = negative_amplitudes(NegativeKind::kEi, peak);
      p.impulses = p.fixed_amplitudes.size();
      p.at_model = ModelCondition::kHump;
      p.vtol = 0.05;
      p.free_zeros = 2;
      expect_fast_convergence(p, 1.0, zeta, {ref->sequence.impulses(), ref->zero_ratios, {}});
    }
  }
}

TEST(SquareJacobian, ExtraModeWithDerivative) {
  // Two-mode ZVD direct: five free impulses, zero + derivative at both modes, each with its
  // own damping.
  const std::vector<std::pair<Mode, Mode>> cases{
      {{1.0, 0.05}, {2.7, 0.1}}, {{2.0, 0.0}, {5.0, 0.0}}, {{1.0, 0.1}, {2.4, 0.02}}};
  for (const auto& [lo, hi] : cases) {
    SCOPED_TRACE("modes " + std::to_string(lo.frequency_hz) + ", " +
                 std::to_string(hi.frequency_hz));
    const auto ref = solve_two_mode_direct(lo, hi, 1);
    ASSERT_TRUE(ref) << ref.error().reason;
    SquareProblem p;
    p.impulses = 5;
    p.model_derivatives = 1;
    p.extra_modes = {{hi.frequency_hz / lo.frequency_hz, hi.zeta, 1}};
    expect_fast_convergence(p, lo.frequency_hz, lo.zeta, {ref->sequence.impulses(), {}, {}});
  }
}

TEST(SquareJacobian, ExactStartNeedsAtMostOneStep) {
  const auto ref = solve_hump_ei(3, 1.0, 0.1, 0.05);
  ASSERT_TRUE(ref) << ref.error().reason;
  SquareProblem p;
  p.impulses = 5;
  p.at_model = ModelCondition::kHump;
  p.free_zeros = ref->zero_ratios.size();
  p.free_humps = ref->hump_ratios.size();
  const auto solved =
      solve_square(p, 1.0, 0.1, {ref->sequence.impulses(), ref->zero_ratios, ref->hump_ratios});
  ASSERT_TRUE(solved) << solved.error().reason;
  EXPECT_LT(solved->max_equation_error, 1e-12);
  EXPECT_LE(solved->newton_iterations, 1);
}

TEST(SquareJacobian, ContinuationInZetaStillConverges) {
  // UMZV-like: fixed [1, -1, 1], zero vibration, continued from the undamped solution.
  SquareProblem p;
  p.fixed_amplitudes = {1.0, -1.0, 1.0};
  p.impulses = 3;
  SquareState s0;
  s0.impulses = {{0.0, 1.0}, {1.0 / 6, -1.0}, {1.0 / 3, 1.0}};
  const auto solved = continue_in_zeta(p, 1.0, 0.0, 0.3, s0);
  ASSERT_TRUE(solved) << solved.error().reason;
  EXPECT_LT(solved->max_equation_error, 1e-12);
  // Steps a fifth as long (hump_ei's retry) reach the same solution in more Newton steps.
  const auto fine = continue_in_zeta(p, 1.0, 0.0, 0.3, s0, 0.2);
  ASSERT_TRUE(fine) << fine.error().reason;
  EXPECT_GT(fine->newton_iterations, solved->newton_iterations);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(fine->state.impulses[i].time_s, solved->state.impulses[i].time_s, 1e-10);
  EXPECT_THAT([&] { (void)continue_in_zeta(p, 1.0, 0.0, 0.3, s0, 0.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("shaping::continue_in_zeta: step_scale")));
}

TEST(SquareJacobian, RigidBodyRowsOfConstantAmplitudeShapers) {
  // CAP shapers: fixed amplitudes [1, -2, 2, ..., 1] (or the constant-velocity patterns) with
  // the rigid-body rows (rest to rest: final velocity and distance; constant velocity: final
  // velocity), on their own and with a zero derivative, a hump and free zeros and humps.
  struct Case {
    CapFamily family;
    CapMotion motion;
    CapPulses pulses;
    int humps;
    double parameter;
    double perturbation = 2e-3;  // smaller where the solution is ill-conditioned
  };
  const std::vector<Case> cases{
      {CapFamily::kZv, CapMotion::kRestToRest, CapPulses::kOnOff, 1, 4.0},
      {CapFamily::kZv, CapMotion::kRestToRest, CapPulses::kOnOff, 1, 40.0,
       1e-4},  // pulse 0.005 t_n
      {CapFamily::kZvd, CapMotion::kRestToRest, CapPulses::kOnOff, 1, 0.3},
      {CapFamily::kEi, CapMotion::kRestToRest, CapPulses::kOnOff, 1, 4.0},
      {CapFamily::kEi, CapMotion::kRestToRest, CapPulses::kOnOff, 2, 2.0, 1e-4},
      {CapFamily::kEi, CapMotion::kRestToRest, CapPulses::kOnOff, 3, 4.0, 1e-4},
      {CapFamily::kZv, CapMotion::kConstantVelocity, CapPulses::kBangBang, 1, 2.0},
      {CapFamily::kZvd, CapMotion::kConstantVelocity, CapPulses::kOnOff, 1, 3.0},
      {CapFamily::kEi, CapMotion::kConstantVelocity, CapPulses::kBangBang, 1, 1.0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(to_string(c.family)) + " humps " + std::to_string(c.humps) +
                 (c.motion == CapMotion::kRestToRest ? " rest d " : " cv v ") +
                 std::to_string(c.parameter));
    CapSpec spec;
    spec.family = c.family;
    spec.motion = c.motion;
    spec.pulses = c.pulses;
    spec.humps = c.humps;
    spec.frequency_hz = 0.7;
    spec.total_mass_kg = 3.0;
    spec.force_limit_n = 2.0;
    const double w = 2 * 3.141592653589793 * spec.frequency_hz;
    spec.distance_m = c.parameter * spec.force_limit_n / (spec.total_mass_kg * w * w);
    spec.velocity_m_s = c.parameter * spec.force_limit_n / (spec.total_mass_kg * w);
    const auto ref = design_cap(spec);
    ASSERT_TRUE(ref) << ref.error().reason;
    SquareProblem p;
    p.fixed_amplitudes = cap_amplitudes(c.family, c.motion, c.pulses, c.humps);
    p.impulses = p.fixed_amplitudes.size();
    p.rigid_body =
        c.motion == CapMotion::kRestToRest ? RigidBody::kRestToRest : RigidBody::kConstantVelocity;
    p.rigid_distance = p.rigid_velocity = c.parameter;
    p.model_derivatives = c.family == CapFamily::kZvd ? 1 : 0;
    p.vtol = spec.vtol;
    if (c.family == CapFamily::kEi) {
      p.at_model = c.humps % 2 == 1 ? ModelCondition::kHump : ModelCondition::kZero;
      p.free_zeros = ref->zero_ratios.size();
      p.free_humps = ref->hump_ratios.size();
    }
    expect_fast_convergence(p, spec.frequency_hz, 0.0,
                            {ref->switches, ref->zero_ratios, ref->hump_ratios}, c.perturbation);
  }
}

TEST(SquareJacobian, RigidBodyParametersAreValidated) {
  SquareProblem p;
  p.fixed_amplitudes = {1, -2, 2, -2, 1};
  p.impulses = 5;
  p.rigid_body = RigidBody::kRestToRest;
  p.rigid_distance = 0.0;
  EXPECT_THROW(check_square(p), std::invalid_argument);
  p.rigid_distance = 4.0;
  EXPECT_NO_THROW(check_square(p));
  p.rigid_body = RigidBody::kConstantVelocity;  // 3 equations for 4 unknowns
  EXPECT_THROW(check_square(p), std::invalid_argument);
}

// The analytic Hessian of a weighted sum of the equations (evaluate_weighted_hessian, the
// active-set solver's Lagrangian) against central differences of the analytic Jacobian, on
// seeded random states and weights: every term (amplitude, time, tau_n, ratio columns; zero,
// hump, frequency-derivative, extra-mode and rigid-body rows) is exercised, so a wrong term
// fails here.
TEST(WeightedHessian, MatchesDifferencesOfTheJacobian) {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<SquareProblem> problems;
  {
    SquareProblem p;  // SI-like: unity gain, free humps, an edge as an extra-mode zero
    p.impulses = 4;
    p.at_model = ModelCondition::kNone;
    p.free_humps = 2;
    p.extra_modes = {{0.8, 0.07, 0}, {1.3, 0.0, 0}};
    problems.push_back(p);
  }
  {
    SquareProblem p;  // hump and zero at the model, free zeros, fixed amplitudes
    p.impulses = 5;
    p.at_model = ModelCondition::kHump;
    p.free_zeros = 2;
    p.fixed_amplitudes = {1.0, -1.0, 1.0, -1.0, 1.0};
    problems.push_back(p);
  }
  {
    SquareProblem p;  // ZV-like zero at the model, a hump, rigid-body rows
    p.impulses = 4;
    p.at_model = ModelCondition::kZero;
    p.free_humps = 1;
    p.rigid_body = RigidBody::kRestToRest;
    p.rigid_distance = 2.5;
    problems.push_back(p);
  }
  {
    SquareProblem p;
    p.impulses = 3;
    p.at_model = ModelCondition::kZero;
    p.fixed_amplitudes = {1.0, -2.0, 1.0};
    p.rigid_body = RigidBody::kConstantVelocity;
    problems.push_back(p);
  }
  {
    SquareProblem p;  // ZVD-like: free amplitudes, the first frequency derivative at the model
    p.impulses = 5;
    p.at_model = ModelCondition::kZero;
    p.model_derivatives = 1;
    problems.push_back(p);
  }
  {
    SquareProblem p;  // ZVDD at the model and a ZVD at a damped extra mode, fixed amplitudes
    p.impulses = 6;
    p.at_model = ModelCondition::kZero;
    p.model_derivatives = 2;
    p.fixed_amplitudes = {0.5, -1.0, 1.5, -1.0, 0.5, 0.5};
    p.extra_modes = {{2.3, 0.05, 1}};
    problems.push_back(p);
  }
  {
    SquareProblem p;  // an extra mode's second and third derivatives beside a hump
    p.impulses = 6;
    p.at_model = ModelCondition::kHump;
    p.extra_modes = {{0.7, 0.1, 3}};
    problems.push_back(p);
  }
  const unsigned seed = 7301;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> weight(-2.0, 2.0), zeta(0.0, 0.2);
  for (std::size_t c = 0; c < problems.size(); ++c) {
    const SquareProblem& p = problems[c];
    const std::size_t m = unknown_count(p), e = equation_count(p);
    for (int trial = 0; trial < 5; ++trial) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " problem " + std::to_string(c) + " trial " +
                   std::to_string(trial));
      const std::vector<double> z = random_unknowns(p, rng);
      std::vector<double> w(e);
      for (double& x : w) x = weight(rng);
      const double zt = zeta(rng);
      Eigen::MatrixXd h(m, m);
      evaluate_weighted_hessian(p, zt, z.data(), w.data(), h.data());
      const Eigen::Map<const Eigen::VectorXd> wv(w.data(), static_cast<Eigen::Index>(e));
      for (std::size_t col = 0; col < m; ++col) {
        const double step = 1e-5;
        std::vector<double> zp = z, zm = z;
        zp[col] += step;
        zm[col] -= step;
        RowMatrix jp(e, m), jm(e, m);
        std::vector<double> vals(e);
        evaluate_equations(p, zt, zp.data(), vals.data(), jp.data());
        evaluate_equations(p, zt, zm.data(), vals.data(), jm.data());
        const Eigen::VectorXd fd = (jp - jm).transpose() * wv / (2.0 * step);
        for (std::size_t r = 0; r < m; ++r)
          EXPECT_NEAR(h(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(col)),
                      fd(static_cast<Eigen::Index>(r)),
                      1e-6 * std::max(1.0, std::abs(fd(static_cast<Eigen::Index>(r)))))
              << "entry (" << r << ", " << col << ")";
      }
    }
  }
}

TEST(SquareJacobian, JacobianPassValuesEqualTheResiduals) {
  // evaluate_equations with a Jacobian takes the values from the Jacobian's own pass over the
  // exponentials; without one, from residuals(). The two are independent codings of the same
  // rows: every row kind (unity gain, hump and zero at the model, zero derivatives, extra
  // modes, free zeros and humps, both rigid-body kinds), at seeded random points.
  std::vector<SquareProblem> problems;
  {
    SquareProblem p;  // free amplitudes, hump at the model, free zeros and humps
    p.impulses = 5;
    p.at_model = ModelCondition::kHump;
    p.vtol = 0.05;
    p.free_zeros = 1;
    p.free_humps = 1;
    problems.push_back(p);
  }
  {
    SquareProblem p;  // zero and two derivatives at the model, an extra mode with one
    p.impulses = 6;
    p.at_model = ModelCondition::kZero;
    p.model_derivatives = 2;
    p.extra_modes = {{2.7, 0.03, 1}};
    problems.push_back(p);
  }
  {
    SquareProblem p;  // fixed amplitudes, rest-to-rest rows
    p.impulses = 4;
    p.at_model = ModelCondition::kZero;
    p.fixed_amplitudes = {1.0, -2.0, 2.0, -1.0};
    p.rigid_body = RigidBody::kRestToRest;
    p.rigid_distance = 1.7;
    problems.push_back(p);
  }
  {
    SquareProblem p;  // constant-velocity row, no condition at the model, free humps
    p.impulses = 4;
    p.at_model = ModelCondition::kNone;
    p.vtol = 0.03;
    p.free_humps = 2;
    p.rigid_body = RigidBody::kConstantVelocity;
    p.rigid_velocity = 0.8;
    problems.push_back(p);
  }
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> zeta(0.0, 0.25);
  for (std::size_t c = 0; c < problems.size(); ++c) {
    const SquareProblem& p = problems[c];
    const std::size_t m = unknown_count(p), e = equation_count(p);
    for (int trial = 0; trial < 8; ++trial) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " problem " + std::to_string(c) + " trial " +
                   std::to_string(trial));
      const std::vector<double> z = random_unknowns(p, rng);
      const double zt = zeta(rng);
      std::vector<double> alone(e), with(e);
      RowMatrix jac(e, m);
      evaluate_equations(p, zt, z.data(), alone.data(), nullptr);
      evaluate_equations(p, zt, z.data(), with.data(), jac.data());
      for (std::size_t r = 0; r < e; ++r)
        EXPECT_NEAR(with[r], alone[r], 1e-13 * std::max(1.0, std::abs(alone[r]))) << "row " << r;
    }
  }
}
