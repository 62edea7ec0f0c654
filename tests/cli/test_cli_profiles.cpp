// End-to-end tests of `quell profile predict|tune` and `quell shaper stream`: they run the built
// binary and check its JSON, files and exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "quell_test/cli.hpp"

namespace {

using json = nlohmann::json;
using quell_test::CliRun;
using quell_test::quell;
using quell_test::slurp;
using quell_test::temp_dir;
using ::testing::HasSubstr;

// The FIG. 70 move with a_max = 1 (x_f = 6, see test_vibration_predict.cpp): m1 = 2, m2 = 3,
// zero residual at f = 1; 1.25 Hz rings.
TEST(CliProfiles, PredictTrapezoidJson) {
  const auto svg = temp_dir() / "sens.svg";
  const CliRun r = quell(
      "profile predict trapezoid --distance 6 --vmax 2 --amax 1 --freq 1 --json "
      "--svg '" +
      svg.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.profile-prediction/1");
  EXPECT_EQ(d["kind"], "trapezoidal");
  EXPECT_DOUBLE_EQ(d["move_time_s"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(d["metrics"]["m1"].get<double>(), 2.0);
  EXPECT_LT(d["residual"].get<double>(), 1e-12);
  EXPECT_EQ(d["acceleration_steps_m_s2"].size(), 4u);
  EXPECT_THAT(slurp(svg), HasSubstr("<svg"));
  const CliRun off = quell(
      "profile predict trapezoidal --distance 6 --vmax 2 --amax 1 --freq 1.25 "
      "--zeta 0.05 --json");
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_GT(json::parse(off.out)["residual"].get<double>(), 0.1);
}

TEST(CliProfiles, TuneSCurveJson) {
  const CliRun r = quell(
      "profile tune scurve --distance 7 --vmax 2.6 --amax 2 --jerk 5 --freq 1 "
      "--json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.profile-tuning/1");
  EXPECT_GT(d["untuned"]["residual"].get<double>(), 0.1);
  EXPECT_LT(d["tuned"]["residual"].get<double>(), 1e-9);
  EXPECT_LE(d["tuned"]["vmax_m_s"].get<double>(), 2.6);
  EXPECT_LE(d["tuned"]["amax_m_s2"].get<double>(), 2.0);
  EXPECT_LE(d["tuned"]["jerk_m_s3"].get<double>(), 5.0);
  EXPECT_LE(d["added_periods"].get<double>(), 1.0);
  EXPECT_TRUE(d.contains("procedure"));
  EXPECT_TRUE(d["tuned"]["metrics"].contains("m0"));
}

// Report procedure 7: the tuned move convolved with a ZV for the damped mode leaves nothing.
TEST(CliProfiles, TuneWithShaperForADampedMode) {
  const CliRun r = quell(
      "profile tune trapezoid --distance 5 --vmax 2 --amax 2 --freq 1 --zeta 0.1 --shaper zv "
      "--json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_GT(d["tuned"]["residual"].get<double>(), 1e-3);
  EXPECT_LT(d["shaped"]["residual"].get<double>(), 1e-9);
  EXPECT_EQ(d["shaped"]["family"], "zv");
  EXPECT_GT(d["shaped"]["move_time_s"].get<double>(), d["tuned"]["move_time_s"].get<double>());
  EXPECT_EQ(
      quell("profile predict trapezoid --distance 5 --vmax 2 --amax 2 --freq 1 --shaper xx").code,
      2);
}

TEST(CliProfiles, TuneParabolicAndTrapezoidShortMove) {
  const CliRun p = quell(
      "profile tune parabolic --distance 5 --vmax 2.6 --amax 2 --jerk 3 "
      "--freq 1 --json");
  ASSERT_EQ(p.code, 0) << p.err;
  const json dp = json::parse(p.out);
  EXPECT_LT(dp["tuned"]["residual"].get<double>(), 1e-9);
  EXPECT_TRUE(dp.contains("t5_half_periods"));
  // Report procedure 8: 2.5 s with v_max = 1 (see tests/profiles/test_tuning.cpp).
  const CliRun t =
      quell("profile tune trapezoid --distance 1.5 --vmax 10 --amax 1 --freq 2 --json");
  ASSERT_EQ(t.code, 0) << t.err;
  const json dt = json::parse(t.out);
  EXPECT_DOUBLE_EQ(dt["tuned"]["move_time_s"].get<double>(), 2.5);
  EXPECT_EQ(dt["untuned"]["move_case"], "velocity_reduced");
  const CliRun text = quell("profile tune trapezoid --distance 1.5 --vmax 10 --amax 1 --freq 2");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("tuned"));
}

TEST(CliProfiles, BadInputAndNoSolution) {
  const CliRun neg = quell(
      "profile predict scurve --distance -1 --vmax 1 --amax 1 --jerk 1 "
      "--freq 1");
  EXPECT_EQ(neg.code, 2);
  EXPECT_THAT(neg.err, HasSubstr("distance_m = -1"));
  EXPECT_EQ(quell("profile predict scurve --distance 1 --vmax 1 --amax 1 --freq 1").code, 2);
  const CliRun z = quell(
      "profile predict trapezoid --distance 1 --vmax 1 --amax 1 --freq 1 "
      "--zeta 1");
  EXPECT_EQ(z.code, 2);
  EXPECT_THAT(z.err, HasSubstr("zeta"));
  EXPECT_EQ(quell("profile tune trapezoid --distance 1 --vmax 1 --amax 1").code, 2);  // no --freq
  const CliRun far = quell("profile tune trapezoid --distance 1e6 --vmax 1 --amax 1 --freq 100");
  EXPECT_EQ(far.code, 1);
  EXPECT_THAT(far.err, HasSubstr("no solution"));
  // The plain command keeps its rules: a kind and the limits are required.
  EXPECT_EQ(quell("profile --distance 1 --vmax 1 --amax 1").code, 2);
  const CliRun missing = quell("profile trapezoidal --vmax 1 --amax 1");
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.err, HasSubstr("--distance is required"));
}

// The integer table: a short move (triangle) ends exactly at D; an emergency stop ends short.
TEST(CliProfiles, FixedPointTable) {
  const auto csv = temp_dir() / "table.csv";
  const CliRun r = quell(
      "profile table --distance-counts 400 --vmax 100 --amax 4 --impulses '0:0.5,10:0.5' --json "
      "--csv '" +
      csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.profile-table/1");
  EXPECT_TRUE(d["short_move"].get<bool>());
  EXPECT_EQ(d["acceleration_steps"], 10);
  EXPECT_EQ(d["end_counts"], 400);
  const std::string text = slurp(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "step,position_counts");
  EXPECT_THAT(text, HasSubstr("\n29,400\n"));
  const CliRun s = quell(
      "profile table --distance-counts 100000 --vmax 100 --amax 10 --impulses '0:0.5,8:0.5' "
      "--stop-at 300 --json");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_LT(json::parse(s.out)["end_counts"].get<int>(), 100000);
  EXPECT_EQ(
      quell("profile table --distance-counts 100 --vmax 1 --amax 1 --impulses '0:0.5,2.5:0.5'")
          .code,
      2);  // off the step grid
}

TEST(CliProfiles, TorqueSpeedMove) {
  const auto csv = temp_dir() / "torque.csv";
  const CliRun r = quell(
      "profile torque --distance 60 --speeds 0,20,50,100 --torques 0.5,0.5,0.25,0.1 --inertia "
      "0.001 --wmax 90 --impulses '0:0.5,0.25:0.5' --json --csv '" +
      csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_NEAR(d["move_time_s"].get<double>(), 0.922656, 1e-6);  // tests/profiles RK4 check
  EXPECT_DOUBLE_EQ(d["peak_speed_rad_s"].get<double>(), 90.0);
  const std::string text = slurp(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,position_rad,shaped_position_rad");
  const CliRun bad = quell(
      "profile torque --distance 1 --speeds 0,20,50 --torques 0.5,0.6,0.1 --inertia 0.001 "
      "--wmax 40");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("torque_n_m[1] = 0.6"));
  EXPECT_EQ(
      quell("profile torque --distance 1 --speeds 0,x --torques 1,1 --inertia 1 --wmax 1").code, 2);
}

// Stream a step through a ZVD on its own 1 ms grid: the file's last value settles at the step's
// size, the taps are at 0, 250 and 500 samples, and an off-grid shaper is refused.
TEST(CliProfiles, ShaperStreamCsv) {
  const auto shaper = temp_dir() / "zvd.json";
  const CliRun d = quell("shaper design zvd --freq 2 --json > '" + shaper.string() + "'");
  ASSERT_EQ(d.code, 0) << d.err;
  const auto in = temp_dir() / "step.csv";
  {
    std::ofstream f(in);
    f << "t_s,x_m\n";
    for (int k = 0; k < 100; ++k) f << k * 1e-3 << ',' << (k == 0 ? 0.0 : 0.01) << '\n';
  }
  const auto out = temp_dir() / "shaped.csv";
  const CliRun r = quell("shaper stream --from '" + shaper.string() + "' --dt 0.001 --in '" +
                         in.string() + "' --out '" + out.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = json::parse(r.out);
  EXPECT_EQ(s["schema"], "quell.stream/1");
  EXPECT_EQ(s["samples_out"], 600);
  EXPECT_EQ(s["taps"][1]["delay_samples"], 250);
  const std::string text = slurp(out);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,x_m");
  const std::string last = text.substr(text.rfind('\n', text.size() - 2) + 1);
  EXPECT_NEAR(std::stod(last.substr(last.find(',') + 1)), 0.01, 1e-15) << last;
  const auto zv = temp_dir() / "zv3.json";
  ASSERT_EQ(quell("shaper design zv --freq 3 --json > '" + zv.string() + "'").code, 0);
  const CliRun off = quell("shaper stream --from '" + zv.string() + "' --dt 0.001 --in '" +
                           in.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(off.code, 2);
  EXPECT_THAT(off.err, HasSubstr("not on the sample grid"));
  const CliRun bad_col = quell("shaper stream --from '" + shaper.string() + "' --dt 0.001 --in '" +
                               in.string() + "' --out '" + out.string() + "' --column y_m");
  EXPECT_EQ(bad_col.code, 2);
  EXPECT_THAT(bad_col.err, HasSubstr("y_m"));
}

}  // namespace
