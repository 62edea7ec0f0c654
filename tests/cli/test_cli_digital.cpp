// End-to-end tests of `quell shaper digital`: JSON contract, the report's cases, exit codes.

#include <cmath>
#include <cstdint>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "quell_test/cli.hpp"

using ::testing::HasSubstr;
using json = nlohmann::json;
using quell_test::CliRun;
using quell_test::quell;

TEST(CliDigital, ExactJsonContractForTheReportCase) {
  // Report FIGS. 39-40: 2.88 Hz, zeta 0, 10 Hz sampling -> five-impulse digital sequence.
  const CliRun r = quell("shaper digital zvd --freq 2.88 --dt 0.1 --method exact --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "quell.shaper/1");
  EXPECT_EQ(d["family"], "zvd");
  ASSERT_EQ(d["impulses"].size(), 5u);
  EXPECT_NEAR(d["duration_s"].get<double>(), 0.4, 1e-12);
  const json& g = d["digital"];
  EXPECT_DOUBLE_EQ(g["dt_s"].get<double>(), 0.1);
  EXPECT_EQ(g["method"], "exact");
  EXPECT_EQ(g["grid_steps"], 5);
  double sum = 0;
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(g["steps"][k]["step"], k);
    EXPECT_DOUBLE_EQ(g["steps"][k]["amplitude"].get<double>(),
                     d["impulses"][k]["amplitude"].get<double>());
    sum += g["steps"][k]["amplitude"].get<double>();
  }
  EXPECT_NEAR(sum, 1.0, 1e-14);
  EXPECT_NEAR(g["steps"][0]["amplitude"].get<double>(), 0.163513, 5e-7);
  const json& m = g["modes"][0];
  EXPECT_LT(m["residual"].get<double>(), 1e-12);
  EXPECT_NEAR(m["cancelled_frequency_hz"].get<double>(), 2.88, 1e-6);
  EXPECT_NEAR(m["insensitivity"]["width"].get<double>(), 0.3198, 1e-4);
  EXPECT_EQ(g["continuous"]["impulses"].size(), 3u);
  for (const auto& c : d["constraints"]) EXPECT_LE(c["residual"].get<double>(), 1e-9) << c["name"];
}

TEST(CliDigital, RotaryTableLengths) {
  // Report: nine-impulse digital sequence 0.644 s vs two five-impulse sequences 0.692 s.
  const std::string modes = "--freq 2.34 --zeta 0.10 --freq 3.90 --zeta 0.01 --dt 0.004";
  const CliRun nine =
      quell("shaper digital zvd " + modes + " --method exact --multi direct --json");
  const CliRun two = quell("shaper digital zvd " + modes + " --method exact --json");
  ASSERT_EQ(nine.code, 0) << nine.err;
  ASSERT_EQ(two.code, 0) << two.err;
  const json a = json::parse(nine.out), b = json::parse(two.out);
  EXPECT_EQ(a["impulses"].size(), 9u);
  EXPECT_NEAR(a["duration_s"].get<double>(), 0.644, 1e-12);
  EXPECT_EQ(b["impulses"].size(), 25u);
  EXPECT_NEAR(b["duration_s"].get<double>(), 0.692, 1e-12);
  EXPECT_EQ(a["digital"]["modes"].size(), 2u);
}

TEST(CliDigital, EveryMethodRunsAndTheOutputFeedsAnalyze) {
  for (const char* method : {"nearest", "respace", "split", "extrapolate", "exact", "matrix"}) {
    const CliRun r = quell(std::string("shaper digital zvd --freq 2.88 --dt 0.1 --method ") +
                           method + " --json");
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const json d = json::parse(r.out);
    EXPECT_EQ(d["digital"]["method"], method);
    for (const auto& s : d["digital"]["steps"]) EXPECT_TRUE(s["step"].is_number_integer());
  }
  const CliRun text = quell("shaper digital zv --freq 2 --zeta 0.05 --dt 0.01 --method split");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("cancels 2 Hz"));
  // The document is a quell.shaper/1 sequence: `shaper analyze --from -` reads it back.
  const std::string bin = std::string("'") + QUELL_BINARY + "'";
  const CliRun chained =
      quell("shaper analyze --from - --freq 2.88 --json",
            bin + " shaper digital zvd --freq 2.88 --dt 0.1 --method split --json");
  ASSERT_EQ(chained.code, 0) << chained.err;
  EXPECT_LT(json::parse(chained.out)["residual"].get<double>(), 1e-12);
}

TEST(CliDigital, FixedPointTableKeepsTheGainInIntegers) {
  const CliRun r =
      quell("shaper digital zvd --freq 2.88 --dt 0.1 --method exact --fixed-bits 16 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json fp = json::parse(r.out)["digital"]["fixed_point"];
  EXPECT_EQ(fp["scale"], 65536);
  std::int64_t sum = 0;
  for (const auto& a : fp["amplitudes"]) sum += a.get<std::int64_t>();
  EXPECT_EQ(sum, 65536);
  EXPECT_EQ(fp["steps"].size(), 5u);
  EXPECT_LT(fp["modes"][0]["residual"].get<double>(), 5.0 / 65536);
  const CliRun bad =
      quell("shaper digital zvd --freq 2.88 --dt 0.1 --method exact --fixed-bits 40");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("fraction_bits = 40"));
}

TEST(CliDigital, BadInputExitsTwoNamingTheParameter) {
  struct Case {
    const char* args;
    const char* says;
  };
  for (const Case& c : {Case{"zvd --freq 2 --dt 0 --method exact", "--dt = 0 s must be"},
                        Case{"zvd --freq 2 --dt -1 --method nearest", "--dt = -1 s"},
                        Case{"zvd --freq 2 --dt nan --method exact", "--dt = nan"},
                        Case{"zvd --freq 2 --dt inf --method split", "--dt = inf"},
                        Case{"zvd --freq 2 --dt 0.3 --method exact",
                             "dt_s = 0.3 s must be < half the damped period"},
                        Case{"zvd --freq 2 --dt 1e-7 --method nearest", "grid steps"},
                        Case{"ei --freq 2 --dt 0.01 --method matrix", "family ei is not supported"},
                        Case{"negzv --freq 2 --dt 0.01 --method exact", "family negzv is not"},
                        Case{"zvd --freq 2 --dt 0.01 --method round", "method = 'round'"},
                        Case{"zvd --freq -2 --dt 0.01 --method exact", "frequency_hz = -2"}}) {
    const CliRun r = quell(std::string("shaper digital ") + c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.says)) << c.args;
  }
  EXPECT_EQ(quell("shaper digital zvd --freq 2 --method exact").code, 2);  // --dt required
}
