// quell profile KIND: a rest-to-rest move and the report's vibration metrics.

#include <cmath>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/csv.hpp"
#include "quell/profiles/profile.hpp"

namespace quell::cli {

namespace {

struct ProfileArgs {
  std::string kind;
  double distance_m = 0.0;
  double v_max = 0.0;
  double a_max = 0.0;
  std::optional<double> jerk;
  std::optional<double> freq_hz;
  bool json = false;
  std::optional<std::string> csv;
  double rate_hz = 1000.0;
};

void run_profile(const ProfileArgs& a) {
  const profiles::ProfileKind kind = profiles::parse_profile_kind(a.kind);
  const profiles::MoveProfile p =
      profiles::MoveProfile::make(kind, a.distance_m, {a.v_max, a.a_max, a.jerk});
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
    const profiles::Metrics m = p.metrics(*a.freq_hz);
    nlohmann::ordered_json metrics{{"frequency_hz", *a.freq_hz}};
    auto put = [&](const char* name, const std::optional<double>& v) {
      if (v) metrics[name] = *v;
    };
    put("m0", m.m0);
    put("m1", m.m1);
    put("m2", m.m2);
    put("n1", m.n1);
    put("n2", m.n2);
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

}  // namespace

void add_profile_command(CLI::App& app) {
  auto a = std::make_shared<ProfileArgs>();
  auto* cmd = app.add_subcommand(
      "profile", "a trapezoidal, S-curve or parabolic rest-to-rest move and its metrics");
  cmd->add_option("kind", a->kind, "trapezoidal, scurve or parabolic")->required();
  cmd->add_option("--distance", a->distance_m, "move distance, m (> 0)")->required();
  cmd->add_option("--vmax", a->v_max, "velocity limit, m/s (> 0)")->required();
  cmd->add_option("--amax", a->a_max, "acceleration limit, m/s^2 (> 0)")->required();
  cmd->add_option("--jerk", a->jerk, "jerk limit, m/s^3 (> 0; S-curve and parabolic)");
  cmd->add_option("--freq", a->freq_hz, "vibration frequency for the report's metrics, Hz");
  cmd->add_flag("--json", a->json, "print a quell.profile/1 JSON document");
  cmd->add_option("--csv", a->csv, "write t_s,x_m,v_m_s,a_m_s2,j_m_s3 samples to this file");
  cmd->add_option("--rate", a->rate_hz, "sample rate of the CSV, Hz")->capture_default_str();
  cmd->callback([a] { run_profile(*a); });
}

}  // namespace quell::cli
