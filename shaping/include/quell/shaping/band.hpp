#pragma once
/// Band shapers: designs that ask for low vibration over a band of frequencies rather than
/// features at one frequency. All are solved by the constrained designer (constrained.hpp).
///
/// SI (specified insensitivity, report "Specified Insensitivity Shapers", Eqs. 31-36): the
/// minimum-length positive shaper with V(f) <= V for every f in
/// [(1 - I/2) f_m, (1 + I/2) f_m]. The report's decision trees (Eqs. 31, 32, fitted for
/// V = 0.05) give the number of humps and of impulses; the engine uses the impulse count as
/// its first try, also tries one more impulse, and keeps the shortest verified shaper. The
/// band is enforced continuously: sampled limits plus exchange rounds that add every local
/// maximum of the sensitivity curve until none exceeds V.
///
/// FS (frequency sampled): minimum-length positive shaper with V <= V at `samples` evenly
/// spaced frequencies of [f_lo, f_hi] (only there: between samples the curve may rise).
///
/// LS (least squares): positive amplitudes on `impulses` evenly spaced times over `duration`,
/// minimising the mean of V^2 over `samples` evenly spaced frequencies of the band.

#include <cstddef>
#include <optional>
#include <string_view>

#include "quell/core/expected.hpp"
#include "quell/shaping/impulse_sequence.hpp"
#include "quell/shaping/square_solver.hpp"

namespace quell::shaping {

/// Report Eq. 31 (V = 0.05): the number of sensitivity-curve humps of the SI shaper for
/// insensitivity I at damping zeta (0, 1 or 2; 3 means "more than two", which the report
/// leaves out).
int si_tree_humps(double insensitivity, double zeta);
/// Report Eq. 32 (V = 0.05): the number of impulses (2, 3 or 4; the tree ends at 4).
int si_tree_impulses(double insensitivity, double zeta);

/// The impulse count the SI's cold paths start from (solve_si): the report's tree (Eq. 32)
/// for V = 0.05 when it gives fewer than 4, else the EI-count rule (the fewest impulses whose
/// widest undamped shaper, ZV or multi-hump EI, reaches width I at V). Validates as solve_si.
int si_first_impulses(double insensitivity, double zeta, double vtol);

/// Report Eq. 36: the fitted two-impulse SI shaper (V = 0.05, times in damped periods).
/// Empty outside its range (vtol != 0.05, or tree 32 gives more than two impulses).
std::optional<ImpulseSequence> si_fit(double frequency_hz, double zeta, double vtol,
                                      double insensitivity);

/// How the SI is solved. kFast: the active-set KKT Newton (constrained.hpp,
/// solve_min_length_active) from the SLSQP path's starts, the active set grown and shrunk
/// from the band check and the multipliers' signs, an impulse the solve drives to vanish
/// dropped (the set solved again with one fewer), at the tree's or rule's impulse count and
/// then one fewer; SLSQP when that path finds no verified shaper. kSlsqp: SLSQP only (the
/// cross-check, and the benchmark's baseline). Both return shapers verified against the whole band.
/// FS takes the same choice: kFast is the active set of samples (a vertex when as many bind as
/// there are unknowns), kSlsqp SLSQP from several starts and impulse counts. (LS has one solver.)
/// kThorough: both, the shorter verified shaper returned (the fast path's when they tie): for
/// problems where either can settle at a longer local optimum than the other finds (the
/// limited negative shapers, negative.hpp), at the cost of both.
enum class BandSolver { kFast, kSlsqp, kThorough };

/// "fast", "slsqp", "thorough".
const char* band_solver_name(BandSolver solver);
/// The solver named so (band_solver_name); throws std::invalid_argument for another name.
BandSolver parse_band_solver(std::string_view name);

struct BandShaper {
  ImpulseSequence sequence;
  double band_low_hz = 0.0;  ///< band the design covers
  double band_high_hz = 0.0;
  double peak_in_band = 0.0;  ///< largest residual on the band (SI), or at the samples (FS, LS)
  double objective = 0.0;     ///< length in s (SI, FS) or mean V^2 (LS)
  int exchange_rounds = 0;    ///< SI: rounds until the band held
  /// SI, FS: true when the active-set KKT Newton found the shaper, false when SLSQP did.
  bool active_set = false;
  /// SI: true when the active-set solve settled from the warm-start table (si_table.hpp),
  /// false when from the cold starts or by SLSQP.
  bool warm_start = false;
};

/// SI shaper. insensitivity in (0, 1.5], vtol in (0, 0.25]. No solution when no impulse
/// count up to 8 reaches the band.
Expected<BandShaper> solve_si(double frequency_hz, double zeta, double vtol, double insensitivity,
                              BandSolver solver = BandSolver::kFast);

/// The other SI objective: the widest band for a given length. Returns the SI shaper with the
/// largest insensitivity I (in (0, 1.5]) whose length is <= max_length_s, found by bisection
/// on I over solve_si (the SI length grows monotonically with I) to within 1e-5 in I; the
/// band_low_hz / band_high_hz of the result are the band reached. No solution when even
/// I = 1e-3 needs a longer shaper. When I = 1.5 fits, returns it (the widest SI designed).
Expected<BandShaper> solve_si_widest(double frequency_hz, double zeta, double vtol,
                                     double max_length_s, BandSolver solver = BandSolver::kFast);

/// FS shaper over [f_lo_hz, f_hi_hz] with `samples` (>= 2) sample frequencies. Verified at
/// every sample (V <= vtol), positive amplitudes, ordered times, whichever solver answered.
Expected<BandShaper> solve_fs(double f_lo_hz, double f_hi_hz, double zeta, double vtol,
                              std::size_t samples, BandSolver solver = BandSolver::kFast);

/// LS shaper: `impulses` (>= 2) on [0, duration_s], `samples` (>= 2) over the band.
Expected<BandShaper> solve_ls(double f_lo_hz, double f_hi_hz, double zeta, std::size_t impulses,
                              double duration_s, std::size_t samples);

}  // namespace quell::shaping
