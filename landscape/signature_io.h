#pragma once
/// @file
/// @brief Signature files: JSON for people (`.sig.json`) and compact binary (`.sig`).
///
/// Both carry the format version, every comparability setting and the scene hash. The
/// binary form is an 8-byte magic "ILSIG\0\0\0", u32 container version (2), u32 header
/// length n, n bytes of the same JSON without histograms, every histogram as little-endian
/// f64 ordered [span][attribute][bin], then a u64 FNV-1a checksum of all bytes before it
/// (docs/signature_format.md; version 1 files, without the checksum, are still read).
/// Readers validate what they read (validateSignature). Writes are atomic. Doubles
/// round-trip exactly in both.

#include <filesystem>
#include <string>

#include "il/landscape/signature.h"

namespace il::landscape {

/// JSON text of a signature (deterministic: same signature, same bytes).
std::string signatureToJson(const Signature& sig);
/// @param source name for error messages (a file path).
/// @throw IoError naming the source and the JSON path of a missing or ill-typed field.
Signature signatureFromJson(const std::string& text, const std::string& source);

void writeSignatureJson(const std::filesystem::path& path, const Signature& sig);
void writeSignatureBinary(const std::filesystem::path& path, const Signature& sig);

/// Reads either form, chosen by content (binary magic or JSON).
/// @throw IoError (unreadable, malformed, checksum mismatch), DataError (invalid values).
Signature readSignature(const std::filesystem::path& path);

}  // namespace il::landscape
