// libFuzzer target: the signature readers (landscape/signature_io.cpp), both formats.
//
// An input starting with the binary magic is written to a file and read by readSignature;
// its trailing checksum is recomputed first (for format version 2), otherwise nearly every
// mutation would stop at the checksum test and the header and histogram code behind it
// would never run. Anything else goes to signatureFromJson. A signature either reader
// accepts must survive both writers: JSON and binary round trips give the same JSON text.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_util.h"
#include "il/core/hash.h"
#include "il/landscape/signature_io.h"

namespace {

constexpr char kMagic[8] = {'I', 'L', 'S', 'I', 'G', '\0', '\0', '\0'};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace il::landscape;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  const bool binary = bytes.size() >= sizeof kMagic && std::memcmp(bytes.data(), kMagic, 8) == 0;
  Signature sig;
  if (binary) {
    std::uint32_t version = 0;
    if (bytes.size() >= 24) std::memcpy(&version, bytes.data() + 8, 4);
    if (version == 2) {
      const std::uint64_t sum = il::Hasher().update(bytes.data(), bytes.size() - 8).value();
      std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
    }
    const auto path = il::fuzz::tempDir() / "input.sig";
    il::fuzz::writeBytes(path, bytes);
    if (!il::fuzz::expectIlErrors([&] { sig = readSignature(path); })) return 0;
  } else {
    if (!il::fuzz::expectIlErrors([&] { sig = signatureFromJson(bytes, "input.sig.json"); })) {
      return 0;
    }
  }

  const std::string json = signatureToJson(sig);
  const auto copy = il::fuzz::tempDir() / "roundtrip.sig";
  try {
    if (signatureToJson(signatureFromJson(json, "roundtrip.sig.json")) != json) {
      il::fuzz::fail("JSON round trip changed the signature");
    }
    writeSignatureBinary(copy, sig);
    if (signatureToJson(readSignature(copy)) != json) {
      il::fuzz::fail("binary round trip changed the signature");
    }
  } catch (const std::exception& e) {
    il::fuzz::fail("an accepted signature does not survive a round trip: " + std::string(e.what()));
  }
  return 0;
}
