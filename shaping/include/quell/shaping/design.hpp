#pragma once
/// One entry point for every shaper family: `design(family, spec)`.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/band.hpp"
#include "quell/shaping/constrained.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

enum class Family {
  kZv,
  kZvd,
  kZvdd,
  kZvddd,
  kMzv,  // positive, closed form
  kEi,
  kEi2,
  kEi3,  // extra-insensitive (kEi with spec.humps = Q for any Q)
  kNegZv,
  kNegZvd,
  kNegEi,  // negative, peak partial sum spec.peak
  kUmZv,   // unity magnitude [1, -1, 1]
  kSi,     // specified insensitivity: V <= vtol on a band of width spec.insensitivity
  kFs,     // frequency sampled: V <= vtol at spec.samples frequencies of the band
  kLs,     // least squares of V over the band, amplitudes on a time grid
};

/// Lower-case name as used by the CLI ("zv", ..., "ei3", "negzv", "negzvd", "negei", "umzv",
/// "si", "fs", "ls").
std::string_view to_string(Family family);
/// Parses a family name; throws std::invalid_argument naming the value and the allowed names.
Family parse_family(std::string_view name);
/// All families, in a fixed order.
const std::vector<Family>& all_families();
/// Whether the family takes a vibration limit (the EI families, si, fs).
bool uses_vtol(Family family);
/// Whether the family takes a peak partial sum (the negative families).
bool uses_peak(Family family);

/// How the returned sequence was obtained.
enum class Method {
  kClosedForm,  ///< exact formula
  kSolved,      ///< constraint solver (verified against every constraint)
  kFit,         ///< the report's published curve fit, on request (ShaperSpec::fit): approximate
};
/// "closed-form", "solver" or "fit".
std::string_view to_string(Method method);

/// A mode of vibration: undamped natural frequency in Hz and damping ratio.
struct Mode {
  double frequency_hz = 1.0;
  double zeta = 0.0;
};

struct ShaperSpec {
  Mode mode;
  /// Vibration limit at the humps (fraction) for the EI families; ignored by the others.
  double vtol = 0.05;
  /// Peak partial sum P for the negative families (report Eq. 2); ignored by the others.
  double peak = 1.0;
  /// Number of humps Q for kEi (1 when empty); kEi2 / kEi3 accept only 2 / 3.
  std::optional<int> humps;
  /// kSi: the band [(1 - I/2) f, (1 + I/2) f] on which V <= vtol, I in (0, 1.5].
  double insensitivity = 0.4;
  /// kSi, the other objective: the widest band for a length. When set (> 0, s), the shaper
  /// is the SI with the largest insensitivity whose length is <= max_length_s, and the
  /// returned Shaper's spec.insensitivity holds the width reached (the input one is ignored).
  std::optional<double> max_length_s;
  /// kFs, kLs: the band in Hz (low < high, both > 0); spec.mode.zeta applies over it and
  /// spec.mode.frequency_hz is ignored (the band's centre is the modelling frequency).
  double band_low_hz = 0.0;
  double band_high_hz = 0.0;
  /// kFs, kLs: sample frequencies over the band (0: 9 for fs, 41 for ls; the returned
  /// Shaper's spec holds the value used, as it holds duration_s).
  std::size_t samples = 0;
  /// kLs: impulses on an even time grid over duration_s (0: one period of the band centre).
  std::size_t grid_impulses = 5;
  double duration_s = 0.0;
  /// Negative families: vibration limits at further modes (report's 7 Hz example); the
  /// amplitudes are then solved too and no longer [P, -2P, ...].
  std::vector<ModeLimit> limits;
  /// kSi, kFs and the negative families with limits: which solver (band.hpp BandSolver: the
  /// active-set fast path with SLSQP as fallback, SLSQP only, or both with the shorter kept).
  BandSolver solver = BandSolver::kFast;
  /// Return the report's published fit instead of the exact shaper: ei (Eq. 22), ei2 (Eq. 30,
  /// V = 0.05), negzv / negzvd / negei (Tables 1-4: P in {1, 2, 3}; negei V in {0.05, 0.1}),
  /// si (Eq. 36: V = 0.05, the two-impulse range of tree 32), two-mode direct zvd (Eq. 14).
  /// The checks then say how far the fit misses (they are not enforced); no solution when the
  /// family has no fit or the request is outside the fit's range.
  bool fit = false;
};

/// One constraint the shaper promises, re-evaluated on the returned sequence.
struct ConstraintCheck {
  std::string name;       ///< e.g. "residual at 1 (ratio)", "unity gain", "partial sums <= P"
  double value = 0.0;     ///< what the sequence gives
  double target = 0.0;    ///< what the constraint asks
  double residual = 0.0;  ///< |value - target| for equalities, max(0, value - target) for limits
};

struct Shaper {
  Family family = Family::kZv;
  ShaperSpec spec;          ///< spec.mode is the first (modelling) mode
  std::vector<Mode> modes;  ///< every mode the shaper was designed for
  ImpulseSequence sequence;
  Method method = Method::kClosedForm;
  /// With Method::kSolved, which solver found it when a family has more than one: "active-set"
  /// (si, fs, and the negative families with a binding limit: the KKT Newton fast path,
  /// band.hpp / negative.hpp) or "slsqp" (their fallback); empty otherwise.
  std::string solver;
  std::vector<ConstraintCheck> checks;
};

/// Designs a shaper. Throws std::invalid_argument for bad input (frequency_hz finite and
/// > 0, 0 <= zeta < 1, 0 < vtol < 1 (<= 0.25 for si), peak finite and > 0 (>= 0.5 for
/// negzv), humps in [1, 12], the band options of si / fs / ls, limits only with the negative
/// families); returns no solution when a solver-designed family has no verified solution.
/// Every returned shaper carries its constraint checks, all with residual <= 1e-9.
Expected<Shaper> design(Family family, const ShaperSpec& spec);

/// How a shaper for several modes is made.
enum class MultiMode {
  kConvolve,  ///< one shaper per mode (same family and options), convolved, equal times merged
  kDirect,    ///< all modes' constraints solved together (families zv, zvd; any number)
};
/// "convolve" or "direct"; throws std::invalid_argument otherwise.
MultiMode parse_multi_mode(std::string_view name);

/// A shaper for every mode in `modes` (spec.mode is ignored; spec's other options apply to
/// each). One mode is the same as design(). kDirect: zv gives the three-impulse and zvd the
/// five-impulse two-mode sequence (report Eqs. 10-16), solved exactly for any damping.
/// With more than two modes kDirect gives m + 1 (zv) or 2m + 1 (zvd) impulses
/// (solve_multi_mode_direct). Throws std::invalid_argument for bad input (no modes, bad mode,
/// kDirect with another family); no solution when a mode's design or the direct solution fails.
Expected<Shaper> design(Family family, const std::vector<Mode>& modes, MultiMode multi,
                        const ShaperSpec& spec);

}  // namespace quell::shaping
