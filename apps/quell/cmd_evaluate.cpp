// quell evaluate: one trajectory-study case (shape on the two-mode stage) scored against its path.

#include <iostream>
#include <memory>

#include "common.hpp"
#include "quell/core/units.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/file.hpp"
#include "study_output.hpp"

namespace quell::cli {

namespace {

struct EvaluateArgs {
  std::string shape = "circle";
  double size_m = 1.0;
  double cycles = 10.0;
  double departure_deg = 0.0;
  double f1_hz = 1.0;
  double ratio = 1.0;
  double zeta = 0.05;
  std::string form = "spring-damper";
  std::string shaper = "none";
  double vtol = 0.05;
  std::string target = "per-axis";
  std::string align = "centroid";
  double rate_hz = 1000.0;
  std::optional<double> settle_s;
  bool json = false;
  std::optional<std::string> svg;
  std::optional<std::string> csv;
};

evaluation::StudyCase to_case(const EvaluateArgs& a) {
  constexpr const char* kWhere = "quell evaluate";
  evaluation::StudyCase c;
  c.shape = evaluation::parse_study_shape(a.shape);
  c.size_m = a.size_m;
  c.cycles_per_shape = a.cycles;
  require_finite(kWhere, "--departure-deg", a.departure_deg, "deg");
  c.departure_angle_rad = a.departure_deg * kPi / 180.0;
  c.f1_hz = a.f1_hz;
  c.ratio = a.ratio;
  c.zeta = a.zeta;
  c.form = dynamics::parse_mode_form(a.form);
  if (a.shaper != "none") c.shaper = shaping::parse_family(a.shaper);
  c.vtol = a.vtol;
  if (a.target == "per-axis")
    c.target = evaluation::ShaperTarget::kPerAxis;
  else if (a.target == "low-mode")
    c.target = evaluation::ShaperTarget::kLowMode;
  else
    fail_input(kWhere, "--target = '" + a.target + "' is not one of per-axis, low-mode");
  if (a.align == "centroid")
    c.alignment = shaping::DelayAlignment::kCentroid;
  else if (a.align == "none")
    c.alignment = shaping::DelayAlignment::kNone;
  else
    fail_input(kWhere, "--align = '" + a.align + "' is not one of centroid, none");
  c.servo_rate_hz = a.rate_hz;
  c.settle_s = a.settle_s;
  return c;
}

void run_evaluate(const EvaluateArgs& a) {
  const evaluation::StudyCase c = to_case(a);
  const evaluation::StudyResult r = value_or_fail(evaluation::run_study_case(c));
  nlohmann::ordered_json doc = study_result_json(r);
  doc["schema"] = "quell.evaluation/1";
  if (a.svg) write_trajectory_svg(*a.svg, c.label(), {&r});
  if (a.csv) {
    std::vector<double> t(r.response.size());
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = r.response.time_s(k);
    io::write_csv(*a.csv, {"t_s", "x_cmd_m", "y_cmd_m", "x_m", "y_m", "contour_error_m"},
                  {t, r.command.axes[0], r.command.axes[1], r.response.axes[0], r.response.axes[1],
                   evaluation::contour_errors(r.response, r.desired)});
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << study_table({&r});
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand(
      "evaluate", "trace a circle or square on the two-mode stage and score its contour error");
  cmd->add_option("--shape", a->shape, "circle or square")->capture_default_str();
  cmd->add_option("--size", a->size_m, "circle radius or square side, m")->capture_default_str();
  cmd->add_option("--cycles", a->cycles, "low-mode periods per traversal (sets the speed)")
      ->capture_default_str();
  cmd->add_option("--departure-deg", a->departure_deg,
                  "start direction relative to the x (low-mode) axis, degrees")
      ->capture_default_str();
  cmd->add_option("--f1", a->f1_hz, "low-mode frequency (x axis), Hz")->capture_default_str();
  cmd->add_option("--ratio", a->ratio, "f2 / f1 (y axis mode)")->capture_default_str();
  cmd->add_option("--zeta", a->zeta, "damping ratio of both modes")->capture_default_str();
  cmd->add_option("--form", a->form, "mode transfer function: spring-damper or spring")
      ->capture_default_str();
  cmd->add_option("--shaper", a->shaper, "none, zv, zvd, zvdd, zvddd, mzv, ei, ei2, ei3")
      ->capture_default_str();
  cmd->add_option("--vtol", a->vtol, "EI vibration limit (fraction)")->capture_default_str();
  cmd->add_option("--target", a->target, "per-axis (each axis its own mode) or low-mode")
      ->capture_default_str();
  cmd->add_option("--align", a->align, "centroid (equal axis delays) or none")
      ->capture_default_str();
  cmd->add_option("--rate", a->rate_hz, "servo (sample) rate, Hz")->capture_default_str();
  cmd->add_option("--settle", a->settle_s,
                  "simulated time after the command rests, s (default 3/f1)");
  cmd->add_flag("--json", a->json, "print a quell.evaluation/1 JSON document");
  cmd->add_option("--svg", a->svg, "write the response over the desired shape to this SVG file");
  cmd->add_option("--csv", a->csv,
                  "write command, response and contour error samples to this CSV file");
  cmd->callback([a] { run_evaluate(*a); });
}

}  // namespace quell::cli
