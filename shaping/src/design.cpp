#include "quell/shaping/design.hpp"

#include <array>

#include "quell/core/validate.hpp"
#include "quell/shaping/closed_form.hpp"
#include "quell/shaping/hump_ei.hpp"

namespace quell::shaping {

namespace {
struct Named {
  Family family;
  std::string_view name;
};
constexpr std::array<Named, 8> kNames{{{Family::kZv, "zv"},
                                       {Family::kZvd, "zvd"},
                                       {Family::kZvdd, "zvdd"},
                                       {Family::kZvddd, "zvddd"},
                                       {Family::kMzv, "mzv"},
                                       {Family::kEi, "ei"},
                                       {Family::kEi2, "ei2"},
                                       {Family::kEi3, "ei3"}}};
}  // namespace

std::string_view to_string(Family family) {
  for (const Named& n : kNames)
    if (n.family == family) return n.name;
  return "?";
}

Family parse_family(std::string_view name) {
  std::string allowed;
  for (const Named& n : kNames) {
    if (n.name == name) return n.family;
    allowed += allowed.empty() ? "" : ", ";
    allowed += n.name;
  }
  fail_input("shaping::parse_family",
             "family = '" + std::string(name) + "' is not one of " + allowed);
}

const std::vector<Family>& all_families() {
  static const std::vector<Family> families = [] {
    std::vector<Family> f;
    for (const Named& n : kNames) f.push_back(n.family);
    return f;
  }();
  return families;
}

bool uses_vtol(Family family) {
  return family == Family::kEi || family == Family::kEi2 || family == Family::kEi3;
}

std::string_view to_string(Method method) {
  return method == Method::kClosedForm ? "closed_form" : "solver";
}

Expected<Shaper> design(Family family, const ShaperSpec& spec) {
  constexpr const char* kWhere = "shaping::design";
  const double f = spec.mode.frequency_hz;
  const double z = spec.mode.zeta;
  require_positive(kWhere, "frequency_hz", f, "Hz");
  require_damping(kWhere, "zeta", z);
  if (uses_vtol(family)) require_in_range(kWhere, "vtol", spec.vtol, 0.0, false, 1.0, false);
  Shaper out;
  out.family = family;
  out.spec = spec;
  switch (family) {
    case Family::kZv: out.sequence = zv(f, z); break;
    case Family::kZvd: out.sequence = zvd(f, z); break;
    case Family::kZvdd: out.sequence = zvdd(f, z); break;
    case Family::kZvddd: out.sequence = zvddd(f, z); break;
    case Family::kMzv: out.sequence = mzv(f, z); break;
    case Family::kEi:
    case Family::kEi2:
    case Family::kEi3: {
      const int humps = family == Family::kEi ? 1 : family == Family::kEi2 ? 2 : 3;
      if (z == 0.0) {
        out.sequence = humps == 1   ? ei_undamped(f, spec.vtol)
                       : humps == 2 ? ei2_undamped(f, spec.vtol)
                                    : ei3_undamped(f, spec.vtol);
      } else {
        auto solved = solve_hump_ei(humps, f, z, spec.vtol);
        if (!solved) return no_solution(std::string(to_string(family)) + ": " + solved.error().reason);
        out.sequence = solved->sequence;
        out.method = Method::kSolved;
      }
      break;
    }
  }
  return out;
}

}  // namespace quell::shaping
