// quell study circle|square|scan: the report's trajectory-following study (FIGS. 46-59) as a
// parameter sweep plus detail runs, written as a self-contained HTML report with the CSV/JSON
// behind every plot and table (the report itself: study_output.cpp, shared with quell demo).

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/file.hpp"
#include "study_output.hpp"

namespace quell::cli {

namespace {

struct StudyArgs {
  std::string shape;
  std::vector<std::string> grid;
  ReportOptions report{"quell-study"};
  double ratio = 1.5;
  double zeta = 0.05;
  double cycles = 10.0;
  double f1_hz = 1.0;
  double rate_hz = 1000.0;
};

void run_study(const StudyArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  StudySpec spec;
  spec.base.shape = evaluation::parse_study_shape(a.shape);
  spec.base.ratio = a.ratio;
  spec.base.zeta = a.zeta;
  spec.base.cycles_per_shape = a.cycles;
  spec.base.f1_hz = a.f1_hz;
  spec.base.servo_rate_hz = a.rate_hz;
  spec.grid = a.grid;
  spec.threads = a.report.threads;
  Report rep{
      io::HtmlPage("Quell trajectory study: " + a.shape), io::ensure_directory(a.report.out), {}};
  const StudySection sec = add_study(rep, spec);
  const nlohmann::ordered_json manifest =
      finish_report(rep, {{"shape", a.shape}, {"cases", sec.rows.size()}});
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (a.report.json) {
    print_json(manifest);
  } else {
    std::cout << "quell study " << a.shape << ": " << sec.rows.size() << " cases, "
              << rep.page.figure_ids().size() << " plots, " << rep.page.table_ids().size()
              << " tables -> " << (rep.dir / "index.html").string() << "\n";
  }
  std::cerr << "quell study: done in " << format_number(std::round(elapsed * 100) / 100) << " s\n";
}

}  // namespace

void add_study_command(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  auto* cmd = app.add_subcommand(
      "study", "the report's trajectory study as a parameter sweep and an HTML report");
  cmd->add_option("shape", a->shape, "circle, square or scan")->required();
  cmd->add_option("--grid", a->grid,
                  "NAME=VALUES sweep axis (repeat): cycles, zeta, ratio, f1, angle (deg), freq "
                  "(f_true/f_model), shaper, vtol, profile, comp, lead, direction, size; values "
                  "v1,v2 or lo:hi:count. Default: the report's figures");
  a->report.add_to(*cmd, "print the report manifest (quell.study/1)");
  cmd->add_option("--ratio", a->ratio, "base r = f2 / f1")->capture_default_str();
  cmd->add_option("--zeta", a->zeta, "base damping")->capture_default_str();
  cmd->add_option("--cycles", a->cycles, "base low-mode periods per shape")->capture_default_str();
  cmd->add_option("--f1", a->f1_hz, "low-mode frequency, Hz")->capture_default_str();
  cmd->add_option("--rate", a->rate_hz, "servo (sample) rate, Hz")->capture_default_str();
  cmd->callback([a] { run_study(*a); });
}

}  // namespace quell::cli
