#include "il/analysis/analysis_plots.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

#include "il/analysis/svg_writer.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il::analysis {

using detail::svgEscaped;
using detail::svgFixed;
using detail::svgFrame;
using detail::svgHeader;
using detail::svgHeatColour;
using detail::svgPaletteColour;

namespace {

/// Legend rows are 18 px apart from y0 + 10; the page grows to hold them all when there are
/// more entries than the plot is tall.
int pageHeightForLegend(int height, int y0, std::size_t entries) {
  return std::max(height, y0 + 18 * static_cast<int>(entries) + 20);
}

}  // namespace

std::vector<std::size_t> orderByLabel(std::span<const std::string> labels) {
  std::vector<std::size_t> order(labels.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return labels[a] < labels[b]; });
  return order;
}

std::string prCurvesSvg(std::span<const PrCurve> curves, const std::string& title) {
  const int plot = 420, margin = 56, legendW = 200;
  const int x0 = margin, y0 = 40;
  const int width = margin + plot + 30 + legendW;
  const int height = pageHeightForLegend(40 + plot + margin + 10, y0, curves.size());
  auto xOf = [&](double r) { return x0 + plot * r; };
  auto yOf = [&](double p) { return y0 + plot * (1.0 - p); };
  std::ostringstream svg;
  svg << svgHeader(width, height, title, margin) << svgFrame(x0, y0, plot, plot);
  for (int t = 0; t <= 10; ++t) {
    const double v = t / 10.0;
    svg << "<line x1=\"" << svgFixed(xOf(v)) << "\" y1=\"" << y0 << "\" x2=\"" << svgFixed(xOf(v))
        << "\" y2=\"" << y0 + plot << "\" stroke=\"#eee\"/>"
        << "<line x1=\"" << x0 << "\" y1=\"" << svgFixed(yOf(v)) << "\" x2=\"" << x0 + plot
        << "\" y2=\"" << svgFixed(yOf(v)) << "\" stroke=\"#eee\"/>\n";
    if (t % 2 == 0) {
      svg << "<text x=\"" << svgFixed(xOf(v) - 8) << "\" y=\"" << y0 + plot + 16 << "\">"
          << svgFixed(v) << "</text>"
          << "<text x=\"" << x0 - 30 << "\" y=\"" << svgFixed(yOf(v) + 4) << "\">" << svgFixed(v)
          << "</text>\n";
    }
  }
  svg << "<text x=\"" << x0 + plot / 2 - 20 << "\" y=\"" << y0 + plot + 36 << "\">recall</text>"
      << "<text x=\"14\" y=\"" << y0 + plot / 2 << "\" transform=\"rotate(-90 14 " << y0 + plot / 2
      << ")\">precision</text>\n";
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const PrCurve& curve = curves[c];
    std::ostringstream points, marks;
    for (std::size_t k = 0; k < curve.recall.size() && k < curve.precision.size(); ++k) {
      if (!std::isfinite(curve.recall[k]) || !std::isfinite(curve.precision[k])) continue;
      const std::string x = svgFixed(xOf(curve.recall[k])), y = svgFixed(yOf(curve.precision[k]));
      points << x << "," << y << " ";
      marks << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"2.5\" fill=\""
            << svgPaletteColour(c) << "\"/>";
    }
    // A curve with no finite point keeps its legend entry but draws nothing.
    svg << "<g class=\"curve\">";
    if (!marks.str().empty()) {
      svg << "<polyline fill=\"none\" stroke=\"" << svgPaletteColour(c)
          << "\" stroke-width=\"1.8\" points=\"" << points.str() << "\"/>\n"
          << marks.str();
    }
    svg << "</g>\n";
  }
  svg << "<g class=\"legend\">\n";
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const int ly = y0 + 10 + 18 * static_cast<int>(c);
    svg << "<rect x=\"" << x0 + plot + 30 << "\" y=\"" << ly - 9 << "\" width=\"12\" height=\"12\" "
        << "fill=\"" << svgPaletteColour(c) << "\"/><text x=\"" << x0 + plot + 48 << "\" y=\""
        << ly + 1 << "\">" << svgEscaped(curves[c].name) << "</text>\n";
  }
  svg << "</g>\n</svg>\n";
  return svg.str();
}

std::string embeddingSvg(const Eigen::MatrixXd& coordinates, std::span<const std::string> names,
                         std::span<const std::string> labels, const std::string& title) {
  const auto n = static_cast<std::size_t>(coordinates.rows());
  if (names.size() != n || labels.size() != n || coordinates.cols() < 1) {
    throw DataError("embedding plot: " + std::to_string(n) + " points, " +
                    std::to_string(names.size()) + " names, " + std::to_string(labels.size()) +
                    " labels");
  }
  std::map<std::string, std::size_t> classes;
  for (const auto& l : labels) classes.emplace(l, 0);
  std::size_t next = 0;
  for (auto& [label, k] : classes) k = next++;
  auto coord = [&](std::size_t i, int axis) {
    return axis < coordinates.cols() ? coordinates(i, axis) : 0.0;
  };
  auto drawn = [&](std::size_t i) {
    return std::isfinite(coord(i, 0)) && std::isfinite(coord(i, 1));
  };
  double lo[2] = {0, 0}, hi[2] = {0, 0};
  bool any = false;
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!drawn(i)) {
      ++skipped;
      continue;
    }
    for (int a = 0; a < 2; ++a) {
      lo[a] = any ? std::min(lo[a], coord(i, a)) : coord(i, a);
      hi[a] = any ? std::max(hi[a], coord(i, a)) : coord(i, a);
    }
    any = true;
  }
  // One scale for both axes: MDS distances mean the same in every direction. The points are
  // centred, so that the narrow axis (or a single point) sits in the middle of the square.
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-12});
  const double mid[2] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])};
  const int plot = 520, margin = 40, legendW = 180;
  const int x0 = margin, y0 = 40;
  const int width = margin + plot + 30 + legendW;
  const int height = pageHeightForLegend(40 + plot + margin, y0, classes.size());
  auto xOf = [&](double v) { return x0 + plot * (0.5 + 0.9 * (v - mid[0]) / extent); };
  auto yOf = [&](double v) { return y0 + plot * (0.5 - 0.9 * (v - mid[1]) / extent); };
  std::ostringstream svg;
  svg << svgHeader(width, height, title, margin) << svgFrame(x0, y0, plot, plot)
      << "<g class=\"points\">\n";
  // Names go beside their points where they do not cover another name or point: right,
  // left, above or below, the first that is free and on the page (greedy, in point order, so the
  // page is deterministic); a name with no free place is left out and its point keeps it as a hover
  // title. Boxes are estimated (9 px type: 5.4 px per character, 10 px high).
  struct Box {
    double x0, y0, x1, y1;
    bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  };
  std::vector<Box> taken;
  for (std::size_t i = 0; i < n; ++i)
    if (drawn(i)) {
      const double cx = xOf(coord(i, 0)), cy = yOf(coord(i, 1));
      taken.push_back({cx - 5, cy - 5, cx + 5, cy + 5});
    }
  std::size_t hidden = 0, point = 0;  // point: this circle's box, taken[point]
  for (std::size_t i = 0; i < n; ++i) {
    if (!drawn(i)) continue;
    const std::size_t own = point++;
    const double cx = xOf(coord(i, 0)), cy = yOf(coord(i, 1));
    const std::string x = svgFixed(cx), y = svgFixed(cy);
    svg << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"5\" fill=\""
        << svgPaletteColour(classes[labels[i]]) << "\" stroke=\"#333\" stroke-width=\"0.5\"><title>"
        << svgEscaped(names[i]) << " (" << svgEscaped(labels[i]) << ")</title></circle>";
    const double w = 5.4 * double(names[i].size()), h = 10;
    struct Place {
      double dx, dy;
      const char* anchor;
      Box box;
    };
    const Place places[] = {{7, 4, "start", {cx + 7, cy - 6, cx + 7 + w, cy + 4}},
                            {-7, 4, "end", {cx - 7 - w, cy - 6, cx - 7, cy + 4}},
                            {0, -8, "middle", {cx - w / 2, cy - 8 - h, cx + w / 2, cy - 8}},
                            {0, 16, "middle", {cx - w / 2, cy + 6, cx + w / 2, cy + 6 + h}}};
    const Place* chosen = nullptr;
    for (const Place& p : places) {
      // On the page and clear of the legend (right of the plot), or not at all.
      bool free = p.box.x0 >= 2 && p.box.x1 <= x0 + plot + 24 && p.box.y0 >= y0 - 12 &&
                  p.box.y1 <= y0 + plot + 12;
      for (std::size_t k = 0; k < taken.size(); ++k) {
        if (k == own) continue;  // the point's own circle does not count against its name
        if (p.box.overlaps(taken[k])) {
          free = false;
          break;
        }
      }
      if (free) {
        chosen = &p;
        break;
      }
    }
    if (chosen) {
      taken.push_back(chosen->box);
      svg << "<text x=\"" << x << "\" y=\"" << y << "\" dx=\"" << chosen->dx << "\" dy=\""
          << chosen->dy << "\" text-anchor=\"" << chosen->anchor << "\" font-size=\"9\" "
          << "fill=\"#444\">" << svgEscaped(names[i]) << "</text>";
    } else {
      ++hidden;
    }
    svg << "\n";
  }
  svg << "</g>\n<g class=\"legend\">\n";
  for (const auto& [label, k] : classes) {
    const int ly = y0 + 10 + 18 * static_cast<int>(k);
    svg << "<circle cx=\"" << x0 + plot + 36 << "\" cy=\"" << ly - 3 << "\" r=\"5\" fill=\""
        << svgPaletteColour(k) << "\"/><text x=\"" << x0 + plot + 48 << "\" y=\"" << ly + 1 << "\">"
        << svgEscaped(label.empty() ? "(no label)" : label) << "</text>\n";
  }
  svg << "</g>\n<text x=\"" << x0 << "\" y=\"" << y0 + plot + 24
      << "\" fill=\"#555\">classical MDS, axes 1 (x) and 2 (y), equal scale";
  if (skipped > 0) svg << "; " << skipped << " points with non-finite coordinates not drawn";
  if (hidden > 0)
    svg << "; " << hidden << " names left out where they would overlap (hover a point)";
  svg << "</text>\n</svg>\n";
  return svg.str();
}

std::string distanceMatrixSvg(const DistanceMatrix& d, std::span<const std::string> names,
                              std::span<const std::string> labels, const std::string& title) {
  const std::size_t n = d.size();
  if (labels.size() != n || names.size() != n) {
    throw DataError("distance heat map: " + std::to_string(n) + " items, " +
                    std::to_string(labels.size()) + " labels, " + std::to_string(names.size()) +
                    " names");
  }
  const std::vector<std::size_t> order = orderByLabel(labels);
  double top = 0.0;
  for (double v : d.values()) {
    if (std::isfinite(v)) top = std::max(top, v);
  }
  if (top <= 0.0) top = 1.0;  // all zero (or nothing finite): white, scale 0..1
  // Above kMaxCells items a drawn cell averages a block of items, so that the file stays a
  // few MB (one rect per pair would be 10^6 elements for 1,000 items).
  constexpr std::size_t kMaxCells = 300;
  const std::size_t m = std::min(n, kMaxCells);
  auto blockBegin = [&](std::size_t a) { return a * n / std::max<std::size_t>(1, m); };
  std::vector<double> shown(m * m, 0.0);
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = 0; b < m; ++b) {
      double sum = 0.0;
      for (std::size_t i = blockBegin(a); i < blockBegin(a + 1); ++i) {
        for (std::size_t j = blockBegin(b); j < blockBegin(b + 1); ++j)
          sum += d(order[i], order[j]);
      }
      shown[a * m + b] = sum / static_cast<double>((blockBegin(a + 1) - blockBegin(a)) *
                                                   (blockBegin(b + 1) - blockBegin(b)));
    }
  }
  const int plot = 560, left = 110, topMargin = 50;
  const double cell = static_cast<double>(plot) / std::max<std::size_t>(1, m);
  const double itemSize = static_cast<double>(plot) / std::max<std::size_t>(1, n);
  const int width = left + plot + 90, height = topMargin + plot + 40;
  std::ostringstream svg;
  svg << svgHeader(width, height, title, left) << "<g class=\"cells\">\n";
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = 0; b < m; ++b) {
      svg << "<rect x=\"" << svgFixed(left + b * cell, 2) << "\" y=\""
          << svgFixed(topMargin + a * cell, 2) << "\" width=\"" << svgFixed(cell + 0.05, 2)
          << "\" height=\"" << svgFixed(cell + 0.05, 2) << "\" fill=\""
          << svgHeatColour(shown[a * m + b] / top) << "\">";
      if (m == n) {
        svg << "<title>" << svgEscaped(names[order[a]]) << " / " << svgEscaped(names[order[b]])
            << ": " << d(order[a], order[b]) << "</title>";
      }
      svg << "</rect>\n";
    }
  }
  svg << "</g>\n<g class=\"classes\">\n";
  // Class blocks: boundaries and one label per block.
  std::size_t start = 0;
  for (std::size_t a = 1; a <= n; ++a) {
    if (a < n && labels[order[a]] == labels[order[start]]) continue;
    const double p0 = start * itemSize, p1 = a * itemSize;
    svg << "<rect x=\"" << svgFixed(left + p0, 2) << "\" y=\"" << svgFixed(topMargin + p0, 2)
        << "\" width=\"" << svgFixed(p1 - p0, 2) << "\" height=\"" << svgFixed(p1 - p0, 2)
        << "\" fill=\"none\" stroke=\"#e15759\" stroke-width=\"1.2\"/>"
        << "<text x=\"" << left - 6 << "\" y=\"" << svgFixed(topMargin + 0.5 * (p0 + p1) + 4)
        << "\" text-anchor=\"end\">"
        << svgEscaped(labels[order[start]].empty() ? "(no label)" : labels[order[start]])
        << "</text>\n";
    start = a;
  }
  // Colour scale: ten bands from 0 (bottom of the map) to `top` (its top edge), each in the
  // colour of its middle value.
  svg << "</g>\n<g class=\"scale\">\n";
  for (int s = 0; s < 10; ++s) {
    svg << "<rect x=\"" << left + plot + 20 << "\" y=\""
        << svgFixed(topMargin + plot * (9 - s) / 10.0) << "\" width=\"16\" height=\""
        << svgFixed(plot / 10.0 + 0.5) << "\" fill=\"" << svgHeatColour((s + 0.5) / 10.0) << "\"/>";
  }
  svg << "</g>\n<text x=\"" << left + plot + 40 << "\" y=\"" << topMargin + 4 << "\">"
      << svgFixed(top, 3) << "</text><text x=\"" << left + plot + 40 << "\" y=\""
      << topMargin + plot << "\">0</text>\n"
      << "<text x=\"" << left << "\" y=\"" << topMargin + plot + 24
      << "\" fill=\"#555\">rows and columns ordered by label</text>\n</svg>\n";
  return svg.str();
}

std::string lineChartSvg(std::span<const std::string> xLabels, std::span<const ChartSeries> series,
                         const std::string& title, const std::string& xTitle,
                         const std::string& yTitle) {
  for (const auto& s : series) {
    if (s.values.size() != xLabels.size())
      throw DataError("line chart: series '" + s.name + "' has " + std::to_string(s.values.size()) +
                      " values for " + std::to_string(xLabels.size()) + " x positions");
  }
  const int plotW = 420, plotH = 300, margin = 64, legendW = 220;
  const int x0 = margin, y0 = 40;
  const int width = margin + plotW + 30 + legendW;
  const int height = pageHeightForLegend(y0 + plotH + margin, y0, series.size());
  double top = 0;
  for (const auto& s : series)
    for (double v : s.values)
      if (std::isfinite(v)) top = std::max(top, v);
  if (top <= 0) top = 1;
  const std::size_t n = xLabels.size();
  auto xOf = [&](std::size_t k) {
    return x0 + (n > 1 ? plotW * double(k) / double(n - 1) : plotW / 2.0);
  };
  auto yOf = [&](double v) { return y0 + plotH * (1.0 - v / top); };
  std::ostringstream svg;
  svg << svgHeader(width, height, title, margin) << svgFrame(x0, y0, plotW, plotH);
  for (int t = 0; t <= 4; ++t) {
    const double v = top * t / 4.0;
    svg << "<line x1=\"" << x0 << "\" y1=\"" << svgFixed(yOf(v)) << "\" x2=\"" << x0 + plotW
        << "\" y2=\"" << svgFixed(yOf(v)) << "\" stroke=\"#eee\"/><text x=\"" << x0 - 8 << "\" y=\""
        << svgFixed(yOf(v) + 4) << "\" text-anchor=\"end\">" << svgFixed(v, 2) << "</text>\n";
  }
  for (std::size_t k = 0; k < n; ++k) {
    svg << "<text x=\"" << svgFixed(xOf(k)) << "\" y=\"" << y0 + plotH + 16
        << "\" text-anchor=\"middle\">" << svgEscaped(xLabels[k]) << "</text>\n";
  }
  svg << "<text x=\"" << x0 + plotW / 2 << "\" y=\"" << y0 + plotH + 36
      << "\" text-anchor=\"middle\">" << svgEscaped(xTitle) << "</text><text x=\"14\" y=\""
      << y0 + plotH / 2 << "\" transform=\"rotate(-90 14 " << y0 + plotH / 2
      << ")\" text-anchor=\"middle\">" << svgEscaped(yTitle) << "</text>\n";
  for (std::size_t c = 0; c < series.size(); ++c) {
    std::ostringstream points, marks;
    for (std::size_t k = 0; k < n; ++k) {
      const double v = series[c].values[k];
      if (!std::isfinite(v)) continue;
      const std::string x = svgFixed(xOf(k)), y = svgFixed(yOf(v));
      points << x << "," << y << " ";
      marks << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"3\" fill=\""
            << svgPaletteColour(c) << "\"/>";
    }
    svg << "<g class=\"series\"><polyline fill=\"none\" stroke=\"" << svgPaletteColour(c)
        << "\" stroke-width=\"1.8\" points=\"" << points.str() << "\"/>" << marks.str() << "</g>\n";
  }
  svg << "<g class=\"legend\">\n";
  for (std::size_t c = 0; c < series.size(); ++c) {
    const int ly = y0 + 10 + 18 * static_cast<int>(c);
    svg << "<rect x=\"" << x0 + plotW + 30 << "\" y=\"" << ly - 9
        << "\" width=\"12\" height=\"12\" fill=\"" << svgPaletteColour(c) << "\"/><text x=\""
        << x0 + plotW + 48 << "\" y=\"" << ly + 1 << "\">" << svgEscaped(series[c].name)
        << "</text>\n";
  }
  svg << "</g>\n</svg>\n";
  return svg.str();
}

void writePrCurvesSvg(const std::filesystem::path& path, std::span<const PrCurve> curves,
                      const std::string& title) {
  writeTextAtomically(path, prCurvesSvg(curves, title));
}

void writeEmbeddingSvg(const std::filesystem::path& path, const Eigen::MatrixXd& coordinates,
                       std::span<const std::string> names, std::span<const std::string> labels,
                       const std::string& title) {
  writeTextAtomically(path, embeddingSvg(coordinates, names, labels, title));
}

void writeDistanceMatrixSvg(const std::filesystem::path& path, const DistanceMatrix& d,
                            std::span<const std::string> names, std::span<const std::string> labels,
                            const std::string& title) {
  writeTextAtomically(path, distanceMatrixSvg(d, names, labels, title));
}

}  // namespace il::analysis
