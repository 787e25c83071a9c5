#include "il/drivers/replay_driver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "il/core/error.h"
#include "il/drivers/trajectory_file.h"

namespace il::drivers {
namespace {

namespace fs = std::filesystem;

fs::path outputPath(const std::string& name) {
  const fs::path dir = fs::path(IL_TEST_OUTPUT_DIR) / "replay_driver_test";
  fs::create_directories(dir);
  return dir / name;
}

struct State {
  Vec3f position, velocity;
};

std::map<ParticleId, State> byId(const ParticleView& view) {
  std::map<ParticleId, State> out;
  for (std::size_t i = 0; i < view.size(); ++i) {
    out[view.ids[i]] = {view.positions[i], view.velocities[i]};
  }
  return out;
}

TrajectoryFrame frame(double t, std::vector<ParticleId> ids) {
  TrajectoryFrame f;
  f.time_seconds = t;
  f.ids = std::move(ids);
  for (ParticleId id : f.ids) {
    // Distinct, time-dependent values so that a mix-up of ids or frames shows.
    const float s = static_cast<float>(id);
    const float tt = static_cast<float>(t);
    f.positions.emplace_back(s + tt, 2.f * s - 3.f * tt, 0.5f * s * tt);
    f.velocities.emplace_back(1.f + tt, -s, s * tt);
  }
  return f;
}

/// Frames at 0, 0.1, 0.2 s; ids unsorted; id 4 only in frame 1, id 5 born in frame 2.
std::vector<TrajectoryFrame> sampleFrames() {
  return {frame(0.0, {3, 1, 2}), frame(0.1, {2, 4, 1, 3}), frame(0.2, {1, 5, 3, 2})};
}

fs::path writeFile(const std::string& name, const std::vector<TrajectoryFrame>& frames) {
  const fs::path path = outputPath(name);
  TrajectoryWriter writer(path);
  for (const auto& f : frames) writer.writeFrame(f.time_seconds, f.view());
  return path;
}

void expectViewIsFrame(const ParticleView& view, const TrajectoryFrame& f) {
  ASSERT_TRUE(view.consistent());
  const auto got = byId(view);
  const auto want = byId(f.view());
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [id, s] : want) {
    ASSERT_TRUE(got.count(id)) << "id " << id;
    EXPECT_EQ(got.at(id).position, s.position) << "id " << id;  // exact
    EXPECT_EQ(got.at(id).velocity, s.velocity) << "id " << id;
  }
}

TEST(ReplayDriver, ReproducesFramesExactlyAtTheirTimes) {
  const auto frames = sampleFrames();
  ReplayDriver driver(writeFile("exact.iltraj", frames));
  EXPECT_EQ(driver.kind(), "replay");
  expectViewIsFrame(driver.particles(), frames[0]);
  driver.advance(0.1);
  expectViewIsFrame(driver.particles(), frames[1]);
  driver.advance(0.1);
  expectViewIsFrame(driver.particles(), frames[2]);
  // The view is in id order.
  const ParticleView view = driver.particles();
  EXPECT_TRUE(std::is_sorted(view.ids.begin(), view.ids.end()));
}

TEST(ReplayDriver, ClockSummedFromStepsLandsOnFrames) {
  // Frames at k * 0.1 s, each with a particle born in it. Summing 0.1 ten times misses
  // most k * 0.1 by an ulp; without the tolerance the driver would interpolate just before
  // a frame and drop the newborn particle.
  std::vector<TrajectoryFrame> frames;
  std::vector<ParticleId> ids;
  for (int k = 0; k <= 10; ++k) {
    ids.push_back(static_cast<ParticleId>(100 + k));
    frames.push_back(frame(k * 0.1, ids));
  }
  const fs::path path = writeFile("summed_clock.iltraj", frames);
  ReplayDriver driver(path);
  int missed = 0;
  for (int k = 1; k <= 10; ++k) {
    driver.advance(0.1);
    missed += driver.timeSeconds() != k * 0.1;
    expectViewIsFrame(driver.particles(), frames[static_cast<std::size_t>(k)]);
  }
  EXPECT_GT(missed, 0);  // the case really arises
  EXPECT_TRUE(driver.finished());
}

TEST(ReplayDriver, InterpolatesLinearlyBetweenFrames) {
  const auto frames = sampleFrames();
  ReplayDriver driver(writeFile("halfway.iltraj", frames));
  driver.advance(0.05);  // halfway between frames 0 and 1
  auto got = byId(driver.particles());
  const auto a = byId(frames[0].view()), b = byId(frames[1].view());
  ASSERT_EQ(got.size(), 3u);  // ids 1, 2, 3: id 4 is only in frame 1
  for (const ParticleId id : {1, 2, 3}) {
    const Vec3f p = 0.5f * (a.at(id).position + b.at(id).position);
    const Vec3f v = 0.5f * (a.at(id).velocity + b.at(id).velocity);
    EXPECT_LT((got.at(id).position - p).norm(), 1e-6f) << "id " << id;
    EXPECT_LT((got.at(id).velocity - v).norm(), 1e-6f) << "id " << id;
  }

  driver.advance(0.075);  // t = 0.125: a quarter of the way from frame 1 to frame 2
  got = byId(driver.particles());
  const auto c = byId(frames[2].view());
  EXPECT_EQ(got.size(), 3u);  // id 4 dies, id 5 is born: neither appears
  EXPECT_FALSE(got.count(4));
  EXPECT_FALSE(got.count(5));
  for (const ParticleId id : {1, 2, 3}) {
    const Vec3f p = 0.75f * b.at(id).position + 0.25f * c.at(id).position;
    EXPECT_LT((got.at(id).position - p).norm(), 1e-5f) << "id " << id;
  }
}

TEST(ReplayDriver, ParticlesInOnlyOneFrameAreOmittedBetweenFrames) {
  const auto frames = std::vector<TrajectoryFrame>{frame(0.0, {1, 2}), frame(1.0, {3, 4})};
  ReplayDriver driver(writeFile("disjoint.iltraj", frames));
  EXPECT_EQ(driver.particles().size(), 2u);
  driver.advance(0.5);
  EXPECT_TRUE(driver.particles().empty());
  driver.advance(0.5);
  expectViewIsFrame(driver.particles(), frames[1]);
}

TEST(ReplayDriver, EmptyBeforeTheFirstFrameAndFinishedAtTheLast) {
  const auto frames = std::vector<TrajectoryFrame>{frame(0.5, {1, 2}), frame(1.0, {1, 2})};
  ReplayDriver driver(writeFile("late_start.iltraj", frames));
  EXPECT_TRUE(driver.particles().empty());
  EXPECT_FALSE(driver.finished());
  driver.advance(0.25);
  EXPECT_TRUE(driver.particles().empty());
  driver.advance(0.25);
  expectViewIsFrame(driver.particles(), frames[0]);
  driver.advance(0.25);
  EXPECT_FALSE(driver.finished());
  EXPECT_EQ(driver.particles().size(), 2u);
  driver.advance(0.25);  // at the last frame: its particles, and nothing more to come
  EXPECT_TRUE(driver.finished());
  expectViewIsFrame(driver.particles(), frames[1]);
  driver.advance(0.25);
  EXPECT_TRUE(driver.finished());
  EXPECT_TRUE(driver.particles().empty());
}

TEST(ReplayDriver, TimeOffsetShiftsPlayback) {
  const auto frames = sampleFrames();
  ReplaySettings settings;
  settings.time_offset_seconds = 0.1;
  ReplayDriver driver(writeFile("offset.iltraj", frames), settings);
  EXPECT_DOUBLE_EQ(driver.fileTimeSeconds(), 0.1);
  expectViewIsFrame(driver.particles(), frames[1]);
  driver.advance(0.1);
  expectViewIsFrame(driver.particles(), frames[2]);
  EXPECT_TRUE(driver.finished());

  settings.time_offset_seconds = -0.2;  // starts 0.2 s before the file does
  ReplayDriver early(writeFile("offset_neg.iltraj", frames), settings);
  EXPECT_TRUE(early.particles().empty());
  early.advance(0.2);
  expectViewIsFrame(early.particles(), frames[0]);
}

TEST(ReplayDriver, EmptyFileIsFinished) {
  ReplayDriver driver(writeFile("empty.iltraj", {}));
  EXPECT_TRUE(driver.finished());
  EXPECT_TRUE(driver.particles().empty());
}

TEST(ReplayDriver, FollowsAFileStillBeingWritten) {
  const auto frames = sampleFrames();
  const fs::path path = outputPath("live.iltraj");
  TrajectoryWriter writer(path);
  writer.writeFrame(frames[0].time_seconds, frames[0].view());
  ReplayDriver driver(path);
  EXPECT_TRUE(driver.finished());  // all there is so far
  writer.writeFrame(frames[1].time_seconds, frames[1].view());
  driver.advance(0.05);
  EXPECT_FALSE(driver.finished());
  EXPECT_EQ(driver.particles().size(), 3u);
  writer.writeFrame(frames[2].time_seconds, frames[2].view());
  driver.advance(0.15);
  expectViewIsFrame(driver.particles(), frames[2]);
  EXPECT_TRUE(driver.finished());
}

TEST(ReplayDriver, CorruptFrameDuringPlaybackIsARuntimeFailure) {
  const fs::path path = writeFile("corrupt.iltraj", sampleFrames());
  std::vector<unsigned char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  bytes[bytes.size() - 10] ^= 0xFF;  // inside the last frame
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  ReplayDriver driver(path);  // frames 0 and 1 are fine
  try {
    driver.advance(0.15);
    FAIL() << "expected RuntimeFailure";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.iltraj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
}

TEST(ReplaySettings, ValidationNamesTheField) {
  ReplaySettings s;
  s.time_offset_seconds = std::nan("");
  try {
    s.validate("/drivers/0");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/drivers/0/time_offset_seconds"), std::string::npos);
  }
  s = {};
  s.time_tolerance_seconds = -1.0;
  EXPECT_THROW(s.validate(), ConfigError);
  EXPECT_THROW(ReplayDriver(outputPath("never_opened.iltraj"), s), ConfigError);
  EXPECT_THROW(ReplayDriver(outputPath("missing.iltraj")), IoError);
}

}  // namespace
}  // namespace il::drivers
