// quell demo: the report's trajectory study on its embedded default (DIGEST §4).

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/file.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/shaping/analysis.hpp"
#include "study_output.hpp"

namespace quell::cli {

namespace {

struct DemoArgs {
  std::string out = "quell-demo";
  bool json = false;
};

void write_sensitivity_svg(const std::string& path,
                           const std::vector<evaluation::StudyResult>& results) {
  // The low-mode (x axis) shaper of each family in the r = 1 circle cases.
  std::vector<io::Series> series;
  for (const auto& r : results) {
    if (r.study.shape != evaluation::StudyShape::kCircle || r.study.ratio != 1.0) continue;
    io::Series s;
    s.label = r.study.shaper ? std::string(shaping::to_string(*r.study.shaper)) : "unshaped";
    s.color = shaper_color(s.label);
    const auto curve = shaping::sensitivity_curve(r.shapers[0], r.study.zeta, 0.01 * r.study.f1_hz,
                                                  2.0 * r.study.f1_hz, 800);
    for (const auto& p : curve) {
      s.x.push_back(p.frequency_hz / r.study.f1_hz);
      s.y.push_back(p.residual * 100.0);
    }
    series.push_back(std::move(s));
  }
  io::PlotOptions o;
  o.title = "Shaper sensitivity (f1 = 1 Hz, zeta = 0.05)";
  o.x_label = "actual frequency / modelling frequency";
  o.y_label = "residual vibration, % of unshaped";
  o.y_reference_lines = {5.0};
  o.y_min = 0.0;
  o.y_max = 110.0;
  o.width_px = 640;
  o.height_px = 420;
  io::write_svg_plot(path, series, o);
}

void run_demo(const DemoArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path out = io::ensure_directory(a.out);
  const auto cases = evaluation::demo_cases();
  std::vector<evaluation::StudyResult> results;
  results.reserve(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::cerr << "quell demo: [" << i + 1 << "/" << cases.size() << "] " << cases[i].label()
              << '\n';
    results.push_back(value_or_fail(evaluation::run_study_case(cases[i])));
  }
  // Group by shape and ratio for the plots.
  std::map<std::string, std::vector<const evaluation::StudyResult*>> groups;
  std::vector<const evaluation::StudyResult*> all;
  for (const auto& r : results) {
    groups[std::string(evaluation::to_string(r.study.shape)) + "_r" + format_number(r.study.ratio)]
        .push_back(&r);
    all.push_back(&r);
  }
  std::vector<std::string> files;
  for (const auto& [key, rs] : groups) {
    const auto& c = rs.front()->study;
    const std::string title = "Unit " + std::string(evaluation::to_string(c.shape)) +
                              ", f1 = 1 Hz, r = " + format_number(c.ratio) +
                              ", zeta = 0.05, 10 cycles";
    write_trajectory_svg((out / (key + ".svg")).string(), title, rs);
    write_contour_error_svg((out / (key + "_error.svg")).string(), title + ": contour error", rs);
    files.push_back(key + ".svg");
    files.push_back(key + "_error.svg");
  }
  write_sensitivity_svg((out / "sensitivity.svg").string(), results);
  files.push_back("sensitivity.svg");

  nlohmann::ordered_json doc{{"schema", "quell.demo/1"}, {"out", out.string()}, {"files", files}};
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto* r : all) rows.push_back(study_result_json(*r));
  doc["results"] = rows;
  io::write_file_atomic(out / "demo.json", doc.dump(2) + "\n");
  files.push_back("demo.json");

  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (a.json) {
    print_json(doc);
  } else {
    std::cout
        << "Trajectory study (report FIGS. 46-59): unit circle and square, 10 cycles per shape,\n"
           "f1 = 1 Hz on x, f2 = r f1 on y, zeta = 0.05, per-axis shapers aligned on their "
           "centroids,\n"
           "contour error = distance to the nearest point of the desired shape over the whole "
           "record.\n\n"
        << study_table(all) << "\nwrote " << files.size() << " files to " << out.string() << ":";
    for (const auto& f : files) std::cout << ' ' << f;
    std::cout << '\n';
  }
  std::cerr << "quell demo: done in " << format_number(std::round(elapsed * 100) / 100) << " s\n";
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* cmd = app.add_subcommand(
      "demo", "run the report's trajectory study on its embedded default and write plots");
  cmd->add_option("--out", a->out, "output folder for the SVG plots and demo.json")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "print the results as one quell.demo/1 JSON document");
  cmd->callback([a] { run_demo(*a); });
}

}  // namespace quell::cli
