#include "il/scenes/procedural.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <sstream>

#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/core/random.h"
#include "il/scenes/procedural_parts.h"

namespace il::scenes {

TriangleMesh makeBox(const Vec3f& size, const Vec3f& centre) {
  TriangleMesh m;
  const Vec3f h = 0.5f * size;
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back(centre + Vec3f((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                        (i & 4) ? h.z() : -h.z()));
  }
  // Outward winding, two triangles per face.
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TriangleMesh makeSphere(float radius, int segments, int rings) {
  TriangleMesh m;
  const float pi = std::numbers::pi_v<float>;
  m.vertices.push_back(Vec3f(0, 0, radius));
  for (int r = 1; r < rings; ++r) {
    const float theta = pi * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.f * pi * static_cast<float>(s) / static_cast<float>(segments);
      m.vertices.push_back(radius * Vec3f(std::sin(theta) * std::cos(phi),
                                          std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  m.vertices.push_back(Vec3f(0, 0, -radius));
  const auto ring = [&](int r, int s) {
    return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
  };
  const auto south = static_cast<std::uint32_t>(m.vertices.size() - 1);
  for (int s = 0; s < segments; ++s) {
    m.triangles.push_back({0, ring(1, s), ring(1, s + 1)});
    for (int r = 1; r < rings - 1; ++r) {
      m.triangles.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      m.triangles.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
    m.triangles.push_back({ring(rings - 1, s), south, ring(rings - 1, s + 1)});
  }
  return m;
}

TriangleMesh makeCylinder(float radius, float height, int segments) {
  TriangleMesh m;
  const float pi = std::numbers::pi_v<float>;
  for (int s = 0; s < segments; ++s) {
    const float phi = 2.f * pi * static_cast<float>(s) / static_cast<float>(segments);
    const Vec3f p(radius * std::cos(phi), radius * std::sin(phi), 0.f);
    m.vertices.push_back(p);
    m.vertices.push_back(p + Vec3f(0, 0, height));
  }
  const auto bottomCentre = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3f::Zero());
  m.vertices.push_back(Vec3f(0, 0, height));
  const auto n = static_cast<std::uint32_t>(segments);
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t a = 2 * s, b = 2 * ((s + 1) % n);
    m.triangles.push_back({a, b, b + 1});
    m.triangles.push_back({a, b + 1, a + 1});
    m.triangles.push_back({bottomCentre, b, a});
    m.triangles.push_back({bottomCentre + 1, a + 1, b + 1});
  }
  return m;
}

TriangleMesh makeChair() {
  const float seatHeight = 0.45f, seatSize = 0.5f, seatThickness = 0.05f;
  const float leg = 0.05f, backHeight = 0.45f, backThickness = 0.05f;
  TriangleMesh m = makeBox(Vec3f(seatSize, seatSize, seatThickness),
                           Vec3f(0, 0, seatHeight - 0.5f * seatThickness));
  const float o = 0.5f * (seatSize - leg);
  for (int i = 0; i < 4; ++i) {
    const Vec3f c((i & 1) ? o : -o, (i & 2) ? o : -o, 0.5f * (seatHeight - seatThickness));
    m.append(makeBox(Vec3f(leg, leg, seatHeight - seatThickness), c));
  }
  m.append(makeBox(Vec3f(backThickness, seatSize, backHeight),
                   Vec3f(-0.5f * (seatSize - backThickness), 0, seatHeight + 0.5f * backHeight)));
  return m;
}

TriangleMesh makeCup(float outerRadius, float height, float thickness, int segments) {
  TriangleMesh m;
  const float pi = std::numbers::pi_v<float>, inner = outerRadius - thickness;
  // Four rings per angle: outer bottom, outer top, inner top, inner bottom.
  for (int s = 0; s < segments; ++s) {
    const float phi = 2.f * pi * static_cast<float>(s) / static_cast<float>(segments);
    const Vec3f dir(std::cos(phi), std::sin(phi), 0.f);
    m.vertices.push_back(outerRadius * dir);
    m.vertices.push_back(outerRadius * dir + Vec3f(0, 0, height));
    m.vertices.push_back(inner * dir + Vec3f(0, 0, height));
    m.vertices.push_back(inner * dir + Vec3f(0, 0, thickness));
  }
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3f::Zero());
  m.vertices.push_back(Vec3f(0, 0, thickness));
  const auto n = static_cast<std::uint32_t>(segments);
  const auto quad = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  };
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t a = 4 * s, b = 4 * ((s + 1) % n);
    quad(a, b, b + 1, a + 1);                           // outer wall, normal outwards
    quad(a + 1, b + 1, b + 2, a + 2);                   // rim, normal up
    quad(a + 2, b + 2, b + 3, a + 3);                   // inner wall, normal to the axis
    m.triangles.push_back({bottom, b, a});              // outer bottom, normal down
    m.triangles.push_back({bottom + 1, a + 3, b + 3});  // inner bottom, normal up
  }
  return m;
}

TriangleMesh makeCar() {
  TriangleMesh m = makeBox(Vec3f(1.0f, 0.42f, 0.18f), Vec3f(0, 0, 0.17f));  // body
  m.append(makeBox(Vec3f(0.5f, 0.36f, 0.15f), Vec3f(0.05f, 0, 0.33f)));     // cabin
  const float wheelRadius = 0.08f, wheelWidth = 0.06f;
  for (int i = 0; i < 4; ++i) {
    TriangleMesh wheel = makeCylinder(wheelRadius, wheelWidth, 24);
    // The cylinder runs along z from 0; turn it to run along y, centred on its axle.
    Affine3f place = Affine3f::Identity();
    place.translate(Vec3f((i & 1) ? 0.32f : -0.32f, (i & 2) ? 0.2f : -0.2f, wheelRadius));
    place.rotate(Eigen::AngleAxisf(0.5f * std::numbers::pi_v<float>, Vec3f::UnitX()));
    place.translate(Vec3f(0, 0, -0.5f * wheelWidth));
    wheel.transform(place);
    m.append(wheel);
  }
  return m;
}

namespace detail {

std::vector<FamilyEntry> primitiveFamilies() {
  std::vector<FamilyEntry> out;
  // The defaults reproduce the pre-parameter builtins bit for bit (x * 1 and 0.5 * x are
  // exact in float), so that existing scenes keep their signatures.
  out.push_back({{"box",
                  "axis-aligned box standing on z = 0",
                  {number("size_x", "edge length along x, m", 0.2, 0.8, 0.5),
                   number("size_y", "edge length along y, m", 0.2, 0.8, 0.5),
                   number("size_z", "edge length along z, m", 0.2, 0.8, 0.5)},
                  false,
                  false,
                  Vec3f(0.2f, 0.2f, 0.2f),
                  Vec3f(0.8f, 0.8f, 0.8f)},
                 [](const Params& p) {
                   return makeBox(Vec3f(p.f("size_x"), p.f("size_y"), p.f("size_z")),
                                  Vec3f(0, 0, 0.5f * p.f("size_z")));
                 }});
  out.push_back({{"cylinder",
                  "closed cylinder standing on z = 0",
                  {number("radius", "m", 0.08, 0.25, 0.15), number("height", "m", 0.2, 0.8, 0.5)},
                  false,
                  false,
                  Vec3f(0.16f, 0.16f, 0.2f),
                  Vec3f(0.5f, 0.5f, 0.8f)},
                 [](const Params& p) { return makeCylinder(p.f("radius"), p.f("height")); }});
  out.push_back({{"paddle",
                  "a stirrer blade: box 0.02 m thick (2r) standing on z = 0",
                  {number("width", "extent along y, m", 0.05, 0.12, 0.08),
                   number("height", "m", 0.15, 0.35, 0.25)},
                  true,
                  false,
                  Vec3f(0.02f, 0.05f, 0.15f),
                  Vec3f(0.02f, 0.12f, 0.35f)},
                 [](const Params& p) {
                   return makeBox(Vec3f(0.02f, p.f("width"), p.f("height")),
                                  Vec3f(0, 0, 0.5f * p.f("height")));
                 }});
  out.push_back({{"sphere",
                  "UV sphere centred at the origin (a driver shape)",
                  {number("radius", "m", 0.08, 0.25, 0.15)},
                  false,
                  false,
                  Vec3f(0.16f, 0.16f, 0.16f),
                  Vec3f(0.5f, 0.5f, 0.5f)},
                 [](const Params& p) { return makeSphere(p.f("radius")); }});
  return out;
}

namespace {

const std::vector<FamilyEntry>& registry() {
  // Built once on first use: a function-local constant, not mutable global state.
  static const std::vector<FamilyEntry> entries = [] {
    std::vector<FamilyEntry> all;
    for (auto&& part :
         {primitiveFamilies(), furnitureFamilies(), containerFamilies(), vehicleFamilies()}) {
      all.insert(all.end(), part.begin(), part.end());
    }
    std::sort(all.begin(), all.end(),
              [](const FamilyEntry& a, const FamilyEntry& b) { return a.info.name < b.info.name; });
    return all;
  }();
  return entries;
}

const FamilyEntry* findEntry(const std::string& name) {
  for (const auto& e : registry()) {
    if (e.info.name == name) return &e;
  }
  return nullptr;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string formatRange(const BuiltinParameter& p) {
  if (!p.choices.empty()) return "one of " + joined(p.choices);
  std::ostringstream s;
  s << (p.integer ? "a whole number in [" : "a number in [") << p.min << ", " << p.max << "]";
  return s.str();
}

/// Parses a whole decimal string as a double; false for anything else (hex, inf, nan, "").
bool parseNumber(const std::string& text, double& out) {
  if (text.empty() || text.find_first_not_of("0123456789.eE+-") != std::string::npos) {
    return false;
  }
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out);
}

}  // namespace
}  // namespace detail

std::vector<std::string> builtinMeshNames() {
  std::vector<std::string> names;
  for (const auto& e : detail::registry()) names.push_back(e.info.name);
  return names;
}

std::vector<std::string> builtinFamilies() {
  std::vector<std::string> names;
  for (const auto& e : detail::registry()) {
    const std::string& n = e.info.name;
    if (n != "box" && n != "cylinder" && n != "paddle" && n != "sphere") names.push_back(n);
  }
  return names;
}

const std::vector<BuiltinFamily>& builtinFamilyTable() {
  static const std::vector<BuiltinFamily> table = [] {
    std::vector<BuiltinFamily> t;
    for (const auto& e : detail::registry()) t.push_back(e.info);
    return t;
  }();
  return table;
}

const BuiltinFamily& builtinFamily(const std::string& name) {
  if (const auto* e = detail::findEntry(name)) return e->info;
  throw ConfigError("unknown builtin mesh 'builtin:" + name +
                    "' (valid: " + detail::joined(builtinMeshNames()) + ")");
}

const std::vector<DemoFamily>& demoFamilies() {
  // docs/objects.md carries the same table; the dataset helper reads this one.
  static const std::vector<DemoFamily> table = {
      {"pouring", "holds", "cup", "pour_cup"},
      {"pouring", "holds", "cup_handle", "pour_cup"},
      {"pouring", "holds", "bowl", "pour_cup"},
      {"pouring", "holds", "bottle", "pour_cup"},
      {"pouring", "holds", "bucket", "pour_cup"},
      {"pouring", "holds", "vase", "pour_cup"},
      {"pouring", "sheds", "plate", "pour_cup"},
      {"pouring", "sheds", "dome", "pour_cup"},
      {"pouring", "sheds", "funnel", "pour_cup"},
      {"pouring", "sheds", "tube", "pour_cup"},
      {"pouring", "sheds", "board", "pour_cup"},
      {"pouring", "sheds", "ring", "pour_cup"},
      {"wind_tunnel", "car", "car", "wind_car"},
      {"wind_tunnel", "plane", "plane", "wind_car"},
      {"wind_tunnel", "bicycle", "bicycle", "wind_car"},
      {"body", "sit", "chair", "sit_chair"},
      {"body", "sit", "bench", "sit_bench"},
      {"body", "lie", "bed", "lie_bed"},
      {"body", "walk", "floor", "walk_floor"},
      {"grasping", "no_handle", "cup", "grasp_cup_side"},
      {"grasping", "handle", "cup_handle", "grasp_cup_side"},
      {"grasping", "bottle", "bottle", "grasp_bottle"},
  };
  return table;
}

std::vector<DemoFamily> demoFamilies(const std::string& dataset) {
  std::vector<DemoFamily> out;
  for (const auto& d : demoFamilies()) {
    if (d.dataset == dataset) out.push_back(d);
  }
  if (out.empty()) {
    throw ConfigError("unknown demonstration dataset '" + dataset +
                      "' (valid: pouring, wind_tunnel, body, grasping)");
  }
  return out;
}

BuiltinSpec parseBuiltinSpec(const std::string& spec) {
  const std::string_view prefix = "builtin:";
  const std::string body = spec.starts_with(prefix) ? spec.substr(prefix.size()) : spec;
  const std::string full = "builtin:" + body;
  const auto bad = [&](const std::string& what) -> ConfigError {
    return ConfigError("builtin spec '" + full + "': " + what);
  };
  const std::size_t question = body.find('?');
  BuiltinSpec out;
  out.family = body.substr(0, question);
  const detail::FamilyEntry* entry = detail::findEntry(out.family);
  if (!entry) {
    throw bad("unknown builtin '" + out.family + "' (valid: " + detail::joined(builtinMeshNames()) +
              ")");
  }
  if (question == std::string::npos) return out;
  const auto& params = entry->info.parameters;
  std::vector<std::string> seen;
  std::size_t pos = question + 1;
  while (true) {
    const std::size_t amp = body.find('&', pos);
    const std::string item = body.substr(pos, amp == std::string::npos ? amp : amp - pos);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw bad("'" + item + "' is not key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
      throw bad("parameter '" + key + "' is given twice");
    }
    seen.push_back(key);
    if (key == "seed") {
      // Decimal digits only: strtoull would accept signs, spaces and hex.
      errno = 0;
      char* end = nullptr;
      const unsigned long long s = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos ||
          errno == ERANGE || end != value.c_str() + value.size()) {
        throw bad("seed is '" + value + "' (must be a decimal integer in [0, 2^64))");
      }
      out.seed = static_cast<std::uint64_t>(s);
    } else {
      const auto it = std::find_if(params.begin(), params.end(),
                                   [&](const BuiltinParameter& p) { return p.name == key; });
      if (it == params.end()) {
        std::vector<std::string> valid{"seed"};
        for (const auto& p : params) valid.push_back(p.name);
        throw bad("unknown parameter '" + key + "' (valid: " + detail::joined(valid) + ")");
      }
      double v = 0;
      if (!it->choices.empty()) {
        const auto c = std::find(it->choices.begin(), it->choices.end(), value);
        if (c == it->choices.end()) {
          throw bad(key + " is '" + value + "' (must be " + detail::formatRange(*it) + ")");
        }
        v = static_cast<double>(c - it->choices.begin());
      } else if (!detail::parseNumber(value, v) || v < it->min || v > it->max ||
                 (it->integer && v != std::floor(v))) {
        throw bad(key + " is '" + value + "' (must be " + detail::formatRange(*it) + ")");
      }
      out.overrides.emplace_back(key, v);
    }
    if (amp == std::string::npos) break;
    pos = amp + 1;
  }
  return out;
}

std::vector<double> resolveBuiltinParameters(const BuiltinSpec& spec) {
  const BuiltinFamily& family = builtinFamily(spec.family);
  std::vector<double> values;
  for (const auto& p : family.parameters) values.push_back(p.default_value);
  if (spec.seed) {
    // Salted by the family name so that chair?seed=1 and bench?seed=1 are unrelated; every
    // parameter is drawn, in table order, even when overridden, so that an override leaves
    // the other draws of the same seed unchanged.
    Rng rng(Rng::mix(*spec.seed, Hasher().update(family.name).value()));
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& p = family.parameters[i];
      if (p.integer) {
        const auto count = static_cast<std::uint64_t>(p.max - p.min) + 1;
        values[i] = p.min + static_cast<double>(rng.below(count));
      } else {
        values[i] = rng.uniform(p.min, p.max);
      }
    }
  }
  for (const auto& [key, v] : spec.overrides) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (family.parameters[i].name == key) values[i] = v;
    }
  }
  return values;
}

TriangleMesh builtinMesh(const std::string& spec) {
  const BuiltinSpec parsed = parseBuiltinSpec(spec);
  const detail::FamilyEntry* entry = detail::findEntry(parsed.family);
  return entry->build(detail::Params(entry->info, resolveBuiltinParameters(parsed)));
}

}  // namespace il::scenes
