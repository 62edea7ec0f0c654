#pragma once
/// A self-contained HTML page for engineering reports: headings, paragraphs, inline SVG plots
/// and tables, each plot and table addressable by id (so a browser test can find them), no
/// scripts, no external resources. Output is deterministic.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace quell::io {

/// XML/HTML-escapes text for element content and attribute values (& < > " '); control
/// characters become spaces. The SVG plots use it too.
std::string escape_html(std::string_view text);

class HtmlPage {
 public:
  explicit HtmlPage(std::string title);

  void heading(std::string_view text, int level = 2);
  /// A paragraph of plain text (escaped).
  void paragraph(std::string_view text);
  /// A bulleted list of plain-text items.
  void list(const std::vector<std::string>& items);
  /// An inline SVG plot (the document from render_svg_plot; its XML declaration is dropped)
  /// in a <figure id="id"> with a caption and links to the data files behind it. Throws
  /// std::invalid_argument for an empty or repeated id or an svg without an <svg element.
  void figure(std::string_view id, std::string_view svg, std::string_view caption,
              const std::vector<std::string>& data_files = {});
  /// A <table id="id"> with a caption, a header row and rows of plain-text cells. Throws
  /// std::invalid_argument for an empty or repeated id or a row whose width differs.
  void table(std::string_view id, std::string_view caption, const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows);

  /// Ids of every figure and table, in order.
  [[nodiscard]] const std::vector<std::string>& figure_ids() const { return figures_; }
  [[nodiscard]] const std::vector<std::string>& table_ids() const { return tables_; }
  /// The whole document.
  [[nodiscard]] std::string render() const;

 private:
  void claim(std::string_view id);
  std::string title_;
  std::string body_;
  std::vector<std::string> figures_, tables_, ids_;
};

}  // namespace quell::io
