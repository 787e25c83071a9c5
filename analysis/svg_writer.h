#pragma once
/// @file
/// @brief Internal helpers shared by the plain-SVG plots (signature_plot.cpp,
/// analysis_plots.cpp): number formatting, text escaping, the palette and the page header.
/// Not part of the public API. Written by hand because none of the listed libraries writes
/// SVG, and the plots need only a handful of elements.

#include <cstddef>
#include <string>

namespace il::analysis::detail {

/// @brief `v` with `digits` decimals ("%.*f"): SVG coordinates need no more than 0.1 px.
std::string svgFixed(double v, int digits = 1);

/// @brief Text safe inside SVG elements and attributes (<, >, &, " escaped; control
/// characters other than tab and newlines, which XML forbids, become '?'): item names,
/// labels and scene names come from users.
std::string svgEscaped(const std::string& text);

/// @brief Colour of class or curve `k`: a qualitative palette (Tableau 10), cycled.
const char* svgPaletteColour(std::size_t k);

/// @brief Heat-map colour "rgb(r,g,b)" for t in [0, 1]: white (0) to dark blue (1); t
/// outside is clamped, NaN (a missing value) is grey.
std::string svgHeatColour(double t);

/// @brief The grey outline of a plot area: a `<rect>` element (pixels) and a newline.
std::string svgFrame(int x, int y, int width, int height);

/// @brief The opening `<svg>` element (viewBox = the page, so that it scales), a white
/// background and the (escaped) title at (titleX, 22), all in pixels. The caller closes the
/// document with "</svg>\n".
std::string svgHeader(int width, int height, const std::string& title, int titleX);

}  // namespace il::analysis::detail
