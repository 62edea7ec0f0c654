// quell profile KIND: a rest-to-rest move and the report's vibration metrics.
// quell profile predict KIND: its residual vibration at a mode and sensitivity curve.
// quell profile tune KIND: the shortest move within the limits that leaves no vibration at f.

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/shaper_json.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/profiles/profile.hpp"
#include "quell/profiles/shaped_table.hpp"
#include "quell/profiles/torque_speed.hpp"
#include "quell/profiles/tuning.hpp"
#include "quell/profiles/vibration.hpp"
#include "quell/shaping/design.hpp"

namespace quell::cli {

namespace {

struct ProfileArgs {
  std::string kind;
  std::optional<double> distance_m;
  std::optional<double> v_max;
  std::optional<double> a_max;
  std::optional<double> jerk;
  std::optional<double> freq_hz;
  bool json = false;
  std::optional<std::string> csv;
  double rate_hz = 1000.0;
  bool tune = false;  // the spelling of `quell profile tune KIND ...`
  double zeta = 0.0;
  std::optional<std::string> shaper;
  std::optional<std::string> svg;
};

/// The value of an option that `quell profile KIND` requires (checked here, not by CLI11, so
/// that `quell profile predict|tune` need not give it to the parent command).
double required(const std::optional<double>& v, const char* option) {
  if (!v) fail_input("quell profile", std::string(option) + " is required");
  return *v;
}

/// "trapezoid" is accepted for "trapezoidal" (the report's word).
profiles::ProfileKind parse_kind(const std::string& text) {
  return profiles::parse_profile_kind(text == "trapezoid" ? "trapezoidal" : text);
}

nlohmann::ordered_json metrics_json(const profiles::Metrics& m) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  const auto put = [&](const char* name, const std::optional<double>& v) {
    if (v) j[name] = *v;
  };
  put("m0", m.m0);
  put("m1", m.m1);
  put("m2", m.m2);
  put("n1", m.n1);
  put("n2", m.n2);
  return j;
}

void run_profile(const ProfileArgs& a) {
  if (a.kind.empty())
    fail_input("quell profile",
               "KIND (trapezoidal, scurve or parabolic) is required, or use `quell profile "
               "predict|tune KIND`");
  const profiles::ProfileKind kind = parse_kind(a.kind);
  const profiles::MoveProfile p = profiles::MoveProfile::make(
      kind, required(a.distance_m, "--distance"),
      {required(a.v_max, "--vmax"), required(a.a_max, "--amax"), a.jerk});
  nlohmann::ordered_json doc{{"schema", "quell.profile/1"},
                             {"kind", std::string(profiles::to_string(kind))},
                             {"distance_m", p.distance_m()},
                             {"duration_s", p.duration_s()},
                             {"move_case", std::string(profiles::to_string(p.move_case()))},
                             {"peak_velocity_m_s", p.peak_velocity_m_s()},
                             {"peak_acceleration_m_s2", p.peak_acceleration_m_s2()}};
  if (p.jerk_m_s3()) doc["jerk_m_s3"] = *p.jerk_m_s3();
  nlohmann::ordered_json events = nlohmann::ordered_json::object();
  for (const auto& e : p.event_times()) events[std::string(e.name) + "_s"] = e.time_s;
  doc["event_times"] = events;
  if (a.freq_hz) {
    nlohmann::ordered_json metrics{{"frequency_hz", *a.freq_hz}};
    metrics.update(metrics_json(p.metrics(*a.freq_hz)));
    doc["metrics"] = metrics;
  }
  if (a.csv) {
    require_positive("quell profile", "--rate", a.rate_hz, "Hz");
    const double dt = 1.0 / a.rate_hz;
    const auto n = static_cast<std::size_t>(std::ceil(p.duration_s() / dt - 1e-9)) + 1;
    std::vector<std::vector<double>> cols(5, std::vector<double>(n));
    for (std::size_t k = 0; k < n; ++k) {
      const double t = std::min(static_cast<double>(k) * dt, p.duration_s());
      const auto s = p.at(t);
      cols[0][k] = t;
      cols[1][k] = s.position_m;
      cols[2][k] = s.velocity_m_s;
      cols[3][k] = s.acceleration_m_s2;
      cols[4][k] = s.jerk_m_s3;
    }
    io::write_csv(*a.csv, {"t_s", "x_m", "v_m_s", "a_m_s2", "j_m_s3"}, cols);
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << a.kind << " move of " << format_number(p.distance_m())
            << " m: " << format_number(p.duration_s()) << " s ("
            << profiles::to_string(p.move_case()) << "), peak velocity "
            << format_number(p.peak_velocity_m_s()) << " m/s, peak acceleration "
            << format_number(p.peak_acceleration_m_s2()) << " m/s^2\n";
  if (doc.contains("metrics")) std::cout << "metrics " << doc["metrics"].dump() << '\n';
}

/// Options of `quell profile predict|tune`.
struct VibrationArgs {
  std::string kind;
  double distance_m = 0.0;
  double v_max = 0.0;
  double a_max = 0.0;
  std::optional<double> jerk;
  double freq_hz = 0.0;
  double zeta = 0.0;
  bool json = false;
  std::optional<std::string> svg;
  double f_lo_ratio = 0.25;
  double f_hi_ratio = 2.0;
  std::size_t points = 801;
  std::optional<std::string> shaper;

  void add_to(CLI::App& cmd) {
    cmd.add_option("kind", kind, "trapezoid(al), scurve or parabolic")->required();
    cmd.add_option("--distance", distance_m, "move distance, m (> 0)")->required();
    cmd.add_option("--vmax", v_max, "velocity limit, m/s (> 0)")->required();
    cmd.add_option("--amax", a_max, "acceleration limit, m/s^2 (> 0)")->required();
    cmd.add_option("--jerk", jerk, "jerk limit, m/s^3 (> 0; S-curve and parabolic)");
    cmd.add_option("--freq", freq_hz, "undamped natural frequency of the mode, Hz (> 0)")
        ->required();
    cmd.add_option("--zeta", zeta, "damping ratio of the mode in [0, 1)")->capture_default_str();
    cmd.add_flag("--json", json, "print one JSON document");
    cmd.add_option("--svg", svg, "write the sensitivity curve (residual vs frequency) as SVG");
    cmd.add_option("--svg-from", f_lo_ratio, "curve's lowest frequency / --freq (> 0)")
        ->capture_default_str();
    cmd.add_option("--svg-to", f_hi_ratio, "curve's highest frequency / --freq")
        ->capture_default_str();
    cmd.add_option("--svg-points", points, "points of the curve (>= 2)")->capture_default_str();
    cmd.add_option("--shaper", shaper,
                   "also shape the move with this family designed for --freq/--zeta (report "
                   "procedure 7), e.g. zv, zvd, ei");
  }
  [[nodiscard]] profiles::Limits limits() const { return {v_max, a_max, jerk}; }
};

nlohmann::ordered_json steps_json(const std::vector<shaping::Impulse>& steps) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& s : steps) j.push_back({{"time_s", s.time_s}, {"amplitude", s.amplitude}});
  return j;
}

/// A move, its metrics and its residual vibration at the mode.
nlohmann::ordered_json move_json(const profiles::MoveProfile& p, const profiles::Limits& limits,
                                 const VibrationArgs& a) {
  nlohmann::ordered_json j{{"vmax_m_s", limits.v_max_m_s}, {"amax_m_s2", limits.a_max_m_s2}};
  if (p.jerk_m_s3()) j["jerk_m_s3"] = *p.jerk_m_s3();
  j["move_time_s"] = p.duration_s();
  j["move_case"] = std::string(profiles::to_string(p.move_case()));
  j["peak_velocity_m_s"] = p.peak_velocity_m_s();
  j["peak_acceleration_m_s2"] = p.peak_acceleration_m_s2();
  j["metrics"] = metrics_json(p.metrics(a.freq_hz));
  j["residual"] = profiles::residual_vibration(p, a.freq_hz, a.zeta);
  return j;
}

/// With --shaper: the move convolved with a shaper of that family for (--freq, --zeta).
void add_shaped(nlohmann::ordered_json& doc, const profiles::MoveProfile& p,
                const VibrationArgs& a) {
  if (!a.shaper) return;
  const shaping::Family family = shaping::parse_family(*a.shaper);
  shaping::ShaperSpec spec;
  spec.mode = {a.freq_hz, a.zeta};
  const shaping::Shaper s = value_or_fail(shaping::design(family, spec));
  doc["shaped"] = {{"family", std::string(shaping::to_string(family))},
                   {"impulses", steps_json(s.sequence.impulses())},
                   {"move_time_s", p.duration_s() + s.sequence.last_time_s()},
                   {"residual", profiles::residual_vibration(p, s.sequence, a.freq_hz, a.zeta)}};
}

void write_sensitivity_svg(
    const VibrationArgs& a,
    const std::vector<std::pair<std::string, profiles::MoveProfile>>& moves) {
  require_positive("quell profile", "--svg-from", a.f_lo_ratio);
  std::vector<io::Series> series;
  for (const auto& [label, p] : moves) {
    io::Series s;
    s.label = label;
    for (const auto& pt : profiles::sensitivity_curve(p, a.zeta, a.f_lo_ratio * a.freq_hz,
                                                      a.f_hi_ratio * a.freq_hz, a.points)) {
      s.x.push_back(pt.frequency_hz);
      s.y.push_back(pt.residual);
    }
    series.push_back(std::move(s));
  }
  io::PlotOptions o;
  o.title = std::string(profiles::to_string(moves.front().second.kind())) +
            " profile: residual vibration (zeta " + format_number(a.zeta) + ")";
  o.x_label = "frequency, Hz";
  o.y_label = "residual, fraction of one peak-acceleration step";
  o.y_reference_lines = {0.05};
  io::write_svg_plot(*a.svg, series, o);
}

void run_predict(const VibrationArgs& a) {
  const profiles::ProfileKind kind = parse_kind(a.kind);
  const profiles::MoveProfile p = profiles::MoveProfile::make(kind, a.distance_m, a.limits());
  nlohmann::ordered_json doc{{"schema", "quell.profile-prediction/1"},
                             {"kind", std::string(profiles::to_string(kind))},
                             {"distance_m", a.distance_m},
                             {"frequency_hz", a.freq_hz},
                             {"zeta", a.zeta}};
  doc.update(move_json(p, a.limits(), a));
  const profiles::ImpulseDecomposition d = profiles::decompose(p);
  doc["acceleration_steps_m_s2"] = steps_json(d.acceleration_steps);
  doc["jerk_steps_m_s3"] = steps_json(d.jerk_steps);
  add_shaped(doc, p, a);
  doc["normalisation"] =
      "residual = ringing at the end of the move / initial ringing of one step of the peak "
      "acceleration";
  if (a.svg) write_sensitivity_svg(a, {{"move", p}});
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << profiles::to_string(kind) << " move of " << format_number(a.distance_m) << " m, "
            << format_number(p.duration_s()) << " s: residual vibration "
            << format_number(doc["residual"].get<double>()) << " at " << format_number(a.freq_hz)
            << " Hz (zeta " << format_number(a.zeta) << ")\n"
            << "metrics " << doc["metrics"].dump() << '\n';
}

void run_tune(const VibrationArgs& a) {
  const profiles::ProfileKind kind = parse_kind(a.kind);
  const profiles::TunedMove t =
      value_or_fail(profiles::tune(kind, a.distance_m, a.limits(), a.freq_hz));
  nlohmann::ordered_json doc{{"schema", "quell.profile-tuning/1"},
                             {"kind", std::string(profiles::to_string(kind))},
                             {"distance_m", a.distance_m},
                             {"frequency_hz", a.freq_hz},
                             {"zeta", a.zeta},
                             {"untuned", move_json(t.untuned, a.limits(), a)},
                             {"tuned", move_json(t.tuned, t.used, a)}};
  doc["tuned_metric"] = std::string(profiles::to_string(t.metric));
  doc["integer"] = t.integer;
  if (t.half_period_count) doc["t5_half_periods"] = static_cast<double>(*t.half_period_count) + 0.5;
  doc["procedure"] = std::string(t.procedure);
  const double added = t.tuned.duration_s() - t.untuned.duration_s();
  doc["added_time_s"] = added;
  doc["added_periods"] = added * a.freq_hz;
  add_shaped(doc, t.tuned, a);
  if (a.svg) write_sensitivity_svg(a, {{"untuned", t.untuned}, {"tuned", t.tuned}});
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << profiles::to_string(kind) << " move of " << format_number(a.distance_m)
            << " m tuned for " << format_number(a.freq_hz) << " Hz by "
            << profiles::to_string(t.metric) << " = " << t.integer << " (" << t.procedure << ")\n"
            << "  untuned " << format_number(t.untuned.duration_s()) << " s, residual "
            << format_number(doc["untuned"]["residual"].get<double>()) << "\n"
            << "  tuned   " << format_number(t.tuned.duration_s()) << " s, residual "
            << format_number(doc["tuned"]["residual"].get<double>()) << ", vmax "
            << format_number(t.used.v_max_m_s) << " m/s, amax " << format_number(t.used.a_max_m_s2)
            << " m/s^2";
  if (t.used.jerk_m_s3) std::cout << ", jerk " << format_number(*t.used.jerk_m_s3) << " m/s^3";
  std::cout << '\n';
}

void add_predict_and_tune(CLI::App& profile) {
  auto p = std::make_shared<VibrationArgs>();
  auto* predict = profile.add_subcommand(
      "predict", "residual vibration of a move at a mode, from its impulse decomposition");
  p->add_to(*predict);
  predict->callback([p] { run_predict(*p); });
  auto t = std::make_shared<VibrationArgs>();
  auto* tune = profile.add_subcommand(
      "tune", "shortest move within the limits with zero residual vibration at --freq");
  t->add_to(*tune);
  tune->callback([t] { run_tune(*t); });
}

/// Options of `quell profile table`: the integer look-up table of a shaped trapezoid.
struct TableArgs {
  std::int64_t distance_counts = 0;
  double v_max = 0.0;
  double a_max = 0.0;
  std::string impulses;
  std::optional<int> stop_at;
  std::optional<std::string> csv;
  bool json = false;
};

void run_table(const TableArgs& a) {
  if (a.stop_at && *a.stop_at < 0)
    fail_input("quell profile table",
               "--stop-at = " + std::to_string(*a.stop_at) + " must be >= 0");
  profiles::ShapedTrapezoidTable t(0, a.distance_counts, a.v_max, a.a_max,
                                   io::parse_impulse_list(a.impulses));
  const int planned_a = t.acceleration_steps(), planned_b = t.deceleration_start();
  std::vector<double> step, pos;
  for (int k = 0; !t.done() || k == 0; ++k) {
    if (a.stop_at && k == *a.stop_at) t.stop();
    step.push_back(k);
    pos.push_back(static_cast<double>(t.step()));
  }
  if (a.csv) io::write_csv(*a.csv, {"step", "position_counts"}, {step, pos});
  nlohmann::ordered_json table = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < t.table_times().size(); ++k)
    table.push_back({{"time_steps", t.table_times()[k]}, {"jerk_q30", t.table_jerk_q30()[k]}});
  const nlohmann::ordered_json doc{
      {"schema", "quell.profile-table/1"},
      {"distance_counts", a.distance_counts},
      {"acceleration_steps", planned_a},
      {"deceleration_start", planned_b},
      {"short_move", planned_a == planned_b},
      {"acceleration_counts_step2", t.acceleration()},
      {"stopped_at", a.stop_at ? nlohmann::ordered_json(*a.stop_at) : nlohmann::ordered_json()},
      {"total_steps", t.total_steps()},
      {"end_counts", t.end_counts()},
      {"table", table}};
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << "shaped trapezoid of " << a.distance_counts << " counts: A = " << planned_a
            << ", B = " << planned_b << " steps, " << t.total_steps() << " steps in all, ends at "
            << t.end_counts() << " counts\n";
}

void add_table(CLI::App& profile) {
  auto a = std::make_shared<TableArgs>();
  auto* cmd = profile.add_subcommand(
      "table", "integer look-up table of a shaped trapezoid (LM628/629 method), step by step");
  cmd->add_option("--distance-counts", a->distance_counts, "move, encoder counts (|D| <= 2^30)")
      ->required();
  cmd->add_option("--vmax", a->v_max, "velocity limit, counts/step (> 0)")->required();
  cmd->add_option("--amax", a->a_max, "acceleration limit, counts/step^2 (> 0)")->required();
  cmd->add_option("--impulses", a->impulses,
                  "digital shaper \"t1:a1,t2:a2,...\" with times in whole steps, gain 1")
      ->required();
  cmd->add_option("--stop-at", a->stop_at, "emergency stop before this step");
  cmd->add_option("--csv", a->csv, "write step,position_counts to this file");
  cmd->add_flag("--json", a->json, "print a quell.profile-table/1 document");
  cmd->callback([a] { run_table(*a); });
}

/// Options of `quell profile torque`: the time-optimal move along a torque-speed curve.
struct TorqueArgs {
  double distance_rad = 0.0;
  std::string speeds;
  std::string torques;
  double inertia = 0.0;
  double w_max = 0.0;
  double dt_s = 1e-3;
  std::optional<std::string> impulses;
  std::optional<std::string> csv;
  bool json = false;
};

/// "v1,v2,..." as numbers; each named `option[i]` in errors.
std::vector<double> number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    out.push_back(parse_number("quell profile torque",
                               option + "[" + std::to_string(out.size()) + "]", item));
  return out;
}

void run_torque(const TorqueArgs& a) {
  const profiles::TorqueLimitedMove m(
      a.distance_rad, {number_list(a.speeds, "--speeds"), number_list(a.torques, "--torques")},
      a.inertia, a.w_max);
  nlohmann::ordered_json doc{{"schema", "quell.profile-torque/1"},
                             {"distance_rad", a.distance_rad},
                             {"move_time_s", m.duration_s()},
                             {"peak_speed_rad_s", m.peak_speed_rad_s()}};
  const Signal raw = m.sample(a.dt_s);
  Signal out = raw;
  if (a.impulses) {
    const shaping::ImpulseSequence seq = io::parse_impulse_list(*a.impulses);
    out = profiles::shaped_samples(m, seq, a.dt_s);
    doc["shaped_move_time_s"] = m.duration_s() + seq.last_time_s();
  }
  if (a.csv) {
    std::vector<double> t(out.size()), unshaped(out.size());
    for (std::size_t k = 0; k < out.size(); ++k) {
      t[k] = out.time_s(k);
      unshaped[k] = raw.at(t[k]);
    }
    io::write_csv(*a.csv, {"t_s", "position_rad", "shaped_position_rad"},
                  {t, unshaped, out.values});
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << "torque-limited move of " << format_number(a.distance_rad)
            << " rad: " << format_number(m.duration_s()) << " s, peak speed "
            << format_number(m.peak_speed_rad_s()) << " rad/s\n";
}

void add_torque(CLI::App& profile) {
  auto a = std::make_shared<TorqueArgs>();
  auto* cmd = profile.add_subcommand(
      "torque", "time-optimal move along a torque-speed (pull-out) curve, optionally shaped");
  cmd->add_option("--distance", a->distance_rad, "move, rad (> 0)")->required();
  cmd->add_option("--speeds", a->speeds, "curve speeds \"0,w1,w2,...\", rad/s, increasing")
      ->required();
  cmd->add_option("--torques", a->torques, "largest torque at each speed, N m (> 0, falling)")
      ->required();
  cmd->add_option("--inertia", a->inertia, "inertia, kg m^2 (> 0)")->required();
  cmd->add_option("--wmax", a->w_max, "speed limit, rad/s (<= the last speed)")->required();
  cmd->add_option("--dt", a->dt_s, "sample period of the CSV and the shaping, s")
      ->capture_default_str();
  cmd->add_option("--impulses", a->impulses, "shape with \"t1:a1,...\" (s:amplitude)");
  cmd->add_option("--csv", a->csv, "write t_s,position_rad,shaped_position_rad");
  cmd->add_flag("--json", a->json, "print a quell.profile-torque/1 document");
  cmd->callback([a] { run_torque(*a); });
}

}  // namespace

void add_profile_command(CLI::App& app) {
  auto a = std::make_shared<ProfileArgs>();
  auto* cmd = app.add_subcommand(
      "profile", "a trapezoidal, S-curve or parabolic rest-to-rest move and its metrics");
  cmd->add_option("kind", a->kind, "trapezoidal (or trapezoid), scurve or parabolic (required)");
  cmd->add_option("--distance", a->distance_m, "move distance, m (> 0; required)");
  cmd->add_option("--vmax", a->v_max, "velocity limit, m/s (> 0; required)");
  cmd->add_option("--amax", a->a_max, "acceleration limit, m/s^2 (> 0; required)");
  cmd->add_option("--jerk", a->jerk, "jerk limit, m/s^3 (> 0; S-curve and parabolic)");
  cmd->add_option("--freq", a->freq_hz, "vibration frequency for the report's metrics, Hz");
  cmd->add_flag("--json", a->json, "print a quell.profile/1 JSON document");
  cmd->add_option("--csv", a->csv, "write t_s,x_m,v_m_s,a_m_s2,j_m_s3 samples to this file");
  cmd->add_option("--rate", a->rate_hz, "sample rate of the CSV, Hz")->capture_default_str();
  cmd->add_flag("--tune", a->tune,
                "tune the move for zero vibration at --freq (the same as `quell profile tune`)");
  cmd->add_option("--zeta", a->zeta, "with --tune: damping ratio of the mode in [0, 1)");
  cmd->add_option("--shaper", a->shaper, "with --tune: also shape with this family");
  cmd->add_option("--svg", a->svg, "with --tune: write the sensitivity curve as SVG");
  cmd->callback([a, cmd] {
    if (!cmd->get_subcommands().empty()) return;
    if (!a->tune) {
      if (a->zeta != 0.0 || a->shaper || a->svg)
        fail_input("quell profile", "--zeta, --shaper and --svg go with --tune");
      run_profile(*a);
      return;
    }
    if (a->csv)
      fail_input("quell profile", "--csv writes the untuned move; it does not go with --tune");
    VibrationArgs v;
    v.kind = a->kind;
    v.distance_m = required(a->distance_m, "--distance");
    v.v_max = required(a->v_max, "--vmax");
    v.a_max = required(a->a_max, "--amax");
    v.jerk = a->jerk;
    v.freq_hz = required(a->freq_hz, "--freq");
    v.zeta = a->zeta;
    v.json = a->json;
    v.svg = a->svg;
    v.shaper = a->shaper;
    run_tune(v);
  });
  add_predict_and_tune(*cmd);
  add_table(*cmd);
  add_torque(*cmd);
}

}  // namespace quell::cli
