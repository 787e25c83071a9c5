// Content of the SVG plots of datasets (PR curves, MDS scatter, distance heat map; the
// signature histograms are in signature_svg_test.cpp): well-formed XML, finite coordinates inside
// the page, one data mark per datum, and the titles, axis labels and legend entries, for ordinary
// and degenerate inputs.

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
#include "il/analysis/svg_writer.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "landscape_test_util.h"
#include "svg_test_util.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

using ::testing::HasSubstr;
using namespace il::testing;  // the XML reader

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "svg_plots";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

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

TEST(LineChartSvg, OneLinePerSeriesGapsForMissingValues) {
  const std::vector<std::string> x = {"250", "500", "1000"};
  const std::vector<ChartSeries> series = {{"ratio", {1.0, 2.0, 4.0}}, {"mAP", {0.5, kNaN, 1.0}}};
  const auto path = kDir / "line.svg";
  writeTextAtomically(path, lineChartSvg(x, series, "sweep", "particles", "value"));
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  const auto lines = doc.find("polyline", "series");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(pointCount(doc, lines[0]), 3u);
  EXPECT_EQ(pointCount(doc, lines[1]), 2u);  // the NaN is a gap
  EXPECT_EQ(doc.count("rect", "legend"), 2u);
  // The largest value (4) is the top of the frame, the first x its left edge.
  const Element& top = doc.elements[doc.find("circle", "series")[2]];
  EXPECT_EQ(top.attributes.at("cx"), "484.0");
  EXPECT_EQ(top.attributes.at("cy"), "40.0");
  EXPECT_THAT(doc.texts(), HasSubstr("particles"));
  const std::vector<ChartSeries> bad = {{"short", {1.0}}};
  EXPECT_THROW(lineChartSvg(x, bad, "t", "x", "y"), DataError);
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

// Names never cover each other: each goes right, left, above or below its point where that
// is free, or is left out (its point keeps a hover title) and counted on the page.
TEST(EmbeddingSvg, NamesDoNotOverlap) {
  // 40 points in 4 tight clusters, and 4 points far apart.
  Eigen::MatrixXd xy(44, 2);
  std::vector<std::string> names, labels;
  for (int i = 0; i < 40; ++i) {
    xy.row(i) << (i % 4) * 10.0 + 1e-3 * i, (i % 2) * 10.0;
    names.push_back("object_" + std::to_string(i));
    labels.push_back(i % 2 ? "cup" : "bowl");
  }
  for (int i = 40; i < 44; ++i) {
    xy.row(i) << -20.0 + 10 * (i - 40), -20.0;
    names.push_back("far_" + std::to_string(i));
    labels.push_back("far");
  }
  const auto path = kDir / "embedding_crowded.svg";
  writeEmbeddingSvg(path, xy, names, labels, "crowded");
  const Document doc = readPlot(path);
  ASSERT_EQ(doc.error, "");
  EXPECT_EQ(doc.count("circle", "points"), 44u);
  const auto texts = doc.find("text", "points");
  struct Box {
    double x0, y0, x1, y1;
  };
  std::vector<Box> boxes;
  for (int t : texts) {
    const auto& a = doc.elements[t].attributes;
    const double x = std::atof(a.at("x").c_str()) + std::atof(a.at("dx").c_str());
    const double y = std::atof(a.at("y").c_str()) + std::atof(a.at("dy").c_str());
    const double w = 5.4 * double(doc.elements[t].text.size());
    const std::string anchor = a.at("text-anchor");
    const double left = anchor == "start" ? x : anchor == "end" ? x - w : x - w / 2;
    boxes.push_back({left, y - 10, left + w, y});
  }
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      const bool overlap = boxes[i].x0 < boxes[j].x1 - 0.5 && boxes[j].x0 < boxes[i].x1 - 0.5 &&
                           boxes[i].y0 < boxes[j].y1 - 0.5 && boxes[j].y0 < boxes[i].y1 - 0.5;
      EXPECT_FALSE(overlap) << doc.elements[texts[i]].text << " / " << doc.elements[texts[j]].text;
    }
  // Each cluster shows at most its four places; the far points all show theirs.
  EXPECT_LE(texts.size(), 4u * 4 + 4);
  EXPECT_GE(texts.size(), 4u + 4);
  for (int i = 40; i < 44; ++i) EXPECT_THAT(doc.texts(), HasSubstr("far_" + std::to_string(i)));
  const std::size_t hidden = 44 - texts.size();
  EXPECT_THAT(doc.texts(), HasSubstr(std::to_string(hidden) + " names left out"));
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

}  // namespace
}  // namespace il::analysis
