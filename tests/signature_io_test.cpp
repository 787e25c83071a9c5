#include "il/landscape/signature_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/random.h"

namespace il::landscape {
namespace {

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "signature_io";

Signature sample() {
  Rng rng(11);
  Signature s;
  s.scene_name = "unit";
  s.scene_hash = "0123456789abcdef";
  s.seed = 18446744073709551557ull;  // needs all 64 bits
  s.settings.bins = 5;
  s.settings.time_spans = 3;
  s.settings.scales = {0.1, 0.2, 0.3, 0.4, 1.0 / 3.0};
  s.stats.sensors = 3001;
  for (int k = 0; k < 3; ++k) {
    SpanHistograms span;
    span.end_time_seconds = 0.1 * (k + 1);
    span.samples = 1000 * (k + 1);
    span.active_sensors = 10 + k;
    for (auto& h : span.histograms) {
      h.resize(5);
      for (auto& v : h) v = rng.uniform();  // arbitrary doubles: must survive bit-exactly
    }
    s.spans.push_back(span);
  }
  return s;
}

void expectSame(const Signature& a, const Signature& b) {
  EXPECT_EQ(a.scene_name, b.scene_name);
  EXPECT_EQ(a.scene_hash, b.scene_hash);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.settings.scales, b.settings.scales);
  EXPECT_EQ(a.settings.bins, b.settings.bins);
  EXPECT_EQ(a.stats.sensors, b.stats.sensors);
  ASSERT_EQ(a.spans.size(), b.spans.size());
  for (std::size_t k = 0; k < a.spans.size(); ++k) {
    EXPECT_EQ(a.spans[k].end_time_seconds, b.spans[k].end_time_seconds);
    EXPECT_EQ(a.spans[k].samples, b.spans[k].samples);
    EXPECT_EQ(a.spans[k].histograms, b.spans[k].histograms);  // bit-exact doubles
  }
}

TEST(SignatureIo, JsonRoundTripsBitExactly) {
  const Signature s = sample();
  writeSignatureJson(kDir / "a.sig.json", s);
  const Signature r = readSignature(kDir / "a.sig.json");
  expectSame(s, r);
  EXPECT_EQ(signatureToJson(r), signatureToJson(s));
}

TEST(SignatureIo, BinaryRoundTripsBitExactlyAndIsSmaller) {
  const Signature s = sample();
  writeSignatureBinary(kDir / "a.sig", s);
  writeSignatureJson(kDir / "b.sig.json", s);
  expectSame(s, readSignature(kDir / "a.sig"));
  EXPECT_LT(std::filesystem::file_size(kDir / "a.sig"),
            std::filesystem::file_size(kDir / "b.sig.json"));
}

TEST(SignatureIo, BadFilesNameTheFileAndPath) {
  auto expectError = [](const std::string& text, const std::string& needle) {
    const auto path = kDir / "bad.sig.json";
    writeTextAtomically(path, text);
    try {
      readSignature(path);
      FAIL() << "expected IoError";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("{not json", "not valid JSON");
  expectError("{\"format_version\": 1e999}", "not valid JSON");  // out of double range
  std::string good = signatureToJson(sample());
  std::string missing = good;
  missing.replace(missing.find("\"bins\""), 6, "\"binz\"");
  expectError(missing, "/settings/bins is missing");
  std::string wrongType = good;
  wrongType.replace(wrongType.find("\"unit\""), 6, "17");
  expectError(wrongType, "/scene/name has the wrong type");
  EXPECT_THROW(readSignature(kDir / "does_not_exist.sig"), IoError);

  // A truncated binary file is rejected, not half-read.
  writeSignatureBinary(kDir / "t.sig", sample());
  std::string bytes = readFile(kDir / "t.sig");
  writeTextAtomically(kDir / "t.sig", bytes.substr(0, bytes.size() - 9));
  EXPECT_THROW(readSignature(kDir / "t.sig"), IoError);
}

}  // namespace
}  // namespace il::landscape
