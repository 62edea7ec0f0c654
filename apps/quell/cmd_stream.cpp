// quell shaper stream: the real-time streaming shaper run over one column of a CSV file, sample
// by sample, as a controller would (shaping::StreamingShaper).

#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/io/csv.hpp"
#include "quell/io/shaper_json.hpp"
#include "quell/shaping/streaming.hpp"

namespace quell::cli {

namespace {

constexpr const char* kWhere = "quell shaper stream";

struct StreamArgs {
  std::string from;
  double dt_s = 0.0;
  std::string in;
  std::string out;
  std::optional<std::string> column;
  bool json = false;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) fields.push_back(f);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

/// One column of a CSV file with a header line, and the first value of a `t_s` column (0 if
/// there is none).
struct Column {
  std::string name;
  std::vector<double> values;
  double t0_s = 0.0;
};

Column read_column(const std::string& path, const std::optional<std::string>& wanted) {
  std::ifstream in(path);
  if (!in) fail_input(kWhere, "--in '" + path + "' cannot be opened");
  std::string line;
  if (!std::getline(in, line)) fail_input(kWhere, "--in '" + path + "' is empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split(line);
  std::size_t col = header.size() - 1;  // default: the last column
  if (wanted) {
    const auto it = std::find(header.begin(), header.end(), *wanted);
    if (it == header.end())
      fail_input(kWhere, "--column '" + *wanted + "' is not in the header '" + line + "'");
    col = static_cast<std::size_t>(it - header.begin());
  }
  const auto t_it = std::find(header.begin(), header.end(), "t_s");
  Column c{header[col], {}, 0.0};
  for (std::size_t row = 2; std::getline(in, line); ++row) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != header.size())
      fail_input(kWhere, "--in line " + std::to_string(row) + " has " +
                             std::to_string(fields.size()) + " fields; the header has " +
                             std::to_string(header.size()));
    const std::string name = "--in line " + std::to_string(row) + " column " + c.name;
    const double v = parse_number(kWhere, name, fields[col]);
    require_finite(kWhere, name, v);
    if (c.values.empty() && t_it != header.end())
      c.t0_s = parse_number(kWhere, "--in line 2 column t_s",
                            fields[static_cast<std::size_t>(t_it - header.begin())]);
    c.values.push_back(v);
  }
  if (c.values.empty()) fail_input(kWhere, "--in '" + path + "' has no data rows");
  require_finite(kWhere, "--in t_s of the first row", c.t0_s, "s");
  return c;
}

shaping::ImpulseSequence read_shaper(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail_input(kWhere, "--from '" + path + "' cannot be opened");
  nlohmann::ordered_json doc;
  try {
    doc = nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::ordered_json::parse_error& e) {
    fail_input(kWhere, std::string("--from is not valid JSON: ") + e.what());
  }
  return io::sequence_from_json(doc);
}

void run_stream(const StreamArgs& a) {
  require_positive(kWhere, "--dt", a.dt_s, "s");
  shaping::StreamingShaper shaper(read_shaper(a.from), a.dt_s);
  const Column c = read_column(a.in, a.column);
  const std::size_t n = c.values.size();
  std::vector<double> y(n + shaper.tail_samples());
  std::vector<double> t(y.size());
  shaper.reset(c.values.front());  // at rest at the first value, as offline shaping assumes
  for (std::size_t k = 0; k < n; ++k) y[k] = shaper.step(c.values[k]);
  shaper.flush(std::span<double>(y).subspan(n));
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = c.t0_s + static_cast<double>(k) * a.dt_s;
  io::write_csv(a.out, {"t_s", c.name}, {t, y});
  nlohmann::ordered_json taps = nlohmann::ordered_json::array();
  for (const auto& tap : shaper.taps())
    taps.push_back({{"delay_samples", tap.delay_samples}, {"amplitude", tap.amplitude}});
  const nlohmann::ordered_json doc{{"schema", "quell.stream/1"},
                                   {"dt_s", a.dt_s},
                                   {"column", c.name},
                                   {"samples_in", n},
                                   {"samples_out", y.size()},
                                   {"tail_samples", shaper.tail_samples()},
                                   {"gain", shaper.gain()},
                                   {"taps", taps},
                                   {"out", a.out}};
  if (a.json) {
    print_json(doc);
    return;
  }
  std::cout << "shaped " << n << " samples of " << c.name << " with " << shaper.taps().size()
            << " taps; wrote " << y.size() << " samples to " << a.out << '\n';
}

}  // namespace

void add_stream_command(CLI::App& app) {
  CLI::App* shaper = app.get_subcommand("shaper");
  auto a = std::make_shared<StreamArgs>();
  auto* cmd = shaper->add_subcommand(
      "stream", "shape a CSV column sample by sample with the real-time streaming filter");
  cmd->add_option("--from", a->from, "quell.shaper/1 JSON file; impulses on the --dt grid")
      ->required();
  cmd->add_option("--dt", a->dt_s, "sample period of the column, s (> 0)")->required();
  cmd->add_option("--in", a->in, "CSV file with a header line")->required();
  cmd->add_option("--out", a->out, "CSV file to write: t_s and the shaped column")->required();
  cmd->add_option("--column", a->column, "column to shape (default: the last one)");
  cmd->add_flag("--json", a->json, "print a quell.stream/1 summary");
  cmd->callback([a] { run_stream(*a); });
}

}  // namespace quell::cli
