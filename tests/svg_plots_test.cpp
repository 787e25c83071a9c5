// Content of the SVG plots (signature histograms, PR curves, MDS scatter, distance heat
// map): well-formed XML, finite coordinates inside the page, one data mark per datum, and
// the titles, axis labels and legend entries, for ordinary and degenerate inputs.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "il/analysis/analysis_plots.h"
#include "il/analysis/signature_plot.h"
#include "il/analysis/svg_writer.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "landscape_test_util.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "svg_plots";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- A minimal XML reader: enough to check that our writers emit well-formed documents.

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  ///< character data directly inside, entities kept as written
  int parent = -1;   ///< index into Document::elements
  std::vector<int> children;
};

struct Document {
  std::vector<Element> elements;  ///< in document order; elements[0] is the root
  std::string error;              ///< empty when the document is well-formed

  /// Indices of the elements called `name` with an ancestor `<g class="group">` (any
  /// ancestor when group is empty).
  std::vector<int> find(const std::string& name, const std::string& group = "") const {
    std::vector<int> found;
    for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
      if (elements[i].name != name) continue;
      bool inGroup = group.empty();
      for (int p = elements[i].parent; p >= 0 && !inGroup; p = elements[p].parent) {
        const auto cls = elements[p].attributes.find("class");
        inGroup =
            elements[p].name == "g" && cls != elements[p].attributes.end() && cls->second == group;
      }
      if (inGroup) found.push_back(i);
    }
    return found;
  }
  std::size_t count(const std::string& name, const std::string& group = "") const {
    return find(name, group).size();
  }
  /// Concatenated text of every <text> element, one per line.
  std::string texts() const {
    std::string all;
    for (const Element& e : elements) {
      if (e.name == "text") all += e.text + "\n";
    }
    return all;
  }
};

bool isNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
         c == '.';
}

/// Character data and attribute values: no raw '<', every '&' starts a known entity, no
/// control character XML 1.0 forbids.
std::string checkCharacterData(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '<') return "raw '<' in '" + s + "'";
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return "control character in '" + s + "'";
    if (c == '&') {
      const std::size_t end = s.find(';', i);
      const std::string entity = end == std::string::npos ? "" : s.substr(i, end - i + 1);
      if (entity != "&lt;" && entity != "&gt;" && entity != "&amp;" && entity != "&quot;" &&
          entity != "&apos;") {
        return "bad entity in '" + s + "'";
      }
    }
  }
  return "";
}

Document parseXml(const std::string& xml) {
  Document doc;
  std::vector<int> open;  // the tag stack
  std::size_t i = 0;
  auto fail = [&](const std::string& why) {
    doc.error = why + " at byte " + std::to_string(i);
    return doc;
  };
  auto skipSpace = [&] {
    while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i]))) ++i;
  };
  auto readName = [&] {
    const std::size_t start = i;
    while (i < xml.size() && isNameChar(xml[i])) ++i;
    return xml.substr(start, i - start);
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      const std::size_t end = std::min(xml.find('<', i), xml.size());
      const std::string text = xml.substr(i, end - i);
      if (const std::string why = checkCharacterData(text); !why.empty()) return fail(why);
      if (open.empty() && text.find_first_not_of(" \t\r\n") != std::string::npos) {
        return fail("text outside the root element");
      }
      if (!open.empty()) doc.elements[open.back()].text += text;
      i = end;
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0 || xml.compare(i, 2, "<?") == 0) {
      const bool comment = xml[i + 1] == '!';
      const std::size_t end = xml.find(comment ? "-->" : "?>", i);
      if (end == std::string::npos) return fail("unterminated comment or declaration");
      i = end + (comment ? 3 : 2);
      continue;
    }
    if (xml.compare(i, 2, "</") == 0) {
      i += 2;
      const std::string name = readName();
      skipSpace();
      if (i >= xml.size() || xml[i] != '>') return fail("bad end tag </" + name);
      ++i;
      if (open.empty() || doc.elements[open.back()].name != name) {
        return fail("</" + name + "> closes " +
                    (open.empty() ? "nothing" : "<" + doc.elements[open.back()].name + ">"));
      }
      open.pop_back();
      continue;
    }
    ++i;  // '<'
    Element e;
    e.name = readName();
    if (e.name.empty()) return fail("empty tag name");
    if (open.empty() && !doc.elements.empty()) return fail("second root element <" + e.name);
    bool selfClosing = false;
    while (true) {
      skipSpace();
      if (i >= xml.size()) return fail("unterminated tag <" + e.name);
      if (xml[i] == '>') {
        ++i;
        break;
      }
      if (xml.compare(i, 2, "/>") == 0) {
        i += 2;
        selfClosing = true;
        break;
      }
      const std::string key = readName();
      if (key.empty()) return fail("bad attribute in <" + e.name);
      skipSpace();
      if (i >= xml.size() || xml[i] != '=') return fail("attribute " + key + " without value");
      ++i;
      skipSpace();
      if (i >= xml.size() || (xml[i] != '"' && xml[i] != '\'')) return fail("unquoted " + key);
      const char quote = xml[i++];
      const std::size_t end = xml.find(quote, i);
      if (end == std::string::npos) return fail("unterminated value of " + key);
      const std::string value = xml.substr(i, end - i);
      if (const std::string why = checkCharacterData(value); !why.empty()) return fail(why);
      if (!e.attributes.emplace(key, value).second) return fail("repeated attribute " + key);
      i = end + 1;
    }
    e.parent = open.empty() ? -1 : open.back();
    doc.elements.push_back(std::move(e));
    const int index = static_cast<int>(doc.elements.size()) - 1;
    if (doc.elements[index].parent >= 0)
      doc.elements[doc.elements[index].parent].children.push_back(index);
    if (!selfClosing) open.push_back(index);
  }
  if (!open.empty()) return fail("<" + doc.elements[open.back()].name + "> never closed");
  if (doc.elements.empty()) return fail("no element");
  return doc;
}

std::vector<double> numbersIn(const std::string& s) {
  std::vector<double> v;
  const char* p = s.c_str();
  while (*p) {
    char* end = nullptr;
    const double x = std::strtod(p, &end);
    if (end == p) {
      ++p;
    } else {
      v.push_back(x);
      p = end;
    }
  }
  return v;
}

/// Reads `path` and checks everything every plot must satisfy: one <svg> root with the SVG
/// namespace and a viewBox equal to its size; no NaN or infinity in any attribute; every
/// position, and every rectangle as a whole, inside the page.
Document readPlot(const std::filesystem::path& path) {
  const Document doc = parseXml(readFile(path));
  EXPECT_EQ(doc.error, "") << path;
  if (!doc.error.empty()) return doc;
  const Element& root = doc.elements[0];
  EXPECT_EQ(root.name, "svg");
  EXPECT_EQ(root.attributes.count("xmlns"), 1u);
  if (root.attributes.count("xmlns")) {
    EXPECT_EQ(root.attributes.at("xmlns"), "http://www.w3.org/2000/svg");
  }
  const double width =
      std::atof(root.attributes.count("width") ? root.attributes.at("width").c_str() : "0");
  const double height =
      std::atof(root.attributes.count("height") ? root.attributes.at("height").c_str() : "0");
  EXPECT_GT(width, 0.0);
  EXPECT_GT(height, 0.0);
  EXPECT_EQ(root.attributes.count("viewBox") ? numbersIn(root.attributes.at("viewBox"))
                                             : std::vector<double>{},
            (std::vector<double>{0, 0, width, height}));

  for (const Element& e : doc.elements) {
    for (const auto& [key, value] : e.attributes) {
      std::string lower = value;
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      EXPECT_EQ(lower.find("nan"), std::string::npos)
          << "<" << e.name << " " << key << "=" << value;
      EXPECT_EQ(lower.find("inf"), std::string::npos)
          << "<" << e.name << " " << key << "=" << value;
    }
    auto number = [&](const char* key) {
      const auto it = e.attributes.find(key);
      return it == e.attributes.end() || it->second.back() == '%' ? kNaN
                                                                  : std::atof(it->second.c_str());
    };
    auto inside = [&](double v, double limit, const char* what) {
      if (std::isnan(v)) return;  // attribute absent
      EXPECT_GE(v, 0.0) << "<" << e.name << "> " << what;
      EXPECT_LE(v, limit) << "<" << e.name << "> " << what;
    };
    for (const char* key : {"x", "x1", "x2", "cx"}) inside(number(key), width, key);
    for (const char* key : {"y", "y1", "y2", "cy"}) inside(number(key), height, key);
    if (e.name == "rect") {
      EXPECT_FALSE(number("width") < 0.0 || number("height") < 0.0) << "negative rect size";
      inside(number("x") + number("width"), width, "x + width");
      inside(number("y") + number("height"), height, "y + height");
    }
    if (e.name == "polyline") {
      const auto xy = numbersIn(e.attributes.at("points"));
      EXPECT_EQ(xy.size() % 2, 0u);
      for (std::size_t k = 0; k + 1 < xy.size(); k += 2) {
        inside(xy[k], width, "points x");
        inside(xy[k + 1], height, "points y");
      }
    }
  }
  return doc;
}

/// Number of points of the k-th polyline among `polylines`.
std::size_t pointCount(const Document& doc, int polyline) {
  return numbersIn(doc.elements[polyline].attributes.at("points")).size() / 2;
}

// ---- The XML reader itself must catch what it is there to catch.

TEST(SvgXmlReader, RejectsMalformedDocuments) {
  EXPECT_EQ(parseXml("<svg><g></g><rect x=\"1\"/></svg>").error, "");
  EXPECT_NE(parseXml("<svg><g></svg>").error, "");                 // unbalanced
  EXPECT_NE(parseXml("<svg></svg><svg></svg>").error, "");         // two roots
  EXPECT_NE(parseXml("<svg><text>a < b</text></svg>").error, "");  // raw '<'
  EXPECT_NE(parseXml("<svg><text>a & b</text></svg>").error, "");  // raw '&'
  EXPECT_NE(parseXml("<svg x=\"1\" x=\"2\"></svg>").error, "");    // repeated attribute
  EXPECT_NE(parseXml("<svg x=1></svg>").error, "");                // unquoted
  EXPECT_NE(parseXml("<svg><text>\x01</text></svg>").error, "");   // control character
  EXPECT_NE(parseXml("<svg>").error, "");                          // never closed
}

TEST(SvgWriter, EscapesMarkupAndControlCharacters) {
  EXPECT_EQ(detail::svgEscaped("a<b>&\"c\"\x01\td"), "a&lt;b&gt;&amp;&quot;c&quot;?\td");
  EXPECT_EQ(detail::svgHeatColour(0.0), "rgb(255,255,255)");
  EXPECT_EQ(detail::svgHeatColour(1.0), "rgb(25,75,155)");
  EXPECT_EQ(detail::svgHeatColour(7.0), detail::svgHeatColour(1.0));  // clamped, not past black
  EXPECT_EQ(detail::svgHeatColour(-1.0), detail::svgHeatColour(0.0));
  EXPECT_EQ(detail::svgHeatColour(kNaN), "rgb(190,190,190)");
}

// ---- Precision-recall curves (retrieval and prediction plots).

TEST(PrCurvesSvg, OneCurvePerInputWithItsPointsAndLegend) {
  const std::vector<PrCurve> curves = {
      {"chairs", {0.0, 0.5, 1.0}, {1.0, 0.8, 0.5}},
      {"cups & <mugs>", {0.0, 0.25, 0.5, 0.75, 1.0}, {1.0, kNaN, 0.6, 0.5, 0.4}},  // NaN skipped
      {"all", {0.0, 1.0}, {0.0, 1.0}},  // the corners of the plot
  };
  const auto path = kDir / "pr.svg";
  writePrCurvesSvg(path, curves, "retrieval: test");
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  ASSERT_EQ(doc.count("g", ""), 4u);  // three curves and the legend
  const auto lines = doc.find("polyline", "curve");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(pointCount(doc, lines[0]), 3u);
  EXPECT_EQ(pointCount(doc, lines[1]), 4u);
  EXPECT_EQ(pointCount(doc, lines[2]), 2u);
  EXPECT_EQ(doc.count("circle", "curve"), 9u);
  EXPECT_EQ(doc.count("rect", "legend"), 3u);
  const std::string texts = doc.texts();
  EXPECT_THAT(texts, HasSubstr("retrieval: test"));
  EXPECT_THAT(texts, HasSubstr("recall"));
  EXPECT_THAT(texts, HasSubstr("precision"));
  EXPECT_THAT(texts, HasSubstr("chairs"));
  EXPECT_THAT(texts, HasSubstr("cups &amp; &lt;mugs&gt;"));
  // Precision 1 at recall 0 is the top-left corner of the plot frame.
  const Element& first = doc.elements[doc.find("circle", "curve")[0]];
  EXPECT_EQ(first.attributes.at("cx"), "56.0");
  EXPECT_EQ(first.attributes.at("cy"), "40.0");
}

TEST(PrCurvesSvg, DegenerateCurvesGiveAValidPlot) {
  // No finite point at all, infinities, no values, no curves: each still a valid page.
  const std::vector<PrCurve> curves = {
      {"all NaN", {kNaN, kNaN}, {kNaN, kNaN}},
      {"inf", {0.0, kInf, 1.0}, {1.0, 0.5, -kInf}},
      {"empty", {}, {}},
      {"ragged", {0.0, 0.5, 1.0}, {1.0}},
  };
  const auto path = kDir / "pr_degenerate.svg";
  writePrCurvesSvg(path, curves, "degenerate");
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  EXPECT_EQ(doc.count("g", ""), 5u);
  const auto lines = doc.find("polyline", "curve");
  ASSERT_EQ(lines.size(), 2u);  // only "inf" and "ragged" have a finite point
  EXPECT_EQ(pointCount(doc, lines[0]), 1u);
  EXPECT_EQ(pointCount(doc, lines[1]), 1u);
  EXPECT_EQ(doc.count("rect", "legend"), 4u);  // every curve keeps its legend entry

  writePrCurvesSvg(kDir / "pr_none.svg", {}, "no curves");
  const Document none = readPlot(kDir / "pr_none.svg");
  EXPECT_EQ(none.count("polyline"), 0u);
  EXPECT_THAT(none.texts(), HasSubstr("no curves"));
}

TEST(PrCurvesSvg, LongLegendFitsOnThePage) {
  // 40 classes: more legend rows than the 420 px plot is tall.
  std::vector<PrCurve> curves;
  for (int c = 0; c < 40; ++c)
    curves.push_back({"class " + std::to_string(c), {0.0, 1.0}, {1.0, 0.5}});
  writePrCurvesSvg(kDir / "pr_many.svg", curves, "many classes");
  const Document doc = readPlot(kDir / "pr_many.svg");  // checks every legend rect is inside
  EXPECT_EQ(doc.count("polyline", "curve"), 40u);
  EXPECT_EQ(doc.count("text", "legend"), 40u);
}

// ---- MDS embedding scatter.

TEST(EmbeddingSvg, OneCirclePerPointAndOneLegendEntryPerClass) {
  Eigen::MatrixXd xy(5, 2);
  xy << 0, 0, 1, 0, 0, 1, -3, 2, 0.5, -4;
  const std::vector<std::string> names = {"a", "b", "c", "d", "e"};
  const std::vector<std::string> labels = {"chair", "cup", "chair", "", "cup"};
  const auto path = kDir / "embedding.svg";
  writeEmbeddingSvg(path, xy, names, labels, "MDS embedding: test");
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  EXPECT_EQ(doc.count("circle", "points"), 5u);
  EXPECT_EQ(doc.count("text", "points"), 5u);
  EXPECT_EQ(doc.count("circle", "legend"), 3u);  // "", chair, cup
  const std::string texts = doc.texts();
  EXPECT_THAT(texts, HasSubstr("MDS embedding: test"));
  EXPECT_THAT(texts, HasSubstr("(no label)"));
  EXPECT_THAT(texts, HasSubstr("chair"));
  EXPECT_THAT(texts, HasSubstr("equal scale"));
  // Equal scale: the plotted distances keep the ratios of the input distances.
  const auto pts = doc.find("circle", "points");
  auto pos = [&](int k) {
    const auto& a = doc.elements[pts[k]].attributes;
    return Eigen::Vector2d(std::atof(a.at("cx").c_str()), std::atof(a.at("cy").c_str()));
  };
  EXPECT_NEAR((pos(1) - pos(0)).norm() / (pos(2) - pos(0)).norm(), 1.0, 0.01);
  EXPECT_LT(pos(2).y(), pos(0).y());  // +y in data is up on the page
  for (int k = 0; k < 5; ++k)
    EXPECT_EQ(doc.elements[doc.elements[pts[k]].children[0]].name, "title");
}

TEST(EmbeddingSvg, DegenerateEmbeddingsGiveValidPlots) {
  const std::vector<std::string> one = {"only"};
  // A single point: no extent at all; it sits in the middle of the plot.
  writeEmbeddingSvg(kDir / "embedding_one.svg", Eigen::MatrixXd::Constant(1, 2, 3.0), one, one,
                    "one point");
  const Document single = readPlot(kDir / "embedding_one.svg");
  ASSERT_EQ(single.count("circle", "points"), 1u);
  const auto& c = single.elements[single.find("circle", "points")[0]].attributes;
  EXPECT_EQ(c.at("cx"), "300.0");  // margin 40 + 520 / 2
  EXPECT_EQ(c.at("cy"), "300.0");  // top 40 + 520 / 2

  // All points equal (all distances zero), and a single column.
  const std::vector<std::string> names = {"a", "b", "c"}, labels = {"x", "x", "y"};
  writeEmbeddingSvg(kDir / "embedding_same.svg", Eigen::MatrixXd::Zero(3, 2), names, labels,
                    "all equal");
  EXPECT_EQ(readPlot(kDir / "embedding_same.svg").count("circle", "points"), 3u);
  Eigen::MatrixXd column(3, 1);
  column << -1, 0, 2;
  writeEmbeddingSvg(kDir / "embedding_column.svg", column, names, labels, "one axis");
  const Document line = readPlot(kDir / "embedding_column.svg");
  const auto pts = line.find("circle", "points");
  ASSERT_EQ(pts.size(), 3u);
  for (int p : pts) EXPECT_EQ(line.elements[p].attributes.at("cy"), "300.0");

  // Non-finite rows are left out and counted, the others drawn.
  Eigen::MatrixXd bad(3, 2);
  bad << 0, 0, kNaN, 1, 1, kInf;
  writeEmbeddingSvg(kDir / "embedding_nan.svg", bad, names, labels, "non-finite");
  const Document partial = readPlot(kDir / "embedding_nan.svg");
  EXPECT_EQ(partial.count("circle", "points"), 1u);
  EXPECT_THAT(partial.texts(), HasSubstr("2 points with non-finite coordinates not drawn"));

  // No points at all.
  writeEmbeddingSvg(kDir / "embedding_empty.svg", Eigen::MatrixXd(0, 2), {}, {}, "empty");
  EXPECT_EQ(readPlot(kDir / "embedding_empty.svg").count("circle"), 0u);

  EXPECT_THROW(writeEmbeddingSvg(kDir / "x.svg", Eigen::MatrixXd::Zero(2, 2), one, one, "t"),
               DataError);
}

TEST(EmbeddingSvg, ManyClassesFitOnThePage) {
  const int n = 45;
  Eigen::MatrixXd xy(n, 2);
  std::vector<std::string> names, labels;
  for (int i = 0; i < n; ++i) {
    xy(i, 0) = std::cos(i);
    xy(i, 1) = std::sin(i);
    names.push_back("item" + std::to_string(i));
    labels.push_back("class" + std::to_string(i));
  }
  writeEmbeddingSvg(kDir / "embedding_many.svg", xy, names, labels, "many classes");
  const Document doc = readPlot(kDir / "embedding_many.svg");
  EXPECT_EQ(doc.count("circle", "legend"), static_cast<std::size_t>(n));
}

// ---- Distance-matrix heat map.

TEST(DistanceMatrixSvg, OneCellPerPairOrderedByLabel) {
  const DistanceMatrix d = il::testing::symmetricDistances(
      4, {{0, 1, 0.9}, {0, 2, 0.1}, {0, 3, 0.8}, {1, 2, 0.7}, {1, 3, 0.2}, {2, 3, 0.6}});
  const std::vector<std::string> names = {"cup1", "chair1", "cup2", "chair2"};
  const std::vector<std::string> labels = {"cup", "chair", "cup", "chair"};
  const auto path = kDir / "distances.svg";
  writeDistanceMatrixSvg(path, d, names, labels, "distances: test");
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  const auto cells = doc.find("rect", "cells");
  ASSERT_EQ(cells.size(), 16u);
  EXPECT_EQ(doc.count("rect", "classes"), 2u);
  EXPECT_EQ(doc.count("text", "classes"), 2u);
  EXPECT_EQ(doc.count("rect", "scale"), 10u);
  const std::string texts = doc.texts();
  EXPECT_THAT(texts, HasSubstr("distances: test"));
  EXPECT_THAT(texts, HasSubstr("chair"));
  EXPECT_THAT(texts, HasSubstr("0.900"));  // top of the colour scale
  EXPECT_THAT(texts, HasSubstr("ordered by label"));
  // Order chair1, chair2, cup1, cup2: cell (0, 1) is chair1 / chair2 = 0.2; the diagonal is
  // white and the largest distance (chair1 / cup1 = 0.9) the darkest.
  auto cell = [&](int row, int col) { return doc.elements[cells[row * 4 + col]]; };
  ASSERT_EQ(cell(0, 1).children.size(), 1u);
  EXPECT_EQ(doc.elements[cell(0, 1).children[0]].text, "chair1 / chair2: 0.2");
  EXPECT_EQ(cell(2, 2).attributes.at("fill"), detail::svgHeatColour(0.0));
  EXPECT_EQ(cell(0, 2).attributes.at("fill"), detail::svgHeatColour(1.0));
}

TEST(DistanceMatrixSvg, DegenerateMatricesGiveValidPlots) {
  // All distances zero (one colour), a single item, no items.
  const std::vector<std::string> three = {"a", "b", "c"};
  writeDistanceMatrixSvg(kDir / "distances_zero.svg", DistanceMatrix(3), three, three, "zero");
  const Document zero = readPlot(kDir / "distances_zero.svg");
  EXPECT_EQ(zero.count("rect", "cells"), 9u);
  EXPECT_EQ(zero.count("text", "classes"), 3u);
  const std::vector<std::string> one = {"a"};
  writeDistanceMatrixSvg(kDir / "distances_one.svg", DistanceMatrix(1), one, one, "one");
  EXPECT_EQ(readPlot(kDir / "distances_one.svg").count("rect", "cells"), 1u);
  writeDistanceMatrixSvg(kDir / "distances_empty.svg", DistanceMatrix(0), {}, {}, "none");
  EXPECT_EQ(readPlot(kDir / "distances_empty.svg").count("rect", "cells"), 0u);

  // Non-finite and negative entries: grey or clamped cells, and a finite scale.
  DistanceMatrix bad = il::testing::symmetricDistances(3, {{0, 1, 0.5}, {0, 2, -1.0}});
  bad(1, 2) = bad(2, 1) = kNaN;
  bad(2, 2) = kInf;
  writeDistanceMatrixSvg(kDir / "distances_bad.svg", bad, three, three, "bad");
  const Document doc = readPlot(kDir / "distances_bad.svg");
  const auto cells = doc.find("rect", "cells");
  ASSERT_EQ(cells.size(), 9u);
  EXPECT_EQ(doc.elements[cells[5]].attributes.at("fill"), detail::svgHeatColour(kNaN));
  EXPECT_EQ(doc.elements[cells[2]].attributes.at("fill"), detail::svgHeatColour(0.0));
  EXPECT_THAT(doc.texts(), HasSubstr("0.500"));
}

TEST(DistanceMatrixSvg, LargeMatricesAreDrawnInBlocks) {
  const std::size_t n = 450;
  DistanceMatrix d(n);
  std::vector<std::string> names, labels;
  for (std::size_t i = 0; i < n; ++i) {
    names.push_back("item" + std::to_string(i));
    labels.push_back(i % 3 ? "odd" : "even");
    for (std::size_t j = 0; j < n; ++j) d(i, j) = i == j ? 0.0 : 1.0;
  }
  writeDistanceMatrixSvg(kDir / "distances_large.svg", d, names, labels, "large");
  const Document doc = readPlot(kDir / "distances_large.svg");
  EXPECT_EQ(doc.count("rect", "cells"), 300u * 300u);
  EXPECT_EQ(doc.count("title", "cells"), 0u);  // a block has no single pair to name
  EXPECT_EQ(doc.count("text", "classes"), 2u);
}

// ---- Signature histograms.

TEST(SignatureSvg, SixPanelsWithBarsPerBinAndOneLinePerPrefix) {
  Signature sig = il::testing::randomSignature(7, /*bins=*/8, /*spans=*/3);
  sig.scene_name = "sweep <chair>";
  sig.stats.sensors = 12;
  const auto path = kDir / "signature.svg";
  writeSignatureSvg(path, sig);
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  EXPECT_EQ(doc.count("g", ""), 6u * 4u + 1u);  // panel, y axis, bars, prefixes; the legend
  EXPECT_EQ(doc.count("rect", "bars"), 6u * 8u);
  const auto lines = doc.find("polyline", "prefixes");
  ASSERT_EQ(lines.size(), 6u * 2u);  // spans but the last, which the bars show
  for (int line : lines) EXPECT_EQ(pointCount(doc, line), 8u);
  // Each span its own colour, the same in every panel and in the legend.
  const auto stroke = [&](int e) { return doc.elements[e].attributes.at("stroke"); };
  EXPECT_NE(stroke(lines[0]), stroke(lines[1]));
  EXPECT_EQ(stroke(lines[0]), stroke(lines[2]));
  const auto legend = doc.find("line", "legend");
  ASSERT_EQ(legend.size(), 2u);
  EXPECT_EQ(stroke(legend[0]), stroke(lines[0]));
  EXPECT_EQ(doc.count("text", "yaxis"), 6u * 3u);  // 0, half and the top of each panel
  const std::string texts = doc.texts();
  EXPECT_THAT(texts, HasSubstr("sweep &lt;chair&gt;"));
  EXPECT_THAT(texts, HasSubstr("3 of 12 sensors active"));
  EXPECT_THAT(texts, HasSubstr("mapped value"));
  EXPECT_THAT(texts, HasSubstr("0%"));
  EXPECT_THAT(texts, HasSubstr("span 1: t ≤ "));
  EXPECT_THAT(texts, HasSubstr("bars: whole capture, t ≤ "));
  for (int a = 0; a < kAttributeCount; ++a) {
    EXPECT_THAT(texts, HasSubstr(attributeName(static_cast<Attribute>(a))));
  }
  // Bar heights are relative to the largest value of the panel over all spans: the frame
  // of the first panel spans y = 56 (that value) to 236 (zero).
  double top = 0.0;
  for (const auto& span : sig.spans) {
    for (double v : span.histograms[0]) top = std::max(top, v);
  }
  const auto bars = doc.find("rect", "bars");
  for (std::size_t b = 0; b < 8; ++b) {
    EXPECT_NEAR(std::atof(doc.elements[bars[b]].attributes.at("y").c_str()),
                56.0 + 180.0 * (1.0 - sig.full().histograms[0][b] / top), 0.051);
  }
}

TEST(SignatureSvg, EmptyCaptureAndOneSpanAndManyBins) {
  // Nothing seen: all-zero histograms give zero-height bars, not NaN.
  Signature empty = il::testing::randomSignature(1, 16, 1);
  for (auto& h : empty.spans[0].histograms) std::fill(h.begin(), h.end(), 0.0);
  empty.spans[0].active_sensors = 0;
  writeSignatureSvg(kDir / "signature_empty.svg", empty);
  const Document doc = readPlot(kDir / "signature_empty.svg");
  EXPECT_EQ(doc.count("rect", "bars"), 6u * 16u);
  EXPECT_EQ(doc.count("polyline"), 0u);  // one span: bars only
  for (int bar : doc.find("rect", "bars"))
    EXPECT_EQ(doc.elements[bar].attributes.at("height"), "0.0");

  // 400 bins: narrower than the 2 px gap between bars, which must not go negative.
  writeSignatureSvg(kDir / "signature_fine.svg", il::testing::randomSignature(2, 400, 2));
  EXPECT_EQ(readPlot(kDir / "signature_fine.svg").count("rect", "bars"), 6u * 400u);
}

TEST(SignatureSvg, MalformedSignatureIsDataErrorNamingTheFile) {
  const auto path = kDir / "signature_bad.svg";
  std::filesystem::remove(path);
  Signature noSpans = il::testing::randomSignature(3, 8, 1);
  noSpans.spans.clear();
  Signature shortHistogram = il::testing::randomSignature(3, 8, 2);
  shortHistogram.spans[0].histograms[4].pop_back();
  Signature nan = il::testing::randomSignature(3, 8, 2);
  nan.spans[1].histograms[2][5] = kNaN;
  for (const Signature* sig : {&noSpans, &shortHistogram, &nan}) {
    try {
      writeSignatureSvg(path, *sig);
      ADD_FAILURE() << "no exception";
    } catch (const DataError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
    }
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace il::analysis
