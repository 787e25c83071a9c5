#include "il/scenes/procedural.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "il/core/atomic_file.h"
#include "il/core/closest_point.h"
#include "il/core/error.h"
#include "il/core/surface_sampling.h"
#include "il/scenes/scene.h"

namespace il::scenes {
namespace {

// ---- independent geometric checks -------------------------------------------------------

/// Triangles grouped into connected parts (triangles sharing a vertex index).
std::vector<TriangleMesh> components(const TriangleMesh& m) {
  std::vector<std::uint32_t> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : m.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<std::uint32_t, TriangleMesh> parts;
  std::map<std::uint32_t, std::map<std::uint32_t, std::uint32_t>> remap;
  for (const auto& t : m.triangles) {
    const std::uint32_t root = find(t[0]);
    TriangleMesh& part = parts[root];
    auto& map = remap[root];
    std::array<std::uint32_t, 3> local{};
    for (int k = 0; k < 3; ++k) {
      const auto [it, added] = map.emplace(t[k], static_cast<std::uint32_t>(part.vertices.size()));
      if (added) part.vertices.push_back(m.vertices[t[k]]);
      local[k] = it->second;
    }
    part.triangles.push_back(local);
  }
  std::vector<TriangleMesh> out;
  for (auto& [root, part] : parts) out.push_back(std::move(part));
  return out;
}

/// Every directed edge once and its reverse once: closed, manifold, consistently wound.
std::string closednessProblem(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    if (n != 1) return "edge used twice in the same direction";
    if (!directed.count({e.second, e.first})) return "open edge";
  }
  return "";
}

/// Surface samples stepped `depth` into the material whose closest surface is an
/// opposite-facing wall nearer than `depth`: a wall thinner than 2 * depth. Samples near a
/// convex edge find the adjacent face (about perpendicular) instead and do not count.
int thinWallSamples(const TriangleMesh& m, double depth, std::uint64_t seed, int perPart) {
  int thin = 0;
  for (const TriangleMesh& part : components(m)) {
    const SurfaceQuery query(part);
    const AreaSampler sampler(part);
    Rng rng(seed);
    for (int i = 0; i < perPart; ++i) {
      const SurfaceSample s = sampler.sample(rng);
      const Vec3f n = part.faceNormal(s.triangle);
      const Vec3f q = s.position(part) - static_cast<float>(depth) * n;
      const SurfacePoint c = query.closest(q);
      if (c.distance < depth - 2e-4 && part.faceNormal(c.triangle).dot(n) < -0.5f) ++thin;
    }
  }
  return thin;
}

/// First hit of a ray (Möller-Trumbore over every triangle).
struct Hit {
  double t;
  Vec3f normal;
};
std::optional<Hit> castRay(const TriangleMesh& m, const Vec3d& o, const Vec3d& d) {
  std::optional<Hit> best;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    const Vec3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                c = m.vertices[t[2]].cast<double>();
    const Vec3d e1 = b - a, e2 = c - a, p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-15) continue;
    const Vec3d s = o - a;
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double dist = e2.dot(q) / det;
    if (dist > 0 && (!best || dist < best->t)) best = Hit{dist, m.faceNormal(i)};
  }
  return best;
}

// ---- the instances every family is checked at -------------------------------------------

std::string withValue(const BuiltinParameter& p, double v) {
  if (!p.choices.empty()) return p.name + "=" + p.choices[static_cast<std::size_t>(v)];
  std::ostringstream s;
  s.precision(17);
  s << p.name << "=" << v;
  return s.str();
}

/// Default, 20 seeds, every parameter at its minimum, at its maximum, and each choice.
std::vector<std::string> instances(const BuiltinFamily& f) {
  std::vector<std::string> specs{f.name};
  for (int seed = 0; seed < 20; ++seed) specs.push_back(f.name + "?seed=" + std::to_string(seed));
  std::string lo = f.name, hi = f.name;
  for (const auto& p : f.parameters) {
    lo += (lo == f.name ? "?" : "&") + withValue(p, p.min);
    hi += (hi == f.name ? "?" : "&") + withValue(p, p.max);
    for (std::size_t c = 0; c < p.choices.size(); ++c) {
      specs.push_back(f.name + "?" + withValue(p, static_cast<double>(c)));
    }
  }
  if (!f.parameters.empty()) {
    specs.push_back(lo);
    specs.push_back(hi);
  }
  return specs;
}

TEST(Procedural, EveryInstanceIsValidClosedCanonicalAndInItsSizeRange) {
  int checked = 0;
  for (const BuiltinFamily& f : builtinFamilyTable()) {
    for (const std::string& spec : instances(f)) {
      SCOPED_TRACE(spec);
      const TriangleMesh m = builtinMesh("builtin:" + spec);
      ASSERT_NO_THROW(m.validate(spec));
      for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        ASSERT_GT(m.triangleArea(t), 1e-9f) << "degenerate triangle " << t;
      }
      const Aabb box = m.bounds();
      const Vec3f centre = box.center(), size = box.sizes();
      EXPECT_NEAR(centre.x(), 0.f, 1e-4f);
      if (f.name == "cup_handle") {
        EXPECT_NEAR(box.min().y(), -0.5f * size.x(), 1e-4f);  // centred on the cup's axis
      } else {
        EXPECT_NEAR(centre.y(), 0.f, 1e-4f);
      }
      if (f.name == "sphere") {
        EXPECT_NEAR(centre.z(), 0.f, 1e-4f);  // a driver shape, centred at the origin
      } else {
        EXPECT_NEAR(box.min().z(), 0.f, 1e-4f);
      }
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(size[a], f.min_size[a] - 1e-3f) << "axis " << a;
        EXPECT_LE(size[a], f.max_size[a] + 1e-3f) << "axis " << a;
      }
      for (const TriangleMesh& part : components(m)) {
        EXPECT_EQ(closednessProblem(part), "");
        EXPECT_GT(part.signedVolume(), 0.0);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(Procedural, WallCheckerFindsAThinWall) {
  // The measurement itself must be able to fail: a cup with 0.012 m walls is too thin.
  EXPECT_GT(thinWallSamples(makeCup(0.15f, 0.25f, 0.012f), 0.0099, 1, 2000), 50);
  EXPECT_EQ(thinWallSamples(makeCup(0.15f, 0.25f, 0.02f), 0.0099, 1, 2000), 0);
}

TEST(Procedural, ContainerWallsAreAtLeastTwoParticleRadiiThick) {
  for (const BuiltinFamily& f : builtinFamilyTable()) {
    if (!f.thick_walls) continue;
    const auto all = instances(f);
    // Default, two seeds, all-min and all-max.
    for (const std::string& spec : {all[0], all[1], all[2], all[all.size() - 2], all.back()}) {
      SCOPED_TRACE(spec);
      EXPECT_EQ(thinWallSamples(builtinMesh(spec), 0.0099, 7, 600), 0);
    }
  }
}

TEST(Procedural, HoldersOpenUpwardsAndSheddersDoNot) {
  int holders = 0;
  for (const BuiltinFamily& f : builtinFamilyTable()) {
    if (!f.thick_walls || f.name == "paddle" || f.name == "bicycle") continue;
    for (const std::string& spec : instances(f)) {
      SCOPED_TRACE(spec);
      const TriangleMesh m = builtinMesh(spec);
      const double top = m.bounds().max().z() + 1.0;
      const auto down = [&](double x, double y) {
        const auto hit = castRay(m, Vec3d(x, y, top), Vec3d(0, 0, -1));
        return hit ? std::optional<std::pair<double, Vec3f>>({top - hit->t, hit->normal})
                   : std::nullopt;
      };
      const double height = m.bounds().sizes().z();
      if (f.holds_fluid) {
        // Down the centre line and 0.028 m off it (the opening is >= 0.03 m in radius) the
        // first surface met is the inner bottom: facing up, low in the object, above the floor.
        for (int k = 0; k < 9; ++k) {
          // Angles off the meshes' vertex fans, so that no ray runs along an edge.
          const double a = (k + 0.37) * std::numbers::pi / 4, r = k == 0 ? 0.001 : 0.028;
          const auto hit = down(r * std::cos(a), r * std::sin(a));
          ASSERT_TRUE(hit.has_value());
          EXPECT_GT(hit->second.z(), 0.99f);
          EXPECT_GE(hit->first, 0.0199);  // the inner bottom, a wall above the floor
          EXPECT_LT(hit->first, 0.035);
          EXPECT_GT(height - hit->first, 0.5 * height);
        }
        ++holders;
      } else if (f.name == "plate") {
        const auto hit = down(0, 0);
        ASSERT_TRUE(hit.has_value());
        EXPECT_LT(m.bounds().max().z() - hit->first, 0.04);  // a shallow dish at most
      } else if (f.name == "dome") {
        const auto hit = down(0, 0);  // the outside of the top
        ASSERT_TRUE(hit.has_value());
        EXPECT_GT(hit->first, 0.9 * height);
      } else if (f.name == "board") {
        const auto hit = down(0, 0);  // the sloping top, halfway up
        ASSERT_TRUE(hit.has_value());
        EXPECT_GT(hit->first, 0.2 * height);
        EXPECT_LT(hit->first, 0.8 * height);
        EXPECT_LT(hit->second.z(), 0.97f);
      } else {
        EXPECT_FALSE(down(0, 0).has_value()) << "funnel, tube and ring let fluid through";
      }
    }
  }
  EXPECT_EQ(holders, 6 * 23);  // six holder families, 23 instances each
}

TEST(Procedural, SameSeedSameMeshDifferentSeedDifferentMesh) {
  for (const std::string& name : builtinMeshNames()) {
    SCOPED_TRACE(name);
    const TriangleMesh a = builtinMesh(name + "?seed=11"), b = builtinMesh(name + "?seed=11");
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_NE(builtinMesh(name + "?seed=12").vertices, a.vertices);
    EXPECT_NE(builtinMesh(name).vertices, a.vertices);
  }
  // An override leaves the other draws of the seed alone.
  const auto values = resolveBuiltinParameters(parseBuiltinSpec("chair?seed=5"));
  const auto pinned = resolveBuiltinParameters(parseBuiltinSpec("chair?seed=5&legs=pedestal"));
  ASSERT_EQ(values.size(), pinned.size());
  for (std::size_t i = 0; i + 1 < values.size(); ++i) EXPECT_EQ(values[i], pinned[i]);
  EXPECT_EQ(pinned.back(), 2.0);
}

TEST(Procedural, SeedsVaryTheStructureNotOnlyTheSizes) {
  for (const std::string name : {"chair", "bench", "bed", "car"}) {
    std::set<std::size_t> triangleCounts;
    std::set<float> heights;
    for (int s = 0; s < 20; ++s) {
      const TriangleMesh m = builtinMesh(name + std::string("?seed=") + std::to_string(s));
      triangleCounts.insert(m.triangleCount());
      heights.insert(m.bounds().sizes().z());
    }
    EXPECT_GE(heights.size(), 15u) << name;
    if (std::string(name) != "car") {
      EXPECT_GE(triangleCounts.size(), 2u) << name;
    }
  }
}

TEST(Procedural, DefaultsKeepTheLegacyMeshesBitForBit) {
  const auto same = [](const TriangleMesh& a, const TriangleMesh& b) {
    return a.vertices == b.vertices && a.triangles == b.triangles;
  };
  EXPECT_TRUE(same(builtinMesh("chair"), makeChair()));
  EXPECT_TRUE(same(builtinMesh("builtin:cup"), makeCup()));
  EXPECT_TRUE(same(builtinMesh("car"), makeCar()));
  EXPECT_TRUE(same(builtinMesh("car?style=sedan&length=1"), makeCar()));
  EXPECT_TRUE(same(builtinMesh("box"), makeBox(Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0, 0, 0.25f))));
  EXPECT_TRUE(same(builtinMesh("cylinder"), makeCylinder(0.15f, 0.5f)));
  EXPECT_TRUE(same(builtinMesh("sphere"), makeSphere(0.15f)));
  EXPECT_TRUE(
      same(builtinMesh("paddle"), makeBox(Vec3f(0.02f, 0.08f, 0.25f), Vec3f(0, 0, 0.125f))));
}

TEST(Procedural, DefaultSizesMatchTheDocumentedObjects) {
  const auto size = [](const std::string& spec) -> Vec3f {
    return builtinMesh(spec).bounds().sizes();
  };
  EXPECT_TRUE(size("cup").isApprox(Vec3f(0.3f, 0.3f, 0.25f), 1e-3f));
  EXPECT_TRUE(size("bench").isApprox(Vec3f(0.4f, 1.2f, 0.45f), 1e-3f));
  EXPECT_TRUE(size("floor").isApprox(Vec3f(3.f, 3.f, 0.05f), 1e-3f));
  const Vec3f bed = size("bed");
  EXPECT_NEAR(bed.x(), 2.0f, 1e-3f);
  EXPECT_NEAR(bed.y(), 1.0f, 1e-3f);
  EXPECT_NEAR(bed.z(), 0.9f, 1e-3f);  // headboard; the mattress top is at 0.5 m
  EXPECT_NEAR(size("bottle").z(), 0.3f, 1e-3f);
  EXPECT_NEAR(size("bottle").x(), 0.14f, 1e-3f);
  EXPECT_NEAR(size("plane").x(), 1.0f, 1e-3f);
  EXPECT_NEAR(size("plane").y(), 0.8f, 1e-3f);
  EXPECT_NEAR(size("bicycle").x(), 1.0f, 1e-3f);
}

template <typename F>
void expectConfigError(F&& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    for (const auto& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " / " << n;
    }
  }
}

TEST(Procedural, BadSpecsAreConfigErrorsNamingTheSpec) {
  expectConfigError([] { builtinMesh("builtin:nope"); }, {"builtin:nope", "bicycle", "chair"});
  expectConfigError([] { builtinMesh("chair?seed=x"); }, {"builtin:chair?seed=x", "seed", "'x'"});
  expectConfigError([] { builtinMesh("chair?seed=-1"); }, {"seed=-1"});
  expectConfigError([] { builtinMesh("chair?seed=18446744073709551616"); }, {"seed"});
  expectConfigError([] { builtinMesh("chair?colour=red"); },
                    {"chair?colour=red", "colour", "seat_height", "legs"});
  expectConfigError([] { builtinMesh("chair?seat_height=2"); },
                    {"seat_height", "'2'", "0.38", "0.52"});
  expectConfigError([] { builtinMesh("chair?seat_height=nan"); }, {"seat_height"});
  expectConfigError([] { builtinMesh("chair?legs=5"); }, {"legs", "pedestal"});
  expectConfigError([] { builtinMesh("chair?seed=1&seed=2"); }, {"twice"});
  expectConfigError([] { builtinMesh("chair?"); }, {"key=value"});
  expectConfigError([] { builtinMesh("chair?seed=1&"); }, {"key=value"});
  expectConfigError([] { demoFamilies("juggling"); }, {"juggling"});
  EXPECT_EQ(parseBuiltinSpec("builtin:cup?seed=18446744073709551615").seed,
            std::optional<std::uint64_t>(18446744073709551615ull));
}

TEST(Procedural, ScenesReportBadBuiltinSpecsWithTheJsonPath) {
  const auto dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "procedural";
  const auto write = [&](const std::string& mesh) {
    const auto path = dir / "scene.json";
    writeTextAtomically(path, R"({"object": {"mesh": ")" + mesh +
                                  R"("}, "drivers": [{"type": "rigid", "mesh": "builtin:sphere",
                                  "keyframes": [{"time_seconds": 0}]}]})");
    return path;
  };
  expectConfigError([&] { loadScene(write("builtin:chair?seed=x")); },
                    {"/object/mesh", "builtin:chair?seed=x"});
  expectConfigError([&] { loadScene(write("builtin:teapot?seed=1")); },
                    {"/object/mesh names unknown builtin 'teapot'"});
  const Scene s = loadScene(write("builtin:bed?seed=3&footboard=yes"));
  const TriangleMesh loaded = s.object.load();
  EXPECT_EQ(loaded.vertices, builtinMesh("bed?seed=3&footboard=yes").vertices);
}

TEST(Procedural, LibraryScenesStillParseAndLoadTheirMeshes) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(IL_SOURCE_DIR) / "scenes/library")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const Scene s = loadScene(entry.path());
    EXPECT_NO_THROW(s.object.load());
    ++scenes;
  }
  EXPECT_GE(scenes, 5);
}

TEST(Procedural, EveryBuiltinSpecInTheShippedJsonFilesBuilds) {
  // Scenes and dataset definitions written by hand must name real families and parameters.
  int specs = 0;
  for (const char* folder : {"scenes/library", "scenes/datasets"}) {
    const auto dir = std::filesystem::path(IL_SOURCE_DIR) / folder;
    if (!std::filesystem::exists(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".json") continue;
      std::ifstream in(entry.path());
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      for (std::size_t at = text.find("\"builtin:"); at != std::string::npos;
           at = text.find("\"builtin:", at + 1)) {
        const std::string spec = text.substr(at + 1, text.find('"', at + 1) - at - 1);
        SCOPED_TRACE(entry.path().string() + ": " + spec);
        EXPECT_NO_THROW(builtinMesh(spec).validate(spec));
        ++specs;
      }
    }
  }
  EXPECT_GE(specs, 5);
}

TEST(Procedural, FamilyTablesAreConsistent) {
  const auto names = builtinMeshNames();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const auto& f : builtinFamilies()) {
    EXPECT_NE(std::find(names.begin(), names.end(), f), names.end()) << f;
  }
  EXPECT_EQ(builtinFamilies().size() + 4, names.size());
  std::set<std::string> datasets;
  for (const DemoFamily& d : demoFamilies()) {
    SCOPED_TRACE(d.family);
    const BuiltinFamily& f = builtinFamily(d.family);
    datasets.insert(d.dataset);
    if (d.dataset == "pouring") {
      EXPECT_TRUE(f.thick_walls);
      EXPECT_EQ(f.holds_fluid, d.label == "holds");
    }
  }
  EXPECT_EQ(datasets, (std::set<std::string>{"body", "grasping", "pouring", "wind_tunnel"}));
  for (const std::string& dataset : datasets) {
    std::set<std::string> labels;
    for (const auto& d : demoFamilies(dataset)) labels.insert(d.label);
    EXPECT_GE(labels.size(), 2u) << dataset;
  }
}

}  // namespace
}  // namespace il::scenes
