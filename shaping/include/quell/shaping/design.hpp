#pragma once
/// One entry point for every shaper family: `design(family, spec)`.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quell/core/expected.hpp"
#include "quell/shaping/impulse_sequence.hpp"

namespace quell::shaping {

enum class Family { kZv, kZvd, kZvdd, kZvddd, kMzv, kEi, kEi2, kEi3 };

/// Lower-case name as used by the CLI ("zv", "zvd", ..., "ei2", "ei3").
std::string_view to_string(Family family);
/// Parses a family name; throws std::invalid_argument naming the value and the allowed names.
Family parse_family(std::string_view name);
/// All families, in a fixed order.
const std::vector<Family>& all_families();
/// Whether the family takes a vibration limit (the EI families).
bool uses_vtol(Family family);

/// How the returned sequence was obtained.
enum class Method {
  kClosedForm,  ///< exact formula
  kSolved,      ///< constraint solver (verified against every constraint)
};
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
};

struct Shaper {
  Family family = Family::kZv;
  ShaperSpec spec;
  ImpulseSequence sequence;
  Method method = Method::kClosedForm;
};

/// Designs a shaper. Throws std::invalid_argument for bad input (frequency_hz finite and
/// > 0, 0 <= zeta < 1, 0 < vtol < 1); returns no solution when a solver-designed family has
/// no verified solution for these parameters.
Expected<Shaper> design(Family family, const ShaperSpec& spec);

}  // namespace quell::shaping
