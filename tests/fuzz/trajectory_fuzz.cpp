// libFuzzer target: the trajectory file reader (drivers/trajectory_file.cpp).
//
// Every complete chunk gets its CRC recomputed before the file is written (without that,
// almost every mutation would stop at the CRC test). The input is then read twice:
//  - as a file still being written: the first half is on disk when a TrajectoryReader
//    starts polling it, the rest is appended once next() reports the current end;
//  - whole, by readAllFrames.
// Both must agree: the same frames, or both refuse the file (the streaming contract of
// drivers/trajectory_file.h: a torn tail is "not written yet", never an error or a frame).
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "il/drivers/trajectory_file.h"

namespace {

std::uint32_t getU32(const char* p) {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= std::uint32_t{static_cast<unsigned char>(p[b])} << (8 * b);
  return v;
}

void repairCrcs(std::string& bytes) {
  constexpr std::size_t kHead = 8;  // chunk magic + payload size
  std::size_t at = il::drivers::kTrajectoryHeaderBytes;
  while (at + kHead <= bytes.size()) {
    const std::uint64_t payload = getU32(bytes.data() + at + 4);
    if (at + kHead + payload + 4 > bytes.size()) return;
    const auto* p = reinterpret_cast<const Bytef*>(bytes.data() + at + kHead);
    const std::uint32_t crc =
        static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), p, static_cast<uInt>(payload)));
    for (int b = 0; b < 4; ++b) bytes[at + kHead + payload + b] = static_cast<char>(crc >> (8 * b));
    at += kHead + payload + 4;
  }
}

bool sameFrame(const il::drivers::TrajectoryFrame& a, const il::drivers::TrajectoryFrame& b) {
  return std::memcmp(&a.time_seconds, &b.time_seconds, sizeof(double)) == 0 && a.ids == b.ids &&
         a.positions == b.positions && a.velocities == b.velocities;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace il::drivers;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  repairCrcs(bytes);
  const auto path = il::fuzz::tempDir() / "input.traj";

  // Streaming read: half the file, then the rest appended.
  const std::size_t half = bytes.size() / 2;
  il::fuzz::writeBytes(path, std::string_view(bytes).substr(0, half));
  std::vector<TrajectoryFrame> streamed;
  const bool streamOk = il::fuzz::expectIlErrors([&] {
    TrajectoryReader reader(path);
    TrajectoryFrame frame;
    while (reader.next(frame)) streamed.push_back(frame);
    {
      std::ofstream out(path, std::ios::binary | std::ios::app);
      out.write(bytes.data() + half, static_cast<std::streamsize>(bytes.size() - half));
    }
    while (reader.next(frame)) streamed.push_back(frame);
  });
  if (!streamOk) {
    // The first half may be refused before the rest exists; write it all for the whole read.
    il::fuzz::writeBytes(path, bytes);
  }

  std::vector<TrajectoryFrame> whole;
  const bool wholeOk = il::fuzz::expectIlErrors([&] { whole = readAllFrames(path); });
  if (streamOk != wholeOk) {
    il::fuzz::fail(std::string("streaming read ") + (streamOk ? "accepted" : "refused") +
                   " a file that readAllFrames " + (wholeOk ? "accepted" : "refused"));
  }
  if (streamOk) {
    if (streamed.size() != whole.size()) il::fuzz::fail("streaming read gave another frame count");
    for (std::size_t k = 0; k < whole.size(); ++k) {
      if (!sameFrame(streamed[k], whole[k])) il::fuzz::fail("streaming read gave another frame");
    }
  }
  return 0;
}
