#pragma once
/// JSON documents for shapers (schema quell.shaper/1) and their analysis (quell.analysis/1).
/// These are stable contracts: tests and users rely on the field names.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"

namespace quell::io {

inline constexpr std::string_view kShaperSchema = "quell.shaper/1";
inline constexpr std::string_view kAnalysisSchema = "quell.analysis/1";

/// {"schema":"quell.shaper/1","family":..., "method":..., "solver" (when Shaper::solver is
///  set: si's "active-set" or "slsqp"), "modes":[{"frequency_hz","zeta"}], "vtol" (EI families
///  only), "impulses":[{"time_s","amplitude"}], "duration_s"}
nlohmann::ordered_json shaper_to_json(const shaping::Shaper& shaper);

/// A bare sequence as a quell.shaper/1 document with family "custom" and no modes.
nlohmann::ordered_json sequence_to_json(const shaping::ImpulseSequence& sequence);

/// Reads the impulses of a quell.shaper/1 document. Throws std::invalid_argument naming the
/// field when the schema is not quell.shaper/1 or an impulse is malformed.
shaping::ImpulseSequence sequence_from_json(const nlohmann::ordered_json& doc);

/// Parses "t1:a1,t2:a2,..." (seconds:amplitude). Throws std::invalid_argument naming the item.
shaping::ImpulseSequence parse_impulse_list(std::string_view text);

}  // namespace quell::io
