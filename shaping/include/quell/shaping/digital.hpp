#pragma once
/// Digital shapers: impulse sequences on a controller's time grid t = k dt (report "Input
/// Shapers for Digital Systems", Eqs. 13-20, FIGS. 38-40; Appendix A scripts ZV-DIG, 2-DIG).
///
/// A shaper designed in continuous time has impulses between the grid points. Six ways to put
/// it on the grid (DigitalMethod):
///   nearest      each impulse to the nearest step (equal steps merged). Keeps the shape of the
///                sensitivity curve for fine grids but shifts the cancelled frequency.
///   respace      evenly spaced impulses (ZV..ZVDDD, undamped EI): the spacing rounded to a whole
///                number of steps, every impulse keeping its place in the pattern: the same
///                shaper for a shifted frequency, so its insensitivity is kept exactly (the
///                report's "changing the time spacing", FIG. 39). Refuses uneven sequences.
///   split        Murphy-Watanabe: each impulse between steps k and k+1 split over both so that
///                its vibration vector at the design mode is unchanged (a graphical vector
///                decomposition), then all amplitudes scaled to unity gain (the split alone
///                breaks it, report: "normalizing the amplitudes to one can fix this problem").
///                Zero vibration at that mode is kept exactly.
///   extrapolate  Rappole's linear split: A (1 - s) at step k and A s at step k+1, s = t/dt - k.
///                Keeps unity gain; good only when f_sample / f_vibration is large.
///   exact        re-solve the constraints on the grid: amplitudes on consecutive steps
///                0..N-1, unity gain, zero vibration and zero derivatives at every mode,
///                amplitudes >= 0, with the smallest N that is feasible (the digital scripts'
///                "reduce the number of impulses until no solution", solved as non-negative
///                least squares; an infeasible N returns its residual as a Farkas certificate,
///                conclusive in floating point unless the residual is tiny). EI families:
///                zero vibration at the continuous shaper's touchdown frequencies and residual
///                <= V at frequencies sampled between them (polygon-linearised |.|), plus every
///                peak above V found between samples (cutting planes).
///   matrix       the report's matrix-inversion method, Eqs. 13-20: each impulse time t_i > 0
///                replaced by floor(t_i/dt) and floor(t_i/dt) + 1 steps, amplitudes from the
///                square linear system (3 -> 5 impulses for ZVD, 5 -> 9 for the two-mode ZVD).
/// Times are s, frequencies Hz (undamped natural frequency), amplitudes dimensionless.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

enum class DigitalMethod { kNearest, kRespace, kSplit, kExtrapolate, kExact, kMatrix };
/// "nearest", "respace", "split", "extrapolate", "exact", "matrix".
std::string_view to_string(DigitalMethod method);
/// Parses a method name; throws std::invalid_argument naming the value and the allowed names.
DigitalMethod parse_digital_method(std::string_view name);

/// One impulse on the grid: time = step * dt.
struct GridImpulse {
  std::int64_t step = 0;
  double amplitude = 0.0;
};

/// Grid impulses as a continuous sequence (times step * dt_s). Throws std::invalid_argument for
/// dt_s not finite and > 0, a negative step, or an empty list.
ImpulseSequence from_grid(const std::vector<GridImpulse>& steps, double dt_s);

/// Convolution on the grid (steps added, amplitudes multiplied, equal steps merged).
std::vector<GridImpulse> convolve_grid(const std::vector<GridImpulse>& a,
                                       const std::vector<GridImpulse>& b);

/// Puts a continuous sequence on the grid by nearest, respace, split or extrapolate (throws for
/// exact and matrix, which need the constraints; respace throws for uneven spacing). `mode` is the
/// mode whose vibration vector split preserves; it requires dt_s < half the mode's damped period.
/// Throws std::invalid_argument for dt_s not finite and > 0 or a sequence needing more than
/// kMaxGridSteps steps.
std::vector<GridImpulse> to_grid(const ImpulseSequence& sequence, double dt_s, DigitalMethod method,
                                 const Mode& mode);

/// Constraints on the grid, all linear in the amplitudes: unity gain; for every mode in `modes`
/// zero vibration and zero derivatives 1..derivatives of the vibration vector (the
/// zero-vibration families); zero vibration at each of `zeros` (no derivatives); and residual
/// <= vtol at each of `limited`, with |.| replaced by an inscribed regular polygon of `sides`
/// half-planes (Re(R e^{-i 2 pi p / sides}) <= vtol cos(pi / sides)), so the limit holds at
/// those frequencies exactly and may be exceeded between them (frequency sampling, FS.GMS).
/// The EI families use zeros (the continuous shaper's touchdowns) and limited (samples between).
struct GridConstraints {
  std::vector<Mode> modes;
  int derivatives = 0;  ///< 0 ZV, 1 ZVD, 2 ZVDD, 3 ZVDDD
  std::vector<Mode> zeros;
  std::vector<Mode> limited;
  double vtol = 0.05;
  int sides = 8;
};

/// Non-negative amplitudes on steps 0..steps-1 meeting the constraints, or proof that none
/// exist: feasible when the non-negative least-squares residual |M a - b| is <= 1e-10 (rows
/// scaled to order 1); otherwise `certificate` y = b - M a satisfies M^T y <= 0 and b^T y > 0
/// (Farkas), so no non-negative a exists.
struct GridFeasibility {
  bool feasible = false;
  std::vector<double> amplitudes;  ///< one per step (zeros included)
  double residual_norm = 0.0;      ///< |M a - b|, scaled rows
  std::vector<double> certificate;
  double max_dual = 0.0;  ///< max_j (M^T y)_j: <= 0 up to rounding for a valid certificate
  double gap = 0.0;       ///< b^T y (= |y|^2 > 0 when infeasible)
};

/// The scaled constraint matrix M (rows: gain; per mode and derivative order d: the cosine and
/// sine parts of sum a_k (t_k/T)^d exp(-zeta w (T - t_k)) exp(i w_d t_k), T = (steps-1) dt_s)
/// and right side b = (1, 0, ...), row-major, rows() = 1 + 2 (derivatives + 1) modes; then two
/// rows per zero, and last `inequalities` = sides x limited rows that are <= b (the others =).
struct GridSystem {
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::size_t inequalities = 0;
  std::vector<double> m;  ///< row-major rows x cols
  std::vector<double> b;
};
GridSystem grid_system(const GridConstraints& constraints, double dt_s,
                       const std::vector<std::int64_t>& steps);

/// Feasibility on the consecutive steps 0..steps-1 (inequalities get slack columns >= 0, which
/// the certificate covers too). Throws std::invalid_argument for bad modes, derivatives outside
/// [0, 3], vtol outside (0, 1), sides outside [4, 64], dt_s not finite and > 0, or steps
/// outside [1, kMaxGridSteps].
GridFeasibility grid_feasibility(const GridConstraints& constraints, double dt_s,
                                 std::int64_t steps);

/// Largest grid a digital shaper may span (steps); a smaller dt_s is refused as bad input.
inline constexpr std::int64_t kMaxGridSteps = 200000;

/// The minimum-length exact digital shaper: the smallest N with grid_feasibility(N) feasible
/// (feasibility grows with N: exponential search outwards from length_hint_s, by default the
/// length of the convolved ZV^(derivatives+1) shapers, then bisection), amplitudes refined on
/// their support. Throws as grid_feasibility, for length_hint_s not finite and > 0, and when
/// dt_s >= half the damped period of a mode or zero; no solution when no N up to kMaxGridSteps
/// is feasible.
struct ExactDigital {
  std::vector<GridImpulse> steps;
  std::int64_t grid_steps = 0;  ///< N: the last step is N - 1
  int feasibility_solves = 0;   ///< how many N were tried
};
Expected<ExactDigital> exact_digital(const GridConstraints& constraints, double dt_s,
                                     std::optional<double> length_hint_s = std::nullopt);

/// The report's Eq. 13 steps for a sequence: 0 for an impulse at t = 0, else floor(t/dt) and
/// floor(t/dt) + 1 (duplicates merged), sorted.
std::vector<std::int64_t> report_digital_steps(const ImpulseSequence& sequence, double dt_s);

/// The report's Eq. 14, A = M^-1 V, on given steps (any sign). No solution when the system is
/// not square or is singular, or its solution misses a constraint by more than 1e-9.
Expected<std::vector<GridImpulse>> solve_on_steps(const GridConstraints& constraints, double dt_s,
                                                  const std::vector<std::int64_t>& steps);

/// A grid sequence in fixed point, as a controller's integer tables hold it (the report's LM628
/// tables: time[j] in steps, amp[j] as a fraction of 2^bits).
struct FixedPointSequence {
  int fraction_bits = 16;
  std::vector<std::int64_t> steps;       ///< step of each impulse
  std::vector<std::int64_t> amplitudes;  ///< amplitude x 2^fraction_bits, integers
  ImpulseSequence sequence;              ///< the quantised sequence on the time axis
};

/// Quantises amplitudes to multiples of 2^-fraction_bits keeping the gain exact: each amplitude
/// is floored, and the units still missing to round(gain 2^bits) go to the largest remainders,
/// so every amplitude moves by less than one unit and the integers sum to round(gain 2^bits).
/// Impulses that quantise to 0 are dropped. Throws std::invalid_argument for fraction_bits
/// outside [1, 30], dt_s not finite and > 0, an empty list, or nothing left after quantising.
FixedPointSequence to_fixed_point(const std::vector<GridImpulse>& steps, double dt_s,
                                  int fraction_bits);

/// What a digital sequence does at one design mode.
struct DigitalModeReport {
  Mode mode;
  double residual = 0.0;                ///< residual vibration at the mode (fraction)
  double cancelled_frequency_hz = 0.0;  ///< frequency near the mode with the least residual
  double cancelled_residual = 0.0;      ///< residual there
  /// Insensitivity at `level` around the design mode (none when the residual there exceeds it).
  std::optional<InsensitivityBand> insensitivity;
  std::string insensitivity_reason;
  /// Insensitivity around the cancelled frequency (normalised by it), damping of the mode.
  std::optional<InsensitivityBand> insensitivity_at_cancelled;
};

/// Residual, cancelled frequency and insensitivity of `sequence` at each mode. The cancelled
/// frequency minimises the residual over ratios [0.5, 1.5] of the mode, cut halfway (geometric
/// mean) to any neighbouring mode: a 1-D scan of 400 points then golden-section refinement to
/// 1e-10 relative. Among minima within 1e-9 of the lowest, the one nearest the mode.
std::vector<DigitalModeReport> digital_report(const ImpulseSequence& sequence,
                                              const std::vector<Mode>& modes, double level = 0.05);

/// A shaper on the grid.
struct DigitalShaper {
  Family family = Family::kZv;
  std::vector<Mode> modes;
  MultiMode multi = MultiMode::kConvolve;
  double dt_s = 0.0;
  DigitalMethod method = DigitalMethod::kNearest;
  std::vector<GridImpulse> steps;  ///< integer steps and amplitudes (what a filter consumes)
  ImpulseSequence sequence;        ///< the same on the time axis
  /// The continuous shaper it came from (none for exact/direct families design() cannot make).
  std::optional<Shaper> continuous;
  std::vector<DigitalModeReport> report;
  std::vector<ConstraintCheck> checks;  ///< exact / matrix: every constraint, re-evaluated
  /// exact / matrix: the grid problems solved (one per mode when convolved, else one).
  std::vector<GridConstraints> grid_constraints;
};

/// Designs a shaper of `family` for `modes` (as design(family, modes, multi, spec)) and puts it
/// on the grid dt_s by `method`. With several modes and multi = convolve every mode's shaper is
/// put on the grid by itself (split then preserves each mode's zero) and the grid sequences are
/// convolved; multi = direct converts the direct continuous shaper (nearest, split, extrapolate,
/// matrix) or solves every mode's constraints together on the grid (exact, any number of modes).
/// exact takes zv, zvd, zvdd, zvddd and the positive EI families (ei, ei2, ei3); matrix the
/// zero-vibration ones only; other families are refused (std::invalid_argument). Throws for bad
/// input: as design(), dt_s not finite and > 0, dt_s >= half the damped period of a mode ("larger
/// than the shaper can use"), or a grid longer than kMaxGridSteps; level in (0, 1). No solution
/// when the continuous design or the grid problem has none. split rotates vibration vectors of the
/// first mode (spec.mode).
Expected<DigitalShaper> design_digital(Family family, const std::vector<Mode>& modes,
                                       MultiMode multi, const ShaperSpec& spec, double dt_s,
                                       DigitalMethod method, double level = 0.05);

}  // namespace quell::shaping
