#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "quell/io/csv.hpp"
#include "quell_test/message.hpp"

namespace {

std::string invalid_message(const auto& f) {
  return quell_test::message_of(f, "<no invalid_argument>");
}

TEST(FormatCsv, GoldenSmallTable) {
  // Shortest round-trip forms: 0.1 stays "0.1", 1/3 needs 17 digits, 2.5e-05 keeps its exponent.
  const std::string csv =
      quell::io::format_csv({"t_s", "x_m", "v_m_per_s"},
                            {{0.0, 0.001, 0.002}, {0.0, 2.5e-05, -1.0 / 3.0}, {0.1, -0.0, 1e21}});
  EXPECT_EQ(csv,
            "t_s,x_m,v_m_per_s\n"
            "0,0,0.1\n"
            "0.001,2.5e-05,-0\n"
            "0.002,-0.3333333333333333,1e+21\n");
}

TEST(FormatCsv, NumbersRoundTrip) {
  const std::vector<double> values = {0.1 + 0.2, 1e-300, 123456789.125, -7.0, 6.02214076e23};
  const std::string csv = quell::io::format_csv({"q_m"}, {values});
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "q_m");
  for (double v : values) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(std::stod(line), v) << line;
  }
  EXPECT_FALSE(std::getline(in, line));
}

TEST(FormatCsv, ZeroRowsGiveHeaderOnly) {
  EXPECT_EQ(quell::io::format_csv({"t_s", "x_m"}, {{}, {}}), "t_s,x_m\n");
}

TEST(FormatCsv, UnequalLengthsNameTheColumn) {
  const std::string msg = invalid_message([] {
    quell::io::format_csv({"t_s", "x_m", "y_m"}, {{0, 1, 2}, {0, 1, 2}, {0, 1}});
  });
  EXPECT_EQ(msg,
            "quell::io::format_csv: column 2 ('y_m') has 2 values but column 0 ('t_s') has 3; "
            "all columns must have the same length");
}

TEST(FormatCsv, RejectsBadHeadersAndValues) {
  EXPECT_EQ(invalid_message([] {
              quell::io::format_csv({"t_s"}, {{0}, {1}});
            }),
            "quell::io::format_csv: headers.size() = 1 must equal columns.size() = 2");
  EXPECT_EQ(invalid_message([] { quell::io::format_csv({}, {}); }),
            "quell::io::format_csv: columns.size() = 0 must be >= 1");
  EXPECT_EQ(invalid_message([] { quell::io::format_csv({"a,b"}, {{0}}); }),
            "quell::io::format_csv: headers[0] = 'a,b' must not contain ',', '\"', CR or LF");
  EXPECT_EQ(invalid_message([] { quell::io::format_csv({""}, {{0}}); }),
            "quell::io::format_csv: headers[0] is empty; name it with its unit");
  EXPECT_EQ(invalid_message([] {
              quell::io::format_csv({"t_s", "x_m"}, {{0, 1}, {0, NAN}});
            }),
            "quell::io::format_csv: column 1 ('x_m') row 1 = nan must be finite");
}

TEST(WriteCsv, WritesTheFormattedTableAndNothingOnBadInput) {
  const auto dir = std::filesystem::temp_directory_path() / "quell-io-test-write-csv";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = dir / "table.csv";
  quell::io::write_csv(path, {"t_s", "x_m"}, {{0, 0.5}, {1, 2}});
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "t_s,x_m\n0,1\n0.5,2\n");
  EXPECT_THROW(quell::io::write_csv(dir / "bad.csv", {"t_s", "x_m"}, {{0, 0.5}, {1}}),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
