// End-to-end tests of `quell simulate`: the Table-5-like rotary comparison, the alpha = 1
// equivalence seen from the CLI, files written, exit codes.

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

TEST(CliSimulate, RotaryTableProducesTheTableFiveRows) {
  const CliRun r = quell("simulate rotary-table --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.rotary_table/1");
  EXPECT_NEAR(d["mode"]["frequency_hz"].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(d["mode"]["zeta"].get<double>(), 0.08, 1e-6);
  EXPECT_NEAR(d["shifted_mode"]["frequency_hz"].get<double>(), 1.5, 0.01);
  ASSERT_EQ(d["rows"].size(), 5u);
  const char* names[] = {"none", "zvd", "negzv", "negzvd", "negei"};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(d["rows"][i]["shaper"], names[i]);
  EXPECT_DOUBLE_EQ(d["rows"][0]["vibration_pct"].get<double>(), 100.0);
  // Exact model: the negative EI keeps its 5 % design residual; with the 25 % lower frequency it
  // is the best shaper, as in the report's Table 5.
  EXPECT_NEAR(d["rows"][4]["vibration_pct"].get<double>(), 5.0, 0.3);
  for (std::size_t i = 1; i < 4; ++i)
    EXPECT_GT(d["rows"][i]["shifted_vibration_pct"].get<double>(),
              d["rows"][4]["shifted_vibration_pct"].get<double>());
  const CliRun text = quell("simulate rotary-table");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("negei"));
}

TEST(CliSimulate, AlphaOneInsideMatchesShapingOutside) {
  // A damped ZV on the 500 Hz grid (split keeps its zero), inside with alpha = 1 vs outside.
  const std::string common = "simulate --model twomass --shaper zv --grid exact --json";
  const CliRun in = quell(common + " --inside --alpha 1");
  ASSERT_EQ(in.code, 0) << in.err;
  const json a = json::parse(in.out);
  EXPECT_EQ(a["shaper"]["placement"], "inside");
  ASSERT_EQ(a["alpha_sweep"].size(), 5u);
  // alpha = 1 restores the nominal margins.
  EXPECT_NEAR(a["margins"]["phase_margin_deg"].get<double>(),
              a["nominal_margins"]["phase_margin_deg"].get<double>(), 1e-9);
  const CliRun in0 = quell(common + " --inside --alpha 0");
  ASSERT_EQ(in0.code, 0) << in0.err;
  EXPECT_NE(json::parse(in0.out)["margins"]["phase_margin_deg"].get<double>(),
            a["nominal_margins"]["phase_margin_deg"].get<double>());
}

TEST(CliSimulate, WritesCsvAndSvgAndReadsAModelFile) {
  const auto dir = quell_test::temp_dir();
  const std::string model = (dir / "m.json").string();
  {
    std::ofstream f(model);
    f << R"({"chain":{"masses_kg":[1,0.5],"springs_n_per_m":[200],"dampers_n_s_per_m":[0.5]},
             "loop":{"servo_rate_hz":500,"kp":130,"kd":20,"effort_limit":50}})";
  }
  const std::string csv = (dir / "sim.csv").string(), svg = (dir / "sim.svg").string();
  const CliRun r = quell("simulate --model " + model + " --shaper zvd --csv " + csv + " --svg " +
                         svg + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.simulate/1");
  EXPECT_DOUBLE_EQ(d["loop"]["kp"].get<double>(), 130.0);
  EXPECT_TRUE(d["metrics"]["settling_time_2pct_s"].is_number());
  const std::string c = quell_test::slurp(csv);
  EXPECT_EQ(c.substr(0, c.find('\n')), "t_s,r_m,x1_m,x2_m,force_n,effort,error_m");
  EXPECT_THAT(quell_test::slurp(svg), HasSubstr("<svg"));
}

TEST(CliSimulate, BadInputAndNoSolution) {
  const CliRun bad = quell("simulate --model twomass --alpha 0.5");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--inside"));
  const CliRun model = quell("simulate --model nosuch");
  EXPECT_EQ(model.code, 2);
  EXPECT_THAT(model.err, HasSubstr("twomass, chain3, rotary"));
  // An undamped ZV has zeros on the unit circle: S^-1 is refused (no solution, exit 1).
  const CliRun inv = quell(
      "simulate --model twomass --shaper zv --shaper-zeta 0 --shaper-freq 2.5 --inside "
      "--grid nearest --alpha 1");
  EXPECT_EQ(inv.code, 1) << inv.err;
  EXPECT_THAT(inv.err, HasSubstr("unit circle"));
}
