#pragma once
/// @file
/// @brief An SVG picture of a signature: one panel per attribute.

#include <filesystem>

#include "landscape/signature.h"

namespace il::landscape {

/// @brief Writes a 3 x 2 grid of histogram panels (bars: full capture; lines: the time-span
/// prefixes, light to dark), labelled with the attribute and the scene. Atomic.
void writeSignatureSvg(const std::filesystem::path& path, const Signature& sig);

}  // namespace il::landscape
