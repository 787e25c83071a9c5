#include "il/drivers/animation_loader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "il/core/error.h"
#include "il/drivers/skinned_driver.h"

using namespace il;
using namespace il::drivers;

namespace {

// Installed by scripts/setup.sh (Debian package assimp-testmodels). Missing models fail the
// tests on purpose: a skipped loader test would hide a broken setup.
const std::string kModels = "/usr/share/assimp/models/";

std::string model(const std::string& relative) {
  return kModels + relative;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string writeTestFile(const std::string& name, const std::string& bytes) {
  const std::filesystem::path dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "animation_loader";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

float boundsChange(const Aabb& a, const Aabb& b) {
  return std::max((a.min() - b.min()).cwiseAbs().maxCoeff(),
                  (a.max() - b.max()).cwiseAbs().maxCoeff());
}

template <class Error>
void expectErrorNaming(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

struct AnimatedFile {
  const char* path;
  std::size_t particles;
};

class AnimatedFiles : public ::testing::TestWithParam<AnimatedFile> {};

}  // namespace

// Each animated file of assimp-testmodels: loads, animates (bounds change over the clip),
// and a driver over it yields non-zero velocities.
TEST_P(AnimatedFiles, LoadsAnimatesAndMoves) {
  const std::string path = model(GetParam().path);
  ASSERT_TRUE(std::filesystem::exists(path))
      << path << " is missing: scripts/setup.sh installs the assimp-testmodels package";
  const SkinnedModel m = loadSkinnedModel(path);
  EXPECT_EQ(m.source, path);
  ASSERT_FALSE(m.clips.empty());
  EXPECT_GT(m.bind_mesh.triangleCount(), 0u);
  EXPECT_NO_THROW(m.validate());

  const AnimationClip& clip = m.clips[0];
  ASSERT_GT(clip.duration_seconds, 0.0);
  const Aabb first = poseMesh(m, 0, 0.0).bounds();
  const float diagonal = first.diagonal().norm();
  float change = 0.f;
  for (int k = 1; k <= 8; ++k) {
    change = std::max(change,
                      boundsChange(first, poseMesh(m, 0, clip.duration_seconds * k / 8).bounds()));
  }
  EXPECT_GT(change, 1e-2f * diagonal) << "bounding box does not change over the clip";

  SkinnedDriverSettings settings;
  settings.particle_count = GetParam().particles;
  SkinnedMeshDriver driver(m, settings);
  EXPECT_EQ(driver.particles().size(), settings.particle_count);
  float fastest = 0.f;
  const double step = clip.duration_seconds / 16;
  for (int k = 0; k < 12 && !driver.finished(); ++k) {
    driver.advance(step);
    for (const Vec3f& v : driver.particles().velocities) {
      ASSERT_TRUE(v.allFinite());
      fastest = std::max(fastest, v.norm());
    }
  }
  EXPECT_GT(fastest, 1e-3f * diagonal / static_cast<float>(clip.duration_seconds));
}

INSTANTIATE_TEST_SUITE_P(
    AssimpTestModels, AnimatedFiles,
    ::testing::Values(AnimatedFile{"BVH/01_01.bvh", 300}, AnimatedFile{"X/BCN_Epileptic.X", 2000},
                      AnimatedFile{"X/Testwuson.X", 300},
                      AnimatedFile{"glTF2/simple_skin/simple_skin.gltf", 50},
                      AnimatedFile{"FBX/animation_with_skeleton.fbx", 300},
                      AnimatedFile{"FBX/huesitos.fbx", 200},
                      AnimatedFile{"Collada/box_nested_animation.dae", 50},
                      AnimatedFile{"Collada/anims_with_full_rotations_between_keys.DAE", 300}),
    [](const auto& info) {
      std::string name = std::filesystem::path(info.param.path).stem().string();
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(AnimationLoader, BvhGetsAGeneratedBodyOnItsSkeleton) {
  const SkinnedModel m = loadSkinnedModel(model("BVH/01_01.bvh"));
  EXPECT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "Motion");
  // 2752 frames at 120 Hz (the file's "Frame Time: .0083333")
  EXPECT_NEAR(m.clips[0].duration_seconds, 2751 * 0.0083333, 1e-3);
  // CMU skeleton: 31 animated joints plus end sites; one capsule per bone of non-zero length,
  // each vertex bound rigidly to one joint.
  EXPECT_GE(m.skeleton.size(), 31u);
  EXPECT_EQ(m.skin.joints.size(), m.bind_mesh.vertexCount());
  // At the bind pose the generated body is the bind mesh.
  const TriangleMesh posed = poseMesh(m, kBindPose, 0.0);
  const float diag = m.bind_mesh.bounds().diagonal().norm();
  for (std::size_t v = 0; v < posed.vertexCount(); ++v) {
    ASSERT_LE((posed.vertices[v] - m.bind_mesh.vertices[v]).norm(), 1e-5f * diag);
  }
}

TEST(AnimationLoader, SkinnedHumanBindPoseMatchesBindMesh) {
  // BCN_Epileptic's rest pose is its bind pose: skinning at rest reproduces the merged mesh
  // of its three parts (Torso, Head, Legs) at the file's placement.
  const SkinnedModel m = loadSkinnedModel(model("X/BCN_Epileptic.X"));
  EXPECT_EQ(m.clips.size(), 1u);
  EXPECT_EQ(m.clips[0].name, "Epileptisch");
  EXPECT_NEAR(m.clips[0].duration_seconds, 15840.0 / 4800.0, 1e-9);
  EXPECT_EQ(m.bind_mesh.vertexCount(), 1170u + 1196u + 648u);
  const TriangleMesh posed = poseMesh(m, kBindPose, 0.0);
  for (std::size_t v = 0; v < posed.vertexCount(); ++v) {
    ASSERT_LE((posed.vertices[v] - m.bind_mesh.vertices[v]).norm(), 1e-4f) << "vertex " << v;
  }
}

TEST(AnimationLoader, SeveralClipsAreKeptApartAndSelectable) {
  const SkinnedModel m = loadSkinnedModel(model("X/Testwuson.X"));
  ASSERT_EQ(m.clips.size(), 3u);  // three clips over the same joints: not merged
  EXPECT_EQ(selectClip(m, "Wuson_Walk", 0, "/clip"), 1u);
  EXPECT_EQ(selectClip(m, "", 2, "/clip"), 2u);
  expectErrorNaming<ConfigError>([&] { selectClip(m, "Wuson_Dance", 0, "/drivers/0/clip"); },
                                 "Wuson_Run");
}

TEST(AnimationLoader, TruncatedFilesAreCleanErrors) {
  for (const char* relative :
       {"BVH/01_01.bvh", "X/BCN_Epileptic.X", "glTF2/simple_skin/simple_skin.gltf",
        "FBX/huesitos.fbx", "Collada/box_nested_animation.dae"}) {
    const std::string bytes = readAll(model(relative));
    ASSERT_FALSE(bytes.empty()) << relative;
    const std::string ext = std::filesystem::path(relative).extension().string();
    const std::string path =
        writeTestFile("truncated" + ext, bytes.substr(0, bytes.size() * 6 / 10));
    expectErrorNaming<IoError>([&] { loadSkinnedModel(path); }, path);
  }
  expectErrorNaming<IoError>([] { loadSkinnedModel("/nonexistent/walk.bvh"); },
                             "/nonexistent/walk.bvh");
}

TEST(AnimationLoader, NanKeysAreDataErrors) {
  std::string bytes = readAll(model("BVH/01_01.bvh"));
  const std::size_t motion = bytes.find("Frame Time:");
  ASSERT_NE(motion, std::string::npos);
  const std::size_t firstFrame = bytes.find('\n', motion) + 1;
  const std::size_t end = bytes.find(' ', firstFrame);
  bytes.replace(firstFrame, end - firstFrame, "nan");
  const std::string path = writeTestFile("nan_key.bvh", bytes);
  expectErrorNaming<DataError>([&] { loadSkinnedModel(path); }, path);
}

TEST(AnimationLoader, MissingBoneIsADataError) {
  // anim_test.x weights its cylinder to a bone "joint3" for which the file has no frame.
  expectErrorNaming<DataError>([] { loadSkinnedModel(model("X/anim_test.x")); }, "joint3");
}

TEST(AnimationLoader, FileWithoutAnimationAskedForAClip) {
  const std::string path = model("FBX/spider.fbx");
  const SkinnedModel m = loadSkinnedModel(path);  // 19 rigid parts, no animation
  EXPECT_TRUE(m.clips.empty());
  EXPECT_GT(m.bind_mesh.triangleCount(), 1000u);
  expectErrorNaming<ConfigError>([&] { selectClip(m, "walk", 0, "/drivers/0/clip"); },
                                 "no animation clips");
  expectErrorNaming<ConfigError>([&] { SkinnedMeshDriver(m, SkinnedDriverSettings{}); }, path);
}

TEST(MergeSplitClips, DisjointClipsMergeOverlappingStayApart) {
  auto clipOf = [](std::string name, std::vector<int> joints, double duration) {
    AnimationClip c{std::move(name), duration, {}};
    for (int j : joints) c.channels.push_back(JointChannel{j, {{0.0, Vec3f::Zero()}}, {}, {}});
    return c;
  };
  const std::vector<AnimationClip> merged = mergeSplitClips(
      {clipOf("a", {0}, 1.0), clipOf("b", {1, 2}, 2.0), clipOf("c", {3}, 0.5),
       clipOf("walk", {0, 1}, 3.0), clipOf("run", {1, 4}, 1.0), clipOf("empty", {}, 1.0)});
  ASSERT_EQ(merged.size(), 4u);
  EXPECT_EQ(merged[0].name, "a+b+c");
  EXPECT_EQ(merged[0].channels.size(), 4u);
  EXPECT_DOUBLE_EQ(merged[0].duration_seconds, 2.0);
  EXPECT_EQ(merged[1].name, "walk");
  EXPECT_EQ(merged[2].name, "run");  // shares joint 1 with walk
  EXPECT_EQ(merged[3].name, "empty");

  std::vector<AnimationClip> many;
  for (int j = 0; j < 6; ++j) many.push_back(clipOf("j" + std::to_string(j), {j}, 1.0));
  const auto one = mergeSplitClips(many);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "j0+j1+j2+j3+...");
  EXPECT_EQ(one[0].channels.size(), 6u);
}

TEST(GenerateBoneBody, CapsulesSurroundTheirBones) {
  SkinnedModel m;
  m.source = "chain";
  m.skeleton.joints.push_back({"root", -1, {}, Affine3f::Identity()});
  Joint knee{"knee", 0, {}, Affine3f::Identity()};
  knee.bind_local.translation = Vec3f(0, 0, 2);
  m.skeleton.joints.push_back(knee);
  Joint foot{"foot", 1, {}, Affine3f::Identity()};
  foot.bind_local.translation = Vec3f(1, 0, 0);
  foot.bind_local.rotation = Quatf(Eigen::AngleAxisf(0.5f, Vec3f::UnitY()));
  m.skeleton.joints.push_back(foot);
  BoneBodySettings body;
  body.min_radius_ratio_of_extent = 0.f;
  generateBoneBody(m, body);
  ASSERT_NO_THROW(m.validate());

  // Two bones: root->knee (length 2, radius 0.24, on joint 0), knee->foot (length 1,
  // radius 0.12, on joint 1). Every vertex lies at exactly its radius from its segment.
  const std::size_t perCapsule = 2 + 2 * body.hemisphere_rings * body.segments;
  ASSERT_EQ(m.bind_mesh.vertexCount(), 2 * perCapsule);
  const Vec3f a[2] = {Vec3f(0, 0, 0), Vec3f(0, 0, 2)};
  const Vec3f b[2] = {Vec3f(0, 0, 2), Vec3f(1, 0, 2)};
  const float r[2] = {0.24f, 0.12f};
  for (std::size_t v = 0; v < m.bind_mesh.vertexCount(); ++v) {
    const int bone = v < perCapsule ? 0 : 1;
    ASSERT_EQ(m.skin.offsets[v + 1] - m.skin.offsets[v], 1u);
    EXPECT_EQ(m.skin.joints[m.skin.offsets[v]], static_cast<std::uint32_t>(bone));
    const Vec3f& x = m.bind_mesh.vertices[v];
    const Vec3f d = b[bone] - a[bone];
    const float s = std::clamp((x - a[bone]).dot(d) / d.squaredNorm(), 0.f, 1.f);
    EXPECT_NEAR((x - (a[bone] + s * d)).norm(), r[bone], 1e-5f) << "vertex " << v;
  }
  // Closed and outward: the signed volume of each capsule is positive.
  double volume = 0.0;
  for (const auto& t : m.bind_mesh.triangles) {
    const Vec3f& p = m.bind_mesh.vertices[t[0]];
    volume += p.dot(m.bind_mesh.vertices[t[1]].cross(m.bind_mesh.vertices[t[2]])) / 6.0;
  }
  EXPECT_GT(volume, 0.0);

  SkinnedModel single;
  single.source = "single";
  single.skeleton.joints.push_back({"only", -1, {}, Affine3f::Identity()});
  EXPECT_THROW(generateBoneBody(single), DataError);
}
