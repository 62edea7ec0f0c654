#pragma once
/// Constant-amplitude pulse (CAP, bang-bang) shapers: commands for an actuator that can only
/// push with a fixed force (reaction jets, on/off valves), moving a body with one flexible
/// mode (report section "Extra-Insensitive Input Shapers for Controlling Flexible
/// Spacecraft", Eqs. 1-13, Table 6; Appendix A scripts CAPZV, CVCAPZV, CAPZVD, CVCAPZVD, CAPEI).
///
/// The shaper is an impulse sequence convolved with a force step of u_max; its amplitudes are
/// fixed so that the force only switches between its levels:
///   rest to rest:        [1, -2, 2, ..., -2, 1]   (force +u_max, -u_max, ..., then 0)
///   constant velocity:   on-off    [1, -1, 1, ..., -1]  (force u_max or 0, positive pulses)
///                        bang-bang [1, -2, 2, ..., -1]  (force +-u_max, an odd number of pulses)
/// Unknowns are the switch times. Constraints (all solved exactly, zeta = 0: the model of
/// FIG. 25 has no damper):
///   rigid body: rest to rest, final velocity 0 and distance x_d (Eq. 3); constant velocity,
///     final velocity v (CVCAPZV's DESIREDVEL);
///   flexible mode w: ZV zero vibration (Eq. 4, V = 0); ZVD plus zero derivative (Eq. 5);
///     EI vibration V with zero slope at w and zeros at one lower and one higher frequency
///     (Eqs. 9-12); Q-hump EI: humps of height V and zeros alternating, zeros outermost (Q odd:
///     a hump at w; Q even: a zero at w).
/// "Vibration" is |sum A_i exp(i w t_i)|: the flexible mode's residual amplitude as a fraction
/// of the one a single unshaped force step of u_max leaves (the report's V; CAPEI's VIBLIMIT).
/// The shapers are time-optimal for their number of switches in the sense of the report's
/// GAMS runs: the solution is continued from the report's published minimum-time switch
/// times (or, without one, the shortest verified root of a multi-start search).
///
/// Everything here depends on the plant only through the flexible frequency w, the total
/// mass M = m1 + m2 and u_max: the non-dimensional problem has one parameter,
/// d = M w^2 x_d / u_max (rest to rest) or v = M w v_final / u_max (constant velocity).

#include <string_view>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/impulse_sequence.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

enum class CapFamily { kZv, kZvd, kEi };
enum class CapMotion {
  kRestToRest,        ///< start and end at rest, moving distance_m
  kConstantVelocity,  ///< start at rest, end coasting at velocity_m_s with no vibration
};
/// Pulse pattern of a constant-velocity shaper (rest-to-rest shapers are always bang-bang).
enum class CapPulses {
  kOnOff,     ///< force u_max or 0 (positive pulses only; CVCAPZV.gms)
  kBangBang,  ///< force +u_max or -u_max, ending at 0
};

/// "zv", "zvd", "ei".
std::string_view to_string(CapFamily family);
/// Parses "zv", "zvd" or "ei"; throws std::invalid_argument naming the value otherwise.
CapFamily parse_cap_family(std::string_view name);
/// "on-off" or "bang-bang".
std::string_view to_string(CapPulses pulses);
/// Parses "on-off" or "bang-bang"; throws std::invalid_argument otherwise.
CapPulses parse_cap_pulses(std::string_view name);

/// Largest number of EI humps accepted.
inline constexpr int kMaxCapHumps = 3;

struct CapSpec {
  CapFamily family = CapFamily::kZv;
  CapMotion motion = CapMotion::kRestToRest;
  CapPulses pulses = CapPulses::kOnOff;  ///< constant velocity only
  double frequency_hz = 1.0;             ///< flexible mode, undamped natural frequency, Hz (> 0)
  double total_mass_kg = 2.0;            ///< M = m1 + m2, kg (> 0): the rigid-body mass
  double force_limit_n = 1.0;            ///< u_max, N (> 0): the actuator's constant force
  double distance_m = 1.0;               ///< rest to rest: move distance x_d, m (> 0)
  double velocity_m_s = 1.0;             ///< constant velocity: final velocity, m/s (> 0)
  double vtol = 0.05;                    ///< EI: vibration V at the humps (0 < V < 1)
  int humps = 1;                         ///< EI: number of humps Q in [1, kMaxCapHumps]

  /// Throws std::invalid_argument naming `where`, the parameter, its value and the rule.
  void validate(std::string_view where) const;
};

struct CapShaper {
  CapSpec spec;
  /// Switch times (s, t_1 = 0) and amplitudes (units of u_max): the force after switch i is
  /// u_max * (A_1 + ... + A_i).
  std::vector<Impulse> switches;
  std::vector<double> zero_ratios;      ///< EI: frequencies of the zeros / w, ascending
  std::vector<double> hump_ratios;      ///< Q-hump EI: frequencies of the off-model humps / w
  double move_time_s = 0.0;             ///< time of the last switch
  std::vector<ConstraintCheck> checks;  ///< every constraint, re-evaluated; all residual <= 1e-9
  int newton_iterations = 0;
  std::string start;  ///< which start gave it: "closed-form", "published", "continuation", "search"
};

/// The fixed amplitudes of a family (n = 5 ZV, 7 ZVD, 2Q + 5 EI rest to rest; one fewer for
/// constant velocity). Throws std::invalid_argument for humps outside [1, kMaxCapHumps].
std::vector<double> cap_amplitudes(CapFamily family, CapMotion motion, CapPulses pulses,
                                   int humps = 1);

/// The non-dimensional parameter of the spec: d = M w^2 x_d / u_max or v = M w v / u_max.
double cap_parameter(const CapSpec& spec);

/// Designs the CAP shaper. kWarm: closed forms (rest-to-rest ZV; constant-velocity on-off ZV
/// for v < 2 pi) or Newton straight from the report's published switch times, then
/// continuation in the move distance (and V) from them; kCold: straight to that
/// continuation. Families without published times (constant-velocity ZVD and EI, multi-hump
/// EI) take the shortest root of search_cap at the request (then continuation from the
/// search's shaper at the benchmark parameter); requests beyond the end of the published
/// branch (a pulse width reaches zero: rest-to-rest ZVD at d = 4 pi^2, where the shaper becomes
/// the plain bang-bang with one period per pulse; EI, V = 0.05, near d = 25) fall back to
/// search_cap too. Search results are not proven time-optimal (start says "search").
/// Throws std::invalid_argument for a bad spec; no solution (with the reasons) when no start
/// gives a verified shaper.
Expected<CapShaper> design_cap(const CapSpec& spec, SolverStart start = SolverStart::kWarm);

/// Multi-start search without any published data: Newton from evenly spaced (and end- or
/// middle-bunched) switch times over a range of lengths, velocity-matched pulse patterns
/// (constant velocity) and 300 seeded random switch-time sets; returns the shortest verified
/// shaper (deterministic). About 450 Newton starts: used where no published start exists and,
/// in tests, to confirm that the continued branch is the shortest.
Expected<CapShaper> search_cap(const CapSpec& spec);

/// The flexible mode's residual vibration after the switches at frequency_hz, as a fraction
/// of a single force step's: |sum A_i exp(i w t_i)| (zero-gain sequences cannot be an
/// ImpulseSequence, whose residual divides by the gain).
double cap_residual(const std::vector<Impulse>& switches, double frequency_hz);

/// Insensitivity of a CAP shaper at `level` (0 < level < 1): the connected band of
/// frequencies around the flexible mode with cap_residual <= level (1e-9 slack), edges / w,
/// found by stepping outward in ratio steps of 1e-3 and bisecting to 1e-12 (the rule of
/// shaping::insensitivity). No solution when the residual at the mode exceeds the level.
Expected<InsensitivityBand> cap_insensitivity(const CapShaper& shaper, double level = 0.05);

}  // namespace quell::shaping
