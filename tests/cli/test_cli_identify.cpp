// End-to-end tests of `quell identify` and `quell recommend`: seeded synthetic measurements are
// written as CSV to a temporary directory, then identified through the binary.

#include <cmath>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "quell/identify/synthetic.hpp"
#include "quell/io/csv.hpp"
#include "quell/shaping/analysis.hpp"
#include "quell/shaping/impulse_sequence.hpp"
#include "quell_test/cli.hpp"

using ::testing::HasSubstr;
using json = nlohmann::json;
using quell_test::CliRun;

namespace {

// The library's namespace is quell too: the runner under another name.
CliRun run(const std::string& args) {
  return quell_test::quell(args);
}

// Two modes, 12 Hz (zeta 0.03) and 31 Hz (zeta 0.08), 5 s at 1 kHz, 25 dB, 1 um encoder.
std::string two_mode_csv() {
  static const std::string path = [] {
    quell::identify::SyntheticTest t;
    t.model.modes = {{12.0, 0.03, 0.6}, {31.0, 0.08, 0.4}};
    t.record_s = 5.0;
    t.snr_db = 25.0;
    t.quantum = 1e-6;
    t.seed = 5;
    const auto m = quell::identify::synthetic_step_test(t);
    const auto p = (quell_test::temp_dir() / "two_mode.csv").string();
    quell::io::write_csv(p, {"t_s", "x_m", "command_m"},
                         {m.time_s, m.channels[0].values, m.command->values});
    return p;
  }();
  return path;
}

std::string write_text(const std::string& name, const std::string& text) {
  const auto p = quell_test::temp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(CliIdentify, JsonHasModesWithUncertaintyAndEveryMethod) {
  const std::string svg = (quell_test::temp_dir() / "spectrum.svg").string();
  const CliRun r =
      run("identify '" + two_mode_csv() + "' --fmin 2 --fmax 100 --json --svg '" + svg + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.identify/1");
  EXPECT_EQ(d["record"]["channel"], "x_m");
  EXPECT_EQ(d["record"]["quantity"], "position");
  EXPECT_NEAR(d["record"]["start_s"].get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(d["noise"]["snr_db"].get<double>(), 25.0, 1.5);
  ASSERT_EQ(d["modes"].size(), 2u);
  const double f[] = {12.0, 31.0}, z[] = {0.03, 0.08};
  for (std::size_t k = 0; k < 2; ++k) {
    const json& m = d["modes"][k];
    EXPECT_NEAR(m["frequency_hz"].get<double>(), f[k], 0.01 * f[k]);
    EXPECT_NEAR(m["zeta"].get<double>(), z[k], 0.2 * z[k]);
    EXPECT_GT(m["frequency_std_hz"].get<double>(), 0.0);
    EXPECT_GT(m["zeta_std"].get<double>(), 0.0);
    EXPECT_TRUE(m["methods"]["time_fit"]["available"].get<bool>());
    EXPECT_TRUE(m["methods"]["matrix_pencil"]["available"].get<bool>());
    EXPECT_TRUE(m["methods"]["half_power"].contains("available"));
  }
  // The 12 Hz peak stands alone: its half-power damping is available and near the truth.
  const json& hp = d["modes"][0]["methods"]["half_power"];
  ASSERT_TRUE(hp["available"].get<bool>()) << hp;
  EXPECT_NEAR(hp["zeta"].get<double>(), 0.03, 0.006);
  const std::string plot = quell_test::slurp(svg);
  EXPECT_THAT(plot, HasSubstr("<svg"));
  EXPECT_THAT(plot, HasSubstr("identified modes"));
  // The text form names the record and the table.
  const CliRun text = run("identify '" + two_mode_csv() + "' --fmax 100");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("frequency_hz"));
  EXPECT_THAT(text.out, HasSubstr("command 'command_m' at rest"));
}

TEST(CliIdentify, BadDataFailsWithTheRule) {
  const std::string nan = write_text("nan.csv", "t_s,x_m\n0,0\n0.001,nan\n0.002,0\n");
  CliRun r = run("identify '" + nan + "' --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("row 2 (line 3): 'x_m' = nan must be finite"));
  const std::string back = write_text("back.csv", "t_s,x_m\n0,0\n0.002,1\n0.001,0\n");
  r = run("identify '" + back + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("time stamps must be strictly increasing"));
  r = run("identify '" + two_mode_csv() + "' --fmin 0.1");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("too short for fmin_hz = 0.1 Hz"));
  r = run("identify '" + two_mode_csv() + "' --channel y_m");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("no channel 'y_m'; the channels are x_m"));
  r = run("identify /nonexistent/data.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot open"));
  // A flat record: valid input, no mode (exit 1).
  std::string flat = "t_s,x_m\n";
  for (int k = 0; k < 2000; ++k) flat += std::to_string(k * 1e-3) + ",0\n";
  r = run("identify '" + write_text("flat.csv", flat) + "' --start 0");
  EXPECT_EQ(r.code, 1) << r.err;
}

TEST(CliRecommend, FromDataRanksShapersThatHoldOnTheTrueModes) {
  const CliRun r = run("recommend '" + two_mode_csv() + "' --fmax 100 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.recommendation/1");
  EXPECT_EQ(d["priority"], "shortest");
  ASSERT_EQ(d["modes"].size(), 2u);
  ASSERT_GE(d["ranking"].size(), 5u);
  const json& best = d["recommended"];
  EXPECT_EQ(best["rank"], 1);
  EXPECT_TRUE(best["passes"].get<bool>());
  EXPECT_LE(best["worst_residual"].get<double>(), 0.05);
  EXPECT_TRUE(best.contains("contour"));
  EXPECT_EQ(d["identification"]["schema"], "quell.identify/1");
  // The recommended impulses on the TRUE system.
  std::vector<quell::shaping::Impulse> imp;
  for (const auto& i : best["impulses"])
    imp.push_back({i["time_s"].get<double>(), i["amplitude"].get<double>()});
  const quell::shaping::ImpulseSequence seq(imp);
  EXPECT_LE(quell::shaping::residual_vibration(seq, 12.0, 0.03), 0.05);
  EXPECT_LE(quell::shaping::residual_vibration(seq, 31.0, 0.08), 0.05);
  for (std::size_t k = 1; k < d["ranking"].size(); ++k) {
    if (d["ranking"][k]["passes"].get<bool>()) {
      EXPECT_LE(best["duration_s"].get<double>(), d["ranking"][k]["duration_s"].get<double>());
    }
  }
}

TEST(CliRecommend, FromGivenModesWithEachPriority) {
  for (const char* p : {"shortest", "robust", "contour"}) {
    const CliRun r = run(std::string("recommend --freq 4 --zeta 0.05 --freq-std 0.05 --priority ") +
                         p + " --json");
    ASSERT_EQ(r.code, 0) << p << ": " << r.err;
    const json d = json::parse(r.out);
    EXPECT_EQ(d["priority"], p);
    EXPECT_NEAR(d["modes"][0]["band_hz"][0].get<double>(), 4 - 0.15, 1e-12);
    EXPECT_TRUE(d["recommended"]["passes"].get<bool>()) << p;
  }
  const CliRun text = run("recommend --freq 4 --zeta 0.05 --no-contour");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("rank shaper"));
  EXPECT_THAT(text.out, HasSubstr("recommended: "));
  const CliRun positive = run("recommend --freq 4 --zeta 0.05 --families zv,zvd,ei --json");
  ASSERT_EQ(positive.code, 0) << positive.err;
  const json p = json::parse(positive.out);
  EXPECT_EQ(p["ranking"].size(), 3u);
  EXPECT_EQ(p["recommended"]["family"], "zv");
  CliRun bad = run("recommend --freq 4 --priority fast");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("'fast' is not one of shortest, robust, contour"));
  bad = run("recommend");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("give DATA.csv or the modes"));
  bad = run("recommend '" + two_mode_csv() + "' --freq 3");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("not both"));
}

}  // namespace
