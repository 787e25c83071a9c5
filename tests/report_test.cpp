// The dataset page (analysis/report.h) on a small made-up dataset whose answers are known:
// two classes on a line, so that every item's nearest neighbours and every figure can be
// worked out by hand. tests/report_browser_test.sh renders a real dataset's page in Chromium.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "il/analysis/report.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/png.h"

namespace il::analysis {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// Items at positions 0, 1, 2 (class "a") and 10, 11, 13 (class "b") on a line; distance
/// = |x_i - x_j|. One item has a preview, one a broken preview, the rest none.
ReportInput lineDataset(const fs::path& dir) {
  const std::vector<double> x{0, 1, 2, 10, 11, 13};
  ReportInput in;
  in.title = "line <test>";
  in.facts = {{"templates", "sweep_chair"}, {"seed", "7"}};
  for (std::size_t i = 0; i < x.size(); ++i)
    in.items.push_back({"item" + std::to_string(i), i < 3 ? "a" : "b", {}, {}});
  RgbImage picture(960, 720, 40, 120, 200);
  writePng(dir / "good.png", picture);
  writeTextAtomically(dir / "broken.png", "not a png");
  in.items[0].preview = dir / "good.png";
  in.items[1].preview = dir / "broken.png";
  in.items[2].preview = dir / "missing.png";
  in.items[3].name = "odd <name> & \"quotes\"";
  in.items[4].warnings = {"walls < 2r"};
  in.failed.push_back({"item6", "b", "mesh not found"});
  in.distances = pairwiseDistances(
      x.size(), [&](std::size_t i, std::size_t j) { return std::abs(x[i] - x[j]); });
  in.neighbours = 2;
  return in;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(IL_TEST_OUTPUT_DIR) / "report_test";
    fs::create_directories(dir_);
  }
  fs::path dir_;
};

TEST_F(ReportTest, ListsEveryItemWithItsNearestNeighbours) {
  const ReportInput in = lineDataset(dir_);
  const std::string html = datasetReportHtml(in);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(count(html, "<tr class=\"item\""), 6u);
  // item0's nearest are item1 (1) then item2 (2); item5 (x = 13) has item4 (2) then item3 (3).
  const auto row = [&](int i) {
    const auto at = html.find("id=\"item-" + std::to_string(i) + "\"");
    return html.substr(at, html.find("</tr>", at) - at);
  };
  EXPECT_NE(row(0).find("<ol class=\"nb\"><li><a class=\"same\" href=\"#item-1\">item1</a> (a, 1)"
                        "</li><li><a class=\"same\" href=\"#item-2\">item2</a> (a, 2)</li></ol>"),
            std::string::npos)
      << row(0);
  EXPECT_NE(row(5).find("href=\"#item-4\">item4</a> (b, 2)</li><li><a class=\"same\" "
                        "href=\"#item-3\">"),
            std::string::npos)
      << row(5);
  // item2 (x = 2) is 8 from item3: its second neighbour is item0 (2), not the other class.
  EXPECT_EQ(row(2).find("class=\"other\""), std::string::npos) << row(2);
  // Classes lie apart, so every query ranks its class first: AP 1 everywhere, mAP 1.
  EXPECT_EQ(count(html, "<td class=\"num\">1.000</td>"), 6u + 3u);
  // The ratio of class a: mean outside (10 + 11 + 13 + 9 + 10 + 12 + 8 + 9 + 11) / 9 = 10.33
  // over mean inside (1 + 2 + 1) / 3 = 1.333: 7.75.
  EXPECT_NE(html.find("<td class=\"num\">1.333</td><td class=\"num\">10.33</td>"
                      "<td class=\"num\">7.75</td>"),
            std::string::npos);
}

TEST_F(ReportTest, InlinesFiguresAndThumbnailsAndEscapesNames) {
  const std::string html = datasetReportHtml(lineDataset(dir_));
  EXPECT_EQ(count(html, "<svg "), 3u);  // embedding, distances, PR curves
  // 960 px wide, shrunk by 4 to 240; a data URI, no file reference.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m,
                                std::regex("width=\"240\" height=\"180\" "
                                           "src=\"data:image/png;base64,([A-Za-z0-9+/=]+)\"")));
  EXPECT_EQ(m[1].length() % 4, 0);
  EXPECT_NE(html.find("preview unreadable: " + (dir_ / "broken.png").string() + ": not a PNG"),
            std::string::npos);
  EXPECT_NE(html.find("no preview (missing.png missing)"), std::string::npos);
  EXPECT_NE(html.find("odd &lt;name&gt; &amp; &quot;quotes&quot;"), std::string::npos);
  EXPECT_NE(html.find("item4<br><span class=\"warning\">warning: walls &lt; 2r</span>"),
            std::string::npos);
  EXPECT_EQ(count(html, "class=\"warning\">"), 1u);
  EXPECT_EQ(html.find("odd <name>"), std::string::npos);
  EXPECT_NE(html.find("<h1>line &lt;test&gt;</h1>"), std::string::npos);
  EXPECT_NE(html.find("<td>item6</td><td>b</td><td>mesh not found</td>"), std::string::npos);
  EXPECT_NE(html.find("6 items, 1 failed"), std::string::npos);
  EXPECT_EQ(html.find("src=\"file:"), std::string::npos);
  // Nothing is fetched: the only addresses are the SVG namespace names.
  EXPECT_EQ(count(html, "http"), count(html, "xmlns=\"http://www.w3.org/2000/svg\""));
}

TEST_F(ReportTest, IsDeterministic) {
  EXPECT_EQ(datasetReportHtml(lineDataset(dir_)), datasetReportHtml(lineDataset(dir_)));
}

TEST_F(ReportTest, SaysWhyThereAreNoRetrievalFiguresForOneClass) {
  ReportInput in = lineDataset(dir_);
  for (auto& item : in.items) item.label.assign(1, 'a');  // assign: GCC 12 -Wrestrict
  const std::string html = datasetReportHtml(in);
  EXPECT_NE(html.find("No retrieval figures or class ratios: retrieval needs items of at least "
                      "two labelled classes"),
            std::string::npos);
  EXPECT_EQ(count(html, "<svg "), 2u);  // no PR curves
  EXPECT_EQ(count(html, "<tr class=\"item\""), 6u);
}

TEST_F(ReportTest, RejectsInputThatCannotMakeAPage) {
  ReportInput in = lineDataset(dir_);
  in.items.pop_back();
  EXPECT_THROW(datasetReportHtml(in), ConfigError);
  EXPECT_THROW(datasetReportHtml(ReportInput{}), ConfigError);
  in = lineDataset(dir_);
  in.neighbours = 0;
  EXPECT_THROW(datasetReportHtml(in), ConfigError);
}

}  // namespace
}  // namespace il::analysis
