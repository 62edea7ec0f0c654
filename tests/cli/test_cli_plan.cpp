// End-to-end tests of `quell plan`: the example jobs run and write their files, the sampled
// setpoints (read back from the CSV) stay within the machine's limits, the written G-code plans
// again to the same toolpath, and bad jobs exit 2 (no solution: 1) with clear messages.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "quell/io/gcode.hpp"
#include "quell/planner/fixtures.hpp"
#include "quell_test/cli.hpp"
#include "quell_test/footprint.hpp"

#ifndef QUELL_EXAMPLES_DIR
#error "QUELL_EXAMPLES_DIR must name examples/plan"
#endif

using ::testing::HasSubstr;
using json = nlohmann::json;
using quell_test::CliRun;
using quell_test::slurp;
using quell_test::temp_dir;

namespace {

std::string example(const std::string& name) {
  return std::string("'") + QUELL_EXAMPLES_DIR + "/" + name + "'";
}

std::string write_job(const std::string& name, const json& job) {
  const auto p = temp_dir() / name;
  std::ofstream(p) << job.dump(2);
  return p.string();
}

// Columns of a CSV with a header line.
std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    std::size_t c = 0;
    while (std::getline(ls, cell, ',')) {
      if (cols.size() <= c) cols.emplace_back();
      cols[c++].push_back(std::stod(cell));
    }
  }
  return cols;
}

json base_job() {
  return json::parse(R"({
    "schema": "quell.plan-job/1",
    "shape": {"polygon_mm": {"outer": [[0, 0], [40, 0], [40, 30], [0, 30]]}},
    "operation": {"type": "contour", "side": "outside"},
    "tool": {"diameter_mm": 6},
    "feed_mm_min": 1200,
    "machine": {"x": {"v_max_m_s": 0.05, "a_max_m_s2": 0.5},
                "y": {"v_max_m_s": 0.04, "a_max_m_s2": 0.4}, "rapid_m_s": 0.05},
    "corners": {"mode": "stop"},
    "servo_rate_hz": 1000
  })");
}

}  // namespace

TEST(CliPlan, ExampleJobsRunEndToEnd) {
  for (const std::string name :
       {"pocket_island.json", "pocket_island_clamps.json", "raster_scan.json", "gcode_file.json"}) {
    SCOPED_TRACE(name);
    const auto out = temp_dir() / ("plan-" + name);
    const CliRun r =
        quell_test::quell("plan " + example(name) + " --out '" + out.string() + "' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const json d = json::parse(r.out);
    EXPECT_EQ(d["schema"], "quell.plan/1");
    EXPECT_EQ(json::parse(slurp(out / "summary.json")), d);
    EXPECT_TRUE(d["limits_check"]["velocity_within"].get<bool>());
    EXPECT_THAT(slurp(out / "toolpath.nc"), HasSubstr("G17 G21 G90 G91.1 G94"));
    EXPECT_THAT(slurp(out / "toolpath.svg"), HasSubstr("<svg"));
    // Independent check of the stream: finite differences of the unshaped columns.
    const auto cols = read_csv((out / "setpoints.csv").string());
    ASSERT_EQ(cols.size(), 5u);
    const double dt = cols[0][1] - cols[0][0];
    const double rate = d["timing"]["servo_rate_hz"].get<double>();
    EXPECT_NEAR(dt, 1.0 / rate, 1e-12);
    const bool accel_bounded = d["timing"]["corners"] != "junction";
    for (std::size_t axis = 0; axis < 2; ++axis) {
      const auto& x = cols[3 + axis];
      const double vmax = d["axes"][axis]["v_max_m_s"].get<double>();
      const double amax = d["axes"][axis]["a_max_m_s2"].get<double>();
      double pv = 0, pa = 0;
      for (std::size_t k = 1; k + 1 < x.size(); ++k) {
        pv = std::max(pv, std::abs(x[k + 1] - x[k]) / dt);
        pa = std::max(pa, std::abs(x[k + 1] - 2 * x[k] + x[k - 1]) / (dt * dt));
      }
      // CSV numbers round-trip exactly; 1e-6 relative covers the differencing's rounding.
      EXPECT_LE(pv, vmax * (1 + 1e-6)) << "axis " << axis;
      if (accel_bounded) {
        EXPECT_LE(pa, amax * (1 + 1e-6)) << "axis " << axis;
      }
    }
  }
}

TEST(CliPlan, WrittenGcodePlansToTheSameToolpath) {
  const auto out = temp_dir() / "plan-pocket-rt";
  const CliRun r = quell_test::quell("plan " + example("pocket_island.json") + " --out '" +
                                     out.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json first = json::parse(r.out);
  json job = json::parse(slurp(std::string(QUELL_EXAMPLES_DIR) + "/pocket_island.json"));
  job.erase("operation");
  job.erase("tool");
  job.erase("feed_mm_min");
  job.erase("start_mm");  // the program starts at the origin and moves to the start itself
  job["shape"] = {{"gcode", (out / "toolpath.nc").string()}};
  const CliRun again = quell_test::quell("plan '" + write_job("rt.json", job) + "' --out '" +
                                         (temp_dir() / "plan-pocket-rt2").string() + "' --json");
  ASSERT_EQ(again.code, 0) << again.err;
  const json second = json::parse(again.out);
  // The start G0 from the origin becomes one more rapid; the cutting moves are identical.
  EXPECT_EQ(second["toolpath"]["arcs"], first["toolpath"]["arcs"]);
  EXPECT_NEAR(second["toolpath"]["feed_length_m"].get<double>(),
              first["toolpath"]["feed_length_m"].get<double>(), 1e-7);
  EXPECT_EQ(second["toolpath"]["moves"].get<int>(), first["toolpath"]["moves"].get<int>() + 1);
}

// operation.rings: the same rings either way; arcs only where asked for (the lead arcs stay).
// arc_finish (ring 0 rebuilt exactly from Clipper's topology) and cgal_finish (ring 0 by CGAL)
// write the same G2/G3 arcs and the same feed length.
TEST(CliPlan, PocketRingKinds) {
  json job = json::parse(slurp(std::string(QUELL_EXAMPLES_DIR) + "/pocket_island.json"));
  std::map<std::string, json> runs;
  for (const std::string kind : {"arcs", "arc_finish", "cgal_finish", "polylines"}) {
    SCOPED_TRACE(kind);
    job["operation"]["rings"] = kind;
    const CliRun r =
        quell_test::quell("plan '" + write_job("rings-" + kind + ".json", job) + "' --out '" +
                          (temp_dir() / ("plan-rings-" + kind)).string() + "' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    runs[kind] = json::parse(r.out);
    EXPECT_EQ(runs[kind]["operation"]["ring_kind"], kind);
  }
  EXPECT_EQ(runs["arcs"]["operation"]["rings"], runs["polylines"]["operation"]["rings"]);
  EXPECT_EQ(runs["arcs"]["operation"]["rings"], runs["arc_finish"]["operation"]["rings"]);
  EXPECT_GT(runs["arcs"]["toolpath"]["arcs"].get<int>(),
            runs["arc_finish"]["toolpath"]["arcs"].get<int>());
  EXPECT_GT(runs["arc_finish"]["toolpath"]["arcs"].get<int>(),
            runs["polylines"]["toolpath"]["arcs"].get<int>());
  EXPECT_EQ(runs["arc_finish"]["toolpath"]["arcs"], runs["cgal_finish"]["toolpath"]["arcs"]);
  // The written programs: ring 0's arcs are G2/G3 moves.
  auto arc_moves = [](const std::string& kind) {
    std::istringstream nc(slurp(temp_dir() / ("plan-rings-" + kind) / "toolpath.nc"));
    int n = 0;
    for (std::string line; std::getline(nc, line);)
      n += line.rfind("G2 ", 0) == 0 || line.rfind("G3 ", 0) == 0;
    return n;
  };
  EXPECT_EQ(arc_moves("arc_finish"), arc_moves("cgal_finish"));
  EXPECT_GT(arc_moves("arc_finish"), arc_moves("polylines"));
  EXPECT_NEAR(runs["arc_finish"]["toolpath"]["feed_length_m"].get<double>(),
              runs["cgal_finish"]["toolpath"]["feed_length_m"].get<double>(), 1e-5);
  job["operation"]["rings"] = "spiral";
  const CliRun bad = quell_test::quell("plan '" + write_job("rings-bad.json", job) + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("job.operation.rings = 'spiral' must be 'arc_finish', "
                                 "'cgal_finish', 'arcs' or 'polylines'"));
}

TEST(CliPlan, ClampsArePlannedAroundAndTheWrittenProgramClearsThem) {
  // The pocket with an island and two clamps: the machine starts behind the left clamp and ends
  // behind the right one, so both end rapids need links. The written G-code is read back and
  // every move checked against the fixtures by an exact footprint distance (no FCL).
  const auto out = temp_dir() / "plan-clamps";
  const CliRun r = quell_test::quell("plan " + example("pocket_island_clamps.json") + " --out '" +
                                     out.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  ASSERT_EQ(d["fixtures"].size(), 2u);
  EXPECT_EQ(d["fixtures"][0]["name"], "left clamp");
  EXPECT_EQ(d["fixtures"][1]["kind"], "mesh");
  EXPECT_EQ(d["links"]["mode"], "planned");
  EXPECT_EQ(d["links"]["rapids_planned"].get<int>(), 2);
  EXPECT_GT(d["links"]["rapids_straight"].get<int>(), 10);
  EXPECT_THAT(slurp(out / "toolpath.svg"), HasSubstr("fixture left clamp"));

  const double tool = d["links"]["tool_radius_m"].get<double>();
  const double clearance = d["links"]["clearance_m"].get<double>();
  std::vector<quell::planner::Fixture> fixtures = {quell::planner::box_fixture(
      "left clamp", quell::geometry::Point(-0.032, 0.022), quell::geometry::Point(-0.004, 0.058))};
  fixtures.push_back(quell::planner::load_fixture_mesh(
      std::string(QUELL_EXAMPLES_DIR) + "/../fixtures/hex-clamp.stl", 1e-3));
  for (auto& v : std::get<quell::planner::TriangleMesh>(fixtures[1].shape).vertices) v.y() -= 0.06;
  quell::io::GcodeReadOptions ro;
  ro.start = quell::geometry::Point(-0.05, 0.04);
  const quell::planner::Toolpath written = quell::io::read_gcode(out / "toolpath.nc", ro);
  double rapid_min = INFINITY, cut_min = INFINITY;
  std::size_t rapid_lines = 0;
  const quell::planner::ToolpathMove* first_cut = nullptr;
  const quell::planner::ToolpathMove* last_cut = nullptr;
  for (const auto& m : written.moves()) {
    const bool rapid = m.kind == quell::planner::MoveKind::kRapid;
    rapid_lines += rapid ? 1 : 0;
    if (!rapid) {
      if (!first_cut) first_cut = &m;
      last_cut = &m;
    }
    for (const auto& f : fixtures) {
      if (rapid) {
        rapid_min = std::min(rapid_min,
                             quell_test::footprint_distance(m.segment.start(), m.segment.end(), f));
      } else {
        // Cuts: every 0.1 mm along lines and arcs.
        const int n = 1 + static_cast<int>(m.segment.length_m() / 1e-4);
        for (int k = 0; k <= n; ++k) {
          const auto p =
              m.segment.point_at(std::min(m.segment.length_m(), m.segment.length_m() * k / n));
          cut_min = std::min(cut_min, quell_test::footprint_distance(p, p, f));
        }
      }
    }
  }
  // 6 decimals in mm in the file: 1 nm of rounding; FCL decides touching to 1 um.
  EXPECT_GE(rapid_min, tool + clearance - 1e-6);
  EXPECT_GE(cut_min, tool);
  // The two links are polylines of more than one line each.
  EXPECT_GE(rapid_lines, d["links"]["rapids_straight"].get<std::size_t>() + 4);
  // The straight lines from the start to the first cut and from the last cut to the end would
  // have hit the clamps (so the links were needed).
  ASSERT_TRUE(first_cut && last_cut);
  EXPECT_LT(quell_test::footprint_distance(ro.start, first_cut->segment.start(), fixtures[0]),
            tool);
  EXPECT_LT(quell_test::footprint_distance(last_cut->segment.end(),
                                           quell::geometry::Point(0.195, 0.04), fixtures[1]),
            tool);
}

TEST(CliPlan, FixturesWithStraightRapidsOrCutsThroughThemAreRefused) {
  json job = base_job();  // contour around [0, 40] x [0, 30] mm, tool 6 mm
  job["start_mm"] = {-30, 15};
  job["fixtures"] =
      json::array({{{"name", "stop block"}, {"box_mm", {{"min", {-20, 5}}, {"max", {-8, 25}}}}}});
  job["links"] = {{"mode", "rapid"}};
  CliRun r = quell_test::quell("plan '" + write_job("straight.json", job) + "' --out '" +
                               (temp_dir() / "plan-straight").string() + "'");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("touches fixture 'stop block'"));
  job["links"] = {{"mode", "planned"}, {"seed", 3}};
  r = quell_test::quell("plan '" + write_job("planned.json", job) + "' --out '" +
                        (temp_dir() / "plan-planned").string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["links"]["rapids_planned"].get<int>(), 1);

  // A clamp on the contour itself: the cut touches it (bad input, exit 2).
  job["fixtures"][0]["box_mm"] = {{"min", {38, 10}}, {"max", {50, 20}}};
  r = quell_test::quell("plan '" + write_job("cut.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("cutting move"));
  EXPECT_THAT(r.err, HasSubstr("touches fixture 'stop block'"));
}

TEST(CliPlan, BadFixturesAndLinksExitTwoNamingTheKey) {
  json job = base_job();
  job["fixtures"] =
      json::array({{{"mesh", "clamp.stl"}, {"box_mm", {{"min", {0, 0}}, {"max", {1, 1}}}}}});
  CliRun r = quell_test::quell("plan '" + write_job("both.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("job.fixtures[0] must have exactly one of box_mm, mesh"));

  job["fixtures"] = json::array({{{"mesh", "no-such-clamp.stl"}}});
  r = quell_test::quell("plan '" + write_job("missing.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("no-such-clamp.stl"));

  job["fixtures"] = json::array({{{"box_mm", {{"min", {5, 5}}, {"max", {1, 9}}}}}});
  r = quell_test::quell("plan '" + write_job("inverted.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("box1"));

  job = base_job();
  job["links"] = {{"mode", "ompl"}};
  r = quell_test::quell("plan '" + write_job("mode.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("job.links.mode = \"ompl\" must be \"rapid\""));

  job["links"] = {{"mode", "planned"}, {"seed", 0}};
  job["fixtures"] = json::array({{{"box_mm", {{"min", {60, 60}}, {"max", {70, 70}}}}}});
  r = quell_test::quell("plan '" + write_job("seed.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("job.links.seed = 0 must be an integer in [1, 4294967295]"));
}

TEST(CliPlan, BadInputExitsTwoWithTheObjectAndLine) {
  json job = base_job();
  job["shape"]["polygon_mm"]["outer"] = json::parse("[[0,0],[10,10],[10,0],[0,10]]");
  CliRun r = quell_test::quell("plan '" + write_job("bowtie.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("job.shape.polygon_mm: outer ring is self-intersecting"));

  std::ofstream(temp_dir() / "bad.nc") << "G21\nG0 X1\nM3 S100\n";
  job = base_job();
  job.erase("operation");
  job.erase("tool");
  job.erase("feed_mm_min");
  job["shape"] = {{"gcode", (temp_dir() / "bad.nc").string()}};
  r = quell_test::quell("plan '" + write_job("badnc.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.nc:3: unsupported word 'M3'"));

  job = base_job();
  job["tool"]["radius_mm"] = 3;
  r = quell_test::quell("plan '" + write_job("key.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("job.tool: unknown key 'radius_mm' (known: diameter_mm)"));

  job = base_job();
  job["machine"]["x"]["a_max_m_s2"] = -1;
  r = quell_test::quell("plan '" + write_job("neg.json", job) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("a_max_m_s2 = -1 m/s^2 must be finite and > 0"));
}

TEST(CliPlan, ToolThatDoesNotFitIsNoSolution) {
  json job = base_job();
  job["operation"] = {{"type", "pocket"}, {"stepover_mm", 5}};
  job["tool"]["diameter_mm"] = 40;
  const CliRun r = quell_test::quell("plan '" + write_job("big.json", job) + "' --out '" +
                                     (temp_dir() / "plan-big").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("does not fit"));
}

// A stop-mode job with jerk limits: the summary reports them and the sampled jerk peaks, which
// (and the third differences of the CSV's unshaped columns, computed here) stay within them;
// the same job without j_max_m_s3 keeps the acceleration-limited timing and says so.
TEST(CliPlan, JerkLimitedStopJobStaysWithinTheJerkLimits) {
  json job = base_job();
  job["machine"]["x"]["j_max_m_s3"] = 5.0;
  job["machine"]["y"]["j_max_m_s3"] = 4.0;
  const auto out = temp_dir() / "plan-jerk";
  const CliRun r = quell_test::quell("plan '" + write_job("jerk.json", job) + "' --out '" +
                                     out.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_TRUE(d["timing"]["jerk_limited"].get<bool>());
  EXPECT_TRUE(d["limits_check"]["jerk_within"].get<bool>());
  const auto cols = read_csv((out / "setpoints.csv").string());
  ASSERT_EQ(cols.size(), 5u);
  const double dt = cols[0][1] - cols[0][0];
  for (std::size_t axis = 0; axis < 2; ++axis) {
    SCOPED_TRACE("axis " + std::to_string(axis));
    const json& ax = d["axes"][axis];
    const double jmax = ax["j_max_m_s3"].get<double>();
    EXPECT_EQ(jmax, axis == 0 ? 5.0 : 4.0);
    const double peak = ax["peak_j_m_s3"].get<double>();
    // Positions of at most 0.05 m: rounding of a third difference ~ 8 * 1.1e-16 * 0.05 / dt^3
    // = 4e-8 m/s^3 at 1 kHz; 1e-6 relative covers it.
    EXPECT_LE(peak, jmax * (1 + 1e-6));
    EXPECT_GT(peak, 0.95 * jmax);  // the limit is used
    const auto& x = cols[3 + axis];
    double pj = 0;
    for (std::size_t k = 1; k + 2 < x.size(); ++k)
      pj = std::max(pj, std::abs(x[k + 2] - 3 * x[k + 1] + 3 * x[k] - x[k - 1]) / (dt * dt * dt));
    EXPECT_NEAR(pj, peak, 1e-6 * jmax);
  }
  job = base_job();
  const CliRun plain = quell_test::quell("plan '" + write_job("nojerk.json", job) + "' --out '" +
                                         (temp_dir() / "plan-nojerk").string() + "' --json");
  ASSERT_EQ(plain.code, 0) << plain.err;
  const json p = json::parse(plain.out);
  EXPECT_FALSE(p["timing"]["jerk_limited"].get<bool>());
  EXPECT_TRUE(p["axes"][0]["j_max_m_s3"].is_null());
  EXPECT_TRUE(p["limits_check"]["jerk_within"].is_null());
  EXPECT_LT(p["timing"]["duration_s"].get<double>(), d["timing"]["duration_s"].get<double>());

  job["machine"]["y"]["j_max_m_s3"] = -1;
  const CliRun bad = quell_test::quell("plan '" + write_job("badjerk.json", job) + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("axes[1] (y).j_max_m_s3 = -1 m/s^3 must be finite and > 0"));
}
