#pragma once
/// Input validation shared by every module.
///
/// Bad input throws std::invalid_argument whose message names the function, the
/// parameter, its value (with unit) and the rule, for example
/// `shaping::design_zv: frequency_hz = -3 Hz must be > 0`. Nothing is clamped.
/// NaN and infinity are always bad input.

#include <cstddef>
#include <string>
#include <string_view>

namespace quell {

/// Formats a double with the shortest representation that round-trips.
std::string format_number(double value);

/// Parses a whole token (surrounding spaces allowed) as a number; throws
/// std::invalid_argument "<where>: <name> = '<text>' is not a number" otherwise. Does not check
/// finiteness (use require_* for the rule).
double parse_number(std::string_view where, std::string_view name, std::string_view text);

/// Throws std::invalid_argument("<where>: <what>").
[[noreturn]] void fail_input(std::string_view where, std::string_view what);

/// Throws unless `value` is finite.
void require_finite(std::string_view where, std::string_view name, double value,
                    std::string_view unit = "");
/// Throws unless `value` is finite and > 0.
void require_positive(std::string_view where, std::string_view name, double value,
                      std::string_view unit = "");
/// Throws unless `value` is finite and >= 0.
void require_non_negative(std::string_view where, std::string_view name, double value,
                          std::string_view unit = "");
/// Throws unless `lo < value < hi` (bounds excluded unless the flags say otherwise).
void require_in_range(std::string_view where, std::string_view name, double value, double lo,
                      bool lo_inclusive, double hi, bool hi_inclusive, std::string_view unit = "");
/// Damping ratio: finite, 0 <= zeta < 1.
void require_damping(std::string_view where, std::string_view name, double zeta);
/// A count that must be at least `minimum`.
void require_count_at_least(std::string_view where, std::string_view name, std::size_t value,
                            std::size_t minimum);

}  // namespace quell
