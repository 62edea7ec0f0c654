#include "quell/core/validate.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace quell {

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

void fail_input(std::string_view where, std::string_view what) {
  std::string msg;
  msg.reserve(where.size() + what.size() + 2);
  msg.append(where).append(": ").append(what);
  throw std::invalid_argument(msg);
}

double parse_number(std::string_view where, std::string_view name, std::string_view text) {
  std::string_view s = text;
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size())
    fail_input(where, std::string(name) + " = '" + std::string(text) + "' is not a number");
  return v;
}

namespace {
std::string describe(std::string_view name, double value, std::string_view unit) {
  std::string s(name);
  s += " = ";
  s += format_number(value);
  if (!unit.empty()) {
    s += ' ';
    s += unit;
  }
  return s;
}
}  // namespace

void require_finite(std::string_view where, std::string_view name, double value,
                    std::string_view unit) {
  if (!std::isfinite(value)) fail_input(where, describe(name, value, unit) + " must be finite");
}

void require_positive(std::string_view where, std::string_view name, double value,
                      std::string_view unit) {
  if (!std::isfinite(value) || !(value > 0.0))
    fail_input(where, describe(name, value, unit) + " must be finite and > 0");
}

void require_non_negative(std::string_view where, std::string_view name, double value,
                          std::string_view unit) {
  if (!std::isfinite(value) || !(value >= 0.0))
    fail_input(where, describe(name, value, unit) + " must be finite and >= 0");
}

void require_in_range(std::string_view where, std::string_view name, double value, double lo,
                      bool lo_inclusive, double hi, bool hi_inclusive, std::string_view unit) {
  const bool lo_ok = lo_inclusive ? value >= lo : value > lo;
  const bool hi_ok = hi_inclusive ? value <= hi : value < hi;
  if (!std::isfinite(value) || !lo_ok || !hi_ok) {
    std::string rule = " must be finite and in ";
    rule += lo_inclusive ? '[' : '(';
    rule += format_number(lo) + ", " + format_number(hi);
    rule += hi_inclusive ? ']' : ')';
    fail_input(where, describe(name, value, unit) + rule);
  }
}

void require_damping(std::string_view where, std::string_view name, double zeta) {
  require_in_range(where, name, zeta, 0.0, true, 1.0, false);
}

void require_count_at_least(std::string_view where, std::string_view name, std::size_t value,
                            std::size_t minimum) {
  if (value < minimum)
    fail_input(where, std::string(name) + " = " + std::to_string(value) +
                          " must be >= " + std::to_string(minimum));
}

}  // namespace quell
