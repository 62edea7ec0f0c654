// quell shaper cap zv|zvd|ei: constant-amplitude (bang-bang) shapers for the two-mass model of
// the report's FIG. 25, solved, verified and simulated.

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/dynamics/two_mass.hpp"
#include "quell/io/csv.hpp"
#include "quell/shaping/cap.hpp"

namespace quell::cli {

namespace {

constexpr const char* kWhere = "quell shaper cap";

struct CapArgs {
  std::string family;
  bool cv = false;
  double m1 = 0, m2 = 0, k = 0;
  std::optional<double> distance, velocity;
  double umax = 1.0;
  double vtol = 0.05;
  std::optional<int> humps;
  std::optional<std::string> pulses;
  bool json = false;
  std::optional<std::string> csv;
  std::optional<double> csv_dt;
  double level = 0.05;
  std::optional<double> sim_k;
};

void run_cap(const CapArgs& a) {
  require_positive(kWhere, "--m1", a.m1, "kg");
  require_positive(kWhere, "--m2", a.m2, "kg");
  require_positive(kWhere, "--k", a.k, "N/m");
  require_positive(kWhere, "--umax", a.umax, "N");
  require_in_range(kWhere, "--vtol", a.vtol, 0.0, false, 1.0, false);
  require_in_range(kWhere, "--level", a.level, 0.0, false, 1.0, false);
  if (a.sim_k) require_positive(kWhere, "--sim-k", *a.sim_k, "N/m");
  if (a.distance) require_positive(kWhere, "--distance", *a.distance, "m");
  if (a.velocity) require_positive(kWhere, "--velocity", *a.velocity, "m/s");
  if (a.humps && (*a.humps < 1 || *a.humps > shaping::kMaxCapHumps))
    fail_input(kWhere, "--humps = " + std::to_string(*a.humps) + " must be in [1, " +
                           std::to_string(shaping::kMaxCapHumps) + "]");
  const dynamics::TwoMassModel model{a.m1, a.m2, a.k};
  // The report's script names (CAPZV, CVCAPZVD, ...) are accepted as family names too.
  std::string family = a.family;
  bool cv = a.cv;
  if (family.rfind("cvcap", 0) == 0) {
    family = family.substr(5);
    cv = true;
  } else if (family.rfind("cap", 0) == 0) {
    family = family.substr(3);
  }
  shaping::CapSpec spec;
  spec.family = shaping::parse_cap_family(family);
  spec.motion = cv ? shaping::CapMotion::kConstantVelocity : shaping::CapMotion::kRestToRest;
  if (cv) {
    if (a.distance)
      fail_input(kWhere, "--distance is for rest-to-rest moves; with --cv give --velocity");
    if (!a.velocity) fail_input(kWhere, "--cv needs --velocity M_S (the final velocity, m/s)");
    spec.velocity_m_s = *a.velocity;
    if (a.pulses) spec.pulses = shaping::parse_cap_pulses(*a.pulses);
  } else {
    if (a.velocity) fail_input(kWhere, "--velocity needs --cv (acceleration to constant velocity)");
    if (a.pulses) fail_input(kWhere, "--pulses needs --cv (rest-to-rest shapers are bang-bang)");
    if (!a.distance) fail_input(kWhere, "--distance M (the move distance, m) is required");
    spec.distance_m = *a.distance;
  }
  if (spec.family != shaping::CapFamily::kEi && a.humps)
    fail_input(kWhere, "--humps is for the ei family");
  spec.humps = a.humps.value_or(1);
  spec.vtol = a.vtol;
  spec.frequency_hz = model.flexible_frequency_hz();
  spec.total_mass_kg = model.total_mass_kg();
  spec.force_limit_n = a.umax;
  spec.validate(kWhere);
  const shaping::CapShaper s = value_or_fail(shaping::design_cap(spec));

  // The force history and its exact simulation up to the last switch.
  dynamics::ForceHistory force;
  double level = 0.0;
  for (const auto& sw : s.switches) {
    level += sw.amplitude;
    force.switches.push_back({sw.time_s, std::abs(level) < 1e-12 ? 0.0 : level * a.umax});
  }
  // Simulated on the model, or with --sim-k on a plant whose spring differs (FIG. 28).
  const dynamics::TwoMassModel plant{a.m1, a.m2, a.sim_k.value_or(a.k)};
  const dynamics::TwoMassState end = dynamics::simulate_to(plant, force, s.move_time_s);
  const double mt = plant.total_mass_kg();
  const double xc = (plant.m1_kg * end.x1_m + plant.m2_kg * end.x2_m) / mt;
  const double vc = (plant.m1_kg * end.v1_m_s + plant.m2_kg * end.v2_m_s) / mt;
  const double ring_m = dynamics::stretch_amplitude_m(plant, end, 0.0);
  const double ring = ring_m / plant.step_vibration_m(a.umax);
  const auto band = shaping::cap_insensitivity(s, a.level);

  if (a.csv) {
    const double t_end = s.move_time_s + 2.0 / plant.flexible_frequency_hz();
    const double dt = a.csv_dt.value_or(t_end / 2000.0);
    require_positive(kWhere, "--csv-dt", dt, "s");
    const auto r = dynamics::simulate_two_mass(plant, force, t_end, dt);
    io::write_csv(*a.csv, {"t_s", "force_n", "x1_m", "x2_m", "v1_m_s", "v2_m_s"},
                  {r.t_s, r.force_n, r.x1_m, r.x2_m, r.v1_m_s, r.v2_m_s});
  }

  nlohmann::ordered_json switches = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < s.switches.size(); ++i)
    switches.push_back({{"time_s", s.switches[i].time_s},
                        {"amplitude", s.switches[i].amplitude},
                        {"force_after_n", force.switches[i].force_n}});
  nlohmann::ordered_json checks = nlohmann::ordered_json::array();
  double worst = 0.0;
  for (const auto& c : s.checks) {
    checks.push_back(
        {{"name", c.name}, {"value", c.value}, {"target", c.target}, {"residual", c.residual}});
    worst = std::max(worst, c.residual);
  }
  nlohmann::ordered_json doc{{"schema", "quell.cap/1"},
                             {"family", shaping::to_string(spec.family)},
                             {"motion", cv ? "constant-velocity" : "rest-to-rest"},
                             {"plant",
                              {{"m1_kg", model.m1_kg},
                               {"m2_kg", model.m2_kg},
                               {"k_n_per_m", model.k_n_per_m},
                               {"total_mass_kg", mt},
                               {"flexible_frequency_hz", model.flexible_frequency_hz()},
                               {"flexible_omega_rad_s", model.flexible_omega_rad_s()},
                               {"force_limit_n", a.umax}}}};
  if (cv) {
    doc["pulses"] = shaping::to_string(spec.pulses);
    doc["velocity_m_s"] = spec.velocity_m_s;
  } else {
    doc["distance_m"] = spec.distance_m;
  }
  if (spec.family == shaping::CapFamily::kEi) {
    doc["vtol"] = spec.vtol;
    doc["humps"] = spec.humps;
  }
  doc["switches"] = switches;
  doc["move_time_s"] = s.move_time_s;
  doc["zero_ratios"] = s.zero_ratios;
  doc["hump_ratios"] = s.hump_ratios;
  doc["start"] = s.start;
  doc["newton_iterations"] = s.newton_iterations;
  doc["constraints"] = checks;
  doc["max_constraint_residual"] = worst;
  doc["simulation"] = {{"k_n_per_m", plant.k_n_per_m},
                       {"time_s", s.move_time_s},
                       {"x1_m", end.x1_m},
                       {"x2_m", end.x2_m},
                       {"v1_m_s", end.v1_m_s},
                       {"v2_m_s", end.v2_m_s},
                       {"centre_of_mass_m", xc},
                       {"centre_of_mass_velocity_m_s", vc},
                       {"residual_vibration_m", ring_m},
                       {"residual_vibration", ring},
                       {"predicted_residual_vibration",
                        shaping::cap_residual(s.switches, plant.flexible_frequency_hz())}};
  // The band at --level around the flexible mode (edges / w), or why there is none.
  nlohmann::ordered_json ins{{"level", a.level}};
  ins["low"] = band ? nlohmann::ordered_json(band->low) : nullptr;
  ins["high"] = band ? nlohmann::ordered_json(band->high) : nullptr;
  ins["width"] = band ? nlohmann::ordered_json(band->width) : nullptr;
  if (!band) ins["reason"] = band.error().reason;
  doc["insensitivity"] = ins;
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << "CAP " << shaping::to_string(spec.family)
            << (cv ? " constant-velocity" : " rest-to-rest") << " shaper, flexible mode "
            << format_number(model.flexible_frequency_hz()) << " Hz, force +-"
            << format_number(a.umax) << " N\n";
  std::cout << "  time_s                  amplitude  force_after_n\n";
  for (const auto& sw : switches)
    std::cout << "  " << std::left << std::setw(24) << format_number(sw["time_s"].get<double>())
              << std::setw(11) << format_number(sw["amplitude"].get<double>())
              << format_number(sw["force_after_n"].get<double>()) << '\n';
  std::cout << "move_time_s " << format_number(s.move_time_s) << '\n';
  std::cout << "simulated: x1 " << format_number(end.x1_m) << " m, x2 " << format_number(end.x2_m)
            << " m, velocity " << format_number(vc) << " m/s, residual vibration "
            << format_number(ring) << " of a step's\n";
  if (band)
    std::cout << "insensitivity at " << format_number(a.level) << ": " << format_number(band->width)
              << '\n';
  std::cout << "largest constraint residual " << format_number(worst) << '\n';
}

}  // namespace

void add_cap_command(CLI::App& app) {
  auto a = std::make_shared<CapArgs>();
  auto* cap = app.get_subcommand("shaper")->add_subcommand(
      "cap", "constant-amplitude (bang-bang) shaper for the two-mass model (m1, m2, spring k)");
  cap->add_option("family", a->family,
                  "zv, zvd or ei (or the report's script names capzv, capzvd, capei, cvcapzv, "
                  "cvcapzvd, cvcapei)")
      ->required();
  cap->add_flag("--cv", a->cv, "accelerate to a constant velocity instead of a rest-to-rest move");
  cap->add_option("--m1,--mass1", a->m1, "mass the force acts on, kg (> 0)")->required();
  cap->add_option("--m2,--mass2", a->m2, "mass at the far end of the spring, kg (> 0)")->required();
  cap->add_option("--k,--stiffness", a->k, "spring stiffness, N/m (> 0)")->required();
  cap->add_option("--distance", a->distance, "rest-to-rest move distance, m (> 0)");
  cap->add_option("--velocity", a->velocity, "with --cv: final velocity, m/s (> 0)");
  cap->add_option("--umax", a->umax, "actuator force, N (> 0): the force is +-umax (or 0)")
      ->capture_default_str();
  cap->add_option("--vtol", a->vtol, "ei: vibration at the humps, fraction of a step's (0..1)")
      ->capture_default_str();
  cap->add_option("--humps", a->humps, "ei: number of humps (1..3)");
  cap->add_option("--pulses", a->pulses,
                  "with --cv: on-off (force umax or 0, default) or bang-bang (+-umax)");
  cap->add_flag("--json", a->json, "print a quell.cap/1 JSON document");
  cap->add_option("--csv", a->csv,
                  "write the simulated response (t_s,force_n,x1_m,x2_m,v1_m_s,v2_m_s) to FILE");
  cap->add_option("--csv-dt", a->csv_dt, "sample spacing of --csv, s (default 1/2000 of its span)");
  cap->add_option("--level", a->level, "vibration level of the reported insensitivity (0..1)")
      ->capture_default_str();
  cap->add_option("--sim-k", a->sim_k,
                  "simulate on a plant with this spring stiffness instead of --k, N/m "
                  "(robustness to a modelling error, as in the report's FIG. 28)");
  cap->callback([a] { run_cap(*a); });
}

}  // namespace quell::cli
