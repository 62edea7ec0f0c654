#include "quell/io/shaper_json.hpp"

#include <string>
#include <vector>

#include "quell/core/validate.hpp"

namespace quell::io {

nlohmann::ordered_json sequence_to_json(const shaping::ImpulseSequence& sequence) {
  nlohmann::ordered_json imps = nlohmann::ordered_json::array();
  for (const shaping::Impulse& i : sequence.impulses())
    imps.push_back({{"time_s", i.time_s}, {"amplitude", i.amplitude}});
  return {{"schema", kShaperSchema},
          {"family", "custom"},
          {"modes", nlohmann::ordered_json::array()},
          {"impulses", imps},
          {"duration_s", sequence.duration_s()}};
}

nlohmann::ordered_json shaper_to_json(const shaping::Shaper& shaper) {
  nlohmann::ordered_json doc = sequence_to_json(shaper.sequence);
  doc["family"] = std::string(shaping::to_string(shaper.family));
  doc["method"] = std::string(shaping::to_string(shaper.method));
  if (!shaper.solver.empty()) doc["solver"] = shaper.solver;
  nlohmann::ordered_json modes = nlohmann::ordered_json::array();
  for (const auto& m :
       shaper.modes.empty() ? std::vector<shaping::Mode>{shaper.spec.mode} : shaper.modes)
    modes.push_back({{"frequency_hz", m.frequency_hz}, {"zeta", m.zeta}});
  doc["modes"] = modes;
  if (shaping::uses_vtol(shaper.family)) doc["vtol"] = shaper.spec.vtol;
  if (shaping::uses_peak(shaper.family)) doc["peak"] = shaper.spec.peak;
  if (shaper.spec.humps) doc["humps"] = *shaper.spec.humps;
  using shaping::Family;
  if (shaper.family == Family::kSi) {
    doc["insensitivity"] = shaper.spec.insensitivity;
    if (shaper.spec.max_length_s) doc["max_length_s"] = *shaper.spec.max_length_s;
    doc["band_hz"] = {(1 - shaper.spec.insensitivity / 2) * shaper.spec.mode.frequency_hz,
                      (1 + shaper.spec.insensitivity / 2) * shaper.spec.mode.frequency_hz};
  }
  if (shaper.family == Family::kFs || shaper.family == Family::kLs) {
    doc["band_hz"] = {shaper.spec.band_low_hz, shaper.spec.band_high_hz};
    doc["samples"] = shaper.spec.samples;
  }
  if (shaper.family == Family::kLs) {
    doc["grid_impulses"] = shaper.spec.grid_impulses;
    doc["grid_duration_s"] = shaper.spec.duration_s;
  }
  if (!shaper.spec.limits.empty()) {
    nlohmann::ordered_json limits = nlohmann::ordered_json::array();
    for (const auto& l : shaper.spec.limits)
      limits.push_back({{"frequency_hz", l.frequency_hz}, {"zeta", l.zeta}, {"level", l.level}});
    doc["limits"] = limits;
  }
  nlohmann::ordered_json checks = nlohmann::ordered_json::array();
  for (const auto& c : shaper.checks)
    checks.push_back(
        {{"name", c.name}, {"value", c.value}, {"target", c.target}, {"residual", c.residual}});
  doc["constraints"] = checks;
  return doc;
}

shaping::ImpulseSequence sequence_from_json(const nlohmann::ordered_json& doc) {
  constexpr const char* kWhere = "io::sequence_from_json";
  if (!doc.is_object()) fail_input(kWhere, "document is not a JSON object");
  if (!doc.contains("schema") || doc["schema"] != kShaperSchema)
    fail_input(
        kWhere,
        "schema = " + (doc.contains("schema") ? doc["schema"].dump() : std::string("(missing)")) +
            " must be \"quell.shaper/1\"");
  if (!doc.contains("impulses") || !doc["impulses"].is_array())
    fail_input(kWhere, "impulses must be an array of {time_s, amplitude}");
  std::vector<shaping::Impulse> imps;
  const auto& arr = doc["impulses"];
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const auto& it = arr[i];
    if (!it.is_object() || !it.contains("time_s") || !it.contains("amplitude") ||
        !it["time_s"].is_number() || !it["amplitude"].is_number())
      fail_input(kWhere, "impulses[" + std::to_string(i) +
                             "] must be {\"time_s\": number, \"amplitude\": number}");
    imps.push_back({it["time_s"].get<double>(), it["amplitude"].get<double>()});
  }
  return shaping::ImpulseSequence(std::move(imps));
}

shaping::ImpulseSequence parse_impulse_list(std::string_view text) {
  std::vector<shaping::Impulse> imps;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string_view item =
        text.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    const std::size_t colon = item.find(':');
    if (colon == std::string_view::npos)
      fail_input("io::parse_impulse_list",
                 "impulse '" + std::string(item) + "' must be time_s:amplitude");
    imps.push_back(
        {parse_number("io::parse_impulse_list", "impulse time_s", item.substr(0, colon)),
         parse_number("io::parse_impulse_list", "impulse amplitude", item.substr(colon + 1))});
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return shaping::ImpulseSequence(std::move(imps));
}

}  // namespace quell::io
