// quell demo: the report's trajectory study on its embedded default (DIGEST §4): the circle,
// square and scan studies of quell study on their default grids, on one self-contained HTML
// page, plus demo.json, the key findings with their numbers.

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

using evaluation::StudyShape;
using evaluation::SweepParameter;

struct DemoArgs {
  ReportOptions report{"quell-demo"};
};

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// A metric (mm) of the row with these parameters (others at the base); null if no solution.
nlohmann::ordered_json metric_mm(const StudySection& s,
                                 const std::vector<std::pair<SweepParameter, std::string>>& at,
                                 double (*get)(const evaluation::StudyScores&)) {
  const evaluation::SweepRow* r = s.find(at);
  if (r == nullptr) return nullptr;
  return get(*r->scores) * 1e3;
}

double envelope(const evaluation::StudyScores& s) {
  return s.circle->radius_envelope_m;
}
double mean_error(const evaluation::StudyScores& s) {
  return s.contour.mean_m;
}

nlohmann::ordered_json robustness_json(const RobustnessSummary& s) {
  auto pair = [](const double(&v)[2]) {
    return nlohmann::ordered_json{{"zvd", v[0] * 1e6}, {"ei", v[1] * 1e6}};
  };
  return {{"conditions", s.pairs},
          {"ei_vibration_lower", s.ei_vibration_lower},
          {"ei_shaping_lower", s.ei_shaping_lower},
          {"ei_total_lower", s.ei_total_lower},
          {"sum_vibration_ms_mm2", pair(s.vibration_m2)},
          {"sum_shaping_ms_mm2", pair(s.shaping_m2)},
          {"sum_total_ms_mm2", pair(s.total_m2)}};
}

// The findings of DIGEST §4 with the numbers behind them, from the three studies.
nlohmann::ordered_json findings(const StudySection& circle, const StudySection& square) {
  using P = SweepParameter;
  const std::vector<std::string> shapers{"none", "zv", "zvd", "ei"};
  nlohmann::ordered_json damping = nlohmann::ordered_json::array();
  for (const char* sh : {"none", "zvd", "ei"})
    for (const char* cyc : {"2", "10", "20"})
      damping.push_back(
          {{"shaper", sh},
           {"cycles", std::stod(cyc)},
           {"zeta0_mm",
            metric_mm(circle, {{P::kShaper, sh}, {P::kCycles, cyc}, {P::kZeta, "0"}}, envelope)},
           {"zeta0.05_mm",
            metric_mm(circle, {{P::kShaper, sh}, {P::kCycles, cyc}, {P::kZeta, "0.05"}},
                      envelope)}});
  nlohmann::ordered_json cycles = nlohmann::ordered_json::array();
  for (const auto& v : circle.grid.axes.front().values)
    cycles.push_back({{"cycles", std::stod(v)},
                      {"circle_unshaped_envelope_mm",
                       metric_mm(circle, {{P::kShaper, "none"}, {P::kCycles, v}}, envelope)},
                      {"circle_zvd_envelope_mm",
                       metric_mm(circle, {{P::kShaper, "zvd"}, {P::kCycles, v}}, envelope)},
                      {"square_unshaped_mean_mm",
                       metric_mm(square, {{P::kShaper, "none"}, {P::kCycles, v}}, mean_error)},
                      {"square_zvd_mean_mm",
                       metric_mm(square, {{P::kShaper, "zvd"}, {P::kCycles, v}}, mean_error)}});
  nlohmann::ordered_json freq = nlohmann::ordered_json::array();
  for (const auto& sh : shapers)
    freq.push_back(
        {{"shaper", sh == "none" ? "unshaped" : sh},
         {"circle_envelope_mm",
          {{"0.8", metric_mm(circle, {{P::kShaper, sh}, {P::kTrueOverModel, "0.8"}}, envelope)},
           {"1", metric_mm(circle, {{P::kShaper, sh}}, envelope)},
           {"1.2", metric_mm(circle, {{P::kShaper, sh}, {P::kTrueOverModel, "1.2"}}, envelope)}}},
         {"square_mean_mm",
          {{"0.8", metric_mm(square, {{P::kShaper, sh}, {P::kTrueOverModel, "0.8"}}, mean_error)},
           {"1", metric_mm(square, {{P::kShaper, sh}}, mean_error)},
           {"1.2",
            metric_mm(square, {{P::kShaper, sh}, {P::kTrueOverModel, "1.2"}}, mean_error)}}}});
  nlohmann::ordered_json radius = nlohmann::ordered_json::array();
  for (const Fig58Row& r : circle.fig58)
    if (r.lead_in_periods > 0.0)
      radius.push_back({{"shaper", r.shaper},
                        {"compensation", r.compensation},
                        {"lead_in_periods", r.lead_in_periods},
                        {"lsq_radius_error_mm", r.lsq_radius_error_m * 1e3},
                        {"envelope_mm", r.envelope_m * 1e3}});
  return {
      {"envelope_vs_damping",
       {{"claim",
         "shaped circles have nearly the same radius envelope whatever the damping (FIG. 49)"},
        {"measure", "circle radius envelope, mm, at zeta = 0 and 0.05 (freq 1, angle 0)"},
        {"rows", damping}}},
      {"unshaped_error_vs_cycles",
       {{"claim", "the unshaped error grows as the cycles per shape fall (FIGS. 49, 54)"},
        {"measure", "circle radius envelope and square mean contour error, mm (base zeta)"},
        {"rows", cycles}}},
      {"ei_vs_zvd_off_frequency",
       {{"claim",
         "shaped responses hold up off the modelled frequency, EI better than ZVD (FIGS. 51, 57)"},
        {"measure",
         "circle radius envelope and square mean contour error, mm, at f_true / f_model = 0.8, 1, "
         "1.2"},
        {"rows", freq},
        {"mean_square_split",
         {{"measure",
           "over evaluation::robustness_grid (r 1, 1.5; zeta 0, 0.05; cycles 15, 17; angle 0, 30 "
           "deg; freq 0.8, 1.2): "
           "whole-record mean square contour error = shaping part (the shaped command's own "
           "distance from the shape) and vibration part (response about the command)"},
          {"square", robustness_json(square.robustness_summary)},
          {"circle", robustness_json(circle.robustness_summary)}}}}},
      {"larger_radius_compensation",
       {{"claim", "shaping a circle of larger radius restores the radius (FIG. 58)"},
        {"measure",
         "least-squares radius minus R, mm, over the measured revolution with a 2-period lead-in"},
        {"rows", radius}}}};
}

void run_demo(const DemoArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  Report rep{io::HtmlPage("Quell demo: the report's trajectory-following study"),
             io::ensure_directory(a.report.out),
             {}};
  rep.page.paragraph(
      "The report's trajectory-following study (FIGS. 46-59, reconstructed in DIGEST section 4) "
      "on its embedded default: a unit circle, a unit square and a raster scan on the two-mode "
      "stage (f1 = 1 Hz on x, f2 = r f1 on y), unshaped and shaped per axis, each swept over the "
      "grid of quell study. The findings with their numbers close the page (and demo.json).");
  std::vector<StudySection> sections;
  for (const auto& [shape, title] : {std::pair{StudyShape::kCircle, "Circles (FIGS. 46-51, 58)"},
                                     std::pair{StudyShape::kSquare, "Squares (FIGS. 52-57, 59)"},
                                     std::pair{StudyShape::kScan, "Raster scans"}}) {
    rep.page.heading(title, 2);
    StudySpec spec;
    spec.base.shape = shape;
    spec.base.ratio = 1.5;
    spec.threads = a.report.threads;
    spec.prefix = std::string(evaluation::to_string(shape)) + "-";
    spec.heading_level = 3;
    sections.push_back(add_study(rep, spec));
  }
  const nlohmann::ordered_json f = findings(sections[0], sections[1]);

  // The findings as tables on the page.
  rep.page.heading("Findings", 2);
  {
    std::vector<std::vector<std::string>> t;
    for (const auto& r : f["envelope_vs_damping"]["rows"])
      t.push_back({r["shaper"], fmt(r["cycles"]), fmt(r["zeta0_mm"]), fmt(r["zeta0.05_mm"])});
    add_table(rep, "findings-envelope-vs-damping",
              "Circle radius envelope against damping (FIG. 49), mm",
              {"shaper", "cycles", "zeta0_mm", "zeta0.05_mm"}, t);
  }
  {
    std::vector<std::vector<std::string>> t;
    for (const auto& r : f["unshaped_error_vs_cycles"]["rows"])
      t.push_back({fmt(r["cycles"]), fmt(r["circle_unshaped_envelope_mm"]),
                   fmt(r["circle_zvd_envelope_mm"]), fmt(r["square_unshaped_mean_mm"]),
                   fmt(r["square_zvd_mean_mm"])});
    add_table(rep, "findings-error-vs-cycles", "Error against cycles per shape, mm",
              {"cycles", "circle_unshaped_envelope_mm", "circle_zvd_envelope_mm",
               "square_unshaped_mean_mm", "square_zvd_mean_mm"},
              t);
  }
  {
    std::vector<std::vector<std::string>> t;
    for (const auto& r : f["ei_vs_zvd_off_frequency"]["rows"]) {
      std::vector<std::string> line{r["shaper"]};
      for (const char* k : {"circle_envelope_mm", "square_mean_mm"})
        for (const char* q : {"0.8", "1", "1.2"}) line.push_back(fmt(r[k][q]));
      t.push_back(std::move(line));
    }
    add_table(
        rep, "findings-off-frequency",
        "Off the modelled frequency (FIGS. 51, 57): circle envelope and square mean error, mm",
        {"shaper", "circle_env_0.8", "circle_env_1", "circle_env_1.2", "square_mean_0.8",
         "square_mean_1", "square_mean_1.2"},
        t);
    std::vector<std::vector<std::string>> s;
    for (const char* shape : {"square", "circle"}) {
      const auto& j = f["ei_vs_zvd_off_frequency"]["mean_square_split"][shape];
      const std::string of = "/" + std::to_string(j["conditions"].get<std::size_t>());
      s.push_back({shape, std::to_string(j["ei_total_lower"].get<std::size_t>()) + of,
                   fmt(j["sum_total_ms_mm2"]["zvd"]), fmt(j["sum_total_ms_mm2"]["ei"]),
                   std::to_string(j["ei_shaping_lower"].get<std::size_t>()) + of,
                   fmt(j["sum_shaping_ms_mm2"]["zvd"]), fmt(j["sum_shaping_ms_mm2"]["ei"]),
                   std::to_string(j["ei_vibration_lower"].get<std::size_t>()) + of,
                   fmt(j["sum_vibration_ms_mm2"]["zvd"]), fmt(j["sum_vibration_ms_mm2"]["ei"])});
    }
    add_table(rep, "findings-ei-vs-zvd-split",
              "EI vs ZVD at 20 % frequency error over the report's parameters: in how many "
              "conditions EI's whole-record mean square error, its shaping part and its "
              "vibration part are below ZVD's, and their sums, mm^2",
              {"shape", "ei_total_lower", "zvd_total_mm2", "ei_total_mm2", "ei_shaping_lower",
               "zvd_shaping_mm2", "ei_shaping_mm2", "ei_vibration_lower", "zvd_vibration_mm2",
               "ei_vibration_mm2"},
              s);
  }
  {
    std::vector<std::vector<std::string>> t;
    for (const auto& r : f["larger_radius_compensation"]["rows"])
      t.push_back(
          {r["shaper"], r["compensation"], fmt(r["lsq_radius_error_mm"]), fmt(r["envelope_mm"])});
    add_table(rep, "findings-larger-radius",
              "Larger radius (FIG. 58), 2-period lead-in: least-squares radius error, mm",
              {"shaper", "compensation", "lsq_radius_error_mm", "envelope_mm"}, t);
  }
  std::size_t cases = 0;
  for (const auto& s : sections) cases += s.rows.size() + s.robustness.size();
  const nlohmann::ordered_json manifest =
      finish_report(rep, {{"shape", "circle, square, scan"}, {"cases", cases}});

  std::vector<const evaluation::StudyResult*> base;
  nlohmann::ordered_json results = nlohmann::ordered_json::array();
  for (const auto& s : sections)
    for (const auto& d : s.details) {
      base.push_back(&d);
      results.push_back(study_result_json(d));
    }
  std::vector<std::string> files = rep.files;
  files.emplace_back("report.json");
  files.emplace_back("demo.json");
  nlohmann::ordered_json doc{{"schema", "quell.demo/1"},
                             {"out", rep.dir.string()},
                             {"page", "index.html"},
                             {"cases", cases},
                             {"plots", manifest["plots"]},
                             {"tables", manifest["tables"]},
                             {"findings", f},
                             {"results", results},
                             {"files", files}};
  io::write_file_atomic(rep.dir / "demo.json", doc.dump(2) + "\n");

  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (a.report.json) {
    print_json(doc);
  } else {
    const auto& split = f["ei_vs_zvd_off_frequency"]["mean_square_split"]["square"];
    std::cout << "Trajectory study (report FIGS. 46-59) on its default grids: " << cases
              << " cases; base f1 = 1 Hz, r = 1.5, zeta = 0.05, 10 cycles per shape.\n\n"
              << study_table(base) << "\nEI vs ZVD at 20 % frequency error (squares, "
              << split["conditions"] << " conditions): EI's vibration part lower in "
              << split["ei_vibration_lower"] << ", its whole-record mean square error lower in "
              << split["ei_total_lower"] << ".\n\nwrote " << (rep.dir / "index.html").string()
              << " (" << manifest["plots"].size() << " plots, " << manifest["tables"].size()
              << " tables), demo.json and " << files.size() - 2 << " data files\n";
  }
  std::cerr << "quell demo: done in " << format_number(std::round(elapsed * 100) / 100) << " s\n";
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* cmd = app.add_subcommand(
      "demo",
      "run the report's trajectory study (circle, square, scan) on its embedded default "
      "into one HTML page");
  a->report.add_to(*cmd, "print demo.json (quell.demo/1: findings, base results, files)");
  cmd->callback([a] { run_demo(*a); });
}

}  // namespace quell::cli
