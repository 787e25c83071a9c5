#include "il/landscape/signature_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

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
      double sum = 0.0;
      for (auto& v : h) sum += (v = rng.uniform());  // arbitrary doubles: survive bit-exactly
      for (auto& v : h) v /= sum;                    // with unit sum, as the format says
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
  // Files of another kind say what they are.
  expectError("v 0 0 0\nf 1 2 3\n", "not a signature (no binary signature header, no JSON object)");
  expectError("", "not a signature");
  expectError(R"({"object": {"mesh": "builtin:cup"}, "drivers": []})", "a scene, not a signature");
  expectError(R"({"template": "sit_chair", "objects": []})", "a dataset spec, not a signature");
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

// Regression (hostile input): bit flips in the histograms were accepted, and NaN, inf or
// negative values loaded (compare of an all-NaN signature printed 0).
TEST(SignatureIo, BinaryChecksumCatchesAnyChangedByte) {
  std::filesystem::create_directories(kDir);
  writeSignatureBinary(kDir / "c.sig", sample());
  const std::string bytes = readFile(kDir / "c.sig");
  ASSERT_EQ(bytes[8], 2);  // container version 2: with checksum
  EXPECT_NO_THROW(readSignature(kDir / "c.sig"));
  // One bit in the histograms (an ordinary-looking double) and one in the header.
  for (std::size_t at : {bytes.size() - 8 - 3, std::size_t{20}}) {
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    writeTextAtomically(kDir / "flipped.sig", flipped);
    try {
      readSignature(kDir / "flipped.sig");
      FAIL() << "a flipped bit at byte " << at << " was accepted";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
    }
  }
}

TEST(SignatureIo, VersionOneFilesWithoutChecksumAreStillRead) {
  std::filesystem::create_directories(kDir);
  writeSignatureBinary(kDir / "v2.sig", sample());
  std::string v1 = readFile(kDir / "v2.sig");
  v1.resize(v1.size() - 8);  // what version 1 wrote: no checksum
  v1[8] = 1;
  writeTextAtomically(kDir / "v1.sig", v1);
  expectSame(readSignature(kDir / "v1.sig"), sample());
  v1[8] = 3;
  writeTextAtomically(kDir / "v3.sig", v1);
  EXPECT_THROW(readSignature(kDir / "v3.sig"), IoError);
}

TEST(SignatureIo, InvalidHistogramsAreRefusedOnLoadAndByDistance) {
  std::filesystem::create_directories(kDir);
  // Binary files carry any double (JSON writes NaN as null, a type error on reading).
  const auto message = [](const Signature& s) {
    writeSignatureBinary(kDir / "bad.sig", s);
    try {
      readSignature(kDir / "bad.sig");
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  Signature nan = sample();
  nan.spans[1].histograms[3][2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(nan).find("/spans/1/histograms/vorticity/2 is nan"), std::string::npos)
      << message(nan);
  Signature negative = sample();
  negative.spans[0].histograms[0][0] = -0.5;
  negative.spans[0].histograms[0][1] += 0.5;
  EXPECT_NE(message(negative).find("/spans/0/histograms/tensor_magnitude/0 is -0.5"),
            std::string::npos);
  writeSignatureJson(kDir / "bad.sig.json", negative);
  EXPECT_THROW(readSignature(kDir / "bad.sig.json"), DataError);
  Signature unnormalised = sample();
  unnormalised.spans[2].histograms[5][0] += 0.25;
  EXPECT_NE(message(unnormalised).find("/spans/2/histograms/orientation sums to 1.25"),
            std::string::npos);
  Signature ghost = sample();
  ghost.spans[0].active_sensors = 0;
  EXPECT_NE(message(ghost).find("the span saw no sensor"), std::string::npos);

  // distance() refuses them too, whatever their source.
  EXPECT_THROW(distance(nan, sample(), {}, 1), DataError);
  EXPECT_NO_THROW(distance(nan, sample(), {}, 0));  // span 0 is valid
  Signature allNan = sample();
  for (auto& span : allNan.spans)
    for (auto& h : span.histograms)
      for (auto& v : h) v = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(distance(allNan, sample()), DataError);
}

}  // namespace
}  // namespace il::landscape
