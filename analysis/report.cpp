#include "il/analysis/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "il/analysis/analysis_plots.h"
#include "il/analysis/embedding.h"
#include "il/analysis/retrieval.h"
#include "il/analysis/svg_writer.h"
#include "il/core/error.h"
#include "il/core/png.h"

namespace il::analysis {

using detail::svgEscaped;

namespace {

/// RFC 4648 base64, for data URIs. Written here because none of the project's libraries
/// offers it in a public API (Boost has one only inside Beast's detail namespace).
std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k)
      v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? digits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

std::string fixed(double v, const char* format) {
  if (!std::isfinite(v)) return "n/a";
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string labelText(const std::string& label) {
  return label.empty() ? "<i>(no label)</i>" : svgEscaped(label);
}

/// The item's thumbnail as an <img>, or a note saying why there is none.
std::string thumbnail(const ReportItem& item, int width) {
  if (item.preview.empty()) return "<span class=\"note\">no preview</span>";
  std::ifstream in(item.preview, std::ios::binary);
  if (!in)
    return "<span class=\"note\">no preview (" + svgEscaped(item.preview.filename().string()) +
           " missing)</span>";
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    const RgbImage small = shrinkToWidth(decodePng(bytes, item.preview.string()), width);
    return "<img alt=\"preview of " + svgEscaped(item.name) + "\" width=\"" +
           std::to_string(small.width) + "\" height=\"" + std::to_string(small.height) +
           "\" src=\"data:image/png;base64," + base64(encodePng(small)) + "\">";
  } catch (const DataError& e) {
    return "<span class=\"note\">preview unreadable: " + svgEscaped(e.what()) + "</span>";
  }
}

const char* kStyle = R"(body{font-family:sans-serif;margin:24px;color:#222;max-width:1500px}
h1{margin-bottom:4px}h2{margin-top:32px;border-bottom:1px solid #ccc}
.facts{color:#555;margin:0 0 12px 0;padding:0;list-style:none}
.figs{display:flex;flex-wrap:wrap;gap:16px}.figs figure{margin:0;flex:1 1 560px;max-width:880px}
.figs figure.narrow{flex-basis:440px;max-width:620px}.figs svg{width:100%;height:auto;border:1px solid #ddd}figcaption{color:#555;font-size:90%}
table{border-collapse:collapse}th,td{padding:4px 10px;border-bottom:1px solid #eee;text-align:left;vertical-align:top}
td.num,th.num{text-align:right}.note{color:#888;font-style:italic}.warning{color:#b35c00}
ol.nb{margin:0;padding-left:22px}.same{color:#1a7f37}.other{color:#b42318}
img{display:block;border:1px solid #ddd}#filter{margin:8px 0;padding:4px;width:320px}
)";

// Filters the item rows by a substring of name or label; marks the page as ready so that a
// test can tell the script ran.
const char* kScript = R"(<script>
(function () {
  var rows = Array.prototype.slice.call(document.querySelectorAll('tr.item'));
  var box = document.getElementById('filter'), shown = document.getElementById('shown');
  function apply() {
    var q = box.value.toLowerCase(), n = 0;
    rows.forEach(function (r) {
      var hit = r.getAttribute('data-key').indexOf(q) >= 0;
      r.hidden = !hit;
      if (hit) n++;
    });
    shown.textContent = n + ' of ' + rows.length + ' items shown';
  }
  box.addEventListener('input', apply);
  apply();
  document.body.setAttribute('data-ready', String(rows.length));
})();
</script>
)";

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

void ReportInput::validate() const {
  if (items.empty()) throw ConfigError("report: the dataset has no items");
  if (distances.size() != items.size())
    throw ConfigError("report: " + std::to_string(items.size()) +
                      " items but a distance matrix of " + std::to_string(distances.size()));
  if (neighbours == 0) throw ConfigError("report: neighbours must be at least 1");
  if (thumbnail_width <= 0) throw ConfigError("report: thumbnail_width must be positive");
}

std::string datasetReportHtml(const ReportInput& in, const ProgressFn& progress) {
  in.validate();
  const std::size_t n = in.items.size();
  std::vector<std::string> names, labels;
  for (const auto& item : in.items) {
    names.push_back(item.name);
    labels.push_back(item.label);
  }
  std::string noClasses;
  try {
    requireLabelledClasses(labels, "retrieval");
  } catch (const DataError& e) {
    noClasses = e.what();
  }
  RetrievalEvaluation retrieval;
  DistanceRatios ratios;
  if (noClasses.empty()) {
    retrieval = evaluateRetrieval(in.distances, labels);
    ratios = classDistanceRatios(in.distances, labels);
  }
  const Embedding mds = classicalMds(in.distances, 2);

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
       << svgEscaped(in.title) << " — dataset report</title>\n<style>\n"
       << kStyle << "</style>\n</head>\n<body>\n<h1>" << svgEscaped(in.title) << "</h1>\n";
  html << "<ul class=\"facts\">\n<li>" << n << " items"
       << (in.failed.empty() ? std::string() : ", " + std::to_string(in.failed.size()) + " failed")
       << "</li>\n";
  for (const auto& [key, value] : in.facts)
    html << "<li>" << svgEscaped(key) << ": " << svgEscaped(value) << "</li>\n";
  html << "</ul>\n";

  // Classes.
  html << "<h2>Classes</h2>\n";
  if (!noClasses.empty()) {
    html << "<p class=\"note\">No retrieval figures or class ratios: " << svgEscaped(noClasses)
         << ".</p>\n";
  } else {
    html << "<table id=\"classes\">\n<tr><th>class</th><th class=\"num\">items</th>"
            "<th class=\"num\">mAP</th><th class=\"num\">mean distance inside</th>"
            "<th class=\"num\">to other classes</th><th class=\"num\">ratio</th></tr>\n";
    auto row = [&](const std::string& name, std::size_t items, double map,
                   const ClassDistanceRatio& r) {
      html << "<tr><td>" << name << "</td><td class=\"num\">" << items << "</td><td class=\"num\">"
           << fixed(map, "%.3f") << "</td><td class=\"num\">" << fixed(r.internal_mean, "%.4g")
           << "</td><td class=\"num\">" << fixed(r.external_mean, "%.4g")
           << "</td><td class=\"num\">" << fixed(r.ratio, "%.2f") << "</td></tr>\n";
    };
    for (std::size_t c = 0; c < retrieval.classes.size(); ++c) {
      const ClassRetrieval& k = retrieval.classes[c];
      ClassDistanceRatio r{};
      r.internal_mean = r.external_mean = r.ratio = NAN;
      for (const auto& candidate : ratios.classes)
        if (candidate.label == k.label) r = candidate;
      row(labelText(k.label), k.items, k.map, r);
    }
    row("<b>all</b>", n, retrieval.map, ratios.overall);
    html << "</table>\n<p class=\"note\">mAP: leave-one-out retrieval, each item a query "
            "against the others; ratio: mean distance to other classes over mean distance "
            "inside the class (higher separates better).</p>\n";
  }

  // Figures.
  html << "<h2>Figures</h2>\n<div class=\"figs\">\n<figure>"
       << embeddingSvg(mds.coordinates, names, labels, "MDS embedding")
       << "<figcaption>Classical MDS of the distances; the two axes show "
       << fixed(100.0 * mds.explained, "%.1f") << " % of the eigenvalue mass.</figcaption>"
       << "</figure>\n<figure>" << distanceMatrixSvg(in.distances, names, labels, "distances")
       << "<figcaption>Distance matrix, items ordered by label.</figcaption></figure>\n";
  if (noClasses.empty()) {
    std::vector<PrCurve> curves;
    for (const auto& c : retrieval.classes)
      if (c.queries) curves.push_back({c.label, retrieval.recall_levels, c.precision_at});
    curves.push_back({"all (mAP " + fixed(retrieval.map, "%.3f") + ")", retrieval.recall_levels,
                      retrieval.precision_at});
    html << "<figure class=\"narrow\">" << prCurvesSvg(curves, "precision-recall")
         << "<figcaption>Precision at each recall level, per class and over all "
            "queries.</figcaption></figure>\n";
  }
  html << "</div>\n";

  // Items.
  html << "<h2>Items</h2>\n<input id=\"filter\" type=\"search\" placeholder=\"filter by item "
          "or label\"> <span id=\"shown\">"
       << n << " items</span>\n<table id=\"items\">\n<tr><th>preview</th><th>item</th>"
       << "<th>label</th>" << (noClasses.empty() ? "<th class=\"num\">AP</th>" : "")
       << "<th>nearest " << in.neighbours << " (distance)</th></tr>\n";
  std::vector<double> row(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ReportItem& item = in.items[i];
    for (std::size_t j = 0; j < n; ++j) row[j] = in.distances(i, j);
    html << "<tr class=\"item\" id=\"item-" << i << "\" data-key=\""
         << svgEscaped(lower(item.name + " " + item.label)) << "\"><td>"
         << thumbnail(item, in.thumbnail_width) << "</td><td>" << svgEscaped(item.name);
    for (const std::string& w : item.warnings) {
      html << "<br><span class=\"warning\">warning: " << svgEscaped(w) << "</span>";
    }
    html << "</td><td>" << labelText(item.label) << "</td>";
    if (noClasses.empty())
      html << "<td class=\"num\">" << fixed(retrieval.average_precision[i], "%.3f") << "</td>";
    html << "<td><ol class=\"nb\">";
    for (const Neighbour& nb : nearestNeighbours(row, in.neighbours, i)) {
      const bool same = !item.label.empty() && in.items[nb.index].label == item.label;
      html << "<li><a class=\"" << (same ? "same" : "other") << "\" href=\"#item-" << nb.index
           << "\">" << svgEscaped(in.items[nb.index].name) << "</a> ("
           << labelText(in.items[nb.index].label) << ", " << fixed(nb.distance, "%.4g") << ")</li>";
    }
    html << "</ol></td></tr>\n";
    report(progress, "thumbnails", double(i + 1) / double(n));
  }
  html << "</table>\n";

  if (!in.failed.empty()) {
    html << "<h2>Failed items</h2>\n<table id=\"failed\">\n<tr><th>item</th><th>label</th>"
            "<th>reason</th></tr>\n";
    for (const auto& f : in.failed) {
      html << "<tr><td>" << svgEscaped(f.name) << "</td><td>" << labelText(f.label) << "</td><td>"
           << svgEscaped(f.error) << "</td></tr>\n";
    }
    html << "</table>\n";
  }
  html << kScript << "</body>\n</html>\n";
  return html.str();
}

}  // namespace il::analysis
