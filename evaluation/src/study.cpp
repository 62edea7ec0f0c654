#include "quell/evaluation/study.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/dynamics/simulate.hpp"
#include "quell/geometry/shapes.hpp"
#include "quell/shaping/analysis.hpp"
#include "scoring.hpp"

namespace quell::evaluation {

std::string_view to_string(StudyShape shape) {
  switch (shape) {
    case StudyShape::kCircle:
      return "circle";
    case StudyShape::kSquare:
      return "square";
    case StudyShape::kScan:
      return "scan";
  }
  return "circle";
}

StudyShape parse_study_shape(std::string_view name) {
  if (name == "circle") return StudyShape::kCircle;
  if (name == "square") return StudyShape::kSquare;
  if (name == "scan") return StudyShape::kScan;
  fail_input("evaluation::parse_study_shape",
             "shape = '" + std::string(name) + "' is not one of circle, square, scan");
}

std::string_view to_string(ShaperTarget target) {
  return target == ShaperTarget::kPerAxis ? "per-axis" : "low-mode";
}

ShaperTarget parse_shaper_target(std::string_view name) {
  if (name == "per-axis") return ShaperTarget::kPerAxis;
  if (name == "low-mode") return ShaperTarget::kLowMode;
  fail_input("evaluation::parse_shaper_target",
             "target = '" + std::string(name) + "' is not one of per-axis, low-mode");
}

std::string_view to_string(RadiusCompensation compensation) {
  switch (compensation) {
    case RadiusCompensation::kNone:
      return "none";
    case RadiusCompensation::kShaper:
      return "shaper";
    case RadiusCompensation::kShaperAndStage:
      return "shaper+stage";
  }
  return "none";
}

RadiusCompensation parse_radius_compensation(std::string_view name) {
  if (name == "none") return RadiusCompensation::kNone;
  if (name == "shaper") return RadiusCompensation::kShaper;
  if (name == "shaper+stage") return RadiusCompensation::kShaperAndStage;
  fail_input("evaluation::parse_radius_compensation",
             "compensation = '" + std::string(name) + "' is not one of none, shaper, shaper+stage");
}

std::string_view to_string(geometry::Direction direction) {
  return direction == geometry::Direction::kCounterClockwise ? "ccw" : "cw";
}

geometry::Direction parse_direction(std::string_view name) {
  if (name == "ccw") return geometry::Direction::kCounterClockwise;
  if (name == "cw") return geometry::Direction::kClockwise;
  fail_input("evaluation::parse_direction",
             "direction = '" + std::string(name) + "' is not one of ccw, cw");
}

std::string StudyCase::label() const {
  std::ostringstream os;
  os << to_string(shape);
  if (model)
    os << " model";
  else
    os << " r=" << format_number(ratio);
  os << ' ' << (shaper ? std::string(shaping::to_string(*shaper)) : std::string("unshaped"));
  if (true_over_model != 1.0) os << " true/model=" << format_number(true_over_model);
  if (compensation != RadiusCompensation::kNone) os << " comp=" << to_string(compensation);
  if (lead_in_periods != 0.0) os << " lead=" << format_number(lead_in_periods);
  if (direction != geometry::Direction::kCounterClockwise) os << " cw";
  if (plant) os << " plant";
  return os.str();
}

dynamics::MachineModel StudyCase::model_machine() const {
  if (model) return *model;
  return dynamics::two_mode_stage(f1_hz, ratio, zeta, form);
}

dynamics::MachineModel StudyCase::plant_machine() const {
  dynamics::MachineModel m = plant ? *plant : model_machine();
  for (auto& axis : m.axes)
    for (auto& mode : axis.modes) mode.frequency_hz *= true_over_model;
  return m;
}

double StudyCase::reference_frequency_hz() const {
  if (!model) return f1_hz;
  double f = std::numeric_limits<double>::infinity();
  for (const auto& axis : model->axes)
    for (const auto& mode : axis.modes) f = std::min(f, mode.frequency_hz);
  if (!std::isfinite(f))
    fail_input("evaluation::StudyCase", "model has no mode; cycles_per_shape needs a frequency");
  return f;
}

const Expected<shaping::Shaper>& StudyWorkspace::shaper(shaping::Family family,
                                                        const std::vector<shaping::Mode>& modes,
                                                        double vtol) {
  std::vector<std::pair<double, double>> key_modes;
  for (const auto& m : modes) key_modes.emplace_back(m.frequency_hz, m.zeta);
  auto key = std::make_tuple(static_cast<int>(family), std::move(key_modes), vtol);
  auto it = shapers_.find(key);
  if (it != shapers_.end()) return it->second;
  shaping::ShaperSpec spec;
  spec.mode = modes.front();
  spec.vtol = vtol;
  if (family == shaping::Family::kFs || family == shaping::Family::kLs) {
    // Band families: +-20 % about the (first) mode, the frequency-error range of the study.
    spec.band_low_hz = 0.8 * spec.mode.frequency_hz;
    spec.band_high_hz = 1.2 * spec.mode.frequency_hz;
  }
  Expected<shaping::Shaper> s =
      modes.size() == 1 ? shaping::design(family, spec)
                        : shaping::design(family, modes, shaping::MultiMode::kConvolve, spec);
  return shapers_.emplace(std::move(key), std::move(s)).first->second;
}

namespace {

// |H(i 2 pi f)| of an axis: the participation-weighted sum of its modes (1 for a rigid axis).
double axis_gain(const dynamics::AxisModel& axis, double f_hz) {
  if (axis.modes.empty()) return 1.0;
  const std::complex<double> s(0.0, kTwoPi * f_hz);
  std::complex<double> h = 0.0;
  for (const auto& m : axis.modes) {
    const double w = kTwoPi * m.frequency_hz;
    const std::complex<double> num = axis.form == dynamics::ModeForm::kSpringDamper
                                         ? 2.0 * m.zeta * w * s + w * w
                                         : std::complex<double>(w * w, 0.0);
    h += m.participation * num / (s * s + 2.0 * m.zeta * w * s + w * w);
  }
  return std::abs(h);
}

// The shape scored against.
geometry::Path desired_path(const StudyCase& c) {
  switch (c.shape) {
    case StudyShape::kCircle:
      return geometry::circle(c.size_m, c.departure_angle_rad, c.direction);
    case StudyShape::kSquare:
      return geometry::square(c.size_m, c.departure_angle_rad, c.direction);
    case StudyShape::kScan:
      return geometry::raster(c.size_m, c.scan.height_m, c.scan.pitch_m, c.departure_angle_rad);
  }
  return geometry::circle(c.size_m, c.departure_angle_rad, c.direction);
}

// The circle with lead_m of the same circle before its start and after its end, in arcs of at
// most one revolution.
geometry::Path circle_with_lead(const StudyCase& c, double lead_m) {
  const bool ccw = c.direction == geometry::Direction::kCounterClockwise;
  const double sign = ccw ? 1.0 : -1.0;
  const double lead_rad = lead_m / c.size_m;
  const double start_angle =
      c.departure_angle_rad + (ccw ? -0.5 * kPi : 0.5 * kPi) - sign * lead_rad;
  geometry::PathBuilder b(c.size_m * geometry::Point(std::cos(start_angle), std::sin(start_angle)));
  double left = kTwoPi + 2.0 * lead_rad;
  while (left > 1e-12) {
    const double piece = std::min(left, kTwoPi);
    b.arc(geometry::Point(0.0, 0.0), sign * piece);
    left -= piece;
  }
  return b.build();
}

// Earliest time at which the timed path has covered s_m (bisection on the monotone s(t)).
double time_at_arc_length(const planner::TimedPath& timed, double s_m) {
  double lo = 0.0, hi = timed.duration_s();
  for (int i = 0; i < 200 && hi - lo > 1e-12 * (1.0 + hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (timed.arc_length_at(mid) < s_m ? lo : hi) = mid;
  }
  return hi;
}

std::vector<shaping::Mode> modes_of(const dynamics::AxisModel& axis) {
  std::vector<shaping::Mode> out;
  for (const auto& m : axis.modes)
    if (m.participation != 0.0) out.push_back({m.frequency_hz, m.zeta});
  return out;
}

void require_two_axes(const char* where, const char* name, const dynamics::MachineModel& m) {
  if (m.axes.size() != 2)
    fail_input(where, std::string(name) + " has " + std::to_string(m.axes.size()) +
                          " axes; the study traces x and y, so it needs exactly 2");
  for (const auto& axis : m.axes) axis.validate(where);
}

// The planned command at index k - lag (lag = whole + w, 0 <= w < 1), held at its ends:
// linear interpolation between samples k - whole - 1 and k - whole.
struct DelayedReference {
  const double* x;
  const double* y;
  std::size_t n;
  std::size_t whole;
  double w;
  // Squared distance of (px, py) from the reference at sample k.
  [[nodiscard]] double error2(std::size_t k, double px, double py) const {
    double rx = x[0], ry = y[0];
    if (k >= whole + 1) {
      const std::size_t i = k - whole;
      rx = (1.0 - w) * x[i] + w * x[i - 1];
      ry = (1.0 - w) * y[i] + w * y[i - 1];
    }
    const double dx = px - rx, dy = py - ry;
    return dx * dx + dy * dy;
  }
};

DelayedReference delayed_reference(const Trajectory& planned, double delay_s) {
  const double lag = delay_s / planned.dt_s;
  const auto whole = static_cast<std::size_t>(std::floor(lag));
  return {planned.axes[0].data(), planned.axes[1].data(), planned.size(), whole,
          lag - static_cast<double>(whole)};
}

// What run_study_case keeps beyond the scores.
struct Extras {
  std::optional<geometry::Path> desired, commanded;
  std::vector<shaping::ImpulseSequence> shapers;
};

Expected<StudyScores> run_case(const char* where, const StudyCase& c, StudyWorkspace& ws,
                               Extras* extras) {
  require_positive(where, "size_m", c.size_m, "m");
  require_finite(where, "departure_angle_rad", c.departure_angle_rad, "rad");
  require_positive(where, "cycles_per_shape", c.cycles_per_shape);
  require_positive(where, "servo_rate_hz", c.servo_rate_hz, "Hz");
  require_positive(where, "true_over_model", c.true_over_model);
  require_non_negative(where, "lead_in_periods", c.lead_in_periods);
  if (c.settle_s) require_non_negative(where, "settle_s", *c.settle_s, "s");
  if (c.profiled && c.profile)
    fail_input(where,
               "profiled (explicit limits) and profile (limits from the cycles) exclude "
               "each other; give one");
  if (c.profile) require_positive(where, "accel_periods", c.accel_periods);
  const bool circle = c.shape == StudyShape::kCircle;
  if (!circle && c.compensation != RadiusCompensation::kNone)
    fail_input(where, "compensation = " + std::string(to_string(c.compensation)) +
                          " applies to circles only (shape = " + std::string(to_string(c.shape)) +
                          ")");
  if (!circle && c.lead_in_periods != 0.0)
    fail_input(where, "lead_in_periods = " + format_number(c.lead_in_periods) +
                          " applies to circles only (shape = " + std::string(to_string(c.shape)) +
                          ")");
  if (c.compensation != RadiusCompensation::kNone && (c.profiled || c.profile))
    fail_input(where,
               "radius compensation needs the constant-speed timing (one circle "
               "frequency); remove profiled/profile");
  const dynamics::MachineModel model = c.model_machine();
  if (c.model) require_two_axes(where, "model", model);
  const dynamics::MachineModel plant = c.plant_machine();
  if (c.plant) require_two_axes(where, "plant", plant);
  const double f_ref = c.reference_frequency_hz();

  StudyScores r;
  geometry::Path desired = desired_path(c);
  const double shape_length =
      c.shape == StudyShape::kScan ? c.size_m : desired.length_m();  // scans: per line
  const double speed = shape_length * f_ref / c.cycles_per_shape;
  const double lead_m = speed * c.lead_in_periods / f_ref;
  geometry::Path commanded = lead_m > 0.0 ? circle_with_lead(c, lead_m) : desired;

  planner::TimingOptions timing;
  if (c.profiled) {
    timing.law = *c.profiled;
  } else if (c.profile) {
    const double a = speed * f_ref / c.accel_periods;
    timing.law = planner::Profiled{*c.profile, {speed, a, 4.0 * a * f_ref / c.accel_periods}};
  } else {
    timing.law = planner::ConstantSpeed{speed};
    r.speed_m_s = speed;
  }
  const planner::TimedPath timed = planner::time_path(commanded, timing);
  r.traversal_s = timed.duration_s();

  // Shapers per axis, designed for the model.
  std::vector<shaping::ImpulseSequence> shapers(2);
  if (c.shaper) {
    std::vector<shaping::Mode> low;
    if (c.target == ShaperTarget::kLowMode) {
      for (const auto& axis : model.axes)
        for (const auto& m : modes_of(axis))
          if (low.empty() || m.frequency_hz < low.front().frequency_hz) low = {m};
    }
    for (std::size_t a = 0; a < 2; ++a) {
      const std::vector<shaping::Mode> modes =
          c.target == ShaperTarget::kLowMode ? low : modes_of(model.axes[a]);
      if (modes.empty()) continue;  // a rigid axis: nothing to shape
      const Expected<shaping::Shaper>& s = ws.shaper(*c.shaper, modes, c.vtol);
      if (!s) return no_solution("axis " + std::to_string(a) + ": " + s.error().reason);
      shapers[a] = s->sequence;
      r.shaper_method = std::string(shaping::to_string(s->method));
    }
  }
  shapers = shaping::align(shapers, c.alignment);
  double shaper_len = 0.0, delay = 0.0;
  for (const auto& s : shapers) {
    shaper_len = std::max(shaper_len, s.last_time_s());
    delay = std::max(delay, s.centroid_s());
  }
  r.rest_s = r.traversal_s + shaper_len;
  const double settle = c.settle_s.value_or(3.0 / f_ref);

  // Sample long enough to hold the command through the shaper tail and the settling time.
  planner::sample_into(timed, c.servo_rate_hz, shaper_len + settle, ws.planned,
                       planner::ArcSampling::kRotation);
  const std::size_t n = ws.planned.size();
  const double dt = ws.planned.dt_s;
  const Trajectory* to_shape = &ws.planned;
  if (c.compensation != RadiusCompensation::kNone) {
    const double fc = speed / (kTwoPi * c.size_m);
    ws.unshaped.t0_s = ws.planned.t0_s;
    ws.unshaped.dt_s = dt;
    ws.unshaped.axes.resize(2);
    for (std::size_t a = 0; a < 2; ++a) {
      double g = std::abs(shaping::frequency_response(shapers[a], fc));
      if (c.compensation == RadiusCompensation::kShaperAndStage) g *= axis_gain(model.axes[a], fc);
      r.command_scale[a] = 1.0 / g;
      ws.unshaped.axes[a].resize(n);
      for (std::size_t k = 0; k < n; ++k) ws.unshaped.axes[a][k] = ws.planned.axes[a][k] / g;
    }
    to_shape = &ws.unshaped;
  }
  ws.command.t0_s = ws.planned.t0_s;
  ws.command.dt_s = dt;
  ws.command.axes.resize(2);
  for (std::size_t a = 0; a < 2; ++a) {
    ws.command.axes[a].resize(n);
    shaping::apply_into(shapers[a], to_shape->axes[a], dt, ws.command.axes[a]);
  }
  dynamics::simulate_into(plant, ws.command, ws.response);

  // The scored window.
  if (lead_m > 0.0) {
    const double t0 = time_at_arc_length(timed, lead_m);
    const double t1 = time_at_arc_length(timed, lead_m + desired.length_m());
    r.window = Window{t0 + delay, t1 + delay};
  }
  const auto [first, last] = window_range(ws.response, r.window);
  if (first == last) fail_input(where, "no response sample lies inside the scored window");

  // Contour error, with the square's corners and the scan's lines.
  ws.errors.resize(last - first);
  const double* x = ws.response.axes[0].data();
  const double* y = ws.response.axes[1].data();
  if (circle) {
    // One square root per sample gives the contour error |rho - R| (what Path::distance gives
    // for the circle), the radius range about the nominal centre and the circle fit's sums.
    const detail::Trace t{x + first, y + first, last - first};
    if (t.n < 3) fail_input(where, "fewer than 3 response samples inside the scored window");
    const detail::CirclePass pass = detail::circle_pass(t, 0.0, 0.0, c.size_m, ws.errors.data());
    r.circle = detail::circle_stats(std::span<const detail::Trace>(&t, 1),
                                    geometry::Point(0.0, 0.0), c.size_m, pass);
  } else if (c.shape == StudyShape::kSquare) {
    SquareStats sq;
    const double side = c.size_m;
    for (std::size_t k = first; k < last; ++k) {
      const geometry::PathProjection p = desired.closest(geometry::Point(x[k], y[k]));
      const auto corner = static_cast<std::size_t>(std::floor(p.s_m / side + 0.5)) % 4;
      sq.corner_peak_m[corner] = std::max(sq.corner_peak_m[corner], p.distance_m);
      ws.errors[k - first] = p.distance_m;
    }
    r.square = sq;
  } else {
    ScanStats sc;
    const std::size_t lines = (desired.segments().size() + 1) / 2;
    sc.line_max_m.assign(lines, 0.0);
    sc.line_rms_m.assign(lines, 0.0);
    std::vector<std::size_t> count(lines, 0);
    double sum2 = 0.0;
    std::size_t total = 0;
    for (std::size_t k = first; k < last; ++k) {
      const geometry::PathProjection p = desired.closest(geometry::Point(x[k], y[k]));
      ws.errors[k - first] = p.distance_m;
      if (p.segment % 2 == 1) {
        sc.step_max_m = std::max(sc.step_max_m, p.distance_m);
        continue;
      }
      const std::size_t line = p.segment / 2;
      sc.line_max_m[line] = std::max(sc.line_max_m[line], p.distance_m);
      sc.line_rms_m[line] += p.distance_m * p.distance_m;
      ++count[line];
      sum2 += p.distance_m * p.distance_m;
      ++total;
    }
    for (std::size_t i = 0; i < lines; ++i)
      sc.line_rms_m[i] =
          count[i] ? std::sqrt(sc.line_rms_m[i] / static_cast<double>(count[i])) : 0.0;
    for (double m : sc.line_max_m) sc.max_m = std::max(sc.max_m, m);
    sc.rms_m = total ? std::sqrt(sum2 / static_cast<double>(total)) : 0.0;
    r.scan = std::move(sc);
  }

  // Tracking error against the planned command delayed by the shapers' centroid.
  {
    const DelayedReference ref = delayed_reference(ws.planned, delay);
    double worst = 0.0, sum2 = 0.0;
    for (std::size_t k = first; k < last; ++k) {
      const double e2 = ref.error2(k, x[k], y[k]);
      worst = std::max(worst, e2);
      sum2 += e2;
    }
    r.tracking = {delay, std::sqrt(worst), std::sqrt(sum2 / static_cast<double>(last - first))};
  }

  // The mean square split: the shaped command's own distance from the shape, and the
  // response's distance from the command.
  {
    const double* cx = ws.command.axes[0].data();
    const double* cy = ws.command.axes[1].data();
    double shaping2 = 0.0, vibration2 = 0.0, contour2 = 0.0;
    if (circle) {
      const double radius = c.size_m;
#pragma omp simd reduction(+ : shaping2, vibration2, contour2)
      for (std::size_t k = first; k < last; ++k) {
        const double e = std::sqrt(cx[k] * cx[k] + cy[k] * cy[k]) - radius;
        const double dx = x[k] - cx[k], dy = y[k] - cy[k];
        const double ce = ws.errors[k - first];
        shaping2 += e * e;
        vibration2 += dx * dx + dy * dy;
        contour2 += ce * ce;
      }
    } else {
      for (std::size_t k = first; k < last; ++k) {
        const double e = desired.distance(geometry::Point(cx[k], cy[k]));
        const double dx = x[k] - cx[k], dy = y[k] - cy[k];
        const double ce = ws.errors[k - first];
        shaping2 += e * e;
        vibration2 += dx * dx + dy * dy;
        contour2 += ce * ce;
      }
    }
    const auto count = static_cast<double>(last - first);
    r.split = {shaping2 / count, vibration2 / count, contour2 / count};
  }

  r.contour = summarize_in_place(ws.errors);
  r.residual = detail::residual_unchecked(ws.response, ws.command, r.rest_s);
  if (r.residual.per_axis_max_m.empty())
    fail_input(where, "no sample at or after rest_s = " + format_number(r.rest_s) + " s");
  if (extras != nullptr) {
    extras->desired = std::move(desired);
    extras->commanded = std::move(commanded);
    extras->shapers = std::move(shapers);
  }
  return r;
}

}  // namespace

Expected<StudyScores> score_study_case(const StudyCase& study, StudyWorkspace& workspace) {
  return run_case("evaluation::score_study_case", study, workspace, nullptr);
}

Expected<StudyResult> run_study_case(const StudyCase& study) {
  StudyWorkspace ws;
  Extras extras;
  Expected<StudyScores> s = run_case("evaluation::run_study_case", study, ws, &extras);
  if (!s) return no_solution(s.error().reason);
  const bool compensated = study.compensation != RadiusCompensation::kNone;
  StudyResult r{*std::move(s),
                study,
                *std::move(extras.desired),
                *std::move(extras.commanded),
                std::move(extras.shapers),
                std::move(ws.planned),
                {},
                std::move(ws.command),
                std::move(ws.response)};
  r.unshaped_command = compensated ? std::move(ws.unshaped) : r.planned;
  return r;
}

std::vector<double> tracking_errors(const StudyResult& r) {
  const DelayedReference ref = delayed_reference(r.planned, r.tracking.delay_s);
  const auto [first, last] = window_range(r.response, r.window);
  std::vector<double> out;
  out.reserve(last - first);
  for (std::size_t k = first; k < last; ++k)
    out.push_back(std::sqrt(ref.error2(k, r.response.axes[0][k], r.response.axes[1][k])));
  return out;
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
