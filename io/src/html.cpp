#include "quell/io/html.hpp"

#include <algorithm>

#include "quell/core/validate.hpp"

namespace quell::io {

std::string escape_html(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // XML 1.0 forbids control characters (and HTML parsers reject most): a space.
        out += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;
    }
  }
  return out;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

void HtmlPage::claim(std::string_view id) {
  constexpr const char* kWhere = "io::HtmlPage";
  if (id.empty()) fail_input(kWhere, "id is empty");
  if (std::find(ids_.begin(), ids_.end(), id) != ids_.end())
    fail_input(kWhere, "id = '" + std::string(id) + "' is used twice");
  ids_.emplace_back(id);
}

void HtmlPage::heading(std::string_view text, int level) {
  const std::string l = std::to_string(std::clamp(level, 1, 6));
  body_ += "<h" + l + ">" + escape_html(text) + "</h" + l + ">\n";
}

void HtmlPage::paragraph(std::string_view text) {
  body_ += "<p>" + escape_html(text) + "</p>\n";
}

void HtmlPage::list(const std::vector<std::string>& items) {
  body_ += "<ul>\n";
  for (const auto& i : items) body_ += "<li>" + escape_html(i) + "</li>\n";
  body_ += "</ul>\n";
}

void HtmlPage::figure(std::string_view id, std::string_view svg, std::string_view caption,
                      const std::vector<std::string>& data_files) {
  const std::size_t at = svg.find("<svg");
  if (at == std::string_view::npos)
    fail_input("io::HtmlPage::figure", "figure '" + std::string(id) + "' has no <svg element");
  claim(id);
  figures_.emplace_back(id);
  body_ += "<figure id=\"" + escape_html(id) + "\">\n";
  body_ += std::string(svg.substr(at));
  body_ += "<figcaption>" + escape_html(caption);
  if (!data_files.empty()) {
    body_ += " Data:";
    for (const auto& f : data_files)
      body_ += " <a href=\"" + escape_html(f) + "\">" + escape_html(f) + "</a>";
  }
  body_ += "</figcaption>\n</figure>\n";
}

void HtmlPage::table(std::string_view id, std::string_view caption,
                     const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  for (std::size_t r = 0; r < rows.size(); ++r)
    if (rows[r].size() != header.size())
      fail_input("io::HtmlPage::table", "table '" + std::string(id) + "' row " + std::to_string(r) +
                                            " has " + std::to_string(rows[r].size()) +
                                            " cells for " + std::to_string(header.size()) +
                                            " columns");
  claim(id);
  tables_.emplace_back(id);
  body_ += "<table id=\"" + escape_html(id) + "\">\n<caption>" + escape_html(caption) +
           "</caption>\n<thead><tr>";
  for (const auto& h : header) body_ += "<th>" + escape_html(h) + "</th>";
  body_ += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    body_ += "<tr>";
    for (const auto& c : row) body_ += "<td>" + escape_html(c) + "</td>";
    body_ += "</tr>\n";
  }
  body_ += "</tbody>\n</table>\n";
}

std::string HtmlPage::render() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         escape_html(title_) +
         "</title>\n<style>\n"
         "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em "
         "auto;padding:0 1em;color:#222}\n"
         "figure{display:inline-block;margin:0.5em;vertical-align:top}\n"
         "figcaption{font-size:0.85em;max-width:640px}\n"
         "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}\n"
         "th,td{border:1px solid #bbb;padding:0.2em 0.5em;text-align:right}\n"
         "caption{text-align:left;font-weight:bold;padding:0.3em 0}\n"
         "</style>\n</head>\n<body>\n<h1>" +
         escape_html(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

}  // namespace quell::io
