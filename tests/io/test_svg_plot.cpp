#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "quell/io/svg_plot.hpp"
#include "quell_test/message.hpp"

namespace {

using quell::io::PlotOptions;
using quell::io::render_svg_plot;
using quell::io::Series;

// ---------------------------------------------------------------------------------------------
// A minimal XML 1.0 well-formedness checker: one root, balanced and matching tags, quoted and
// unique attributes, no raw '<' in values, every '&' a known entity. It keeps every element
// with its decoded attributes and text so tests can look inside.

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;  // decoded character data directly inside the element
  std::vector<std::string> ancestors;
  std::map<std::string, std::string> parent_attrs;
};

struct Document {
  std::string error;  // empty when well-formed
  std::vector<Element> elements;
};

bool is_name_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':';
}
bool is_name_char(char c) {
  return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
}

Document parse_xml(const std::string& s) {
  Document doc;
  std::size_t i = 0;
  std::vector<std::size_t> stack;  // indices into doc.elements
  bool root_seen = false;
  const auto fail = [&](const std::string& why) {
    doc.error = why + " at offset " + std::to_string(i);
    return doc;
  };
  const auto skip_ws = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  const auto read_name = [&]() -> std::string {
    const std::size_t b = i;
    if (i >= s.size() || !is_name_start(s[i])) return "";
    while (i < s.size() && is_name_char(s[i])) ++i;
    return s.substr(b, i - b);
  };
  // Decodes s[b, e); false on a bad entity or a raw '<'.
  const auto decode = [&](std::size_t b, std::size_t e, std::string& out) {
    for (std::size_t k = b; k < e; ++k) {
      if (s[k] == '<') return false;
      if (s[k] != '&') {
        out += s[k];
        continue;
      }
      const std::size_t semi = s.find(';', k);
      if (semi == std::string::npos || semi >= e) return false;
      const std::string ent = s.substr(k + 1, semi - k - 1);
      static const std::map<std::string, char> kNamed = {
          {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
      if (auto it = kNamed.find(ent); it != kNamed.end()) {
        out += it->second;
      } else if (ent.size() > 1 && ent[0] == '#') {
        const bool hex = ent[1] == 'x';
        const std::string digits = ent.substr(hex ? 2 : 1);
        if (digits.empty() || digits.find_first_not_of(hex ? "0123456789abcdefABCDEF"
                                                           : "0123456789") != std::string::npos)
          return false;
        // ASCII references decoded (the renderer writes &#39;), others accepted as '?'.
        const long v = std::stol(digits, nullptr, hex ? 16 : 10);
        out += v > 0 && v < 128 ? static_cast<char>(v) : '?';
      } else {
        return false;
      }
      k = semi;
    }
    return true;
  };

  if (s.compare(0, 5, "<?xml") == 0) {
    const std::size_t e = s.find("?>");
    if (e == std::string::npos) return fail("unterminated XML declaration");
    i = e + 2;
  }
  while (i < s.size()) {
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t e = s.find("-->", i + 4);
      if (e == std::string::npos) return fail("unterminated comment");
      i = e + 3;
    } else if (s.compare(i, 2, "</") == 0) {
      i += 2;
      const std::string name = read_name();
      skip_ws();
      if (i >= s.size() || s[i] != '>') return fail("bad end tag");
      ++i;
      if (stack.empty() || doc.elements[stack.back()].name != name)
        return fail("end tag </" + name + "> does not match");
      stack.pop_back();
    } else if (s[i] == '<') {
      ++i;
      Element el;
      el.name = read_name();
      if (el.name.empty()) return fail("bad start tag");
      if (stack.empty() && root_seen) return fail("second root element");
      root_seen = true;
      for (std::size_t k : stack) el.ancestors.push_back(doc.elements[k].name);
      if (!stack.empty()) el.parent_attrs = doc.elements[stack.back()].attrs;
      bool self_closing = false;
      while (true) {
        const std::size_t before = i;
        skip_ws();
        if (i >= s.size()) return fail("unterminated start tag");
        if (s.compare(i, 2, "/>") == 0) {
          i += 2;
          self_closing = true;
          break;
        }
        if (s[i] == '>') {
          ++i;
          break;
        }
        if (i == before) return fail("attributes must be separated by white space");
        const std::string an = read_name();
        if (an.empty()) return fail("bad attribute name");
        skip_ws();
        if (i >= s.size() || s[i] != '=') return fail("attribute without '='");
        ++i;
        skip_ws();
        if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) return fail("unquoted attribute");
        const char q = s[i++];
        const std::size_t e = s.find(q, i);
        if (e == std::string::npos) return fail("unterminated attribute value");
        std::string value;
        if (!decode(i, e, value)) return fail("bad character data in attribute " + an);
        if (!el.attrs.emplace(an, value).second) return fail("duplicate attribute " + an);
        i = e + 1;
      }
      doc.elements.push_back(std::move(el));
      if (!self_closing) stack.push_back(doc.elements.size() - 1);
    } else {
      const std::size_t e = std::min(s.find('<', i), s.size());
      std::string text;
      if (!decode(i, e, text)) return fail("bad character data");
      if (stack.empty()) {
        if (text.find_first_not_of(" \t\r\n") != std::string::npos)
          return fail("text outside the root element");
      } else {
        doc.elements[stack.back()].text += text;
      }
      i = e;
    }
  }
  if (!stack.empty()) return fail("unclosed element <" + doc.elements[stack.back()].name + ">");
  if (!root_seen) return fail("no root element");
  return doc;
}

Document parse_ok(const std::string& svg) {
  Document doc = parse_xml(svg);
  EXPECT_EQ(doc.error, "") << svg.substr(0, 2000);
  return doc;
}

std::vector<const Element*> with_class(const Document& doc, const std::string& cls) {
  std::vector<const Element*> out;
  for (const Element& e : doc.elements) {
    auto it = e.attrs.find("class");
    if (it != e.attrs.end() && it->second == cls) out.push_back(&e);
  }
  return out;
}

std::vector<double> numbers_of(const std::vector<const Element*>& texts) {
  std::vector<double> v;
  for (const Element* e : texts) v.push_back(std::stod(e->text));
  return v;
}

struct Px {
  double x, y;
};

/// Polylines of the series with data-index `index`, as lists of points.
std::vector<std::vector<Px>> polylines_of(const Document& doc, int index) {
  std::vector<std::vector<Px>> out;
  for (const Element& e : doc.elements) {
    if (e.name != "polyline") continue;
    auto it = e.parent_attrs.find("data-index");
    if (it == e.parent_attrs.end() || it->second != std::to_string(index)) continue;
    std::vector<Px> pts;
    std::istringstream in(e.attrs.at("points"));
    std::string pair;
    while (in >> pair) {
      const auto comma = pair.find(',');
      pts.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
    }
    out.push_back(std::move(pts));
  }
  return out;
}

struct Extent {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  std::size_t points = 0;
};

Extent extent_of(const std::vector<std::vector<Px>>& lines) {
  Extent e;
  for (const auto& line : lines)
    for (const Px& p : line) {
      e.x0 = std::min(e.x0, p.x);
      e.x1 = std::max(e.x1, p.x);
      e.y0 = std::min(e.y0, p.y);
      e.y1 = std::max(e.y1, p.y);
      ++e.points;
    }
  return e;
}

struct Rect {
  double x, y, w, h;
};
Rect rect_of(const Element& e) {
  return {std::stod(e.attrs.at("x")), std::stod(e.attrs.at("y")), std::stod(e.attrs.at("width")),
          std::stod(e.attrs.at("height"))};
}

/// True if step is 1, 2 or 5 times a power of ten.
bool is_nice_step(double step) {
  const double e = std::floor(std::log10(step) + 1e-9);
  const double m = step / std::pow(10.0, e);
  return std::abs(m - 1.0) < 1e-6 || std::abs(m - 2.0) < 1e-6 || std::abs(m - 5.0) < 1e-6;
}

/// Ticks equally spaced by a nice step, covering [lo, hi].
void expect_nice_ticks_covering(const std::vector<double>& ticks, double lo, double hi,
                                const std::string& what) {
  ASSERT_GE(ticks.size(), 2u) << what;
  const double step = ticks[1] - ticks[0];
  EXPECT_TRUE(is_nice_step(step)) << what << ": step " << step;
  for (std::size_t k = 1; k < ticks.size(); ++k)
    EXPECT_NEAR(ticks[k] - ticks[k - 1], step, 1e-9 * std::abs(step) + 1e-12) << what;
  EXPECT_LE(ticks.front(), lo) << what;
  EXPECT_GE(ticks.back(), hi) << what;
  EXPECT_LE(ticks.size(), 11u) << what;
}

std::string invalid_message(const std::vector<Series>& series, const PlotOptions& o) {
  return quell_test::message_of([&] { render_svg_plot(series, o); }, "<no invalid_argument>");
}

Series line(std::string label, std::vector<double> x, std::vector<double> y) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

Series circle(std::string label, std::size_t n, double r = 1.0) {
  Series s;
  s.label = std::move(label);
  for (std::size_t k = 0; k <= n; ++k) {
    const double a = 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(n);
    s.x.push_back(r * std::cos(a));
    s.y.push_back(r * std::sin(a));
  }
  return s;
}

// ---------------------------------------------------------------------------------------------

TEST(SvgPlot, IsWellFormedStandaloneSvgWithTitleLabelsAndLegend) {
  PlotOptions o;
  o.title = "Step response";
  o.x_label = "t_s";
  o.y_label = "x_m";
  const std::string svg = render_svg_plot({line("commanded", {0, 1, 2, 3}, {0, 1, 1, 1}),
                                           line("measured", {0, 1, 2, 3}, {0, 1.2, 0.9, 1})},
                                          o);
  const Document doc = parse_ok(svg);
  ASSERT_FALSE(doc.elements.empty());
  const Element& root = doc.elements.front();
  EXPECT_EQ(root.name, "svg");
  EXPECT_EQ(root.attrs.at("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(root.attrs.at("viewBox"), "0 0 640 480");
  EXPECT_EQ(root.attrs.at("width"), "640");
  EXPECT_EQ(root.attrs.at("height"), "480");
  ASSERT_EQ(with_class(doc, "title").size(), 1u);
  EXPECT_EQ(with_class(doc, "title")[0]->text, "Step response");
  EXPECT_EQ(with_class(doc, "xlabel")[0]->text, "t_s");
  EXPECT_EQ(with_class(doc, "ylabel")[0]->text, "x_m");
  std::set<std::string> legend_texts;
  for (const Element& e : doc.elements)
    if (e.name == "text" &&
        std::find(e.ancestors.begin(), e.ancestors.end(), "g") != e.ancestors.end() &&
        e.parent_attrs.count("class") && e.parent_attrs.at("class") == "legend")
      legend_texts.insert(e.text);
  EXPECT_EQ(legend_texts, (std::set<std::string>{"commanded", "measured"}));
  // A clip path exists and the data group uses it.
  const auto data = with_class(doc, "data");
  ASSERT_EQ(data.size(), 1u);
  const std::string clip_ref = data[0]->attrs.at("clip-path");
  const std::string clip_id = clip_ref.substr(5, clip_ref.size() - 6);  // url(#...)
  EXPECT_TRUE(std::any_of(doc.elements.begin(), doc.elements.end(), [&](const Element& e) {
    return e.name == "clipPath" && e.attrs.count("id") && e.attrs.at("id") == clip_id;
  }));
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  // Deterministic output.
  EXPECT_EQ(svg, render_svg_plot({line("commanded", {0, 1, 2, 3}, {0, 1, 1, 1}),
                                  line("measured", {0, 1, 2, 3}, {0, 1.2, 0.9, 1})},
                                 o));
}

TEST(SvgPlot, TickLabelsAreNiceNumbersCoveringTheData) {
  const Document doc =
      parse_ok(render_svg_plot({line("a", {0.3, 2.0, 7.7}, {-1.3, 2.2, 0.4})}, PlotOptions{}));
  expect_nice_ticks_covering(numbers_of(with_class(doc, "xtick")), 0.3, 7.7, "x");
  expect_nice_ticks_covering(numbers_of(with_class(doc, "ytick")), -1.3, 2.2, "y");
}

TEST(SvgPlot, TicksAreNiceCoverRandomRangesAndDoNotOverlap) {
  const unsigned seed = 20240607;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> log_span(-1.5, 3.5), unit(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const double span = std::pow(10.0, log_span(rng));
    const double x0 = unit(rng) * span, x1 = x0 + span * (0.05 + std::abs(unit(rng)));
    const double y0 = unit(rng) * span, y1 = y0 + span * (0.05 + std::abs(unit(rng)));
    PlotOptions o;
    o.width_px = 200 + static_cast<int>(600 * std::abs(unit(rng)));
    o.height_px = 150 + static_cast<int>(500 * std::abs(unit(rng)));
    o.equal_aspect = trial % 3 == 0;
    const std::string what = "seed " + std::to_string(seed) + " trial " + std::to_string(trial);
    const Document doc = parse_ok(render_svg_plot({line("a", {x0, x1}, {y0, y1})}, o));
    const auto xt = with_class(doc, "xtick");
    const auto yt = with_class(doc, "ytick");
    const std::string xl =
        with_class(doc, "xlabel").empty() ? "" : with_class(doc, "xlabel")[0]->text;
    const std::string yl =
        with_class(doc, "ylabel").empty() ? "" : with_class(doc, "ylabel")[0]->text;
    // With a shared power of ten the labels are scaled; undo it before comparing.
    const auto scale_of = [](const std::string& label) {
      const auto p = label.find("\u00D710");
      if (p == std::string::npos) return 1.0;
      std::string rest = label.substr(p + 3);
      const bool negative = rest.rfind("\u207B", 0) == 0;
      if (negative) rest = rest.substr(3);
      static const std::vector<std::string> kDigits = {"\u2070", "\u00B9", "\u00B2", "\u00B3",
                                                       "\u2074", "\u2075", "\u2076", "\u2077",
                                                       "\u2078", "\u2079"};
      int e = 0;
      while (!rest.empty()) {
        bool matched = false;
        for (int d = 0; d < 10; ++d)
          if (rest.rfind(kDigits[d], 0) == 0) {
            e = 10 * e + d;
            rest = rest.substr(kDigits[d].size());
            matched = true;
            break;
          }
        if (!matched) break;
      }
      return std::pow(10.0, negative ? -e : e);
    };
    std::vector<double> xv = numbers_of(xt), yv = numbers_of(yt);
    for (double& v : xv) v *= scale_of(xl);
    for (double& v : yv) v *= scale_of(yl);
    if (!o.equal_aspect) {
      const double tol = 1e-9 * span;
      expect_nice_ticks_covering(xv, x0 + tol, x1 - tol, what + " x");
      expect_nice_ticks_covering(yv, y0 + tol, y1 - tol, what + " y");
    } else {
      ASSERT_GE(xv.size(), 2u) << what;
      ASSERT_GE(yv.size(), 2u) << what;
      EXPECT_TRUE(is_nice_step(xv[1] - xv[0])) << what;
      EXPECT_NEAR(xv[1] - xv[0], yv[1] - yv[0], 1e-9 * span) << what << ": one step on both axes";
    }
    // Neighbouring x labels do not overlap (estimated width 0.65 em per character).
    for (std::size_t k = 1; k < xt.size(); ++k) {
      const double gap = std::stod(xt[k]->attrs.at("x")) - std::stod(xt[k - 1]->attrs.at("x"));
      const double half_widths =
          0.5 * 0.65 * 12.0 * static_cast<double>(xt[k]->text.size() + xt[k - 1]->text.size());
      EXPECT_GT(gap, half_widths + 4.0) << what;
    }
    // Neighbouring y labels are at least a line apart.
    for (std::size_t k = 1; k < yt.size(); ++k)
      EXPECT_GT(std::abs(std::stod(yt[k]->attrs.at("y")) - std::stod(yt[k - 1]->attrs.at("y"))),
                16.0)
          << what;
  }
}

TEST(SvgPlot, TinyValuesShareAPowerOfTenInTheAxisLabel) {
  PlotOptions o;
  o.y_label = "error_m";
  const Document doc = parse_ok(render_svg_plot({line("e", {0, 1, 2}, {0, 3e-6, 1.5e-6})}, o));
  EXPECT_EQ(with_class(doc, "ylabel")[0]->text, "error_m  [\u00D710\u207B\u2076]");
  expect_nice_ticks_covering(numbers_of(with_class(doc, "ytick")), 0.0, 3.0, "scaled y");
}

TEST(SvgPlot, EqualAspectGivesEqualPixelsPerUnit) {
  PlotOptions o;
  o.equal_aspect = true;
  o.width_px = 720;
  o.height_px = 400;
  const Document doc = parse_ok(render_svg_plot({circle("unit circle", 2000)}, o));
  const Extent e = extent_of(polylines_of(doc, 0));
  EXPECT_NEAR(e.x1 - e.x0, e.y1 - e.y0, 1.0);
  EXPECT_GT(e.y1 - e.y0, 200.0);  // the circle fills the height
  // Tick spacing in pixels is the same on both axes (same step, same scale).
  const auto xt = with_class(doc, "xtick");
  const auto yt = with_class(doc, "ytick");
  ASSERT_GE(xt.size(), 2u);
  ASSERT_GE(yt.size(), 2u);
  EXPECT_NEAR(std::stod(xt[1]->attrs.at("x")) - std::stod(xt[0]->attrs.at("x")),
              std::stod(yt[0]->attrs.at("y")) - std::stod(yt[1]->attrs.at("y")), 0.02);

  // Tall image too, and without equal_aspect the circle is stretched.
  o.width_px = 300;
  o.height_px = 700;
  const Extent tall = extent_of(polylines_of(parse_ok(render_svg_plot({circle("c", 2000)}, o)), 0));
  EXPECT_NEAR(tall.x1 - tall.x0, tall.y1 - tall.y0, 1.0);
  o.equal_aspect = false;
  const Extent free = extent_of(polylines_of(parse_ok(render_svg_plot({circle("c", 2000)}, o)), 0));
  EXPECT_GT(std::abs((free.x1 - free.x0) - (free.y1 - free.y0)), 100.0);
}

TEST(SvgPlot, NonFinitePointsSplitThePolyline) {
  const double nan = std::nan("");
  Series s = line("gappy", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 1, 0, 1, 0, nan, 0, 1, INFINITY, 1});
  s.x[2] = 2.0;
  const std::string svg = render_svg_plot({s}, PlotOptions{});
  const Document doc = parse_ok(svg);
  const auto lines = polylines_of(doc, 0);
  ASSERT_EQ(lines.size(), 2u);  // [0..4] and [6, 7]; point 9 stands alone
  EXPECT_EQ(lines[0].size(), 5u);
  EXPECT_EQ(lines[1].size(), 2u);
  EXPECT_EQ(with_class(doc, "dots").size(), 1u);  // the isolated point is a dot, not lost
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(SvgPlot, DecimationKeepsLongSeriesSmallAndTheirExtremes) {
  for (double periods : {1.0, 10.0}) {
    const std::size_t n = 100000;
    Series big, small;
    for (std::size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(n - 1);
      big.x.push_back(t);
      big.y.push_back(std::sin(2.0 * M_PI * periods * t));
    }
    // A reference drawn from the exact extremes only: same axes, so same pixel map.
    small.x = {0.0, 0.25 / periods, 0.75 / periods, 1.0};
    small.y = {0.0, 1.0, -1.0, big.y.back()};
    const std::string svg = render_svg_plot({big, small}, PlotOptions{});
    const Document doc = parse_ok(svg);
    const Extent e = extent_of(polylines_of(doc, 0));
    const Extent ref = extent_of(polylines_of(doc, 1));
    EXPECT_LT(e.points, 3000u) << periods << " periods";
    EXPECT_LT(svg.size(), 80000u) << periods << " periods";
    EXPECT_NEAR(e.y0, ref.y0, 0.02);
    EXPECT_NEAR(e.y1, ref.y1, 0.02);
    EXPECT_NEAR(e.x0, ref.x0, 0.02);
    EXPECT_NEAR(e.x1, ref.x1, 0.02);
  }
}

TEST(SvgPlot, LabelsAndTitleAreEscaped) {
  PlotOptions o;
  o.title = "x < y & \"z\"";
  o.x_label = "t_s <raw>";
  const std::string svg = render_svg_plot({line("a<b & c", {0, 1}, {0, 1})}, o);
  const Document doc = parse_ok(svg);
  EXPECT_NE(svg.find("a&lt;b &amp; c"), std::string::npos);
  EXPECT_NE(svg.find("x &lt; y &amp; &quot;z&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  EXPECT_EQ(svg.find("<raw>"), std::string::npos);
  EXPECT_EQ(with_class(doc, "title")[0]->text, "x < y & \"z\"");
  EXPECT_EQ(with_class(doc, "xlabel")[0]->text, "t_s <raw>");
  // Apostrophes are escaped and control characters (forbidden in XML 1.0) become spaces.
  PlotOptions odd;
  odd.title =
      "it's\x01"
      "done";
  const std::string svg2 = render_svg_plot({line("a", {0, 1}, {0, 1})}, odd);
  EXPECT_NE(svg2.find("it&#39;s done"), std::string::npos);
  EXPECT_EQ(with_class(parse_ok(svg2), "title")[0]->text, "it's done");
  // An odd colour cannot break out of its attribute either.
  Series s = line("c", {0, 1}, {1, 0});
  s.color = "red\" onload=\"x";
  EXPECT_EQ(parse_xml(render_svg_plot({s}, o)).error, "");
}

TEST(SvgPlot, LegendAvoidsTheData) {
  // A curve that crowds the top right corner: the legend moves elsewhere.
  Series s = line("rising", {}, {});
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 100.0;
    s.x.push_back(t);
    s.y.push_back(t * t * t * t);
  }
  const Document doc = parse_ok(render_svg_plot({s}, PlotOptions{}));
  const auto legend = with_class(doc, "legend");
  ASSERT_EQ(legend.size(), 1u);
  const Rect frame = rect_of(*with_class(doc, "frame")[0]);
  const Element* box = nullptr;
  for (const Element& e : doc.elements)
    if (e.name == "rect" && e.parent_attrs.count("class") && e.parent_attrs.at("class") == "legend")
      box = &e;
  ASSERT_NE(box, nullptr);
  const Rect b = rect_of(*box);
  EXPECT_LT(b.x + b.w / 2, frame.x + frame.w / 2) << "legend should be on the left";
  EXPECT_LT(b.y + b.h / 2, frame.y + frame.h / 2) << "legend should be at the top";
  // No labels, or legend off: no legend.
  PlotOptions off;
  off.legend = false;
  EXPECT_TRUE(with_class(parse_ok(render_svg_plot({s}, off)), "legend").empty());
  s.label.clear();
  EXPECT_TRUE(with_class(parse_ok(render_svg_plot({s}, PlotOptions{})), "legend").empty());
}

TEST(SvgPlot, ReferenceLinesAreDashedAndInRange) {
  PlotOptions o;
  o.y_reference_lines = {0.05, 1.5};
  const Document doc = parse_ok(render_svg_plot({line("s", {0, 1, 2}, {1, 0.2, 0.01})}, o));
  std::vector<const Element*> lines;
  for (const Element& e : doc.elements)
    if (e.name == "line" && e.parent_attrs.count("class") &&
        e.parent_attrs.at("class") == "reference")
      lines.push_back(&e);
  ASSERT_EQ(lines.size(), 2u);  // 1.5 widened the y range so both are visible
  EXPECT_TRUE(lines[0]->attrs.count("stroke-dasharray"));
  expect_nice_ticks_covering(numbers_of(with_class(doc, "ytick")), 0.01, 1.5, "y");
}

TEST(SvgPlot, GivenLimitsAreKeptAndDataOutsideIsCut) {
  PlotOptions o;
  o.x_min = 2.0;
  o.x_max = 4.0;
  Series s;
  for (int k = 0; k <= 1000; ++k) {
    s.x.push_back(k / 100.0);         // 0 .. 10
    s.y.push_back(k < 500 ? 1 : 50);  // the jump lies outside the window
  }
  const Document doc = parse_ok(render_svg_plot({s}, o));
  const auto xv = numbers_of(with_class(doc, "xtick"));
  ASSERT_GE(xv.size(), 2u);
  EXPECT_DOUBLE_EQ(xv.front(), 2.0);
  EXPECT_DOUBLE_EQ(xv.back(), 4.0);
  // y autoscales to the points inside the x window only: y == 1 there.
  const auto yv = numbers_of(with_class(doc, "ytick"));
  EXPECT_LT(yv.back(), 2.0);
  const Rect frame = rect_of(*with_class(doc, "frame")[0]);
  const Extent e = extent_of(polylines_of(doc, 0));
  // Geometry is cut 12 px plus the ink reach (1.5 px here) outside the frame.
  EXPECT_GE(e.x0, frame.x - 13.51);
  EXPECT_LE(e.x1, frame.x + frame.w + 13.51);
  // The 201 samples in [2, 4] and the few within the 12 px cut margin; the other ~780 are gone.
  EXPECT_LT(e.points, 230u);
}

TEST(SvgPlot, NarrowGivenRangesStillGetTicksInside) {
  PlotOptions o;
  o.x_min = 0.1003;
  o.x_max = 0.1031;
  o.y_min = -7.0;
  o.y_max = -6.9;
  o.width_px = 160;
  o.height_px = 120;
  const Document doc = parse_ok(render_svg_plot({line("a", {0, 1}, {-10, 0})}, o));
  for (const char* cls : {"xtick", "ytick"}) {
    const auto v = numbers_of(with_class(doc, cls));
    ASSERT_FALSE(v.empty()) << cls;
    const double lo = cls[0] == 'x' ? *o.x_min : *o.y_min, hi = cls[0] == 'x' ? *o.x_max : *o.y_max;
    for (double t : v) {
      EXPECT_GE(t, lo - 1e-12) << cls;
      EXPECT_LE(t, hi + 1e-12) << cls;
    }
  }
  o.x_max = 0.1003 * (1 + 1e-15);
  EXPECT_NE(invalid_message({line("a", {0, 1}, {-10, 0})}, o).find("cannot be resolved"),
            std::string::npos);
}

TEST(SvgPlot, AutomaticColoursAreDistinct) {
  std::vector<Series> many;
  for (int i = 0; i < 7; ++i) many.push_back(line(std::to_string(i), {0, 1}, {0, 1.0 * i}));
  many[3].color = "#123456";
  const Document doc = parse_ok(render_svg_plot(many, PlotOptions{}));
  std::set<std::string> colours;
  for (const auto* g : with_class(doc, "series")) colours.insert(g->attrs.at("stroke"));
  EXPECT_EQ(colours.size(), 7u);
  EXPECT_EQ(colours.count("#123456"), 1u);
}

TEST(SvgPlot, RejectsBadInputWithClearMessages) {
  const std::string w = "quell::io::render_svg_plot: ";
  PlotOptions o;
  EXPECT_EQ(invalid_message({line("a", {0, 1, 2}, {0, 1})}, o),
            w + "series[0] 'a': x.size() = 3 and y.size() = 2 must be equal");
  EXPECT_EQ(invalid_message({}, o),
            w + "no point with finite x and y in 0 series; there is nothing to plot");
  EXPECT_EQ(invalid_message({line("a", {0, NAN}, {NAN, 1})}, o),
            w + "no point with finite x and y in 1 series; there is nothing to plot");
  Series thin = line("", {0, 1}, {0, 1});
  thin.width_px = 0.0;
  EXPECT_EQ(invalid_message({thin}, o), w + "series[0]: width_px = 0 px must be finite and > 0");
  o.width_px = 99;
  EXPECT_EQ(invalid_message({line("a", {0}, {0})}, o),
            w + "options.width_px = 99 px must be >= 100");
  o = PlotOptions{};
  o.height_px = 0;
  EXPECT_EQ(invalid_message({line("a", {0}, {0})}, o),
            w + "options.height_px = 0 px must be >= 100");
  o = PlotOptions{};
  o.x_min = 3.0;
  o.x_max = 3.0;
  EXPECT_EQ(invalid_message({line("a", {0}, {0})}, o),
            w + "options.x_min = 3 must be < options.x_max = 3");
  o = PlotOptions{};
  o.y_max = INFINITY;
  EXPECT_EQ(invalid_message({line("a", {0}, {0})}, o), w + "options.y_max = inf must be finite");
  o = PlotOptions{};
  o.x_min = 5.0;
  EXPECT_EQ(invalid_message({line("a", {0, 2}, {0, 1})}, o),
            w + "options.x_min = 5 is above all data (largest x = 2); give options.x_max as well");
  o = PlotOptions{};
  o.y_reference_lines = {0.05, NAN};
  EXPECT_EQ(invalid_message({line("a", {0}, {0})}, o),
            w + "options.y_reference_lines[1] = nan must be finite");
}

TEST(SvgPlot, ConstantAndSinglePointDataStillGetAnAxis) {
  const Document one = parse_ok(render_svg_plot({line("p", {2.0}, {3.0})}, PlotOptions{}));
  expect_nice_ticks_covering(numbers_of(with_class(one, "xtick")), 2.0, 2.0, "x");
  expect_nice_ticks_covering(numbers_of(with_class(one, "ytick")), 3.0, 3.0, "y");
  EXPECT_EQ(with_class(one, "dots").size(), 1u);
  const Document flat = parse_ok(render_svg_plot({line("z", {0, 1}, {0, 0})}, PlotOptions{}));
  expect_nice_ticks_covering(numbers_of(with_class(flat, "ytick")), 0.0, 0.0, "y");
}

TEST(WriteSvgPlot, WritesTheRenderedDocument) {
  const auto path = std::filesystem::temp_directory_path() / "quell-io-test-plot.svg";
  std::filesystem::remove(path);
  const std::vector<Series> s = {line("a", {0, 1}, {0, 1})};
  quell::io::write_svg_plot(path, s, PlotOptions{});
  EXPECT_EQ(std::filesystem::file_size(path), render_svg_plot(s, PlotOptions{}).size());
  std::filesystem::remove(path);
}

}  // namespace
