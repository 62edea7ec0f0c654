// quell shaper digital: a shaper on the controller's time grid (report "Input Shapers for
// Digital Systems").

#include <iomanip>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/shaper_json.hpp"
#include "quell/shaping/digital.hpp"

namespace quell::cli {

namespace {

struct DigitalArgs {
  std::string family;
  ModeOptions mode;
  double vtol = 0.05;
  double peak = 1.0;
  std::optional<int> humps;
  std::string multi = "convolve";
  double dt_s = 0.0;
  std::string method;
  double level = 0.05;
  std::optional<int> fixed_bits;
  bool json = false;
};

nlohmann::ordered_json band_json(const std::optional<shaping::InsensitivityBand>& b) {
  if (!b) return nullptr;
  return {{"level", b->level}, {"low", b->low}, {"high", b->high}, {"width", b->width}};
}

void run_digital(const DigitalArgs& a) {
  constexpr const char* kWhere = "quell shaper digital";
  require_positive(kWhere, "--dt", a.dt_s, "s");
  const shaping::Family family = shaping::parse_family(a.family);
  const shaping::MultiMode multi = shaping::parse_multi_mode(a.multi);
  const shaping::DigitalMethod method = shaping::parse_digital_method(a.method);
  std::vector<shaping::Mode> modes;
  for (const auto& [f, z] : a.mode.modes()) modes.push_back({f, z});
  shaping::ShaperSpec spec;
  spec.mode = modes.front();
  spec.vtol = a.vtol;
  spec.peak = a.peak;
  spec.humps = a.humps;
  const shaping::DigitalShaper d =
      value_or_fail(shaping::design_digital(family, modes, multi, spec, a.dt_s, method, a.level));

  // The grid sequence as a quell.shaper/1 document (readable by `shaper analyze --from`).
  shaping::Shaper as_shaper;
  as_shaper.family = family;
  as_shaper.spec = spec;
  as_shaper.modes = modes;
  as_shaper.sequence = d.sequence;
  as_shaper.method = d.continuous ? d.continuous->method : shaping::Method::kSolved;
  as_shaper.checks = d.checks;
  nlohmann::ordered_json doc = io::shaper_to_json(as_shaper);
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  for (const auto& g : d.steps) steps.push_back({{"step", g.step}, {"amplitude", g.amplitude}});
  nlohmann::ordered_json per_mode = nlohmann::ordered_json::array();
  for (const auto& r : d.report) {
    nlohmann::ordered_json m{
        {"frequency_hz", r.mode.frequency_hz},
        {"zeta", r.mode.zeta},
        {"residual", r.residual},
        {"cancelled_frequency_hz", r.cancelled_frequency_hz},
        {"cancelled_residual", r.cancelled_residual},
        {"insensitivity", band_json(r.insensitivity)},
        {"insensitivity_at_cancelled", band_json(r.insensitivity_at_cancelled)}};
    if (!r.insensitivity) m["insensitivity_reason"] = r.insensitivity_reason;
    per_mode.push_back(m);
  }
  nlohmann::ordered_json continuous = nullptr;
  if (d.continuous) {
    continuous = io::shaper_to_json(*d.continuous);
    continuous.erase("schema");
  }
  doc["digital"] = {{"dt_s", d.dt_s},
                    {"sample_rate_hz", 1.0 / d.dt_s},
                    {"method", std::string(shaping::to_string(method))},
                    {"multi", a.multi},
                    {"grid_steps", d.steps.back().step + 1},
                    {"steps", steps},
                    {"modes", per_mode},
                    {"continuous", continuous}};
  std::optional<shaping::FixedPointSequence> fp;
  if (a.fixed_bits) {
    fp = shaping::to_fixed_point(d.steps, d.dt_s, *a.fixed_bits);
    nlohmann::ordered_json res = nlohmann::ordered_json::array();
    for (const auto& m : modes)
      res.push_back(
          {{"frequency_hz", m.frequency_hz},
           {"zeta", m.zeta},
           {"residual", shaping::residual_vibration(fp->sequence, m.frequency_hz, m.zeta)}});
    doc["digital"]["fixed_point"] = {{"fraction_bits", fp->fraction_bits},
                                     {"scale", std::int64_t{1} << fp->fraction_bits},
                                     {"steps", fp->steps},
                                     {"amplitudes", fp->amplitudes},
                                     {"modes", res}};
  }
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << shaping::to_string(family) << " shaper on a " << format_number(d.dt_s) << " s grid ("
            << shaping::to_string(method) << ", " << d.steps.size() << " impulses over "
            << d.steps.back().step << " steps = " << format_number(d.sequence.duration_s()) << " s";
  if (d.continuous)
    std::cout << "; continuous " << format_number(d.continuous->sequence.duration_s()) << " s";
  std::cout << ")\n  step      time_s                  amplitude\n";
  for (const auto& g : d.steps)
    std::cout << "  " << std::left << std::setw(10) << g.step << std::setw(24)
              << format_number(static_cast<double>(g.step) * d.dt_s) << format_number(g.amplitude)
              << '\n';
  for (const auto& r : d.report) {
    std::cout << "mode " << format_number(r.mode.frequency_hz) << " Hz (zeta "
              << format_number(r.mode.zeta) << "): residual " << format_number(r.residual)
              << ", cancels " << format_number(r.cancelled_frequency_hz) << " Hz";
    if (r.insensitivity)
      std::cout << ", insensitivity at " << format_number(a.level) << " "
                << format_number(r.insensitivity->width);
    else
      std::cout << ", no band at " << format_number(a.level) << " (" << r.insensitivity_reason
                << ')';
    std::cout << '\n';
  }
  if (fp) {
    std::cout << "fixed point (amplitude x 2^" << fp->fraction_bits << "):";
    for (std::size_t i = 0; i < fp->steps.size(); ++i)
      std::cout << ' ' << fp->steps[i] << ':' << fp->amplitudes[i];
    std::cout << "\n  residual";
    for (const auto& m : modes)
      std::cout << ' '
                << format_number(shaping::residual_vibration(fp->sequence, m.frequency_hz, m.zeta));
    std::cout << '\n';
  }
}

}  // namespace

void add_digital_command(CLI::App& app) {
  auto* shaper = app.get_subcommand("shaper");
  auto a = std::make_shared<DigitalArgs>();
  auto* digital = shaper->add_subcommand(
      "digital", "put a shaper on the controller's time grid (integer steps of --dt)");
  digital->add_option("family", a->family, "shaper family, as in `shaper design`")->required();
  a->mode.add_to(*digital);
  digital->add_option("--dt", a->dt_s, "controller sample period, s (> 0)")->required();
  digital
      ->add_option("--method", a->method,
                   "nearest (move to the nearest step), respace (evenly spaced shapers: round the "
                   "spacing), split (Murphy-Watanabe, renormalised), "
                   "extrapolate (Rappole's linear split), exact (minimum-length grid solution of "
                   "the constraints; zv..zvddd, ei, ei2, ei3), matrix (report Eqs. 13-20; "
                   "zv..zvddd)")
      ->required();
  digital
      ->add_option("--multi", a->multi,
                   "several modes: convolve (each mode's shaper on the grid, then convolved) or "
                   "direct (all modes together)")
      ->capture_default_str();
  digital->add_option("--vtol", a->vtol, "vibration limit of the EI families (fraction)")
      ->capture_default_str();
  digital->add_option("--peak", a->peak, "peak partial sum P of the negative families")
      ->capture_default_str();
  digital->add_option("--humps", a->humps, "number of humps Q of the ei family");
  digital->add_option("--level", a->level, "vibration level of the insensitivity (fraction)")
      ->capture_default_str();
  digital->add_option("--fixed-bits", a->fixed_bits,
                      "also quantise the amplitudes to integers x 2^-B (gain kept exact; 1..30), "
                      "as a fixed-point controller's table holds them");
  digital->add_flag("--json", a->json,
                    "print a quell.shaper/1 JSON document with a \"digital\" section");
  digital->callback([a] { run_digital(*a); });
}

}  // namespace quell::cli
