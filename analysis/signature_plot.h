#pragma once
/// @file
/// @brief An SVG picture of a signature: one panel per attribute.

#include <filesystem>

#include "il/landscape/signature.h"

namespace il::analysis {

/// @brief Writes a 3 x 2 grid of histogram panels (bars: full capture; lines: the time-span
/// prefixes, light to dark), labelled with the attribute and the scene. Atomic.
/// @throw DataError naming the file when the signature has no span, or a histogram that
///        does not hold settings.bins finite values >= 0; IoError when the file cannot be written.
void writeSignatureSvg(const std::filesystem::path& path, const landscape::Signature& sig);

}  // namespace il::analysis
