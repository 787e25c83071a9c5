#include "il/analysis/svg_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace il::analysis::detail {

std::string svgFixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string svgEscaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        // XML 1.0 allows no control characters but tab, newline and carriage return, not
        // even as character references; a stray one would make the whole file unreadable.
        out +=
            static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r' ? '?' : c;
    }
  }
  return out;
}

const char* svgPaletteColour(std::size_t k) {
  static const char* kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                   "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
  return kPalette[k % 10];
}

std::string svgHeatColour(double t) {
  if (std::isnan(t)) return "rgb(190,190,190)";
  t = std::clamp(t, 0.0, 1.0);
  const int r = static_cast<int>(255 - 230 * t), g = static_cast<int>(255 - 180 * t),
            b = static_cast<int>(255 - 100 * t);
  return "rgb(" + std::to_string(r) + "," + std::to_string(g) + "," + std::to_string(b) + ")";
}

std::string svgFrame(int x, int y, int width, int height) {
  return "<rect x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\" width=\"" +
         std::to_string(width) + "\" height=\"" + std::to_string(height) +
         "\" fill=\"none\" stroke=\"#999\"/>\n";
}

std::string svgHeader(int width, int height, const std::string& title, int titleX) {
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << titleX << "\" y=\"22\" font-size=\"15\">" << svgEscaped(title)
      << "</text>\n";
  return svg.str();
}

}  // namespace il::analysis::detail
