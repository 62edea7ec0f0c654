#include "quell/evaluation/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"

namespace quell::evaluation {

namespace {

struct Named {
  SweepParameter parameter;
  std::string_view name;
  bool numeric;
};

constexpr Named kParameters[] = {
    {SweepParameter::kCycles, "cycles", true},
    {SweepParameter::kZeta, "zeta", true},
    {SweepParameter::kRatio, "ratio", true},
    {SweepParameter::kF1, "f1", true},
    {SweepParameter::kDepartureDeg, "angle", true},
    {SweepParameter::kTrueOverModel, "freq", true},
    {SweepParameter::kShaper, "shaper", false},
    {SweepParameter::kVtol, "vtol", true},
    {SweepParameter::kProfile, "profile", false},
    {SweepParameter::kCompensation, "comp", false},
    {SweepParameter::kLeadIn, "lead", true},
    {SweepParameter::kDirection, "direction", false},
    {SweepParameter::kSize, "size", true},
};

const Named& named(SweepParameter p) {
  for (const Named& n : kParameters)
    if (n.parameter == p) return n;
  return kParameters[0];
}

}  // namespace

std::string_view to_string(SweepParameter parameter) {
  return named(parameter).name;
}

SweepParameter parse_sweep_parameter(std::string_view name) {
  std::string allowed;
  for (const Named& n : kParameters) {
    if (n.name == name) return n.parameter;
    allowed += allowed.empty() ? "" : ", ";
    allowed += n.name;
  }
  fail_input("evaluation::parse_sweep_parameter",
             "parameter = '" + std::string(name) + "' is not one of " + allowed);
}

const std::vector<SweepParameter>& all_sweep_parameters() {
  static const std::vector<SweepParameter> all = [] {
    std::vector<SweepParameter> v;
    for (const Named& n : kParameters) v.push_back(n.parameter);
    return v;
  }();
  return all;
}

bool is_numeric(SweepParameter parameter) {
  return named(parameter).numeric;
}

std::string parameter_value(const StudyCase& c, SweepParameter p) {
  switch (p) {
    case SweepParameter::kCycles:
      return format_number(c.cycles_per_shape);
    case SweepParameter::kZeta:
      return format_number(c.zeta);
    case SweepParameter::kRatio:
      return format_number(c.ratio);
    case SweepParameter::kF1:
      return format_number(c.f1_hz);
    case SweepParameter::kDepartureDeg:  // to 1e-9 degree: 30 stays "30" after the radians
      return format_number(std::round(c.departure_angle_rad * 180.0 / kPi * 1e9) / 1e9);
    case SweepParameter::kTrueOverModel:
      return format_number(c.true_over_model);
    case SweepParameter::kShaper:
      return c.shaper ? std::string(shaping::to_string(*c.shaper)) : "none";
    case SweepParameter::kVtol:
      return format_number(c.vtol);
    case SweepParameter::kProfile:
      if (c.profile) return std::string(profiles::to_string(*c.profile));
      if (c.profiled) return std::string(profiles::to_string(c.profiled->kind)) + "(limits)";
      return "constant";
    case SweepParameter::kCompensation:
      return std::string(to_string(c.compensation));
    case SweepParameter::kLeadIn:
      return format_number(c.lead_in_periods);
    case SweepParameter::kDirection:
      return std::string(to_string(c.direction));
    case SweepParameter::kSize:
      return format_number(c.size_m);
  }
  return "";
}

void apply_parameter(StudyCase& c, SweepParameter p, const std::string& value) {
  constexpr const char* kWhere = "evaluation::apply_parameter";
  const std::string name(to_string(p));
  auto number = [&] { return parse_number(kWhere, name, value); };
  switch (p) {
    case SweepParameter::kCycles:
      c.cycles_per_shape = number();
      require_positive(kWhere, name, c.cycles_per_shape);
      return;
    case SweepParameter::kZeta:
      c.zeta = number();
      require_damping(kWhere, name, c.zeta);
      return;
    case SweepParameter::kRatio:
      c.ratio = number();
      require_positive(kWhere, name, c.ratio);
      return;
    case SweepParameter::kF1:
      c.f1_hz = number();
      require_positive(kWhere, name, c.f1_hz, "Hz");
      return;
    case SweepParameter::kDepartureDeg: {
      const double deg = number();
      require_finite(kWhere, name, deg, "deg");
      c.departure_angle_rad = deg * kPi / 180.0;
      return;
    }
    case SweepParameter::kTrueOverModel:
      c.true_over_model = number();
      require_positive(kWhere, name, c.true_over_model);
      return;
    case SweepParameter::kShaper:
      if (value == "none") {
        c.shaper.reset();
      } else {
        c.shaper = shaping::parse_family(value);
      }
      return;
    case SweepParameter::kVtol:
      c.vtol = number();
      require_in_range(kWhere, name, c.vtol, 0.0, false, 1.0, false);
      return;
    case SweepParameter::kProfile:
      c.profiled.reset();
      if (value == "constant") {
        c.profile.reset();
      } else {
        c.profile = profiles::parse_profile_kind(value);
      }
      return;
    case SweepParameter::kCompensation:
      c.compensation = parse_radius_compensation(value);
      return;
    case SweepParameter::kLeadIn:
      c.lead_in_periods = number();
      require_non_negative(kWhere, name, c.lead_in_periods);
      return;
    case SweepParameter::kDirection:
      c.direction = parse_direction(value);
      return;
    case SweepParameter::kSize:
      c.size_m = number();
      require_positive(kWhere, name, c.size_m, "m");
      return;
  }
}

SweepAxis parse_sweep_axis(std::string_view text) {
  constexpr const char* kWhere = "evaluation::parse_sweep_axis";
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos)
    fail_input(kWhere, "grid axis '" + std::string(text) +
                           "' must be NAME=VALUES (for example cycles=2:20:10 or shaper=none,zvd)");
  SweepAxis axis;
  axis.parameter = parse_sweep_parameter(text.substr(0, eq));
  const std::string name(to_string(axis.parameter));
  std::string_view rest = text.substr(eq + 1);
  if (rest.empty()) fail_input(kWhere, "grid axis '" + std::string(text) + "' has no values");
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    if (item.empty())
      fail_input(kWhere, "grid axis '" + std::string(text) + "' has an empty value");
    const std::size_t c1 = item.find(':');
    if (c1 != std::string_view::npos) {
      if (!is_numeric(axis.parameter))
        fail_input(kWhere, "grid axis '" + std::string(text) + "': " + name +
                               " takes names, not a range lo:hi:count");
      const std::size_t c2 = item.find(':', c1 + 1);
      if (c2 == std::string_view::npos || item.find(':', c2 + 1) != std::string_view::npos)
        fail_input(kWhere, "grid range '" + std::string(item) + "' must be lo:hi:count");
      const double lo = parse_number(kWhere, name + " lo", item.substr(0, c1));
      const double hi = parse_number(kWhere, name + " hi", item.substr(c1 + 1, c2 - c1 - 1));
      const double count = parse_number(kWhere, name + " count", item.substr(c2 + 1));
      require_finite(kWhere, name + " lo", lo);
      require_finite(kWhere, name + " hi", hi);
      if (!(count >= 1.0 && count <= 100000.0 && count == std::floor(count)))
        fail_input(kWhere, "grid range '" + std::string(item) + "': count = " +
                               format_number(count) + " must be a whole number in [1, 100000]");
      const auto n = static_cast<std::size_t>(count);
      for (std::size_t i = 0; i < n; ++i) {
        const double v =
            n == 1 ? lo : lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
        axis.values.push_back(format_number(v));
      }
    } else {
      axis.values.emplace_back(item);
    }
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  for (const std::string& v : axis.values) {
    StudyCase probe;
    apply_parameter(probe, axis.parameter, v);  // throws for a value the parameter does not take
    if (is_numeric(axis.parameter)) axis.numbers.push_back(parse_number(kWhere, name, v));
  }
  return axis;
}

std::size_t StudyGrid::size() const {
  constexpr const char* kWhere = "evaluation::StudyGrid";
  std::size_t n = 1;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (axes[a].values.empty())
      fail_input(kWhere, "axis " + std::string(to_string(axes[a].parameter)) + " has no values");
    for (std::size_t b = 0; b < a; ++b)
      if (axes[b].parameter == axes[a].parameter)
        fail_input(kWhere, "parameter " + std::string(to_string(axes[a].parameter)) +
                               " appears twice; give all its values in one axis");
    n *= axes[a].values.size();
    if (n > 100'000'000)
      fail_input(kWhere, "the grid has more than 100000000 cases; split the sweep");
  }
  return n;
}

std::vector<std::size_t> StudyGrid::coordinates(std::size_t index) const {
  std::vector<std::size_t> out(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    out[a] = index % axes[a].values.size();
    index /= axes[a].values.size();
  }
  return out;
}

StudyCase StudyGrid::at(std::size_t index) const {
  StudyCase c = base;
  const std::vector<std::size_t> k = coordinates(index);
  for (std::size_t a = 0; a < axes.size(); ++a)
    apply_parameter(c, axes[a].parameter, axes[a].values[k[a]]);
  return c;
}

std::vector<SweepRow> run_sweep(const StudyGrid& grid, const SweepOptions& options) {
  const std::size_t total = grid.size();
  std::vector<SweepRow> rows(total);
  std::vector<std::string> bad(total);  // bad-input message per case ("" = none)
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  std::size_t reported = 0;  // guarded by progress_mutex
  const std::size_t every = std::max<std::size_t>(1, total / 100);
  tbb::enumerable_thread_specific<StudyWorkspace> workspaces;

  auto body = [&](const tbb::blocked_range<std::size_t>& range) {
    StudyWorkspace& ws = workspaces.local();
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      SweepRow& row = rows[i];
      row.index = i;
      row.coordinates = grid.coordinates(i);
      try {
        row.study = grid.at(i);
        Expected<StudyScores> s = score_study_case(row.study, ws);
        if (s) {
          row.scores = *std::move(s);
        } else {
          row.no_solution = s.error().reason;
        }
      } catch (const std::invalid_argument& e) {
        bad[i] = e.what();
      }
      const std::size_t d = ++done;
      if (options.progress && d % every == 0 && d < total) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (d > reported) {
          reported = d;
          options.progress(d, total);
        }
      }
    }
  };
  const int threads =
      options.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(options.threads);
  tbb::task_arena arena(threads);
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, total, 4), body); });
  for (std::size_t i = 0; i < total; ++i)
    if (!bad[i].empty())
      throw std::invalid_argument("evaluation::run_sweep: case " + std::to_string(i) + " (" +
                                  rows[i].study.label() + "): " + bad[i]);
  if (options.progress) options.progress(total, total);
  return rows;
}

StudyGrid robustness_grid(StudyShape shape) {
  StudyGrid g;
  g.base.shape = shape;
  g.base.f1_hz = 1.0;
  for (const char* axis : {"ratio=1,1.5", "zeta=0,0.05", "cycles=15,17", "angle=0,30",
                           "freq=0.8,1.2", "shaper=zvd,ei"})
    g.axes.push_back(parse_sweep_axis(axis));
  return g;
}

}  // namespace quell::evaluation
