#pragma once
/// A discrete position loop around a continuous plant, with an input shaper inside the loop
/// (report, "Input Shapers in Closed Loop Systems", FIGS. 76-78).
///
///   r --(+)--> e --> PID --> v --> S --> u --> [saturation] --> plant --> y (measured output)
///         ^(-)                                                          |
///         +------------- F = (1 - alpha) + alpha S^-1 <-----------------+
///
/// Everything runs at the servo period T = 1 / servo_rate_hz; the plant sees u held constant
/// over each period (zero-order hold) and is discretised exactly (dynamics/state_space.hpp).
/// The PID law is v[k] = kp e[k] + kd (e[k] - e[k-1]) / T + ki T sum_{j<=k} e[j].
/// S(z) = sum_i a_i z^-i is the shaper on the servo grid (impulse i at step i; an impulse off
/// the grid is refused), S^-1 the recursive filter w[k] = (y[k] - sum_{i>=1} a_i w[k-i]) / a_0.
/// alpha = 0 is FIG. 76 (shaper in the loop), alpha = 1 FIG. 77 (equivalent to FIG. 78, the
/// reference shaped outside the loop). The loop gain broken at the measurement is
///   L(z) = C(z) S(z) P(z) F(z) = C(z) P(z) [(1 - alpha) S(z) + alpha].
/// Units: SI; the effort is whatever the plant's input is (N, N m).

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "quell/core/expected.hpp"
#include "quell/dynamics/state_space.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::dynamics {

/// A shaper on the servo grid: taps a_0 .. a_N (a_i the amplitude at step i, zeros between).
class GridShaper {
 public:
  /// Throws std::invalid_argument naming the impulse when an impulse time is not an integer
  /// multiple of dt_s (to 1e-9 of a step; put it on the grid first with shaping::to_grid or
  /// shaping::design_digital), or when dt_s is not finite and > 0, or the shaper spans more than
  /// 100000 steps.
  GridShaper(const shaping::ImpulseSequence& sequence, double dt_s);

  [[nodiscard]] const std::vector<double>& taps() const { return taps_; }
  [[nodiscard]] double dt_s() const { return dt_s_; }
  /// S(e^{j w T}) at frequency_hz.
  [[nodiscard]] std::complex<double> response(double frequency_hz) const;
  /// Zeros of S in the z-plane: roots of a_0 z^N + a_1 z^(N-1) + ... + a_N, where a_0 is the
  /// first non-zero tap (leading zero taps are a pure delay).
  [[nodiscard]] std::vector<std::complex<double>> zeros() const;
  /// Why S^-1 cannot be realised as a stable causal recursive filter (first impulse not at
  /// step 0: the inverse would have to predict; a zero on or outside the unit circle: the inverse
  /// is unstable), or empty when it can. The largest |zero| is named.
  [[nodiscard]] std::optional<std::string> inverse_obstacle() const;

 private:
  std::vector<double> taps_;
  double dt_s_ = 0.0;
};

struct PidGains {
  double kp = 0.0;  ///< effort per m of error (> 0)
  double ki = 0.0;  ///< effort per m s of integrated error (>= 0)
  double kd = 0.0;  ///< effort per m/s of error rate (>= 0)
};

struct LoopSettings {
  double servo_rate_hz = 500.0;  ///< controller rate, Hz (> 0)
  PidGains gains;
  /// Actuator saturation |u| <= effort_limit (> 0); none when empty. The linear analyses
  /// (margins, poles, frequency responses) ignore it; the simulation counts saturated samples.
  std::optional<double> effort_limit;
  /// Name of the plant output the loop measures (its D entry must be 0: no algebraic loop).
  std::string feedback_output = "x1_m";
  /// The shaper inside the loop (none: a plain loop, alpha ignored).
  std::optional<shaping::ImpulseSequence> shaper;
  double alpha = 0.0;  ///< feedback filter blend, [0, 1]
};

/// Gain and phase margins and closed-loop bandwidth of the linear loop.
struct LoopMargins {
  std::optional<double> gain_margin;         ///< 1 / |L| at the worst phase crossover (ratio)
  std::optional<double> phase_crossover_hz;  ///< where L crosses the negative real axis
  std::optional<double> phase_margin_deg;    ///< worst over the gain crossovers
  std::optional<double> gain_crossover_hz;   ///< where |L| = 1
  /// First frequency where |T| (reference to measured output) falls below |T(0)| / sqrt(2).
  std::optional<double> bandwidth_hz;
  bool stable = false;  ///< every closed-loop pole strictly inside the unit circle
  double max_pole_magnitude = 0.0;
};

/// A simulated closed-loop run on the servo grid.
struct LoopResponse {
  double dt_s = 0.0;
  std::vector<double> reference;             ///< r[k]
  std::vector<std::vector<double>> outputs;  ///< every plant output, plant's order
  std::vector<double> effort;                ///< u[k] after saturation
  std::vector<double> error;                 ///< e[k]
  std::size_t saturated_samples = 0;
};

class ClosedLoop {
 public:
  /// Throws std::invalid_argument for bad settings (rate, gains, limit, alpha outside [0, 1], an
  /// unknown or direct-feedthrough feedback output, a multi-input plant, a shaper off the grid).
  /// No solution when alpha > 0 and S^-1 is not realisable (GridShaper::inverse_obstacle).
  static Expected<ClosedLoop> create(const StateSpace& plant, const LoopSettings& settings);

  /// Runs the loop from rest (plant, controller and filters at zero) on reference r[k] (one
  /// sample per servo period, finite, non-empty).
  [[nodiscard]] LoopResponse simulate(const std::vector<double>& reference) const;

  /// Discrete plant P(e^{jwT}) from the effort to the measured output.
  [[nodiscard]] std::complex<double> plant_response(double frequency_hz) const;
  /// Controller C(e^{jwT}).
  [[nodiscard]] std::complex<double> controller_response(double frequency_hz) const;
  /// Loop gain L (see the file comment).
  [[nodiscard]] std::complex<double> loop_gain(double frequency_hz) const;
  /// Reference to measured output T = C S P / (1 + L).
  [[nodiscard]] std::complex<double> closed_loop_response(double frequency_hz) const;
  /// Margins from a 20000-point logarithmic scan (1e-3 Hz .. Nyquist) refined by bisection.
  [[nodiscard]] LoopMargins margins() const;
  /// The linear closed-loop state matrix (plant, controller, shaper and inverse filter states).
  [[nodiscard]] Eigen::MatrixXd closed_loop_matrix() const;
  /// Its eigenvalues (z-plane).
  [[nodiscard]] std::vector<std::complex<double>> closed_loop_poles() const;

  [[nodiscard]] const LoopSettings& settings() const { return settings_; }
  [[nodiscard]] const StateSpace& plant() const { return plant_; }
  [[nodiscard]] const DiscreteStateSpace& discrete_plant() const { return plant_d_; }
  [[nodiscard]] double dt_s() const { return plant_d_.dt_s; }

 private:
  ClosedLoop() = default;
  struct StepOut {
    double e = 0, u = 0;
    bool saturated = false;
  };
  // One servo step: z <- next state; the plant outputs are read from z before the call.
  StepOut step(Eigen::VectorXd& z, double r, bool saturate) const;

  StateSpace plant_;
  DiscreteStateSpace plant_d_;
  LoopSettings settings_;
  std::vector<double> taps_{1.0};  // a_0 .. a_N (identity without a shaper)
  Eigen::Index feedback_ = 0;
  Eigen::Index n_ = 0, taps_n_ = 0;  // plant states, N
};

}  // namespace quell::dynamics
