// Content of signature.svg: six histogram panels with a y scale, a line per time-span prefix
// in its own colour, a legend; well-formed and inside the page for degenerate signatures too.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include "il/analysis/signature_plot.h"
#include "il/core/error.h"
#include "landscape_test_util.h"
#include "svg_test_util.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures plotted here
using namespace il::testing;    // the XML reader
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "signature_svg";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
