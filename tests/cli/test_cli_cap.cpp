// `quell shaper cap`: constant-amplitude shapers for the two-mass model, end to end.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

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

const std::string kBenchmark = " --m1 1 --m2 1 --k 1 --distance 1 --json";

json run_json(const std::string& args) {
  const CliRun r = quell(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return json::parse(r.out);
}

void expect_all_constraints_met(const json& d) {
  ASSERT_FALSE(d["constraints"].empty());
  for (const auto& c : d["constraints"]) EXPECT_LE(c["residual"].get<double>(), 1e-9) << c["name"];
  EXPECT_LE(d["max_constraint_residual"].get<double>(), 1e-9);
}

}  // namespace

TEST(CliCap, ZvJsonReproducesTheReportAndItsSimulation) {
  const json d = run_json("shaper cap zv" + kBenchmark);
  EXPECT_EQ(d["schema"], "quell.cap/1");
  EXPECT_EQ(d["family"], "zv");
  EXPECT_EQ(d["motion"], "rest-to-rest");
  EXPECT_DOUBLE_EQ(d["plant"]["flexible_omega_rad_s"].get<double>(), std::sqrt(2.0));
  // Report (Liu and Wie): [0, 1.00268, 2.10893, 3.21518, 4.21786], last digits truncated.
  const std::vector<double> report{0, 1.00268, 2.10893, 3.21518, 4.21786};
  const std::vector<double> amps{1, -2, 2, -2, 1};
  const std::vector<double> force{1, -1, 1, -1, 0};
  ASSERT_EQ(d["switches"].size(), report.size());
  for (std::size_t i = 0; i < report.size(); ++i) {
    EXPECT_NEAR(d["switches"][i]["time_s"].get<double>(), report[i], 1e-5);
    EXPECT_EQ(d["switches"][i]["amplitude"].get<double>(), amps[i]);
    EXPECT_EQ(d["switches"][i]["force_after_n"].get<double>(), force[i]);
  }
  EXPECT_NEAR(d["move_time_s"].get<double>(), 4.21787, 1e-5);
  expect_all_constraints_met(d);
  const json& sim = d["simulation"];
  EXPECT_NEAR(sim["x1_m"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(sim["x2_m"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(sim["v1_m_s"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(sim["v2_m_s"].get<double>(), 0.0, 1e-9);
  EXPECT_LT(sim["residual_vibration"].get<double>(), 1e-9);
  // Table 6 prints 0.0191; solved exactly the band is 0.99044 to 1.00927 (docs/cap.md).
  EXPECT_NEAR(d["insensitivity"]["width"].get<double>(), 0.018832, 1e-6);
}

TEST(CliCap, EiRingsAtTheDesignedFivePercent) {
  const json d = run_json("shaper cap ei" + kBenchmark);
  expect_all_constraints_met(d);
  EXPECT_EQ(d["switches"].size(), 7u);
  EXPECT_NEAR(d["switches"][6]["time_s"].get<double>(), 5.8930, 5e-5);
  EXPECT_NEAR(d["simulation"]["residual_vibration"].get<double>(), 0.05, 1e-9);
  EXPECT_NEAR(d["simulation"]["predicted_residual_vibration"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(d["simulation"]["centre_of_mass_m"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(d["insensitivity"]["width"].get<double>(), 0.2118, 1e-4);  // Table 6
  ASSERT_EQ(d["zero_ratios"].size(), 2u);
  EXPECT_EQ(d["vtol"].get<double>(), 0.05);
}

TEST(CliCap, ForceLimitAndMassScaleTheSameShaper) {
  // u_max = 2 with x_d = 2 is the same non-dimensional move as u_max = 1, x_d = 1.
  const json a = run_json("shaper cap zvd" + kBenchmark);
  const json b = run_json("shaper cap zvd --m1 1 --m2 1 --k 1 --distance 2 --umax 2 --json");
  ASSERT_EQ(a["switches"].size(), b["switches"].size());
  for (std::size_t i = 0; i < a["switches"].size(); ++i) {
    EXPECT_NEAR(a["switches"][i]["time_s"].get<double>(), b["switches"][i]["time_s"].get<double>(),
                1e-12);
    EXPECT_EQ(b["switches"][i]["force_after_n"].get<double>(),
              2 * a["switches"][i]["force_after_n"].get<double>());
  }
  EXPECT_NEAR(b["simulation"]["x2_m"].get<double>(), 2.0, 1e-9);
}

TEST(CliCap, ConstantVelocityEndsCoastingWithoutVibration) {
  for (const char* pulses : {"on-off", "bang-bang"}) {
    const json d = run_json(std::string("shaper cap zvd --cv --pulses ") + pulses +
                            " --m1 2 --m2 0.5 --k 3 --velocity 0.4 --umax 1.5 --json");
    EXPECT_EQ(d["motion"], "constant-velocity");
    EXPECT_EQ(d["pulses"], pulses);
    expect_all_constraints_met(d);
    EXPECT_NEAR(d["simulation"]["v1_m_s"].get<double>(), 0.4, 1e-9);
    EXPECT_NEAR(d["simulation"]["v2_m_s"].get<double>(), 0.4, 1e-9);
    EXPECT_LT(d["simulation"]["residual_vibration"].get<double>(), 1e-9);
    for (const auto& s : d["switches"]) {
      const double f = s["force_after_n"].get<double>();
      EXPECT_TRUE(f == 1.5 || f == 0.0 || (std::string(pulses) == "bang-bang" && f == -1.5));
    }
  }
}

TEST(CliCap, CsvHoldsTheSimulatedResponseWrittenWhole) {
  const auto path = temp_dir() / "cap-ei.csv";
  const CliRun r = quell("shaper cap ei --humps 2" + kBenchmark + " --csv '" + path.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(path);
  std::istringstream in(text);
  std::string line, last;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,force_n,x1_m,x2_m,v1_m_s,v2_m_s");
  int rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(rows, 2001);
  // Last row: two periods after the move the force is 0 and both masses ring about x_d = 1.
  std::vector<double> v;
  std::istringstream row(last);
  for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 6u);
  EXPECT_EQ(v[1], 0.0);
  EXPECT_NEAR(0.5 * (v[2] + v[3]), 1.0, 1e-9);  // centre of mass (m1 = m2)
  for (const auto& e : std::filesystem::directory_iterator(temp_dir()))
    EXPECT_EQ(e.path().filename().string().find(".cap-ei.csv.tmp"), std::string::npos);
}

TEST(CliCap, TextOutputListsTheSwitches) {
  const CliRun r = quell("shaper cap zv --m1 1 --m2 1 --k 1 --distance 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("move_time_s 4.2178"));
  EXPECT_THAT(r.out, HasSubstr("insensitivity at 0.05: 0.0188"));
}

TEST(CliCap, BadInputExitsTwoNamingTheOption) {
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases{
      {"zv --m1 -1 --m2 1 --k 1 --distance 1", "--m1 = -1 kg must be finite and > 0"},
      {"zv --m1 1 --m2 1 --k 0 --distance 1", "--k = 0 N/m must be finite and > 0"},
      {"zv --m1 1 --m2 1 --k 1", "--distance M (the move distance, m) is required"},
      {"zv --m1 1 --m2 1 --k 1 --distance 1 --umax nan", "--umax"},
      {"zv --cv --m1 1 --m2 1 --k 1", "--cv needs --velocity"},
      {"zv --cv --m1 1 --m2 1 --k 1 --distance 1 --velocity 1", "with --cv give --velocity"},
      {"zv --m1 1 --m2 1 --k 1 --distance 1 --pulses on-off", "--pulses needs --cv"},
      {"zv --m1 1 --m2 1 --k 1 --distance 1 --humps 2", "--humps is for the ei family"},
      {"ei --m1 1 --m2 1 --k 1 --distance 1 --humps 9", "--humps = 9 must be in [1, 3]"},
      {"ei --m1 1 --m2 1 --k 1 --distance 1 --vtol 1.2", "--vtol = 1.2"},
      {"zvdd --m1 1 --m2 1 --k 1 --distance 1", "family = 'zvdd' must be one of zv, zvd, ei"},
      {"zv --cv --pulses half --m1 1 --m2 1 --k 1 --velocity 1", "pulses = 'half'"},
  };
  for (const Case& c : cases) {
    const CliRun r = quell("shaper cap " + c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

TEST(CliCap, NoSolutionExitsOneWithTheReason) {
  // EI for a move of 0.1 mm (d = 4e-4): the continuation stalls just short of it and the
  // search finds no verified root (documented in docs/cap.md).
  const CliRun r = quell("shaper cap ei --m1 1 --m2 1 --k 1 --distance 0.0001 --json");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("no solution: ei CAP shaper for parameter"));
  EXPECT_TRUE(r.out.empty());
}

TEST(CliCap, SimKReproducesFig28Envelope) {
  // FIG. 28: the k = 1 ZVD and EI shapers on plants with k = 1.0 .. 0.7. The simulation on the
  // mistuned plant agrees with the vibration vector at its frequency, and EI's worst residual
  // (k = 0.7) is 24.9% below ZVD's (the report says 32%; docs/cap.md).
  double worst_zvd = 0, worst_ei = 0;
  for (const char* k : {"1", "0.9", "0.8", "0.7"}) {
    for (const char* f : {"zvd", "ei"}) {
      const json d = run_json(std::string("shaper cap ") + f + kBenchmark + " --sim-k " + k);
      const json& s = d["simulation"];
      EXPECT_EQ(s["k_n_per_m"].get<double>(), std::stod(k));
      EXPECT_NEAR(s["residual_vibration"].get<double>(),
                  s["predicted_residual_vibration"].get<double>(), 1e-12);
      EXPECT_NEAR(s["centre_of_mass_m"].get<double>(), 1.0, 1e-9);  // rigid body unaffected
      double& worst = std::string(f) == "ei" ? worst_ei : worst_zvd;
      worst = std::max(worst, 0.5 * s["residual_vibration_m"].get<double>());  // x2's share
    }
  }
  EXPECT_NEAR(worst_zvd, 0.0604, 1e-4);
  EXPECT_NEAR(worst_ei, 0.0454, 1e-4);
}

TEST(CliCap, LevelSetsTheInsensitivityBand) {
  // V = 10% EI: no band at 5% (the mode itself rings at 10%), one at 15%.
  const json at5 = run_json("shaper cap ei --vtol 0.1" + kBenchmark);
  expect_all_constraints_met(at5);
  EXPECT_TRUE(at5["insensitivity"]["width"].is_null());
  EXPECT_THAT(at5["insensitivity"]["reason"].get<std::string>(), HasSubstr("above the level"));
  const json at15 = run_json("shaper cap ei --vtol 0.1 --level 0.15" + kBenchmark);
  EXPECT_GT(at15["insensitivity"]["width"].get<double>(), 0.2118);
  EXPECT_EQ(at15["insensitivity"]["level"].get<double>(), 0.15);
}

TEST(CliCap, UnwritableCsvExitsTwoAndWritesNothing) {
  const auto dir = temp_dir() / "no-such-dir";
  const CliRun r =
      quell("shaper cap zv" + kBenchmark + " --csv '" + (dir / "r.csv").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("r.csv"));
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(std::filesystem::exists(dir));
}
