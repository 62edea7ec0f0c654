// Runs the quell binary and checks its JSON output, files and exit codes end to end.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <utility>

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

TEST(Cli, ShaperDesignJsonContract) {
  const CliRun r = quell("shaper design zvd --freq 2 --zeta 0.05 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.shaper/1");
  EXPECT_EQ(d["family"], "zvd");
  EXPECT_EQ(d["method"], "closed-form");
  EXPECT_DOUBLE_EQ(d["modes"][0]["frequency_hz"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(d["modes"][0]["zeta"].get<double>(), 0.05);
  ASSERT_EQ(d["impulses"].size(), 3u);
  EXPECT_NEAR(d["impulses"][0]["amplitude"].get<double>(), 0.2908, 5e-5);
  EXPECT_DOUBLE_EQ(d["impulses"][0]["time_s"].get<double>(), 0.0);
  EXPECT_NEAR(d["duration_s"].get<double>(), 0.5006, 5e-5);
  double sum = 0;
  for (const auto& i : d["impulses"]) sum += i["amplitude"].get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-14);
}

TEST(Cli, DampedFrequencyIsConvertedExplicitly) {
  const CliRun a = quell("shaper design zv --damped-freq 1.9975 --zeta 0.05 --json");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NEAR(json::parse(a.out)["modes"][0]["frequency_hz"].get<double>(),
              1.9975 / std::sqrt(1 - 0.0025), 1e-12);
  const CliRun both = quell("shaper design zv --freq 2 --damped-freq 2");
  EXPECT_EQ(both.code, 2);
}

TEST(Cli, EveryFamilyDesignsAndEiSaysSolverWhenDamped) {
  for (const char* f : {"zv", "zvd", "zvdd", "zvddd", "mzv", "ei", "ei2", "ei3", "negzv", "negzvd",
                        "negei", "umzv"}) {
    const CliRun r = quell(std::string("shaper design ") + f + " --freq 1.5 --zeta 0.05 --json");
    ASSERT_EQ(r.code, 0) << f << ": " << r.err;
    const json d = json::parse(r.out);
    EXPECT_EQ(d["family"], f);
    const std::string fam = f;
    const bool ei = fam.find("ei") != std::string::npos;
    const bool solved = ei || fam.rfind("neg", 0) == 0 || fam == "umzv";
    EXPECT_EQ(d["method"], solved ? "solver" : "closed-form") << f;
    EXPECT_EQ(d.contains("vtol"), ei) << f;
    EXPECT_EQ(d.contains("peak"), fam.rfind("neg", 0) == 0) << f;
    ASSERT_TRUE(d["constraints"].is_array()) << f;
    EXPECT_GE(d["constraints"].size(), 3u) << f;
    for (const auto& c : d["constraints"])
      EXPECT_LE(c["residual"].get<double>(), 1e-9) << f << " " << c["name"];
  }
}

TEST(Cli, DesignPipesIntoAnalyze) {
  const std::string design =
      std::string("'") + QUELL_BINARY + "' shaper design ei --freq 1 --vtol 0.05 --json";
  const CliRun r = quell("shaper analyze --from - --freq 1 --json", design);
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = json::parse(r.out);
  EXPECT_EQ(a["schema"], "quell.analysis/1");
  EXPECT_NEAR(a["residual"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(a["insensitivity"]["width"].get<double>(), 0.3995, 5e-5);
  EXPECT_NEAR(a["insensitivity"]["low"].get<double>(), 0.8003, 5e-5);
  EXPECT_NEAR(a["insensitivity"]["high"].get<double>(), 1.1997, 5e-5);
  EXPECT_DOUBLE_EQ(a["insensitivity"]["level"].get<double>(), 0.05);
}

TEST(Cli, AnalyzeFromFileAndImpulseListAgree) {
  const auto file = temp_dir() / "zv.json";
  const CliRun d = quell("shaper design zv --freq 1 --json");
  ASSERT_EQ(d.code, 0);
  std::ofstream(file) << d.out;
  const CliRun a = quell("shaper analyze --from '" + file.string() + "' --freq 1 --json");
  const CliRun b = quell("shaper analyze --impulses \"0:0.5,0.5:0.5\" --freq 1 --json");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NEAR(json::parse(a.out)["insensitivity"]["width"].get<double>(), 0.0637, 5e-5);
  EXPECT_EQ(json::parse(a.out)["insensitivity"], json::parse(b.out)["insensitivity"]);
  const auto svg = temp_dir() / "sens.svg";
  const CliRun c =
      quell("shaper analyze --impulses \"0:0.5,0.5:0.5\" --freq 1 --svg '" + svg.string() + "'");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_THAT(slurp(svg), HasSubstr("<svg"));
}

TEST(Cli, BadInputExitsTwoAndNamesTheParameter) {
  const CliRun r = quell("shaper design zv --freq -3");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("frequency_hz = -3 Hz must be finite and > 0"));
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(quell("shaper design zv --freq nan").code, 2);
  EXPECT_EQ(quell("shaper design zv --freq 1 --zeta 1").code, 2);
  const CliRun fam = quell("shaper design zz --freq 1");
  EXPECT_EQ(fam.code, 2);
  EXPECT_THAT(fam.err, HasSubstr("family = 'zz' is not one of"));
  EXPECT_EQ(quell("shaper analyze --impulses \"0:1,-1:1\" --freq 1").code, 2);
  EXPECT_EQ(quell("shaper analyze --impulses \"0:1,oops\" --freq 1").code, 2);
  EXPECT_EQ(quell("shaper design zv").code, 2);                               // no frequency
  EXPECT_EQ(quell("profile scurve --distance 1 --vmax 1 --amax 1").code, 2);  // no jerk
  EXPECT_EQ(quell("no-such-command").code, 2);
}

TEST(Cli, NegativeAndMultiHumpOptions) {
  const CliRun neg = quell("shaper design negzv --freq 1 --peak 1 --json");
  ASSERT_EQ(neg.code, 0) << neg.err;
  const json d = json::parse(neg.out);
  EXPECT_EQ(d["method"], "closed-form");  // undamped negative ZV: Eq. 6
  EXPECT_NEAR(d["duration_s"].get<double>(), 0.29, 0.005);
  EXPECT_DOUBLE_EQ(d["impulses"][1]["amplitude"].get<double>(), -2.0);
  const CliRun q5 = quell("shaper design ei --humps 5 --freq 1 --zeta 0.05 --json");
  ASSERT_EQ(q5.code, 0) << q5.err;
  EXPECT_EQ(json::parse(q5.out)["impulses"].size(), 7u);
  EXPECT_EQ(quell("shaper design negzv --freq 1 --peak 0.2").code, 2);
  EXPECT_EQ(quell("shaper design zvd --freq 1 --humps 2").code, 2);
}

TEST(Cli, NoSolutionExitsOne) {
  const CliRun r = quell("shaper design ei3 --freq 1 --zeta 0.3 --vtol 0.2");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("no solution"));
}

TEST(Cli, HelpEverywhereExitsZero) {
  for (const char* args :
       {"--help", "shaper --help", "shaper design --help", "shaper analyze --help",
        "profile --help", "evaluate --help", "demo --help"}) {
    const CliRun r = quell(args);
    EXPECT_EQ(r.code, 0) << args;
    EXPECT_THAT(r.out, HasSubstr("Usage")) << args;
  }
}

TEST(Cli, ProfileJsonAndCsv) {
  const auto csv = temp_dir() / "move.csv";
  const CliRun r =
      quell("profile trapezoidal --distance 3 --vmax 2 --amax 2 --freq 1 --json --csv '" +
            csv.string() + "' --rate 100");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.profile/1");
  EXPECT_DOUBLE_EQ(d["duration_s"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(d["metrics"]["m1"].get<double>(), 1.0);  // report Eq. 7, FIG. 70 case
  EXPECT_DOUBLE_EQ(d["metrics"]["m2"].get<double>(),
                   1.5);  // Eq. 8 (the report prints 3: DIGEST §3)
  const std::string text = slurp(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,x_m,v_m_s,a_m_s2,j_m_s3");
  EXPECT_THAT(text, HasSubstr("\n2.5,3,0,0,0\n"));
}

TEST(Cli, EvaluateShapedBeatsUnshaped) {
  const CliRun u = quell("evaluate --shape square --ratio 1.5 --shaper none --rate 500 --json");
  const CliRun s = quell("evaluate --shape square --ratio 1.5 --shaper zvd --rate 500 --json");
  ASSERT_EQ(u.code, 0) << u.err;
  ASSERT_EQ(s.code, 0) << s.err;
  const json ju = json::parse(u.out), js = json::parse(s.out);
  EXPECT_EQ(js["schema"], "quell.evaluation/1");
  EXPECT_EQ(js["conditions"]["shaper"], "zvd");
  EXPECT_LT(js["contour_error_m"]["rms"].get<double>(),
            0.5 * ju["contour_error_m"]["rms"].get<double>());
  EXPECT_LT(js["residual_m"]["max"].get<double>(), 1e-6);
  EXPECT_GT(ju["residual_m"]["max"].get<double>(), 1e-2);
  EXPECT_EQ(quell("evaluate --shape hexagon").code, 2);
}

TEST(Cli, DemoWritesTheStudyPageAndItsFindings) {
  const auto out = temp_dir() / "demo";
  const CliRun r = quell("demo --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("circle"));
  EXPECT_THAT(r.out, HasSubstr("square"));
  EXPECT_THAT(r.out, HasSubstr("index.html"));
  const json d = json::parse(slurp(out / "demo.json"));
  EXPECT_EQ(d["schema"], "quell.demo/1");
  // One page with every plot inline and its data beside it.
  const std::string html = slurp(out / "index.html");
  for (const auto& id : d["plots"]) {
    EXPECT_THAT(html, HasSubstr("<figure id=\"" + id.get<std::string>() + "\"")) << id;
    EXPECT_TRUE(std::filesystem::exists(out / (id.get<std::string>() + ".csv"))) << id;
  }
  for (const auto& f : d["files"])
    EXPECT_TRUE(std::filesystem::exists(out / f.get<std::string>())) << f;
  for (const char* f : {"circle-sweep.csv", "square-sweep.json", "scan-sweep.csv"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  EXPECT_THAT(slurp(out / "square-sweep.csv"), HasSubstr("shaping_ms_m2,vibration_ms_m2"));
  // The base results: circle, square, scan, each unshaped, zv, zvd, ei. Shaping leaves a
  // smaller contour error and residual vibration than the unshaped command.
  ASSERT_EQ(d["results"].size(), 12u);
  for (std::size_t i = 0; i < 12; i += 4) {
    const auto& un = d["results"][i];
    ASSERT_EQ(un["conditions"]["shaper"], "unshaped");
    for (std::size_t j = i + 2; j < i + 4; ++j) {  // zvd, ei
      const auto& sh = d["results"][j];
      EXPECT_LT(sh["contour_error_m"]["max"].get<double>(),
                un["contour_error_m"]["max"].get<double>())
          << sh["label"];
      EXPECT_LT(sh["residual_m"]["max"].get<double>(), 0.1 * un["residual_m"]["max"].get<double>())
          << sh["label"];
    }
  }
  // The findings' numbers agree with the claims they state.
  const json& f = d["findings"];
  for (const auto& row : f["envelope_vs_damping"]["rows"]) {
    if (row["shaper"] == "zvd") {
      EXPECT_NEAR(row["zeta0_mm"].get<double>(), row["zeta0.05_mm"].get<double>(),
                  0.01 * row["zeta0_mm"].get<double>())
          << row;
    }
  }
  const json& cyc = f["unshaped_error_vs_cycles"]["rows"];
  EXPECT_GT(cyc.front()["circle_unshaped_envelope_mm"].get<double>(),
            5.0 * cyc.back()["circle_unshaped_envelope_mm"].get<double>());
  const json& split = f["ei_vs_zvd_off_frequency"]["mean_square_split"]["square"];
  EXPECT_EQ(split["conditions"], 32);
  bool restored = false;
  for (const auto& row : f["larger_radius_compensation"]["rows"])
    if (row["shaper"] == "zvd" && row["compensation"] == "shaper+stage")
      restored = std::abs(row["lsq_radius_error_mm"].get<double>()) < 0.01;
  EXPECT_TRUE(restored) << f["larger_radius_compensation"];
  EXPECT_EQ(std::filesystem::exists(out / "demo.json.tmp"), false);
}

TEST(Cli, DemoIsDeterministic) {
  // Same bytes whatever the thread count (the sweeps keep grid order).
  const auto one = temp_dir() / "demo-1", two = temp_dir() / "demo-2";
  ASSERT_EQ(quell("demo --threads 1 --out '" + one.string() + "'").code, 0);
  ASSERT_EQ(quell("demo --threads 2 --out '" + two.string() + "'").code, 0);
  const json d = json::parse(slurp(one / "demo.json"));
  for (const auto& f : d["files"]) {
    const std::string name = f.get<std::string>();
    if (name == "demo.json") continue;  // holds the folder name
    EXPECT_EQ(slurp(one / name), slurp(two / name)) << name;
  }
  json d2 = json::parse(slurp(two / "demo.json"));
  d2["out"] = d["out"];
  EXPECT_EQ(d, d2);
}

TEST(Cli, TwoModesDirectAndConvolved) {
  // Report: the 1.0 Hz / 2.25 Hz five-impulse sequence has 5% insensitivity of about +-17%
  // around the low mode and +-8% around the high mode.
  const CliRun d = quell("shaper design zvd --freq 1 --freq 2.25 --multi direct --json");
  ASSERT_EQ(d.code, 0) << d.err;
  const json s = json::parse(d.out);
  ASSERT_EQ(s["impulses"].size(), 5u);
  ASSERT_EQ(s["modes"].size(), 2u);
  EXPECT_NEAR(s["duration_s"].get<double>(), 4.0 / 3.25, 1e-12);  // Eq. 12
  const std::string design = std::string("'") + QUELL_BINARY +
                             "' shaper design zvd --freq 1 --freq 2.25 --multi direct --json";
  const CliRun a = quell("shaper analyze --from - --freq 1 --freq 2.25 --json", design);
  ASSERT_EQ(a.code, 0) << a.err;
  const json an = json::parse(a.out);
  ASSERT_EQ(an["modes"].size(), 2u);
  EXPECT_NEAR(an["modes"][0]["insensitivity"]["width"].get<double>(), 0.34, 0.01);
  EXPECT_NEAR(an["modes"][1]["insensitivity"]["width"].get<double>(), 0.16, 0.01);
  const CliRun c = quell("shaper design zvd --freq 1 --freq 2.25 --zeta 0.05 --zeta 0.02 --json");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(json::parse(c.out)["impulses"].size(), 9u);  // two 3-impulse ZVDs convolved (default)
  EXPECT_EQ(quell("shaper design ei --freq 1 --freq 2 --multi direct").code, 2);
  const CliRun three =
      quell("shaper design zvd --freq 1 --freq 2.3 --freq 3.7 --zeta 0.02 --multi direct --json");
  ASSERT_EQ(three.code, 0) << three.err;
  const json t = json::parse(three.out);
  EXPECT_EQ(t["impulses"].size(), 7u);
  EXPECT_EQ(t["method"], "solver");
  for (const auto& k : t["constraints"]) EXPECT_LE(k["residual"].get<double>(), 1e-9) << k["name"];
  EXPECT_EQ(quell("shaper design zv --freq 1 --freq 2 --zeta 0.1 --zeta 0.1 --zeta 0.1").code, 2);
}

TEST(Cli, LowPassInSeriesAndHighModeCurve) {
  const auto svg = temp_dir() / "high.svg";
  const CliRun r =
      quell("shaper design negei --freq 1 --peak 1 --lowpass 1:12:13 --lowpass-rate 100 --svg '" +
            svg.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  ASSERT_TRUE(d.contains("lowpass"));
  EXPECT_EQ(d["lowpass"]["taps"].size(), 13u);
  EXPECT_NEAR(d["lowpass"]["added_delay_s"].get<double>(), 0.06, 1e-12);
  EXPECT_GT(d["lowpass"]["stop_band_max_gain_shaper"].get<double>(), 1.0);
  EXPECT_LT(d["lowpass"]["stop_band_max_gain_series"].get<double>(), 0.35);
  EXPECT_THAT(slurp(svg), HasSubstr("low-pass"));
  EXPECT_EQ(quell("shaper design negei --freq 1 --lowpass 1:12:13").code, 2);  // no rate
  EXPECT_EQ(quell("shaper design negei --freq 1 --lowpass 12:1:13 --lowpass-rate 100").code, 2);
  const CliRun junk = quell("shaper design negei --freq 1 --lowpass 1x:12:13 --lowpass-rate 100");
  EXPECT_EQ(junk.code, 2);
  EXPECT_THAT(junk.err, HasSubstr("--lowpass PASS_HZ = '1x' is not a number"));
  EXPECT_EQ(quell("shaper design negei --freq 1 --lowpass 1:12:13.5 --lowpass-rate 100").code, 2);
}

TEST(Cli, BandAndLimitedDesignsEndToEnd) {
  const CliRun si = quell("shaper design si --freq 2 --zeta 0.05 --insensitivity 0.3 --json");
  ASSERT_EQ(si.code, 0) << si.err;
  const json s = json::parse(si.out);
  EXPECT_EQ(s["family"], "si");
  EXPECT_EQ(s["method"], "solver");
  EXPECT_EQ(s["solver"], "active-set");  // the SI fast path answered (docs/shapers.md)
  EXPECT_DOUBLE_EQ(s["insensitivity"].get<double>(), 0.3);
  EXPECT_NEAR(s["band_hz"][0].get<double>(), 1.7, 1e-12);
  EXPECT_NEAR(s["band_hz"][1].get<double>(), 2.3, 1e-12);
  for (const auto& c : s["constraints"]) EXPECT_LE(c["residual"].get<double>(), 1e-9) << c["name"];

  const CliRun lim = quell("shaper design negei --freq 1 --limit 7:0.5 --json");
  ASSERT_EQ(lim.code, 0) << lim.err;
  const json l = json::parse(lim.out);
  ASSERT_EQ(l["impulses"].size(), 5u);
  EXPECT_NEAR(l["impulses"][2]["amplitude"].get<double>(), 1.82, 0.006);
  EXPECT_DOUBLE_EQ(l["limits"][0]["frequency_hz"].get<double>(), 7.0);
  EXPECT_DOUBLE_EQ(l["limits"][0]["level"].get<double>(), 0.5);
  EXPECT_EQ(l["solver"], "sqp");  // the limited fast path answered (docs/shapers.md)
  // --solver thorough: both solvers, the shorter kept. On this random negative EI request
  // (docs/shapers.md, seed 1 #26) SLSQP's shaper is 4.6 % shorter than the fast path's.
  const std::string zv_limited =
      "shaper design negei --freq 1 --zeta 0.026031510214238981 --peak 1.1330729649226208 "
      "--limit 8.6332819584447797:2.2849591472631312 --json --solver ";
  const CliRun quick = quell(zv_limited + "fast");
  const CliRun thorough = quell(zv_limited + "thorough");
  ASSERT_EQ(quick.code, 0) << quick.err;
  ASSERT_EQ(thorough.code, 0) << thorough.err;
  const json fq = json::parse(quick.out), ft = json::parse(thorough.out);
  EXPECT_EQ(fq["solver"], "sqp");
  EXPECT_EQ(ft["solver"], "slsqp");
  EXPECT_LT(ft["impulses"].back()["time_s"].get<double>(),
            0.96 * fq["impulses"].back()["time_s"].get<double>());
  for (const auto& c : ft["constraints"]) EXPECT_LE(c["residual"].get<double>(), 1e-9) << c["name"];
  const CliRun free = quell("shaper design negei --freq 1 --json");
  ASSERT_EQ(free.code, 0) << free.err;
  EXPECT_FALSE(json::parse(free.out).contains("solver"));  // the square solver only

  const CliRun fs = quell("shaper design fs --band 1.6:2.4 --samples 7 --json");
  ASSERT_EQ(fs.code, 0) << fs.err;
  const json f = json::parse(fs.out);
  EXPECT_DOUBLE_EQ(f["modes"][0]["frequency_hz"].get<double>(), 2.0);
  EXPECT_EQ(f["samples"], 7);
  ASSERT_TRUE(f.contains("solver"));
  EXPECT_TRUE(f["solver"] == "active-set" || f["solver"] == "slsqp") << f["solver"];
  // The bench grid's width-0.3 band at 2 Hz (9 samples): one the fast path answers.
  const CliRun fs3 = quell("shaper design fs --band 1.7:2.3 --json");
  ASSERT_EQ(fs3.code, 0) << fs3.err;
  EXPECT_EQ(json::parse(fs3.out)["solver"], "active-set");

  const CliRun ls = quell("shaper design ls --band 1.6:2.4 --grid 6 --duration 0.6 --json");
  ASSERT_EQ(ls.code, 0) << ls.err;
  const json q = json::parse(ls.out);
  EXPECT_LE(q["impulses"].size(), 6u);
  EXPECT_DOUBLE_EQ(q["grid_duration_s"].get<double>(), 0.6);
}

TEST(Cli, WidestSiForALength) {
  // One undamped period (1 s at 1 Hz) is the EI's length: the widest SI band is the EI's
  // width, about 0.399 at V = 5%.
  const CliRun r = quell("shaper design si --freq 1 --max-length 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_NEAR(d["insensitivity"].get<double>(), 0.399, 3e-3);
  EXPECT_DOUBLE_EQ(d["max_length_s"].get<double>(), 1.0);
  EXPECT_LE(d["duration_s"].get<double>(), 1.0);
  for (const auto& c : d["constraints"]) EXPECT_LE(c["residual"].get<double>(), 1e-9) << c["name"];
  const CliRun too_short = quell("shaper design si --freq 1 --max-length 0.3");
  EXPECT_EQ(too_short.code, 1);
  EXPECT_THAT(too_short.err, HasSubstr("longer than max_length_s"));
  const CliRun both = quell("shaper design si --freq 1 --max-length 1 --insensitivity 0.2");
  EXPECT_EQ(both.code, 2);
  const CliRun stray = quell("shaper design zvd --freq 1 --max-length 1");
  EXPECT_EQ(stray.code, 2);
  EXPECT_THAT(stray.err, HasSubstr("max_length_s applies to family si only"));
}

TEST(Cli, BandAndLimitOptionsAreValidated) {
  const CliRun no_band = quell("shaper design fs --freq 2");
  EXPECT_EQ(no_band.code, 2);
  EXPECT_THAT(no_band.err, HasSubstr("--band"));
  const CliRun stray_band = quell("shaper design zv --freq 2 --band 1:3");
  EXPECT_EQ(stray_band.code, 2);
  EXPECT_THAT(stray_band.err, HasSubstr("--band applies"));
  const CliRun bad_band = quell("shaper design ls --band 3:x");
  EXPECT_EQ(bad_band.code, 2);
  EXPECT_THAT(bad_band.err, HasSubstr("--band"));
  const CliRun stray_limit = quell("shaper design zvd --freq 1 --limit 7:0.5");
  EXPECT_EQ(stray_limit.code, 2);
  EXPECT_THAT(stray_limit.err, HasSubstr("limits apply to the negative families"));
  const CliRun short_limit = quell("shaper design negzv --freq 1 --limit 7");
  EXPECT_EQ(short_limit.code, 2);
  EXPECT_THAT(short_limit.err, HasSubstr("FREQ_HZ:V"));
  for (const auto& [args, text] :
       {std::pair{"shaper design si --freq 1 --solver best",
                  "solver = 'best' is not one of fast, slsqp, thorough"},
        std::pair{"shaper design zv --freq 1 --solver slsqp", "solver = slsqp applies to si, fs"},
        std::pair{"shaper design negzv --freq 1 --solver thorough", "negzv without limits"},
        std::pair{"shaper design zvd --freq 1 --freq 2 --multi direct --solver slsqp",
                  "not to multi = direct"}}) {
    const CliRun r = quell(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_THAT(r.err, HasSubstr(text)) << args;
  }
  const CliRun wide = quell("shaper design si --freq 1 --insensitivity 2");
  EXPECT_EQ(wide.code, 2);
  EXPECT_THAT(wide.err, HasSubstr("insensitivity"));
}

TEST(Cli, FitMethodIsReportedAndItsMissesShown) {
  const CliRun r = quell("shaper design negzvd --freq 2 --zeta 0.1 --fit --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["method"], "fit");
  double worst = 0.0;
  for (const auto& c : d["constraints"]) worst = std::max(worst, c["residual"].get<double>());
  EXPECT_GT(worst, 0.0);
  const CliRun none = quell("shaper design negzvd --freq 2 --peak 1.5 --fit");
  EXPECT_EQ(none.code, 1);
  EXPECT_THAT(none.err, HasSubstr("no fit"));
}

TEST(Cli, ReportScriptNamesForConstantAmplitudeShapers) {
  // The spelling (CAPEI.gms etc.): capei --mass1 --mass2 --stiffness.
  const CliRun r = quell("shaper cap capei --mass1 1 --mass2 1 --stiffness 1 --distance 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["family"], "ei");
  EXPECT_EQ(d["motion"], "rest-to-rest");
  ASSERT_EQ(d["switches"].size(), 7u);
  EXPECT_NEAR(d["switches"][6]["time_s"].get<double>(), 5.8930, 5e-5);  // report, 7-pulse EI
  const CliRun cv =
      quell("shaper cap cvcapzv --mass1 1 --mass2 1 --stiffness 1 --velocity 1 --json");
  ASSERT_EQ(cv.code, 0) << cv.err;
  EXPECT_EQ(json::parse(cv.out)["motion"], "constant-velocity");
  EXPECT_EQ(quell("shaper cap capzz --mass1 1 --mass2 1 --stiffness 1 --distance 1").code, 2);
}

TEST(Cli, DigitalShaperFeedsTheStreamingFilter) {
  // The digital form (integer steps) is what the real-time filter consumes: an exact digital
  // ZVD streamed over a step ends at the step's value and has the shaper's length.
  const auto shaper = temp_dir() / "digital-zvd.json";
  const auto in = temp_dir() / "step.csv";
  const auto out = temp_dir() / "shaped.csv";
  const CliRun d = quell("shaper digital zvd --freq 2.88 --dt 0.01 --method exact --json > '" +
                         shaper.string() + "'");
  ASSERT_EQ(d.code, 0) << d.err;
  {
    std::ofstream f(in);
    f << "t_s,x\n";
    for (int i = 0; i <= 200; ++i) f << i * 0.01 << ',' << (i >= 10 ? 1.0 : 0.0) << '\n';
  }
  const CliRun s = quell("shaper stream --from '" + shaper.string() + "' --dt 0.01 --in '" +
                         in.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(s.code, 0) << s.err;
  std::ifstream f(out);
  std::string line, last;
  int rows = 0;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    last = line;
    ++rows;
  }
  EXPECT_GT(rows, 201);
  EXPECT_NEAR(std::stod(last.substr(last.find(',') + 1)), 1.0, 1e-12);
  // A continuous (off-grid) shaper is refused by the filter, not rounded.
  const auto cont = temp_dir() / "zvd.json";
  ASSERT_EQ(quell("shaper design zvd --freq 2.88 --json > '" + cont.string() + "'").code, 0);
  const CliRun refused = quell("shaper stream --from '" + cont.string() + "' --dt 0.01 --in '" +
                               in.string() + "' --out '" + out.string() + "-x'");
  EXPECT_EQ(refused.code, 2);
}

TEST(Cli, ProfileTuneFlagIsTheTuneCommand) {
  const std::string args = "trapezoid --distance 1 --vmax 1 --amax 2 --freq 2 --json";
  const CliRun flag = quell("profile " + args + " --tune");
  const CliRun sub = quell("profile tune " + args);
  ASSERT_EQ(flag.code, 0) << flag.err;
  EXPECT_EQ(flag.out, sub.out);
  EXPECT_EQ(json::parse(flag.out)["schema"], "quell.profile-tuning/1");
  EXPECT_EQ(quell("profile trapezoid --distance 1 --vmax 1 --amax 2 --zeta 0.1").code, 2);
  EXPECT_EQ(quell("profile trapezoid --distance 1 --vmax 1 --amax 2 --freq 2 --tune --csv x").code,
            2);
}
