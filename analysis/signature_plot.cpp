#include "il/analysis/signature_plot.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "il/analysis/saliency.h"
#include "il/analysis/svg_writer.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il::analysis {

using detail::svgFixed;

void writeSignatureSvg(const std::filesystem::path& path, const landscape::Signature& sig) {
  // The plot indexes every histogram by bin: a malformed signature must not read past one.
  const int bins = sig.settings.bins;
  bool wellFormed = bins >= 1 && !sig.spans.empty();
  for (const auto& span : sig.spans) {
    for (const auto& h : span.histograms) {
      wellFormed =
          wellFormed && h.size() == static_cast<std::size_t>(bins) &&
          std::all_of(h.begin(), h.end(), [](double v) { return std::isfinite(v) && v >= 0.0; });
    }
  }
  if (!wellFormed) {
    throw DataError(path.string() + ": signature to plot needs at least one span and " +
                    std::to_string(bins) + " finite values >= 0 per histogram");
  }
  const std::size_t spans = sig.spans.size();
  // Prefix lines: one colour per span from viridis, dark (early) to yellow (late), so that
  // neighbouring spans differ and the order reads off the colour; the legend names each.
  const auto spanColour = [&](std::size_t k) {
    const auto c = viridis(spans <= 2 ? 0.f : 0.9f * float(k) / float(spans - 2));
    return "rgb(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) +
           ")";
  };
  const int panelW = 300, panelH = 180, margin = 44, cols = 3;
  const int width = cols * (panelW + margin) + margin;
  const int legendRows = static_cast<int>((spans + 3) / 4);  // 4 entries per row, bars first
  const int height = 2 * (panelH + margin + 16) + margin + 24 + 16 * legendRows;
  std::ostringstream title;
  title << sig.scene_name << " — " << landscape::fieldModeName(sig.settings.field_mode) << ", "
        << sig.settings.field_resolution << "³ cells, " << sig.full().active_sensors << " of "
        << sig.stats.sensors << " sensors active, " << sig.full().samples << " samples";
  std::ostringstream svg;
  svg << detail::svgHeader(width, height, title.str(), margin);
  for (int a = 0; a < landscape::kAttributeCount; ++a) {
    const int x0 = margin + (a % cols) * (panelW + margin);
    const int y0 = 40 + (a / cols) * (panelH + margin + 16);
    double top = 1e-12;
    for (const auto& span : sig.spans) {
      for (double v : span.histograms[a]) top = std::max(top, v);
    }
    const double barW = static_cast<double>(panelW) / bins;
    const double gap = std::min(2.0, 0.2 * barW);  // so that many bins keep a positive width
    auto yOf = [&](double v) { return y0 + 16 + panelH * (1.0 - v / top); };
    svg << "<g class=\"panel\">\n<text x=\"" << x0 << "\" y=\"" << y0 + 10 << "\">"
        << landscape::attributeName(landscape::Attribute(a)) << "</text>\n"
        << detail::svgFrame(x0, y0 + 16, panelW, panelH);
    // y scale: the bin's share of the histogram (bins sum to 1), at 0, half and the top.
    svg << "<g class=\"yaxis\" font-size=\"10\" fill=\"#555\" text-anchor=\"end\">\n";
    for (const double f : {0.0, 0.5, 1.0}) {
      const double y = yOf(f * top);
      svg << "<line x1=\"" << x0 - 3 << "\" y1=\"" << svgFixed(y) << "\" x2=\"" << x0 << "\" y2=\""
          << svgFixed(y) << "\" stroke=\"#999\"/><text x=\"" << x0 - 5 << "\" y=\""
          << svgFixed(y + 3) << "\">" << svgFixed(100.0 * f * top, top < 0.1 ? 1 : 0)
          << "%</text>\n";
    }
    svg << "</g>\n<g class=\"bars\">\n";
    for (int b = 0; b < bins; ++b) {
      const double v = sig.full().histograms[a][b];
      svg << "<rect x=\"" << svgFixed(x0 + b * barW + 0.5 * gap) << "\" y=\"" << svgFixed(yOf(v))
          << "\" width=\"" << svgFixed(barW - gap, 2) << "\" height=\""
          << svgFixed(y0 + 16 + panelH - yOf(v)) << "\" fill=\"#c9d7e3\"/>\n";
    }
    svg << "</g>\n<g class=\"prefixes\">\n";
    for (std::size_t k = 0; k + 1 < spans; ++k) {
      svg << "<polyline fill=\"none\" stroke=\"" << spanColour(k) << "\" "
          << "stroke-width=\"1.4\" points=\"";
      for (int b = 0; b < bins; ++b) {
        svg << svgFixed(x0 + (b + 0.5) * barW) << ","
            << svgFixed(yOf(sig.spans[k].histograms[a][b])) << " ";
      }
      svg << "\"/>\n";
    }
    svg << "</g>\n<text x=\"" << x0 << "\" y=\"" << y0 + panelH + 30 << "\">0</text>"
        << "<text x=\"" << x0 + panelW - 8 << "\" y=\"" << y0 + panelH + 30 << "\">1</text>"
        << "<text x=\"" << x0 + panelW / 2 - 40 << "\" y=\"" << y0 + panelH + 30
        << "\">mapped value</text>\n</g>\n";
  }
  // Legend: the bars, then each prefix line with the time it ends at.
  const int legendY = 2 * (panelH + margin + 16) + 40;
  svg << "<g class=\"legend\" font-size=\"11\">\n";
  for (std::size_t k = 0; k < spans; ++k) {
    const std::size_t slot = k + 1 < spans ? k + 1 : 0;  // the whole capture (last span) first
    const int x = margin + static_cast<int>(slot % 4) * 240;
    const int y = legendY + static_cast<int>(slot / 4) * 16;
    if (k + 1 < spans) {
      svg << "<line x1=\"" << x << "\" y1=\"" << y - 4 << "\" x2=\"" << x + 18 << "\" y2=\""
          << y - 4 << "\" stroke=\"" << spanColour(k) << "\" stroke-width=\"2\"/>";
    } else {
      svg << "<rect x=\"" << x << "\" y=\"" << y - 9 << "\" width=\"18\" height=\"9\" "
          << "fill=\"#c9d7e3\"/>";
    }
    svg << "<text x=\"" << x + 24 << "\" y=\"" << y << "\">"
        << (k + 1 < spans ? "span " + std::to_string(k + 1) + ": t ≤ "
                          : std::string("bars: whole capture, t ≤ "))
        << svgFixed(sig.spans[k].end_time_seconds, 2) << " s</text>\n";
  }
  svg << "</g>\n</svg>\n";
  writeTextAtomically(path, svg.str());
}

}  // namespace il::analysis
