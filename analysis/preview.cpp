#include "il/analysis/preview.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "il/analysis/saliency.h"  // viridis
#include "il/core/error.h"

// A rasteriser of ~150 lines instead of a library: Debian's options are an OpenGL context
// (none on headless machines), VTK's offscreen renderer (a dependency larger than the
// project) or ParaView at run time, which the issue rules out.
namespace il::analysis {

namespace {

struct Camera {
  Vec3f centre, right, up, forward;
  float scale = 1, u0 = 0, v0 = 0;
  int width = 0, height = 0;

  // Pixel coordinates (x right, y down) and depth (larger is farther).
  Vec3f project(const Vec3f& p) const {
    const Vec3f d = p - centre;
    return {(d.dot(right) - u0) * scale, float(height) - (d.dot(up) - v0) * scale, d.dot(forward)};
  }
};

Camera fitCamera(const std::vector<Vec3f>& points, int width, int height) {
  Camera c;
  c.width = width;
  c.height = height;
  c.forward = Vec3f(-1.f, 1.6f, -0.9f).normalized();
  c.right = c.forward.cross(Vec3f::UnitZ()).normalized();
  c.up = c.right.cross(c.forward);
  Aabb box;
  for (const Vec3f& p : points) box.extend(p);
  c.centre = box.isEmpty() ? Vec3f(Vec3f::Zero()) : Vec3f(box.center());
  float uMin = 1e30f, uMax = -1e30f, vMin = 1e30f, vMax = -1e30f;
  for (const Vec3f& p : points) {
    const Vec3f d = p - c.centre;
    uMin = std::min(uMin, d.dot(c.right)), uMax = std::max(uMax, d.dot(c.right));
    vMin = std::min(vMin, d.dot(c.up)), vMax = std::max(vMax, d.dot(c.up));
  }
  if (points.empty()) uMin = vMin = -1, uMax = vMax = 1;
  const float margin = 0.06f * float(std::min(width, height));
  const float du = std::max(uMax - uMin, 1e-6f), dv = std::max(vMax - vMin, 1e-6f);
  c.scale = std::min((float(width) - 2 * margin) / du, (float(height) - 2 * margin) / dv);
  // Centre the fitted extent in the image.
  c.u0 = 0.5f * (uMin + uMax) - 0.5f * float(width) / c.scale;
  c.v0 = 0.5f * (vMin + vMax) - 0.5f * float(height) / c.scale;
  return c;
}

class Canvas {
 public:
  Canvas(int w, int h)
      : image(w, h, 250, 250, 250), depth(std::size_t(w) * h, std::numeric_limits<float>::max()) {}

  // Writes the pixel if it is in front of what is there (a small bias lets lines on a
  // surface show).
  void plot(int x, int y, float z, const std::array<std::uint8_t, 3>& rgb, float bias = 0.f) {
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
    float& d = depth[std::size_t(y) * image.width + x];
    if (z - bias > d) return;
    d = std::min(d, z);
    std::copy(rgb.begin(), rgb.end(), image.at(x, y));
  }

  void triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c,
                const std::array<std::uint8_t, 3>& rgb) {
    const float area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12f) return;
    const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(image.width - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(image.height - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const float px = float(x) + 0.5f, py = float(y) + 0.5f;
        const float w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const float w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const float w2 = 1.f - w0 - w1;
        if (w0 < 0.f || w1 < 0.f || w2 < 0.f) continue;
        plot(x, y, w0 * a.z() + w1 * b.z() + w2 * c.z(), rgb);
      }
  }

  void line(const Vec3f& a, const Vec3f& b, const std::array<std::uint8_t, 3>& rgb, float bias) {
    const int n =
        std::max(1, int(std::ceil(std::max(std::abs(b.x() - a.x()), std::abs(b.y() - a.y())))));
    for (int k = 0; k <= n; ++k) {
      const Vec3f p = a + (b - a) * (float(k) / float(n));
      plot(int(std::floor(p.x())), int(std::floor(p.y())), p.z(), rgb, bias);
    }
  }

  RgbImage image;
  std::vector<float> depth;
};

std::array<std::uint8_t, 3> speedColour(float t) {
  t = std::clamp(std::isfinite(t) ? t : 0.f, 0.f, 1.f);
  // Blue (slow) through purple to red (fast): readable on white and on the grey object.
  return {std::uint8_t(std::lround(40 + 215 * t)), std::uint8_t(std::lround(70 * (1 - t))),
          std::uint8_t(std::lround(220 * (1 - t) + 30 * t))};
}

}  // namespace

RgbImage renderPreview(const PreviewInput& in, int width, int height) {
  if (width < 16 || height < 16)
    throw ConfigError("renderPreview: the image must be 16 x 16 or larger");
  if (in.speeds.size() != in.paths.size() || in.sensorSamples.size() != in.sensorCentres.size())
    throw ConfigError("renderPreview: speeds or sensor samples do not match their points");
  for (std::size_t p = 0; p < in.paths.size(); ++p)
    if (in.speeds[p].size() != in.paths[p].size())
      throw ConfigError("renderPreview: path " + std::to_string(p) + " has " +
                        std::to_string(in.paths[p].size()) + " points and " +
                        std::to_string(in.speeds[p].size()) + " speeds");

  std::vector<Vec3f> all = in.sensorCentres;
  if (in.object) all.insert(all.end(), in.object->vertices.begin(), in.object->vertices.end());
  for (const auto& path : in.paths) all.insert(all.end(), path.begin(), path.end());
  const Camera cam = fitCamera(all, width, height);
  Canvas canvas(width, height);

  if (in.object) {
    // Light from behind the viewer's left shoulder; both faces lit (meshes from files are
    // not always consistently wound).
    const Vec3f light = (-cam.forward + 0.4f * cam.up - 0.3f * cam.right).normalized();
    for (const auto& t : in.object->triangles) {
      const Vec3f a = in.object->vertices[t[0]], b = in.object->vertices[t[1]],
                  c = in.object->vertices[t[2]];
      const Vec3f n = (b - a).cross(c - a);
      const float len = n.norm();
      if (!(len > 0.f)) continue;
      const float shade = 0.35f + 0.6f * std::abs(n.dot(light)) / len;
      const auto level = [&](float base) { return std::uint8_t(std::lround(base * shade)); };
      canvas.triangle(cam.project(a), cam.project(b), cam.project(c),
                      {level(215), level(215), level(222)});
    }
  }
  // Lines and dots lie on or just off the surface: a bias of a pixel's depth keeps them
  // from being hidden by the surface they touch.
  const float bias = 1.5f / cam.scale;
  float top = 0;
  for (float s : in.sensorSamples) top = std::max(top, s);
  for (std::size_t i = 0; i < in.sensorCentres.size(); ++i) {
    const Vec3f p = cam.project(in.sensorCentres[i]);
    const float t = top > 0 ? std::log1p(in.sensorSamples[i]) / std::log1p(top) : 0.f;
    const auto rgb = viridis(t);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        canvas.plot(int(std::floor(p.x())) + dx, int(std::floor(p.y())) + dy, p.z(), rgb, bias);
  }
  std::vector<float> allSpeeds;
  for (const auto& s : in.speeds) allSpeeds.insert(allSpeeds.end(), s.begin(), s.end());
  float fast = 0;
  if (!allSpeeds.empty()) {
    const std::size_t k =
        std::min(allSpeeds.size() - 1, std::size_t(0.95 * double(allSpeeds.size())));
    std::nth_element(allSpeeds.begin(), allSpeeds.begin() + std::ptrdiff_t(k), allSpeeds.end());
    fast = allSpeeds[k];
  }
  for (std::size_t p = 0; p < in.paths.size(); ++p)
    for (std::size_t k = 0; k + 1 < in.paths[p].size(); ++k) {
      const float s = 0.5f * (in.speeds[p][k] + in.speeds[p][k + 1]);
      canvas.line(cam.project(in.paths[p][k]), cam.project(in.paths[p][k + 1]),
                  speedColour(fast > 0 ? s / fast : 0.f), bias);
    }
  return std::move(canvas.image);
}

}  // namespace il::analysis
