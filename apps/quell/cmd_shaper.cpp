// quell shaper design | analyze

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/file.hpp"
#include "quell/io/shaper_json.hpp"
#include "quell/io/svg_plot.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/design.hpp"
#include "quell/shaping/lowpass.hpp"

namespace quell::cli {

namespace {

struct DesignArgs {
  std::string family;
  ModeOptions mode;
  double vtol = 0.05;
  double peak = 1.0;
  std::optional<int> humps;
  std::string multi = "convolve";
  std::optional<std::string> lowpass;  // "PASS_HZ:STOP_HZ:TAPS"
  std::optional<double> lowpass_rate_hz;
  std::optional<std::string> svg;
  double svg_max_hz = 0.0;
  bool json = false;
  double insensitivity = 0.4;
  std::optional<double> max_length_s;
  std::optional<std::string> band;  // "LO_HZ:HI_HZ"
  std::size_t samples = 0;
  std::size_t grid = 5;
  double duration_s = 0.0;
  std::vector<std::string> limits;  // "FREQ_HZ:V[:ZETA]"
  std::string solver = "fast";
  bool fit = false;
};

// Parses "PASS_HZ:STOP_HZ:TAPS".
shaping::LowPass parse_lowpass(const std::string& text, std::optional<double> rate) {
  const auto a = text.find(':'), b = text.find(':', a == std::string::npos ? a : a + 1);
  if (a == std::string::npos || b == std::string::npos)
    fail_input("quell shaper design", "--lowpass = '" + text + "' must be PASS_HZ:STOP_HZ:TAPS");
  if (!rate)
    fail_input("quell shaper design",
               "--lowpass needs --lowpass-rate HZ (the filter's sample rate)");
  constexpr const char* kWhere = "quell shaper design";
  const double pass = parse_number(kWhere, "--lowpass PASS_HZ", text.substr(0, a));
  const double stop = parse_number(kWhere, "--lowpass STOP_HZ", text.substr(a + 1, b - a - 1));
  const double taps_d = parse_number(kWhere, "--lowpass TAPS", text.substr(b + 1));
  if (!(taps_d == std::floor(taps_d)) || std::abs(taps_d) > 1e6)
    fail_input(kWhere, "--lowpass TAPS = " + format_number(taps_d) + " must be a whole number");
  const int taps = static_cast<int>(taps_d);
  return shaping::design_lowpass(pass, stop, taps, *rate);
}

struct AnalyzeArgs {
  std::optional<std::string> impulses;
  std::optional<std::string> from;
  ModeOptions mode;
  double level = 0.05;
  bool json = false;
  std::optional<std::string> svg;
  double curve_low = 0.0;   // ratio; 0 = automatic
  double curve_high = 2.0;  // ratio
  std::size_t curve_points = 401;
};

void run_design(const DesignArgs& a) {
  constexpr const char* kWhere = "quell shaper design";
  const shaping::Family family = shaping::parse_family(a.family);
  const shaping::MultiMode multi = shaping::parse_multi_mode(a.multi);
  const bool band_family = family == shaping::Family::kFs || family == shaping::Family::kLs;
  shaping::ShaperSpec spec;
  if (a.band) {
    if (!band_family) fail_input(kWhere, "--band applies to the families fs and ls");
    const auto b = parse_fields(kWhere, "--band", *a.band, 2, 2, "LO_HZ:HI_HZ");
    spec.band_low_hz = b[0];
    spec.band_high_hz = b[1];
  } else if (band_family) {
    fail_input(kWhere, "family " + a.family + " needs --band LO_HZ:HI_HZ");
  }
  std::vector<shaping::Mode> modes;
  if (band_family && a.mode.freq_hz.empty() && a.mode.damped_freq_hz.empty()) {
    // The band's centre is the modelling frequency; --zeta applies over the band.
    if (a.mode.zeta.size() > 1) fail_input(kWhere, "fs and ls take one --zeta");
    modes.push_back(
        {0.5 * (spec.band_low_hz + spec.band_high_hz), a.mode.zeta.empty() ? 0.0 : a.mode.zeta[0]});
  } else {
    for (const auto& [f, z] : a.mode.modes()) modes.push_back({f, z});
  }
  spec.mode = modes.front();
  spec.vtol = a.vtol;
  spec.peak = a.peak;
  spec.humps = a.humps;
  spec.insensitivity = a.insensitivity;
  spec.max_length_s = a.max_length_s;
  spec.samples = a.samples;
  spec.grid_impulses = a.grid;
  spec.duration_s = a.duration_s;
  spec.fit = a.fit;
  spec.solver = shaping::parse_band_solver(a.solver);
  for (const std::string& l : a.limits) {
    const auto v = parse_fields(kWhere, "--limit", l, 2, 3, "FREQ_HZ:V or FREQ_HZ:V:ZETA");
    spec.limits.push_back({v[0], v.size() == 3 ? v[2] : 0.0, v[1]});
  }
  const shaping::Shaper s = value_or_fail(shaping::design(family, modes, multi, spec));
  nlohmann::ordered_json doc = io::shaper_to_json(s);
  std::optional<shaping::LowPass> lp;
  if (a.lowpass) {
    lp = parse_lowpass(*a.lowpass, a.lowpass_rate_hz);
    nlohmann::ordered_json taps = nlohmann::ordered_json::array();
    for (const auto& i : lp->filter.impulses()) taps.push_back(i.amplitude);
    const shaping::ImpulseSequence series = shaping::convolve(s.sequence, lp->filter);
    double alone = 0, with = 0;
    for (double f = lp->stop_hz; f <= 0.5 * lp->sample_rate_hz; f += 0.01 * lp->stop_hz) {
      alone = std::max(alone, std::abs(shaping::frequency_response(s.sequence, f)));
      with = std::max(with, std::abs(shaping::frequency_response(series, f)));
    }
    doc["lowpass"] = {
        {"pass_hz", lp->pass_hz},
        {"stop_hz", lp->stop_hz},
        {"sample_rate_hz", lp->sample_rate_hz},
        {"taps", taps},
        {"added_delay_s", lp->delay_s},
        {"series_duration_s", series.duration_s()},
        {"stop_band_max_gain_shaper", alone},
        {"stop_band_max_gain_series", with},
        {"note",
         "apply the filter in series with the shaper (not convolved) to save run-time work"}};
  }
  if (a.svg) {
    // High-mode sensitivity of the shaper (and of the series with the low-pass), FIGS. 16, 20, 22.
    const double top = a.svg_max_hz > 0 ? a.svg_max_hz
                       : lp             ? 0.5 * lp->sample_rate_hz
                                        : 10.0 * s.modes.front().frequency_hz;
    require_positive("quell shaper design", "--svg-max-hz", top, "Hz");
    std::vector<io::Series> series(lp ? 2 : 1);
    series[0].label = std::string(shaping::to_string(s.family));
    if (lp) series[1].label = series[0].label + " + low-pass";
    const shaping::ImpulseSequence with =
        lp ? shaping::convolve(s.sequence, lp->filter) : s.sequence;
    for (int k = 1; k <= 2000; ++k) {
      const double f = top * k / 2000.0;
      series[0].x.push_back(f);
      series[0].y.push_back(100 * std::abs(shaping::frequency_response(s.sequence, f)));
      if (lp) {
        series[1].x.push_back(f);
        series[1].y.push_back(100 * std::abs(shaping::frequency_response(with, f)));
      }
    }
    io::PlotOptions o;
    o.title = "High-mode sensitivity (undamped)";
    o.x_label = "frequency, Hz";
    o.y_label = "vibration, % of unshaped";
    o.y_reference_lines = {100.0};
    io::write_svg_plot(*a.svg, series, o);
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << shaping::to_string(s.family) << " shaper for";
  for (const auto& m : s.modes)
    std::cout << ' ' << format_number(m.frequency_hz) << " Hz (zeta " << format_number(m.zeta)
              << ')';
  if (shaping::uses_vtol(family)) std::cout << ", V " << format_number(spec.vtol);
  if (shaping::uses_peak(family)) std::cout << ", P " << format_number(spec.peak);
  std::cout << " (" << shaping::to_string(s.method) << ")\n";
  std::cout << "  time_s                  amplitude\n";
  for (const auto& i : s.sequence.impulses())
    std::cout << "  " << std::left << std::setw(24) << format_number(i.time_s)
              << format_number(i.amplitude) << '\n';
  std::cout << "duration_s " << format_number(s.sequence.duration_s()) << '\n';
}

shaping::ImpulseSequence read_sequence(const AnalyzeArgs& a) {
  if (a.impulses && a.from)
    fail_input("quell shaper analyze", "give either --impulses or --from, not both");
  if (a.impulses) return io::parse_impulse_list(*a.impulses);
  if (!a.from)
    fail_input("quell shaper analyze", "--impulses \"t1:a1,...\" or --from FILE|- is required");
  std::string text;
  if (*a.from == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    text = ss.str();
  } else {
    std::ifstream in(*a.from);
    if (!in) fail_input("quell shaper analyze", "--from '" + *a.from + "' cannot be opened");
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  nlohmann::ordered_json doc;
  try {
    doc = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::ordered_json::parse_error& e) {
    fail_input("quell shaper analyze", std::string("--from is not valid JSON: ") + e.what());
  }
  return io::sequence_from_json(doc);
}

void run_analyze(const AnalyzeArgs& a) {
  const shaping::ImpulseSequence seq = read_sequence(a);
  const auto modes = a.mode.modes();
  const double f = modes[0].first, zeta = modes[0].second;
  const double residual = shaping::residual_vibration(seq, f, zeta);
  const auto band = shaping::insensitivity(seq, f, zeta, a.level);
  nlohmann::ordered_json doc{
      {"schema", io::kAnalysisSchema}, {"frequency_hz", f},  {"zeta", zeta},
      {"residual", residual},          {"gain", seq.gain()}, {"duration_s", seq.duration_s()},
      {"centroid_s", seq.centroid_s()}};
  if (band) {
    doc["insensitivity"] = {
        {"level", band->level}, {"low", band->low}, {"high", band->high}, {"width", band->width}};
  } else {
    doc["insensitivity"] = nullptr;
    doc["insensitivity_reason"] = band.error().reason;
  }
  // Every mode: residual and insensitivity (the top-level fields are the first mode's).
  nlohmann::ordered_json per_mode = nlohmann::ordered_json::array();
  for (const auto& [fm, zm] : modes) {
    const auto b = shaping::insensitivity(seq, fm, zm, a.level);
    nlohmann::ordered_json m{
        {"frequency_hz", fm}, {"zeta", zm}, {"residual", shaping::residual_vibration(seq, fm, zm)}};
    if (b) {
      m["insensitivity"] = {
          {"level", b->level}, {"low", b->low}, {"high", b->high}, {"width", b->width}};
    } else {
      m["insensitivity"] = nullptr;
    }
    per_mode.push_back(m);
  }
  doc["modes"] = per_mode;
  const shaping::VectorDiagram vd = shaping::vector_diagram(seq, f, zeta);
  nlohmann::ordered_json vectors = nlohmann::ordered_json::array();
  for (const auto& v : vd.vectors)
    vectors.push_back({{"time_s", v.time_s},
                       {"amplitude", v.amplitude},
                       {"angle_rad", v.angle_rad},
                       {"effective_amplitude", v.effective_amplitude}});
  doc["vector_diagram"] = {
      {"vectors", vectors}, {"resultant_x", vd.resultant_x}, {"resultant_y", vd.resultant_y}};
  if (a.svg) {
    require_in_range("quell shaper analyze", "--curve-low", a.curve_low, 0.0, true, a.curve_high,
                     false);
    require_count_at_least("quell shaper analyze", "--curve-points", a.curve_points, 2);
    const double lo = std::max(a.curve_low, 1e-3);
    const auto curve =
        shaping::sensitivity_curve(seq, zeta, lo * f, a.curve_high * f, a.curve_points);
    io::Series s;
    s.label = "shaper";
    for (const auto& p : curve) {
      s.x.push_back(p.frequency_hz / f);
      s.y.push_back(p.residual);
    }
    io::PlotOptions o;
    o.title = "Sensitivity (zeta " + format_number(zeta) + ")";
    o.x_label = "frequency / modelling frequency";
    o.y_label = "residual vibration (fraction of unshaped)";
    o.y_reference_lines = {a.level};
    o.legend = false;
    io::write_svg_plot(*a.svg, {s}, o);
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  for (const auto& m : per_mode)
    std::cout << "residual at " << format_number(m["frequency_hz"].get<double>()) << " Hz, zeta "
              << format_number(m["zeta"].get<double>()) << ": "
              << format_number(m["residual"].get<double>()) << '\n';
  if (band)
    std::cout << "insensitivity at " << format_number(a.level) << ": " << format_number(band->width)
              << " (" << format_number(band->low) << " to " << format_number(band->high) << ")\n";
  else
    std::cout << "insensitivity at " << format_number(a.level) << ": none (" << band.error().reason
              << ")\n";
}

}  // namespace

void add_shaper_commands(CLI::App& app) {
  auto* shaper =
      app.add_subcommand("shaper", "design and analyse input shapers (impulse sequences)");
  shaper->require_subcommand(1);

  auto d = std::make_shared<DesignArgs>();
  auto* design =
      shaper->add_subcommand("design", "design a shaper of a family for one or more modes");
  design
      ->add_option(
          "family", d->family,
          "zv, zvd, zvdd, zvddd, mzv (positive, closed form); ei, ei2, ei3 (extra-insensitive; "
          "ei --humps Q for any Q); negzv, negzvd, negei (negative, --peak P, --limit); umzv "
          "(unity magnitude [1, -1, 1]); si (specified insensitivity, --insensitivity I); fs "
          "(frequency sampled, --band, --samples); ls (least squares, --band, --grid, "
          "--duration)")
      ->required();
  d->mode.add_to(*design);
  design->add_option("--vtol", d->vtol, "vibration limit of the EI families (fraction, 0 < V < 1)")
      ->capture_default_str();
  design
      ->add_option(
          "--peak", d->peak,
          "peak partial sum P of the negative families (report Eq. 2; negzv needs P >= 0.5)")
      ->capture_default_str();
  design->add_option("--humps", d->humps, "number of humps Q of the ei family (1..12)");
  auto* insensitivity =
      design
          ->add_option("--insensitivity", d->insensitivity,
                       "si: band width I / f around the mode on which V <= --vtol (0 < I <= 1.5)")
          ->capture_default_str();
  design
      ->add_option("--max-length", d->max_length_s,
                   "si, the other objective: the widest band (largest I) whose shaper is at most "
                   "this long, s; the JSON's spec.insensitivity is the width reached")
      ->excludes(insensitivity);
  design->add_option("--band", d->band,
                     "fs, ls: the band LO_HZ:HI_HZ (the centre is the modelling frequency; --freq "
                     "is then optional)");
  design->add_option("--samples", d->samples,
                     "fs, ls: sample frequencies over the band (default 9 for fs, 41 for ls)");
  design->add_option("--grid", d->grid, "ls: impulses on an even time grid (>= 2)")
      ->capture_default_str();
  design->add_option("--duration", d->duration_s,
                     "ls: length of the time grid, s (default one period of the band centre)");
  design->add_flag("--fit", d->fit,
                   "return the report's published fit instead of the exact shaper (ei Eq. 22, ei2 "
                   "Eq. 30, negzv/negzvd/negei Tables 1-4, si Eq. 36, two-mode direct zvd Eq. 14); "
                   "the constraints then show how far the fit misses");
  design->add_option("--limit", d->limits,
                     "negzv, negzvd, negei: vibration limit FREQ_HZ:V[:ZETA] at another mode "
                     "(repeatable; report's 7 Hz example: --limit 7:0.5); amplitudes are then "
                     "solved too");
  design
      ->add_option("--solver", d->solver,
                   "si, fs, and negzv/negzvd/negei with --limit: fast (active set for si/fs, "
                   "SQP for --limit; SLSQP when it finds nothing), slsqp (SLSQP only), or "
                   "thorough (both, the shorter kept: with --limit either can settle at a longer "
                   "local optimum; docs/shapers.md)")
      ->capture_default_str();
  design
      ->add_option(
          "--multi", d->multi,
          "several modes: convolve (per-mode shapers convolved) or direct (zv, zvd: all modes "
          "solved together: m + 1 or 2m + 1 impulses)")
      ->capture_default_str();
  design->add_option(
      "--lowpass", d->lowpass,
      "FIR low-pass in series, PASS_HZ:STOP_HZ:TAPS (least-squares linear phase); reports its "
      "delay and stop-band gain");
  design->add_option("--lowpass-rate", d->lowpass_rate_hz,
                     "sample rate of the low-pass filter, Hz");
  design->add_option("--svg", d->svg,
                     "write the high-mode sensitivity curve (|S|, undamped) to this SVG file");
  design->add_option("--svg-max-hz", d->svg_max_hz,
                     "highest frequency of that curve, Hz (default 10 x the mode)");
  design->add_flag("--json", d->json,
                   "print a quell.shaper/1 JSON document (with constraint checks)");
  design->callback([d] { run_design(*d); });

  auto a = std::make_shared<AnalyzeArgs>();
  auto* analyze = shaper->add_subcommand(
      "analyze", "residual vibration, insensitivity and vector diagram of a sequence");
  analyze->add_option("--impulses", a->impulses, "impulses as \"t1:a1,t2:a2,...\" (s:amplitude)");
  analyze->add_option("--from", a->from,
                      "read a quell.shaper/1 JSON document from FILE, or - for stdin");
  a->mode.add_to(*analyze);
  analyze->add_option("--level", a->level, "vibration level for the insensitivity (fraction)")
      ->capture_default_str();
  analyze->add_flag("--json", a->json, "print a quell.analysis/1 JSON document");
  analyze->add_option("--svg", a->svg, "write the sensitivity curve to this SVG file");
  analyze->add_option("--curve-low", a->curve_low, "lowest frequency ratio of the curve")
      ->capture_default_str();
  analyze->add_option("--curve-high", a->curve_high, "highest frequency ratio of the curve")
      ->capture_default_str();
  analyze->add_option("--curve-points", a->curve_points, "points on the curve")
      ->capture_default_str();
  analyze->callback([a] { run_analyze(*a); });
}

}  // namespace quell::cli
