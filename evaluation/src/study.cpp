#include "quell/evaluation/study.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quell/core/validate.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/geometry/shapes.hpp"

namespace quell::evaluation {

std::string_view to_string(StudyShape shape) {
  return shape == StudyShape::kCircle ? "circle" : "square";
}

StudyShape parse_study_shape(std::string_view name) {
  if (name == "circle") return StudyShape::kCircle;
  if (name == "square") return StudyShape::kSquare;
  fail_input("evaluation::parse_study_shape",
             "shape = '" + std::string(name) + "' is not one of circle, square");
}

std::string StudyCase::label() const {
  std::ostringstream os;
  os << to_string(shape) << " r=" << format_number(ratio) << ' '
     << (shaper ? std::string(shaping::to_string(*shaper)) : std::string("unshaped"));
  return os.str();
}

Expected<StudyResult> run_study_case(const StudyCase& c) {
  constexpr const char* kWhere = "evaluation::run_study_case";
  require_positive(kWhere, "size_m", c.size_m, "m");
  require_finite(kWhere, "departure_angle_rad", c.departure_angle_rad, "rad");
  require_positive(kWhere, "cycles_per_shape", c.cycles_per_shape);
  require_positive(kWhere, "servo_rate_hz", c.servo_rate_hz, "Hz");
  if (c.settle_s) require_non_negative(kWhere, "settle_s", *c.settle_s, "s");
  const dynamics::MachineModel stage = dynamics::two_mode_stage(c.f1_hz, c.ratio, c.zeta, c.form);

  StudyResult r{.study = c,
                .desired = c.shape == StudyShape::kCircle
                               ? geometry::circle(c.size_m, c.departure_angle_rad)
                               : geometry::square(c.size_m, c.departure_angle_rad),
                .shapers = {},
                .shaper_method = "none",
                .unshaped_command = {},
                .command = {},
                .response = {},
                .traversal_s = 0.0,
                .rest_s = 0.0,
                .contour = {},
                .circle = std::nullopt,
                .residual = {}};

  planner::TimingOptions timing;
  if (c.profiled) {
    timing.law = *c.profiled;
  } else {
    timing.law = planner::ConstantSpeed{r.desired.length_m() * c.f1_hz / c.cycles_per_shape};
  }
  const planner::TimedPath timed = planner::time_path(r.desired, timing);
  r.traversal_s = timed.duration_s();

  // Shapers per axis.
  std::vector<shaping::ImpulseSequence> shapers;
  for (std::size_t a = 0; a < stage.axes.size(); ++a) {
    if (!c.shaper) {
      shapers.emplace_back();
      continue;
    }
    const auto& mode =
        (c.target == ShaperTarget::kLowMode ? stage.axes[0] : stage.axes[a]).modes[0];
    shaping::ShaperSpec spec;
    spec.mode = {mode.frequency_hz, mode.zeta};
    spec.vtol = c.vtol;
    auto s = shaping::design(*c.shaper, spec);
    if (!s) return no_solution("axis " + std::to_string(a) + ": " + s.error().reason);
    shapers.push_back(s->sequence);
    r.shaper_method = std::string(shaping::to_string(s->method));
  }
  r.shapers = shaping::align(shapers, c.alignment);
  double shaper_len = 0.0;
  for (const auto& s : r.shapers) shaper_len = std::max(shaper_len, s.last_time_s());
  r.rest_s = r.traversal_s + shaper_len;
  const double settle = c.settle_s.value_or(3.0 / c.f1_hz);

  // Sample long enough to hold the command through the shaper tail and the settling time.
  r.unshaped_command = planner::sample(timed, c.servo_rate_hz, shaper_len + settle);
  r.command = shaping::apply(r.shapers, r.unshaped_command, shaping::DelayAlignment::kNone);
  for (auto& axis : r.command.axes) axis.resize(r.unshaped_command.size());
  r.response = dynamics::simulate(stage, r.command);

  r.contour = contour_error(r.response, r.desired);
  if (c.shape == StudyShape::kCircle)
    r.circle = circle_metrics(r.response, geometry::Point(0.0, 0.0), c.size_m);
  r.residual = residual_after(r.response, r.command, r.rest_s);
  return r;
}

std::vector<StudyCase> demo_cases() {
  std::vector<StudyCase> out;
  for (StudyShape shape : {StudyShape::kCircle, StudyShape::kSquare})
    for (double ratio : {1.0, 1.5})
      for (std::optional<shaping::Family> f :
           {std::optional<shaping::Family>{}, std::optional{shaping::Family::kZvd},
            std::optional{shaping::Family::kEi}}) {
        StudyCase c;
        c.shape = shape;
        c.ratio = ratio;
        c.shaper = f;
        out.push_back(c);
      }
  return out;
}

}  // namespace quell::evaluation
