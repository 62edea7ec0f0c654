#include "quell/io/csv.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "quell/core/validate.hpp"
#include "quell/io/file.hpp"

namespace quell::io {
namespace {

constexpr std::string_view kWhere = "quell::io::format_csv";

std::string column_name(const std::vector<std::string>& headers, std::size_t c) {
  return "column " + std::to_string(c) + " ('" + headers[c] + "')";
}

void validate_table(const std::vector<std::string>& headers,
                    const std::vector<std::vector<double>>& columns) {
  if (headers.size() != columns.size())
    fail_input(kWhere, "headers.size() = " + std::to_string(headers.size()) +
                           " must equal columns.size() = " + std::to_string(columns.size()));
  require_count_at_least(kWhere, "columns.size()", columns.size(), 1);
  for (std::size_t c = 0; c < headers.size(); ++c) {
    if (headers[c].empty())
      fail_input(kWhere, "headers[" + std::to_string(c) + "] is empty; name it with its unit");
    if (headers[c].find_first_of(",\"\r\n") != std::string::npos)
      fail_input(kWhere, "headers[" + std::to_string(c) + "] = '" + headers[c] +
                             "' must not contain ',', '\"', CR or LF");
  }
  const std::size_t rows = columns[0].size();
  for (std::size_t c = 1; c < columns.size(); ++c)
    if (columns[c].size() != rows)
      fail_input(kWhere, column_name(headers, c) + " has " + std::to_string(columns[c].size()) +
                             " values but " + column_name(headers, 0) + " has " +
                             std::to_string(rows) + "; all columns must have the same length");
  for (std::size_t c = 0; c < columns.size(); ++c)
    for (std::size_t r = 0; r < rows; ++r)
      if (!std::isfinite(columns[c][r]))
        fail_input(kWhere, column_name(headers, c) + " row " + std::to_string(r) + " = " +
                               format_number(columns[c][r]) + " must be finite");
}

}  // namespace

std::string format_csv(const std::vector<std::string>& headers,
                       const std::vector<std::vector<double>>& columns) {
  validate_table(headers, columns);
  const std::size_t rows = columns[0].size();
  std::string out;
  // About 12 characters per number is typical for shortest round-trip doubles.
  out.reserve(16 * headers.size() + rows * columns.size() * 12);
  for (std::size_t c = 0; c < headers.size(); ++c) {
    if (c > 0) out += ',';
    out += headers[c];
  }
  out += '\n';
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c > 0) out += ',';
      out += format_number(columns[c][r]);
    }
    out += '\n';
  }
  return out;
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& headers,
               const std::vector<std::vector<double>>& columns) {
  write_file_atomic(path, format_csv(headers, columns));
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

std::size_t CsvTable::find(std::string_view name) const {
  for (std::size_t c = 0; c < headers.size(); ++c)
    if (headers[c] == name) return c;
  return headers.size();
}

CsvTable parse_csv(std::string_view text, std::string_view source) {
  const std::string where = "quell::io::parse_csv(" + std::string(source) + ")";
  CsvTable t;
  bool have_header = false;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    ++line_no;
    pos = end + 1;
    if (line.empty() || line.front() == '#') {
      if (end == text.size()) break;
      continue;
    }
    const auto fields = split_fields(line);
    if (!have_header) {
      for (std::size_t c = 0; c < fields.size(); ++c) {
        const std::string name(fields[c]);
        if (name.empty())
          fail_input(where, "line " + std::to_string(line_no) + ": header of column " +
                                std::to_string(c + 1) + " is empty; name every column");
        for (const auto& h : t.headers)
          if (h == name)
            fail_input(where, "line " + std::to_string(line_no) + ": column '" + name +
                                  "' appears twice in the header");
        t.headers.push_back(name);
      }
      t.columns.assign(t.headers.size(), {});
      have_header = true;
    } else {
      if (fields.size() != t.headers.size())
        fail_input(where, "line " + std::to_string(line_no) + " has " +
                              std::to_string(fields.size()) + " fields but the header has " +
                              std::to_string(t.headers.size()) + " columns");
      for (std::size_t c = 0; c < fields.size(); ++c)
        t.columns[c].push_back(parse_number(
            where, "line " + std::to_string(line_no) + " column '" + t.headers[c] + "'",
            fields[c]));
      t.lines.push_back(line_no);
    }
    if (end == text.size()) break;
  }
  if (!have_header) fail_input(where, "no header line (the file is empty or only comments)");
  return t;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_input("quell::io::read_csv", "cannot open '" + path.string() + "' for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_csv(os.str(), path.string());
}

std::string format_csv_text(const std::vector<std::string>& headers,
                            const std::vector<std::vector<std::string>>& rows) {
  constexpr const char* kWhere = "io::format_csv_text";
  auto cell = [](const std::string& c) {
    if (c.find_first_of(",\"\r\n") == std::string::npos) return c;
    std::string q = "\"";
    for (char ch : c) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  std::string out;
  for (std::size_t c = 0; c < headers.size(); ++c) {
    if (headers[c].empty()) fail_input(kWhere, "header " + std::to_string(c) + " is empty");
    if (c) out += ',';
    out += cell(headers[c]);
  }
  out += '\n';
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != headers.size())
      fail_input(kWhere, "row " + std::to_string(r) + " has " + std::to_string(rows[r].size()) +
                             " cells for " + std::to_string(headers.size()) + " headers");
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      if (c) out += ',';
      out += cell(rows[r][c]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace quell::io
