#pragma once
/// Linear time-invariant machine models in state-space form, built from physical parameters
/// (the report's toolbox NMASSSYS and TWOMASS, Appendix B), their exact discretisation and
/// their frequency response.
///
///   x' = A x + B u,   y = C x + D u        (continuous, SI units)
///   x[k+1] = Phi x[k] + Gamma0 u[k] + Gamma1 (u[k+1] - u[k])   (discrete, exact)
///
/// The discretisation is exact for an input held constant over each step (zero-order hold,
/// Gamma1 unused) or linear between samples (first-order hold): one matrix exponential of the
/// augmented matrix [[A, B, 0], [0, 0, I/dt], [0, 0, 0]] dt.

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "quell/dynamics/axis_model.hpp"
#include "quell/dynamics/two_mass.hpp"

namespace quell::dynamics {

/// A continuous model with one input column per input and one named output row per output.
struct StateSpace {
  Eigen::MatrixXd a, b, c, d;
  std::vector<std::string> state_names;   ///< e.g. "x1_m", "v1_m_s"
  std::vector<std::string> output_names;  ///< CSV-style names with units, e.g. "x2_m", "force_n"

  [[nodiscard]] Eigen::Index states() const { return a.rows(); }
  [[nodiscard]] Eigen::Index inputs() const { return b.cols(); }
  [[nodiscard]] Eigen::Index outputs() const { return c.rows(); }
  /// Index of the output named `name`; throws std::invalid_argument listing the names.
  [[nodiscard]] Eigen::Index output_index(const std::string& name) const;
  /// Throws std::invalid_argument (naming `where`) unless the sizes agree, there is at least one
  /// state, the names match the rows and every entry is finite.
  void validate(const char* where) const;
};

/// An n-mass chain F -> m1 -- k1 (c1) -- m2 -- k2 (c2) -- m3 ... (toolbox NMASSSYS): masses in
/// kg, springs between neighbours in N/m, optional viscous dampers in N s/m (empty: none; else
/// one per spring, each >= 0). The force acts on mass 1. States x1, v1, x2, v2, ...; outputs
/// the position of every mass ("x1_m", "x2_m", ...) and the actuator effort ("force_n", the
/// input passed through: D = 1).
struct ChainParameters {
  std::vector<double> masses_kg;
  std::vector<double> springs_n_per_m;
  std::vector<double> dampers_n_s_per_m;
  /// Throws std::invalid_argument: at least one mass, springs = masses - 1, dampers empty or
  /// one per spring, masses and springs finite and > 0, dampers finite and >= 0.
  void validate(const char* where) const;
};
StateSpace n_mass_chain(const ChainParameters& chain);

/// The report's two-mass system (FIG. 25, toolbox TWOMASS) as the chain m1 -- k -- m2.
StateSpace two_mass(const TwoMassModel& model);

/// A mode-sum axis (dynamics/axis_model.hpp) as a state-space model: input the position
/// command (m), output "x_m" the axis position; states (q_i, q_i') per mode with
/// q_i'' + 2 zeta w q_i' + w^2 q_i = u and y = sum participation_i (w^2 q_i [+ 2 zeta w q_i']).
/// A rigid axis (no modes) is y = u (D = 1) with one unused state.
StateSpace mode_sum_axis(const AxisModel& model);

/// Undamped natural frequencies (Hz) of a chain, sorted, the rigid-body mode (0 Hz) included:
/// the square roots of the generalised eigenvalues of K x = w^2 M x. Independent of
/// n_mass_chain (built from the mass and stiffness matrices directly).
std::vector<double> chain_natural_frequencies_hz(const ChainParameters& chain);

/// How the input moves between samples.
enum class Hold { kZero, kFirst };

struct DiscreteStateSpace {
  Eigen::MatrixXd phi, gamma0, gamma1, c, d;
  double dt_s = 0.0;
};

/// Exact discretisation at step dt_s (finite, > 0). Throws std::invalid_argument for a bad
/// model or step.
DiscreteStateSpace discretize(const StateSpace& model, double dt_s);

/// Poles of the continuous model (eigenvalues of A), rad/s.
std::vector<std::complex<double>> poles(const StateSpace& model);

/// A pole as a mode: frequency |s| / 2 pi (Hz) and damping -Re(s) / |s|.
struct ModalPole {
  std::complex<double> s;  ///< rad/s
  double frequency_hz = 0.0;
  double zeta = 0.0;
};
/// Continuous-equivalent poles s = ln(z) / dt_s of discrete poles z (complex-conjugate pairs kept
/// once, with Im s >= 0), sorted by frequency. z = 0 (pure delays) are left out.
std::vector<ModalPole> modal_poles(const std::vector<std::complex<double>>& z, double dt_s);

/// Frequency response C (j w I - A)^-1 B + D from input `input` to output `output` at
/// frequency_hz (>= 0), complex. Throws std::invalid_argument for bad indices or frequency.
std::complex<double> frequency_response(const StateSpace& model, Eigen::Index output,
                                        Eigen::Index input, double frequency_hz);

/// Samples of an open-loop simulation: outputs[o][k] at t = k dt.
struct StateSpaceResponse {
  double dt_s = 0.0;
  std::vector<std::vector<double>> outputs;
};

/// Simulates from rest (x = 0) under the single-input command u[k] (k = 0 .. n-1, one sample per
/// dt_s), held as `hold` says; exact. Throws std::invalid_argument unless the model has one input
/// and the command is non-empty and finite.
StateSpaceResponse simulate(const DiscreteStateSpace& model, const std::vector<double>& u,
                            Hold hold);

}  // namespace quell::dynamics
