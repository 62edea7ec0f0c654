// quell simulate: a machine model (n-mass chain under a discrete PID loop) driven by a shaped
// move, the shaper outside or inside the loop (report "Input Shapers in Closed Loop Systems"),
// and `quell simulate rotary-table`: the report's Table 5 comparison as a simulation.

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/dynamics/closed_loop.hpp"
#include "quell/dynamics/rotary_table.hpp"
#include "quell/dynamics/state_space.hpp"
#include "quell/dynamics/vibration.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/shaper_json.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/profiles/profile.hpp"
#include "quell/shaping/apply.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/digital.hpp"

namespace quell::cli {

namespace {

constexpr const char* kWhere = "quell simulate";
using Json = nlohmann::ordered_json;

struct SimulateArgs {
  std::string model = "twomass";
  std::string profile = "trapezoidal";
  double distance = 1.0, v_max = 1.0, a_max = 2.0;
  std::optional<double> jerk;
  std::optional<std::string> shaper;
  std::optional<double> shaper_freq, shaper_zeta;
  double peak = 1.0, vtol = 0.05;
  bool inside = false;
  std::string grid = "split";
  double alpha = 0.0;
  std::optional<double> rate, kp, ki, kd, limit;
  std::optional<std::string> feedback, measure;
  double duration = 6.0;
  std::size_t fft_samples = 1024;
  bool json = false;
  std::optional<std::string> csv, svg;
};

struct RotaryArgs {
  double shift = 0.75;
  double loop_hz = 8.0;
  bool json = false;
};

struct Model {
  std::string name;
  dynamics::StateSpace plant;
  dynamics::LoopSettings loop;
};

// PD gains placing a rigid body of mass `total_kg` at loop_hz with damping 0.7.
dynamics::PidGains pd_for(double total_kg, double loop_hz) {
  const double wc = 2 * std::numbers::pi * loop_hz;
  return {total_kg * wc * wc, 0.0, total_kg * 2 * 0.7 * wc};
}

Model builtin(const std::string& name) {
  Model m;
  m.name = name;
  if (name == "twomass") {
    m.plant = dynamics::n_mass_chain({{1.0, 0.5}, {200.0}, {0.5}});
    m.loop.gains = pd_for(1.5, 1.5);
  } else if (name == "chain3") {
    m.plant = dynamics::n_mass_chain({{1.0, 0.5, 0.5}, {300.0, 300.0}, {0.3, 0.3}});
    m.loop.gains = pd_for(2.0, 1.5);
  } else if (name == "rotary") {
    const dynamics::RotaryTable t = dynamics::rotary_table({});
    m.plant = t.plant;
    m.loop = t.loop;
  } else {
    std::ifstream in(name);
    if (!in)
      fail_input(kWhere, "--model = '" + name +
                             "' is neither twomass, chain3, rotary nor a readable JSON file");
    const Json doc = Json::parse(in);
    const Json& c = doc.at("chain");
    dynamics::ChainParameters p;
    p.masses_kg = c.at("masses_kg").get<std::vector<double>>();
    p.springs_n_per_m = c.value("springs_n_per_m", std::vector<double>{});
    p.dampers_n_s_per_m = c.value("dampers_n_s_per_m", std::vector<double>{});
    m.plant = dynamics::n_mass_chain(p);
    if (doc.contains("loop")) {
      const Json& l = doc["loop"];
      m.loop.servo_rate_hz = l.value("servo_rate_hz", 500.0);
      m.loop.gains = {l.at("kp").get<double>(), l.value("ki", 0.0), l.value("kd", 0.0)};
      if (l.contains("effort_limit")) m.loop.effort_limit = l["effort_limit"].get<double>();
      m.loop.feedback_output = l.value("feedback", std::string("x1_m"));
    } else {
      double total = 0.0;
      for (double x : p.masses_kg) total += x;
      m.loop.gains = pd_for(total, 1.5);
    }
  }
  return m;
}

Json margins_json(const dynamics::LoopMargins& m) {
  auto opt = [](const std::optional<double>& v) -> Json { return v ? Json(*v) : Json(nullptr); };
  return {{"gain_margin", opt(m.gain_margin)},
          {"gain_margin_db", m.gain_margin ? Json(20 * std::log10(*m.gain_margin)) : Json(nullptr)},
          {"phase_crossover_hz", opt(m.phase_crossover_hz)},
          {"phase_margin_deg", opt(m.phase_margin_deg)},
          {"gain_crossover_hz", opt(m.gain_crossover_hz)},
          {"bandwidth_hz", opt(m.bandwidth_hz)},
          {"stable", m.stable},
          {"max_pole_magnitude", m.max_pole_magnitude}};
}

// The least-damped oscillatory closed-loop mode (what a shaper is designed for by default).
dynamics::ModalPole dominant_mode(const dynamics::ClosedLoop& cl) {
  dynamics::ModalPole best;
  best.zeta = 2.0;
  for (const auto& p : dynamics::modal_poles(cl.closed_loop_poles(), cl.dt_s()))
    if (p.s.imag() > 1e-9 && p.zeta < best.zeta) best = p;
  if (best.zeta > 1.0) fail_input(kWhere, "the closed loop has no oscillatory mode to shape");
  return best;
}

void run_simulate(const SimulateArgs& a) {
  Model m = builtin(a.model);
  if (a.rate) m.loop.servo_rate_hz = *a.rate;
  if (a.kp) m.loop.gains.kp = *a.kp;
  if (a.ki) m.loop.gains.ki = *a.ki;
  if (a.kd) m.loop.gains.kd = *a.kd;
  if (a.limit) m.loop.effort_limit = *a.limit;
  if (a.feedback) m.loop.feedback_output = *a.feedback;
  require_positive(kWhere, "--duration", a.duration, "s");
  require_in_range(kWhere, "--alpha", a.alpha, 0.0, true, 1.0, true);
  if (a.alpha > 0.0 && !a.inside)
    fail_input(kWhere, "--alpha = " + format_number(a.alpha) +
                           " needs --inside (alpha blends the inverse shaper into the feedback)");
  const std::string measure = a.measure.value_or(
      m.plant.output_names[static_cast<std::size_t>(m.plant.outputs()) - 2]);  // last mass
  const Eigen::Index out_idx = m.plant.output_index(measure);

  const dynamics::ClosedLoop plain = value_or_fail(dynamics::ClosedLoop::create(m.plant, m.loop));
  const dynamics::ModalPole dom = dominant_mode(plain);
  const double dt = plain.dt_s();

  const auto profile = profiles::MoveProfile::make(profiles::parse_profile_kind(a.profile),
                                                   a.distance, {a.v_max, a.a_max, a.jerk});
  const auto n = static_cast<std::size_t>(std::llround(a.duration / dt)) + 1;
  Signal reference{0.0, dt, std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k)
    reference.values[k] = profile.at(static_cast<double>(k) * dt).position_m;

  Json doc{{"schema", "quell.simulate/1"},
           {"model", m.name},
           {"outputs", m.plant.output_names},
           {"loop",
            {{"servo_rate_hz", m.loop.servo_rate_hz},
             {"kp", m.loop.gains.kp},
             {"ki", m.loop.gains.ki},
             {"kd", m.loop.gains.kd},
             {"effort_limit", m.loop.effort_limit ? Json(*m.loop.effort_limit) : Json(nullptr)},
             {"feedback", m.loop.feedback_output}}},
           {"dominant_mode",
            {{"frequency_hz", dom.frequency_hz},
             {"damped_frequency_hz", dom.s.imag() / (2 * std::numbers::pi)},
             {"zeta", dom.zeta}}},
           {"nominal_margins", margins_json(plain.margins())}};

  // The shaper: designed for --shaper-freq / --shaper-zeta, else for the dominant mode.
  dynamics::LoopSettings loop = m.loop;
  Signal command = reference;
  double command_end = profile.duration_s();
  if (a.shaper) {
    const shaping::Family family = shaping::parse_family(*a.shaper);
    shaping::ShaperSpec spec;
    spec.mode = {a.shaper_freq.value_or(dom.frequency_hz), a.shaper_zeta.value_or(dom.zeta)};
    spec.peak = a.peak;
    spec.vtol = a.vtol;
    shaping::ImpulseSequence seq;
    if (a.inside) {
      const auto d =
          value_or_fail(shaping::design_digital(family, {spec.mode}, shaping::MultiMode::kConvolve,
                                                spec, dt, shaping::parse_digital_method(a.grid)));
      seq = d.sequence;
      loop.shaper = seq;
      loop.alpha = a.alpha;
    } else {
      seq = value_or_fail(shaping::design(family, spec)).sequence;
      command = shaping::apply(seq, reference);
      command.values.resize(n);
    }
    command_end += seq.last_time_s();
    Json sj = io::sequence_to_json(seq);
    sj["family"] = *a.shaper;
    sj["frequency_hz"] = spec.mode.frequency_hz;
    sj["zeta"] = spec.mode.zeta;
    sj["placement"] = a.inside ? "inside" : "outside";
    if (a.inside) sj["grid"] = a.grid;
    sj["alpha"] = a.alpha;
    doc["shaper"] = sj;
  }
  const dynamics::ClosedLoop cl = value_or_fail(dynamics::ClosedLoop::create(m.plant, loop));
  doc["margins"] = margins_json(cl.margins());
  if (a.inside && a.shaper) {
    Json sweep = Json::array();
    for (double al : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      dynamics::LoopSettings s = loop;
      s.alpha = al;
      auto c = dynamics::ClosedLoop::create(m.plant, s);
      if (!c) {
        sweep.push_back({{"alpha", al}, {"margins", nullptr}, {"reason", c.error().reason}});
        continue;
      }
      sweep.push_back({{"alpha", al}, {"margins", margins_json(c->margins())}});
    }
    doc["alpha_sweep"] = sweep;
  }

  const dynamics::LoopResponse r = cl.simulate(command.values);
  const dynamics::LoopResponse u = plain.simulate(reference.values);
  const Signal y{0.0, dt, r.outputs[out_idx]}, yu{0.0, dt, u.outputs[out_idx]};
  const double f_ring = dom.s.imag() / (2 * std::numbers::pi);
  Json metrics{{"measured_output", measure}};
  const auto settle = dynamics::settling_time_s(y, a.distance, a.distance);
  const auto settle_u = dynamics::settling_time_s(yu, a.distance, a.distance);
  metrics["settling_time_2pct_s"] = settle ? Json(*settle) : Json(nullptr);
  metrics["unshaped_settling_time_2pct_s"] = settle_u ? Json(*settle_u) : Json(nullptr);
  const double window_s = static_cast<double>(a.fft_samples) * dt;
  if (command_end + window_s <= a.duration) {
    const double v =
        dynamics::fft_mode_amplitude(y, command_end, a.fft_samples, f_ring, a.distance);
    const double vu =
        dynamics::fft_mode_amplitude(yu, profile.duration_s(), a.fft_samples, f_ring, a.distance);
    metrics["vibration_amplitude"] = v;
    metrics["unshaped_vibration_amplitude"] = vu;
    metrics["vibration_pct_of_unshaped"] = 100.0 * v / vu;
    metrics["fft"] = {{"frequency_hz", f_ring},
                      {"samples", a.fft_samples},
                      {"window_start_s", command_end},
                      {"note",
                       "magnitude at the mode's ringing frequency, window from where the "
                       "command comes to rest"}};
  } else {
    metrics["vibration_amplitude"] = nullptr;
    metrics["vibration_reason"] = "the " + std::to_string(a.fft_samples) +
                                  "-sample FFT window after the command does not fit in "
                                  "--duration " +
                                  format_number(a.duration) + " s";
  }
  double peak = 0.0;
  for (double e : r.effort) peak = std::max(peak, std::abs(e));
  metrics["peak_effort"] = peak;
  metrics["saturated_samples"] = r.saturated_samples;
  doc["metrics"] = metrics;

  if (a.csv) {
    std::vector<std::string> headers{"t_s", "r_m"};
    std::vector<std::vector<double>> cols(2, std::vector<double>(n));
    for (std::size_t k = 0; k < n; ++k) {
      cols[0][k] = static_cast<double>(k) * dt;
      cols[1][k] = command.values[k];
    }
    for (Eigen::Index o = 0; o < m.plant.outputs(); ++o) {
      headers.push_back(m.plant.output_names[o]);
      cols.push_back(r.outputs[o]);
    }
    headers.push_back("effort");
    cols.push_back(r.effort);
    headers.push_back("error_m");
    cols.push_back(r.error);
    io::write_csv(*a.csv, headers, cols);
  }
  if (a.svg) {
    std::vector<double> t(n);
    for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * dt;
    io::PlotOptions po;
    po.title = "quell simulate: " + m.name;
    po.x_label = "t_s";
    po.y_label = measure;
    io::write_svg_plot(*a.svg,
                       {{"command", t, command.values, "", 1.0, true},
                        {"unshaped " + measure, t, yu.values},
                        {(a.shaper ? *a.shaper + " " : std::string()) + measure, t, y.values}},
                       po);
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  auto secs = [](const std::optional<double>& v) {
    std::ostringstream o;
    if (v)
      o << std::fixed << std::setprecision(3) << *v << " s";
    else
      o << "not settled";
    return o.str();
  };
  std::cout << std::setprecision(4) << m.name << ": dominant closed-loop mode " << dom.frequency_hz
            << " Hz, zeta " << dom.zeta << "\n"
            << "settling (2 %) " << secs(settle) << ", unshaped " << secs(settle_u);
  if (metrics.contains("vibration_pct_of_unshaped"))
    std::cout << ", vibration " << metrics["vibration_pct_of_unshaped"].get<double>()
              << " % of unshaped";
  std::cout << '\n';
}

void run_rotary(const RotaryArgs& a) {
  dynamics::RotaryTableSetup setup;
  setup.frequency_shift = a.shift;
  setup.loop_frequency_hz = a.loop_hz;
  const dynamics::RotaryComparison c = value_or_fail(dynamics::rotary_table_comparison(setup));
  auto settle = [](const std::optional<double>& s) -> Json { return s ? Json(*s) : Json(nullptr); };
  Json rows = Json::array();
  for (const auto& r : c.rows)
    rows.push_back({{"shaper", r.shaper},
                    {"length_s", r.length_s},
                    {"vibration_pct", r.vibration_pct},
                    {"settling_time_s", settle(r.settle_s)},
                    {"shifted_vibration_pct", r.vibration_pct_shifted},
                    {"shifted_settling_time_s", settle(r.settle_s_shifted)}});
  const Json doc{{"schema", "quell.rotary_table/1"},
                 {"model",
                  {{"table_inertia_kg_m2", setup.table_inertia},
                   {"payload_inertia_kg_m2", setup.payload_inertia},
                   {"spring_n_m_per_rad", c.spring_n_m_per_rad},
                   {"damper_n_m_s_per_rad", c.damper_n_m_s_per_rad},
                   {"servo_rate_hz", setup.servo_rate_hz},
                   {"kp", c.gains.kp},
                   {"kd", c.gains.kd}}},
                 {"mode", {{"frequency_hz", c.mode.frequency_hz}, {"zeta", c.mode.zeta}}},
                 {"shifted_mode",
                  {{"frequency_hz", c.shifted_mode.frequency_hz}, {"zeta", c.shifted_mode.zeta}}},
                 {"move",
                  {{"distance_rad", setup.move_rad},
                   {"v_max_rad_s", setup.v_max_rad_s},
                   {"a_max_rad_s2", setup.a_max_rad_s2},
                   {"profile", "trapezoidal"}}},
                 {"fft_samples", setup.fft_samples},
                 {"record_s", setup.record_s},
                 {"rows", rows},
                 {"note",
                  "simulation of an exactly known linear model: shapers meet their design residual "
                  "(0 for zvd/negzv/negzvd, V for negei); the experiment's residuals (0.6-5.8 %) "
                  "come from identification error, unmodelled modes and nonlinearity, which a "
                  "simulation does not have unless they are modelled"}};
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << std::setprecision(4) << "Rotary table (simulated): mode " << c.mode.frequency_hz
            << " Hz, zeta " << c.mode.zeta << "; extra mass " << c.shifted_mode.frequency_hz
            << " Hz, zeta " << c.shifted_mode.zeta << " (vibration: % of the unshaped original)\n";
  std::cout << std::left << std::setw(10) << "shaper" << std::right << std::setw(10) << "length_s"
            << std::setw(12) << "vib_%" << std::setw(12) << "settle_s" << std::setw(14)
            << "shift_vib_%" << std::setw(14) << "shift_settle" << '\n';
  for (const auto& r : c.rows) {
    auto s = [&](const std::optional<double>& v) {
      std::ostringstream o;
      if (v)
        o << std::fixed << std::setprecision(2) << *v;
      else
        o << "> " << setup.record_s;
      return o.str();
    };
    std::cout << std::left << std::setw(10) << r.shaper << std::right << std::fixed
              << std::setprecision(3) << std::setw(10) << r.length_s << std::setprecision(2)
              << std::setw(12) << r.vibration_pct << std::setw(12) << s(r.settle_s) << std::setw(14)
              << r.vibration_pct_shifted << std::setw(14) << s(r.settle_s_shifted) << '\n';
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* cmd = app.add_subcommand(
      "simulate", "a machine model under a discrete PID loop driven by a (shaped) move");
  cmd->require_subcommand(0, 1);
  cmd->add_option("--model", a->model, "twomass, chain3, rotary or a JSON model file")
      ->capture_default_str();
  cmd->add_option("--profile", a->profile, "trapezoidal, scurve or parabolic")
      ->capture_default_str();
  cmd->add_option("--distance", a->distance, "move distance, m")->capture_default_str();
  cmd->add_option("--vmax", a->v_max, "velocity limit, m/s")->capture_default_str();
  cmd->add_option("--amax", a->a_max, "acceleration limit, m/s^2")->capture_default_str();
  cmd->add_option("--jerk", a->jerk, "jerk limit, m/s^3 (scurve, parabolic)");
  cmd->add_option("--shaper", a->shaper, "shaper family (zv, zvd, ei, negzv, ...); none: unshaped");
  cmd->add_option("--shaper-freq", a->shaper_freq,
                  "shaper's undamped frequency, Hz (default: the dominant closed-loop mode)");
  cmd->add_option("--shaper-zeta", a->shaper_zeta, "shaper's damping (default: the mode's)");
  cmd->add_option("--peak", a->peak, "negative shapers' peak partial sum P")->capture_default_str();
  cmd->add_option("--vtol", a->vtol, "EI families' vibration limit")->capture_default_str();
  cmd->add_flag("--inside", a->inside, "put the shaper inside the loop (on the servo grid)");
  cmd->add_option("--grid", a->grid, "digital method for --inside: nearest, split, exact, ...")
      ->capture_default_str();
  cmd->add_option("--alpha", a->alpha, "feedback filter (1 - alpha) + alpha S^-1, [0, 1]")
      ->capture_default_str();
  cmd->add_option("--rate", a->rate, "servo rate, Hz (overrides the model)");
  cmd->add_option("--kp", a->kp, "proportional gain, effort per m");
  cmd->add_option("--ki", a->ki, "integral gain, effort per m s");
  cmd->add_option("--kd", a->kd, "derivative gain, effort per m/s");
  cmd->add_option("--limit", a->limit, "actuator saturation |effort| <= LIMIT");
  cmd->add_option("--feedback", a->feedback, "measured output the loop closes on (x1_m, ...)");
  cmd->add_option("--measure", a->measure, "output scored (default: the last mass)");
  cmd->add_option("--duration", a->duration, "simulated time, s")->capture_default_str();
  cmd->add_option("--fft-samples", a->fft_samples, "FFT window for the vibration measure")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "print a quell.simulate/1 JSON document");
  cmd->add_option("--csv", a->csv, "write t_s, r_m, every output, effort, error_m");
  cmd->add_option("--svg", a->svg, "plot command, unshaped and shaped response");
  auto r = std::make_shared<RotaryArgs>();
  auto* rot = cmd->add_subcommand(
      "rotary-table", "the report's Table 5 (negative shapers on a rotary table) as a simulation");
  rot->add_option("--shift", r->shift, "extra-mass frequency ratio (0.75: 25 % lower)")
      ->capture_default_str();
  rot->add_option("--loop-freq", r->loop_hz, "PD design frequency of the table loop, Hz")
      ->capture_default_str();
  rot->add_flag("--json", r->json, "print a quell.rotary_table/1 JSON document");
  rot->callback([r] { run_rotary(*r); });
  cmd->callback([a, cmd, rot] {
    if (!rot->parsed()) run_simulate(*a);
  });
  (void)cmd;
}

}  // namespace quell::cli
