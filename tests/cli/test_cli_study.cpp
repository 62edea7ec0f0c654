// quell study: the sweep files, the HTML report, and the report in a real browser (headless
// Chromium, Debian's `chromium`, installed by scripts/install-deps.sh): the DOM it builds holds
// every plot (inline SVG) and table the report's manifest lists, by id, and it renders a
// screenshot.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "quell_test/cli.hpp"

using ::testing::HasSubstr;
using json = nlohmann::json;
using quell_test::CliRun;
using quell_test::quell;
using quell_test::slurp;
using quell_test::temp_dir;

namespace {

constexpr const char* kChromium = "/usr/bin/chromium";

// A small grid: 2 cycles x 2 freq x 3 shapers = 12 cases.
const std::string kGrid =
    " --grid cycles=5,10 --grid freq=0.8,1 --grid shaper=none,zvd,ei --rate 200";

std::filesystem::path run_report(const std::string& shape) {
  const auto out = temp_dir() / ("study-" + shape);
  const CliRun r = quell("study " + shape + kGrid + " --out '" + out.string() + "' --json");
  EXPECT_EQ(r.code, 0) << r.err;
  const json m = json::parse(r.out);
  EXPECT_EQ(m["schema"], "quell.study/1");
  EXPECT_EQ(m["cases"], 12);
  EXPECT_THAT(r.err, HasSubstr("12/12 cases"));
  return out;
}

// The element with id="id" in the DOM text, from its start tag to its end tag.
std::string element(const std::string& dom, const std::string& tag, const std::string& id) {
  const std::size_t at = dom.find("<" + tag + " id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const std::size_t end = dom.find("</" + tag + ">", at);
  return end == std::string::npos ? "" : dom.substr(at, end - at);
}

}  // namespace

TEST(CliStudy, WritesSweepFilesAndAReport) {
  const auto out = run_report("square");
  const json sweep = json::parse(slurp(out / "sweep.json"));
  EXPECT_EQ(sweep["schema"], "quell.sweep/1");
  ASSERT_EQ(sweep["rows"].size(), 12u);
  // Rows in grid order: cycles slowest, shaper fastest.
  EXPECT_EQ(sweep["rows"][0]["shaper"], "none");
  EXPECT_EQ(sweep["rows"][1]["shaper"], "zvd");
  EXPECT_EQ(sweep["rows"][11]["cycles"], "10");
  const std::string csv = slurp(out / "sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);
  EXPECT_THAT(csv, HasSubstr("index,cycles,freq,shaper,contour_max_m"));
  const json m = json::parse(slurp(out / "report.json"));
  for (const auto& f : m["files"])
    EXPECT_TRUE(std::filesystem::exists(out / f.get<std::string>())) << f;
  const std::string html = slurp(out / "index.html");
  EXPECT_THAT(html, HasSubstr("table-corners"));
  EXPECT_THAT(html, HasSubstr("plot-mean-vs-cycles"));
  EXPECT_THAT(html, HasSubstr("plot-mean-vs-freq"));
  // The table's claim at the base (10 cycles, true frequency): shaping lowers the mean error.
  double unshaped = 0, zvd = 0;
  for (const auto& r : sweep["rows"])
    if (r["cycles"] == "10" && r["freq"] == "1") {
      if (r["shaper"] == "none") unshaped = r["contour_error_m"]["mean"].get<double>();
      if (r["shaper"] == "zvd") zvd = r["contour_error_m"]["mean"].get<double>();
    }
  EXPECT_LT(zvd, 0.5 * unshaped);
  EXPECT_EQ(quell("study triangle").code, 2);
  EXPECT_EQ(quell("study circle --grid speed=1 --out '" + (temp_dir() / "x").string() + "'").code,
            2);
}

namespace {

// Opens out/index.html in headless Chromium: the DOM holds every plot (a <figure> with an
// inline <svg> and a <polyline>) and every table (with cells) that `manifest` lists, and a
// screenshot renders.
void check_in_browser(const std::filesystem::path& out, const json& manifest) {
  ASSERT_TRUE(std::filesystem::exists(kChromium))
      << kChromium << " is missing: the browser test needs Debian's chromium package; install "
      << "it with `bash scripts/install-deps.sh` (or apt-get install -y "
         "--no-install-recommends chromium)";
  const auto page = "file://" + (out / "index.html").string();
  const auto dom_file = out / "dom.html";
  const std::string flags = std::string(kChromium) +
                            " --headless --no-sandbox --disable-gpu --no-first-run "
                            "--disable-dev-shm-usage --user-data-dir='" +
                            (out / "profile").string() + "'";
  ASSERT_EQ(
      std::system(
          (flags + " --dump-dom '" + page + "' > '" + dom_file.string() + "' 2>/dev/null").c_str()),
      0);
  const std::string dom = slurp(dom_file);
  ASSERT_THAT(dom, HasSubstr("</html>"));
  ASSERT_GE(manifest["plots"].size(), 4u);
  ASSERT_GE(manifest["tables"].size(), 2u);
  for (const auto& id : manifest["plots"]) {
    const std::string fig = element(dom, "figure", id.get<std::string>());
    EXPECT_THAT(fig, HasSubstr("<svg")) << id;
    EXPECT_THAT(fig, HasSubstr("<polyline")) << id;
  }
  for (const auto& id : manifest["tables"]) {
    const std::string t = element(dom, "table", id.get<std::string>());
    EXPECT_THAT(t, HasSubstr("<td>")) << id;
  }
  const auto png = out / "screenshot.png";
  ASSERT_EQ(std::system((flags + " --hide-scrollbars --window-size=1280,2400 --screenshot='" +
                         png.string() + "' '" + page + "' >/dev/null 2>&1")
                            .c_str()),
            0);
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
}

}  // namespace

TEST(CliStudy, ReportPassesTheBrowserCheck) {
  for (const std::string shape : {"circle", "square", "scan"}) {
    SCOPED_TRACE(shape);
    const auto out = run_report(shape);
    check_in_browser(out, json::parse(slurp(out / "report.json")));
  }
}

TEST(CliStudy, DemoPagePassesTheBrowserCheck) {
  // quell demo: the three studies on one page; every plot and table of its manifest (and of
  // demo.json, which lists the same) is in the DOM.
  const auto out = temp_dir() / "demo-browser";
  const CliRun r = quell("demo --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(slurp(out / "report.json"));
  const json d = json::parse(slurp(out / "demo.json"));
  EXPECT_EQ(d["plots"], m["plots"]);
  EXPECT_EQ(d["tables"], m["tables"]);
  for (const char* id :
       {"circle-plot-envelope-vs-cycles", "square-plot-mean-vs-freq",
        "scan-plot-scan_rms-vs-cycles", "circle-plot-fig58", "square-plot-tracking-error"})
    EXPECT_NE(std::find(m["plots"].begin(), m["plots"].end(), id), m["plots"].end()) << id;
  for (const char* id : {"square-table-ei-vs-zvd-split", "findings-ei-vs-zvd-split",
                         "circle-table-iso230-4", "scan-table-scan-lines"})
    EXPECT_NE(std::find(m["tables"].begin(), m["tables"].end(), id), m["tables"].end()) << id;
  check_in_browser(out, m);
}
