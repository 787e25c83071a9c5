#include "scenes/procedural.h"

#include <cmath>
#include <numbers>

#include "core/error.h"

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

std::vector<std::string> builtinMeshNames() {
  return {"box", "car", "chair", "cup", "cylinder", "paddle", "sphere"};
}

TriangleMesh builtinMesh(const std::string& name) {
  if (name == "box") return makeBox(Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0, 0, 0.25f));
  if (name == "car") return makeCar();
  if (name == "chair") return makeChair();
  if (name == "cup") return makeCup();
  if (name == "cylinder") return makeCylinder(0.15f, 0.5f);
  if (name == "paddle") return makeBox(Vec3f(0.02f, 0.08f, 0.25f), Vec3f(0, 0, 0.125f));
  if (name == "sphere") return makeSphere(0.15f);
  std::string valid;
  for (const auto& n : builtinMeshNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw ConfigError("unknown builtin mesh 'builtin:" + name + "' (valid: " + valid + ")");
}

}  // namespace il::scenes
