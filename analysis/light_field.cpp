#include "il/analysis/light_field.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include <tbb/parallel_for.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "il/core/error.h"
#include "il/core/json.h"
#include "il/core/random.h"

// Written here: none of the project's libraries renders silhouettes or computes Zernike
// moments, and the descriptor is small (a rasteriser of filled triangles, a moment sum and a
// 64-point DFT per image).
namespace il::analysis {
namespace {

using Mat3d = Eigen::Matrix3d;
constexpr int kZernikeOrder = 10, kAngularBins = 64;

/// The dodecahedron's 20 vertices (unit length).
std::vector<Vec3d> dodecahedronVertices() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0, inv = 1.0 / phi;
  std::vector<Vec3d> v;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) v.emplace_back(sx, sy, sz);
  for (int a : {-1, 1}) {
    for (int b : {-1, 1}) {
      v.emplace_back(0, a * inv, b * phi);
      v.emplace_back(a * inv, b * phi, 0);
      v.emplace_back(a * phi, 0, b * inv);
    }
  }
  for (Vec3d& x : v) x.normalize();
  return v;
}

/// The 60 rotations of the icosahedral group, by closure of two generators: thirds of a turn
/// about two vertex axes of the dodecahedron, one of the inscribed cube and one not (two
/// axes of the cube alone would give only the tetrahedral group).
std::vector<Mat3d> icosahedralRotations() {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  const Mat3d a = Eigen::AngleAxisd(2.0 * M_PI / 3.0, Vec3d(1, 1, 1).normalized()).matrix();
  const Mat3d b = Eigen::AngleAxisd(2.0 * M_PI / 3.0, Vec3d(0, 1 / phi, phi).normalized()).matrix();
  std::vector<Mat3d> group{Mat3d::Identity()};
  for (std::size_t k = 0; k < group.size() && group.size() <= 60; ++k) {
    for (const Mat3d& g : {a, b}) {
      const Mat3d r = g * group[k];
      const bool known = std::any_of(group.begin(), group.end(),
                                     [&](const Mat3d& m) { return (m - r).norm() < 1e-9; });
      if (!known) group.push_back(r);
    }
  }
  if (group.size() != 60)
    throw RuntimeFailure("lfd: the rotation group has " + std::to_string(group.size()) +
                         " elements, not 60");  // a bug, never input
  return group;
}

struct Views {
  std::array<Vec3d, kLfdViews> directions;
  std::vector<std::array<int, kLfdViews>> permutations;
};

const Views& views() {
  static const Views v = [] {
    const std::vector<Vec3d> vertices = dodecahedronVertices();
    Views out;
    int n = 0;
    for (const Vec3d& x : vertices) {  // the first of each opposite pair
      bool seen = false;
      for (int k = 0; k < n; ++k) seen = seen || (out.directions[k] + x).norm() < 1e-9;
      if (!seen) out.directions[n++] = x;
    }
    const auto classOf = [&](const Vec3d& x) {
      for (int k = 0; k < kLfdViews; ++k)
        if ((out.directions[k] - x).norm() < 1e-6 || (out.directions[k] + x).norm() < 1e-6)
          return k;
      return -1;
    };
    for (const Mat3d& r : icosahedralRotations()) {
      std::array<int, kLfdViews> p{};
      for (int k = 0; k < kLfdViews; ++k) p[k] = classOf(r * out.directions[k]);
      out.permutations.push_back(p);
    }
    return out;
  }();
  return v;
}

/// Coefficients of the Zernike radial polynomials R_nm(ρ) = Σ_s c_s ρ^(n-2s), for the 36
/// (n, m) with m <= n <= 10 and n - m even.
struct ZernikeTerm {
  int n, m;
  std::vector<std::pair<int, double>> powers;  // (exponent, coefficient)
};

const std::vector<ZernikeTerm>& zernikeTerms() {
  static const std::vector<ZernikeTerm> terms = [] {
    const auto fact = [](int k) {
      double f = 1;
      for (int i = 2; i <= k; ++i) f *= i;
      return f;
    };
    std::vector<ZernikeTerm> t;
    for (int n = 0; n <= kZernikeOrder; ++n) {
      for (int m = n % 2; m <= n; m += 2) {
        ZernikeTerm z{n, m, {}};
        for (int s = 0; s <= (n - m) / 2; ++s) {
          const double c = (s % 2 ? -1.0 : 1.0) * fact(n - s) /
                           (fact(s) * fact((n + m) / 2 - s) * fact((n - m) / 2 - s));
          z.powers.emplace_back(n - 2 * s, c);
        }
        t.push_back(z);
      }
    }
    return t;
  }();
  return terms;
}

/// Fills the triangles of `mesh` projected along `d` into a size x size mask; the unit
/// sphere maps onto the image's inscribed circle.
std::vector<std::uint8_t> silhouette(const TriangleMesh& mesh, const Vec3d& d, int size) {
  const Vec3d helper = std::abs(d.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  const Vec3d u = d.cross(helper).normalized(), w = d.cross(u);
  const double half = 0.5 * size;
  std::vector<Eigen::Vector2d> p(mesh.vertices.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3d x = mesh.vertices[i].cast<double>();
    p[i] = {half + half * x.dot(u), half - half * x.dot(w)};
  }
  std::vector<std::uint8_t> mask(std::size_t(size) * size, 0);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector2d &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(size - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(size - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    const double s = area > 0 ? 1.0 : -1.0;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        const auto edge = [&](const Eigen::Vector2d& e0, const Eigen::Vector2d& e1) {
          return s * ((e1 - e0).x() * (q - e0).y() - (e1 - e0).y() * (q - e0).x());
        };
        if (edge(a, b) >= 0 && edge(b, c) >= 0 && edge(c, a) >= 0) mask[y * size + x] = 1;
      }
    }
  }
  return mask;
}

/// The 46 features of one silhouette.
void describe(const std::vector<std::uint8_t>& mask, int size, float* out) {
  const auto& terms = zernikeTerms();
  std::vector<std::complex<double>> moments(terms.size(), 0.0);
  double cx = 0, cy = 0, count = 0;
  const double half = 0.5 * size;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      if (!mask[y * size + x]) continue;
      cx += x + 0.5;
      cy += y + 0.5;
      ++count;
      const double px = (x + 0.5 - half) / half, py = (half - y - 0.5) / half;
      const double rho = std::sqrt(px * px + py * py);
      if (rho > 1.0) continue;
      // Powers of ρ and of e^(-iθ) = (px - i py) / ρ, by repeated products.
      std::array<double, kZernikeOrder + 1> rp{};
      std::array<std::complex<double>, kZernikeOrder + 1> turn{};
      rp[0] = 1;
      turn[0] = 1;
      const std::complex<double> unit =
          rho > 0 ? std::complex<double>(px / rho, -py / rho) : std::complex<double>(1, 0);
      for (int k = 1; k <= kZernikeOrder; ++k) {
        rp[k] = rp[k - 1] * rho;
        turn[k] = turn[k - 1] * unit;
      }
      for (std::size_t t = 0; t < terms.size(); ++t) {
        double r = 0;
        for (const auto& [e, c] : terms[t].powers) r += c * rp[e];
        moments[t] += r * turn[terms[t].m];
      }
    }
  }
  // A_nm = (n + 1) / π Σ f V*_nm ΔA, with ΔA = (1 / half)² the pixel's area in the unit disk.
  const double pixelArea = 1.0 / (half * half);
  for (std::size_t t = 0; t < terms.size(); ++t)
    out[t] = float((terms[t].n + 1) / M_PI * std::abs(moments[t]) * pixelArea);
  // Centroid distance: the largest radius in each angular bin, then DFT magnitudes.
  std::array<double, kAngularBins> radius{};
  if (count > 0) {
    cx /= count;
    cy /= count;
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        if (!mask[y * size + x]) continue;
        const double dx = x + 0.5 - cx, dy = cy - y - 0.5;
        const double a = std::atan2(dy, dx) + M_PI;
        const int bin = std::min(kAngularBins - 1, int(a / (2 * M_PI) * kAngularBins));
        radius[bin] = std::max(radius[bin], std::sqrt(dx * dx + dy * dy) + 0.5);
      }
    }
  }
  double dc = 0;
  for (double r : radius) dc += r;
  for (int k = 1; k <= kLfdFourier; ++k) {
    std::complex<double> f = 0;
    for (int i = 0; i < kAngularBins; ++i)
      f += radius[i] * std::polar(1.0, -2.0 * M_PI * k * i / kAngularBins);
    out[kLfdZernike + k - 1] = dc > 0 ? float(std::abs(f) / dc) : 0.0f;
  }
}

/// A uniformly random rotation (Shoemake's method) from `rng`.
Mat3d randomRotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const Eigen::Quaterniond q(
      std::sqrt(u1) * std::cos(2 * M_PI * u3), std::sqrt(1 - u1) * std::sin(2 * M_PI * u2),
      std::sqrt(1 - u1) * std::cos(2 * M_PI * u2), std::sqrt(u1) * std::sin(2 * M_PI * u3));
  return q.normalized().toRotationMatrix();
}

TriangleMesh normalised(const TriangleMesh& mesh) {
  // Surface centroid (area-weighted), then the farthest vertex at distance 1.
  Vec3d centre = Vec3d::Zero();
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                c = mesh.vertices[t[2]].cast<double>();
    const double A = 0.5 * (b - a).cross(c - a).norm();
    centre += A * (a + b + c) / 3.0;
    area += A;
  }
  if (!(area > 0)) throw DataError("lfd: the mesh has no area");
  centre /= area;
  double reach = 0;
  for (const Vec3f& v : mesh.vertices) reach = std::max(reach, (v.cast<double>() - centre).norm());
  TriangleMesh out = mesh;
  for (Vec3f& v : out.vertices) v = ((v.cast<double>() - centre) / reach).cast<float>();
  return out;
}

}  // namespace

void LfdOptions::validate(const std::string& path) const {
  if (image_size < 32 || image_size > 1024)
    throw ConfigError(path + "/image_size must be in [32, 1024], got " +
                      std::to_string(image_size));
  if (light_fields < 1 || light_fields > 100)
    throw ConfigError(path + "/light_fields must be in [1, 100], got " +
                      std::to_string(light_fields));
}

const std::array<Vec3d, kLfdViews>& lfdViewDirections() {
  return views().directions;
}

const std::vector<std::array<int, kLfdViews>>& lfdRotationPermutations() {
  return views().permutations;
}

std::vector<std::uint8_t> lfdSilhouette(const TriangleMesh& normalisedMesh, const Vec3d& direction,
                                        int size) {
  return silhouette(normalisedMesh, direction.normalized(), size);
}

LightFieldDescriptor computeLfd(const TriangleMesh& mesh, const LfdOptions& options) {
  options.validate();
  const TriangleMesh shape = normalised(mesh);
  std::vector<Mat3d> rotations{Mat3d::Identity()};
  Rng rng(options.seed);
  while (int(rotations.size()) < options.light_fields) rotations.push_back(randomRotation(rng));
  LightFieldDescriptor d;
  d.options = options;
  d.features.resize(std::size_t(options.light_fields) * kLfdViews * kLfdFeatures);
  // Each image is written by one task only: the result is the same at any thread count.
  tbb::parallel_for(0, options.light_fields * kLfdViews, [&](int k) {
    const int lf = k / kLfdViews, view = k % kLfdViews;
    const Vec3d direction = rotations[lf] * lfdViewDirections()[view];
    describe(silhouette(shape, direction, options.image_size), options.image_size,
             d.features.data() + std::size_t(k) * kLfdFeatures);
  });
  return d;
}

double lfdDistance(const LightFieldDescriptor& a, const LightFieldDescriptor& b) {
  if (a.options.image_size != b.options.image_size ||
      a.options.light_fields != b.options.light_fields)
    throw IncompatibleError("lfd: image sizes " + std::to_string(a.options.image_size) + " vs " +
                            std::to_string(b.options.image_size) + ", light fields " +
                            std::to_string(a.options.light_fields) + " vs " +
                            std::to_string(b.options.light_fields));
  const auto& perms = lfdRotationPermutations();
  double best = std::numeric_limits<double>::infinity();
  std::array<std::array<double, kLfdViews>, kLfdViews> table{};
  for (int i = 0; i < a.options.light_fields; ++i) {
    for (int j = 0; j < b.options.light_fields; ++j) {
      for (int k = 0; k < kLfdViews; ++k) {
        for (int l = 0; l < kLfdViews; ++l) {
          const float *x = a.view(i, k), *y = b.view(j, l);
          double s = 0;
          for (int f = 0; f < kLfdFeatures; ++f) s += std::abs(double(x[f]) - double(y[f]));
          table[k][l] = s;
        }
      }
      for (const auto& p : perms) {
        double s = 0;
        for (int k = 0; k < kLfdViews; ++k) s += table[k][p[k]];
        best = std::min(best, s);
      }
    }
  }
  return best;
}

std::string lightFieldToJson(const LightFieldDescriptor& d, const std::string& sourceHash) {
  nlohmann::ordered_json j;
  j["format"] = "il-lfd";
  j["version"] = 1;
  j["source_hash"] = sourceHash;
  j["image_size"] = d.options.image_size;
  j["light_fields"] = d.options.light_fields;
  j["seed"] = d.options.seed;
  j["features"] = d.features;
  return j.dump() + "\n";
}

LightFieldDescriptor lightFieldFromJson(const std::string& text, const std::string& source,
                                        std::string* sourceHash) {
  const nlohmann::json j = parseJson(text, source);
  auto need = [&](const char* key) -> const nlohmann::json& { return requiredKey(j, key, source); };
  try {
    requireFormat(j, "il-lfd", 1, source);
    LightFieldDescriptor d;
    if (sourceHash) *sourceHash = need("source_hash").get<std::string>();
    d.options.image_size = need("image_size").get<int>();
    d.options.light_fields = need("light_fields").get<int>();
    d.options.seed = need("seed").get<std::uint64_t>();
    d.options.validate(source);
    d.features = need("features").get<std::vector<float>>();
    if (d.features.size() != std::size_t(d.options.light_fields) * kLfdViews * kLfdFeatures)
      throw IoError(source + ": /features has " + std::to_string(d.features.size()) + " values");
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw IoError(source + ": " + e.what());
  } catch (const ConfigError& e) {
    throw IoError(e.what());
  }
}

}  // namespace il::analysis
