#include "il/analysis/signature_plot.h"

#include <algorithm>
#include <cmath>
#include <sstream>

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
  const int panelW = 300, panelH = 180, margin = 36, cols = 3;
  const int width = cols * (panelW + margin) + margin;
  const int height = 2 * (panelH + margin + 16) + margin + 24;
  std::ostringstream title;
  title << sig.scene_name << " — " << landscape::fieldModeName(sig.settings.field_mode) << ", "
        << sig.settings.field_resolution << "³ cells, " << sig.full().active_sensors << " of "
        << sig.stats.sensors << " sensors active, " << sig.full().samples << " samples";
  std::ostringstream svg;
  svg << detail::svgHeader(width, height, title.str(), margin);
  const std::size_t spans = sig.spans.size();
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
        << detail::svgFrame(x0, y0 + 16, panelW, panelH) << "<g class=\"bars\">\n";
    for (int b = 0; b < bins; ++b) {
      const double v = sig.full().histograms[a][b];
      svg << "<rect x=\"" << svgFixed(x0 + b * barW + 0.5 * gap) << "\" y=\"" << svgFixed(yOf(v))
          << "\" width=\"" << svgFixed(barW - gap, 2) << "\" height=\""
          << svgFixed(y0 + 16 + panelH - yOf(v)) << "\" fill=\"#7aa6c2\"/>\n";
    }
    svg << "</g>\n<g class=\"prefixes\">\n";
    for (std::size_t k = 0; k + 1 < spans; ++k) {
      const int shade = static_cast<int>(200 - 170.0 * k / std::max<std::size_t>(1, spans - 1));
      svg << "<polyline fill=\"none\" stroke=\"rgb(" << shade << "," << shade / 2 << ",40)\" "
          << "stroke-width=\"1.2\" points=\"";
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
  svg << "<text x=\"" << margin << "\" y=\"" << height - 10
      << "\" fill=\"#555\">bars: whole capture; lines: time-span prefixes (light = early)"
      << "</text>\n</svg>\n";
  writeTextAtomically(path, svg.str());
}

}  // namespace il::analysis
