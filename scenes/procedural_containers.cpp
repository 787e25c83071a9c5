/// @file
/// @brief Container families for the pouring dataset: holders (cup, cup_handle, bowl, bottle,
/// bucket, vase) and shedders (plate, dome, funnel, tube, board, ring).
///
/// Sized for the pour_cup scene (a 0.05 m nozzle 0.45 m above the floor) and for SPH with
/// particle radius r = 0.01 m: every wall is at least 0.02 m = 2r thick, measured
/// perpendicular to the wall, so that the boundary sampling resolves it; holders' openings
/// have an inner radius of at least 0.03 m.

#include <cmath>
#include <numbers>

#include "il/scenes/procedural_parts.h"

namespace il::scenes::detail {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSegments = 48;  // as the legacy cup

TriangleMesh shell(const std::vector<Vec2d>& outer, double wall) {
  const auto profile = shellProfile(outer, wall);
  TriangleMesh m = lathe(profile, kSegments);
  placeCanonically(m);
  return m;
}

TriangleMesh buildCup(const Params& p) {
  return makeCup(p.f("outer_radius"), p.f("height"), p.f("wall"));
}

TriangleMesh buildCupHandle(const Params& p) {
  const double radius = p.value("outer_radius"), height = p.value("height"), wall = p.value("wall");
  TriangleMesh m = makeCup(p.f("outer_radius"), p.f("height"), p.f("wall"));
  // A torus arc in the y-z plane on the +y side whose capped ends sit in the middle of the
  // wall, so that the handle is joined to the cup without reaching into its cavity.
  const double major = p.value("handle_size") * height, minor = 0.5 * p.value("handle_thickness");
  const double centreY = radius + 0.5 * major, zc = p.value("handle_height") * height;
  const double endAngle = std::acos((radius - 0.5 * wall - centreY) / major);
  const Vec3d start(0, std::cos(-endAngle), std::sin(-endAngle));
  m.append(
      torusArc(Vec3d(0, centreY, zc), Vec3d::UnitX(), start, major, minor, 2.0 * endAngle, 24, 12));
  // Kept on the cup's axis rather than centring the bounding box: pouring aims at the axis,
  // and a large handle on a small cup would move the opening off the scene's nozzle.
  return m;
}

/// Quarter ellipse from the edge of a flat foot up to a vertical rim.
std::vector<Vec2d> bowlOutline(const Params& p) {
  const double radius = p.value("radius"), height = p.value("height");
  const double foot = p.value("foot_fraction") * radius, lip = 0.01;
  std::vector<Vec2d> outer{{0, 0}, {foot, 0}};
  const int n = 12;
  for (int k = 1; k <= n; ++k) {
    const double s = 0.5 * kPi * k / n;
    outer.emplace_back(foot + (radius - foot) * std::sin(s), (height - lip) * (1 - std::cos(s)));
  }
  outer.emplace_back(radius, height);  // a short vertical lip gives a flat rim at `height`
  return outer;
}

TriangleMesh buildBowl(const Params& p) {
  return shell(bowlOutline(p), p.value("wall"));
}

TriangleMesh buildDome(const Params& p) {
  // The bowl turned upside down: a half turn about x keeps the winding outward.
  TriangleMesh m = shell(bowlOutline(p), p.value("wall"));
  for (Vec3f& v : m.vertices) v = Vec3f(v.x(), -v.y(), -v.z());
  placeCanonically(m);
  return m;
}

TriangleMesh buildBottle(const Params& p) {
  const double body = p.value("body_radius"), neck = p.value("neck_radius"),
               height = p.value("height");
  const std::vector<Vec2d> outer{{0, 0},
                                 {body, 0},
                                 {body, p.value("shoulder_start") * height},
                                 {neck, p.value("neck_start") * height},
                                 {neck, height}};
  return shell(outer, 0.02);
}

TriangleMesh buildBucket(const Params& p) {
  const double bottom = p.value("bottom_radius"), top = p.value("top_radius"),
               height = p.value("height");
  // A short vertical lip gives a flat rim.
  const std::vector<Vec2d> outer{{0, 0}, {bottom, 0}, {top, height - 0.02}, {top, height}};
  return shell(outer, p.value("wall"));
}

/// Uniform Catmull-Rom through (r, z) control points c[1] .. c[n-2], `perSpan` samples per
/// span, c[1] itself left out (the caller has it); c[0] and c[n-1] only set the end tangents.
std::vector<Vec2d> catmullRom(const std::vector<Vec2d>& c, int perSpan) {
  std::vector<Vec2d> out;
  for (std::size_t i = 1; i + 2 < c.size(); ++i) {
    const Vec2d &p0 = c[i - 1], &p1 = c[i], &p2 = c[i + 1], &p3 = c[i + 2];
    for (int k = 1; k <= perSpan; ++k) {
      const double t = static_cast<double>(k) / perSpan, t2 = t * t, t3 = t2 * t;
      out.push_back(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                           (-p0 + 3 * p1 - 3 * p2 + p3) * t3));
    }
  }
  return out;
}

TriangleMesh buildVase(const Params& p) {
  const double height = p.value("height"), base = p.value("base_radius"),
               lip = p.value("lip_radius");
  // The lip ends in a vertical stretch longer than the wall, and the phantom end points make
  // the curve leave the base and enter the lip along those directions, so that the mitred
  // inner side never folds over.
  const double lipHeight = 0.03;
  const std::vector<Vec2d> controls{{base - 0.05, -0.02},
                                    {base, 0},
                                    {p.value("belly_radius"), 0.35 * height},
                                    {p.value("neck_radius"), 0.75 * height},
                                    {lip, height - lipHeight},
                                    {lip, height - lipHeight + 0.05}};
  std::vector<Vec2d> outer{{0, 0}, {base, 0}};
  for (const Vec2d& q : catmullRom(controls, 6)) outer.push_back(q);
  outer.emplace_back(lip, height);
  return shell(outer, 0.02);
}

TriangleMesh buildPlate(const Params& p) {
  const double radius = p.value("radius");
  const std::vector<Vec2d> outer{
      {0, 0}, {p.value("flat_fraction") * radius, 0}, {radius, p.value("rim_height")}};
  return shell(outer, 0.02);
}

TriangleMesh buildFunnel(const Params& p) {
  const double top = p.value("top_radius"), spout = p.value("spout_radius"),
               height = p.value("height");
  const std::vector<Vec2d> outer{
      {spout, 0}, {spout, p.value("spout_fraction") * height}, {top, height - 0.02}, {top, height}};
  return shell(outer, 0.02);
}

TriangleMesh buildTube(const Params& p) {
  const double radius = p.value("radius"), height = p.value("height");
  return shell({{radius, 0}, {radius, height}}, 0.02);
}

TriangleMesh buildBoard(const Params& p) {
  const double length = p.value("length"), width = p.value("width"),
               thickness = p.value("thickness");
  const double slope = p.value("slope_deg") * kPi / 180.0, c = std::cos(slope), s = std::sin(slope);
  // The board rotated about y so that its +x end is high and it sheds towards -x.
  const auto tilt = [&](double x, double y, double z) {
    return Vec3d(x * c - z * s, y, x * s + z * c);
  };
  std::array<Vec3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    corners[static_cast<std::size_t>(i)] =
        tilt((i & 1) ? 0.5 * length : -0.5 * length, (i & 2) ? 0.5 * width : -0.5 * width,
             (i & 4) ? 0.5 * thickness : -0.5 * thickness);
  }
  TriangleMesh m = hexahedron(corners);
  // A block under the high end, reaching into the board, holds it up.
  const Vec3d under = tilt(0.5 * length - 0.05, 0, 0);
  const double low = std::min({corners[0].z(), corners[2].z()});
  const double blockTop = under.z(), block = 0.05;
  m.append(makeBox(Vec3d(block, width, blockTop - low).cast<float>(),
                   Vec3d(under.x(), 0, 0.5 * (blockTop + low)).cast<float>()));
  placeCanonically(m);
  return m;
}

TriangleMesh buildRing(const Params& p) {
  const double minor = p.value("tube_radius");
  return torusArc(Vec3d(0, 0, minor), Vec3d::UnitZ(), Vec3d::UnitX(), p.value("radius"), minor,
                  2.0 * kPi, kSegments, 16);
}

BuiltinFamily container(std::string name, std::string description,
                        std::vector<BuiltinParameter> params, bool holds, Vec3f minSize,
                        Vec3f maxSize) {
  return {std::move(name), std::move(description), std::move(params), true, holds, minSize,
          maxSize};
}

std::vector<BuiltinParameter> cupParameters() {
  return {number("outer_radius", "m", 0.12, 0.18, 0.15), number("height", "m", 0.18, 0.3, 0.25),
          number("wall", "wall and bottom thickness, m", 0.02, 0.03, 0.02)};
}

/// Deep enough that the pour_cup jet does not splash straight out again; the ranges keep the
/// ellipse's smallest radius of curvature (min(a²/b, b²/a)) above the wall thickness, so that
/// the mitred inner side does not fold over.
std::vector<BuiltinParameter> bowlParameters() {
  return {number("radius", "outer radius at the rim, m", 0.15, 0.2, 0.17),
          number("height", "m", 0.12, 0.18, 0.14),
          number("foot_fraction", "flat foot radius / radius", 0.3, 0.45, 0.4),
          number("wall", "m", 0.02, 0.025, 0.02)};
}

}  // namespace

std::vector<FamilyEntry> containerFamilies() {
  std::vector<FamilyEntry> out;
  out.push_back({container("cup", "open cylinder with a bottom (the legacy cup)", cupParameters(),
                           true, Vec3f(0.24f, 0.24f, 0.18f), Vec3f(0.36f, 0.36f, 0.3f)),
                 buildCup});
  auto handle = cupParameters();
  handle.push_back(number("handle_size", "handle path radius / height", 0.22, 0.28, 0.24));
  handle.push_back(number("handle_thickness", "handle tube diameter, m", 0.024, 0.032, 0.024));
  handle.push_back(number("handle_height", "handle centre height / height", 0.45, 0.6, 0.55));
  out.push_back(
      {container("cup_handle",
                 "the cup with a torus-arc handle on the +y side; the cup axis is at x = y = 0",
                 std::move(handle), true, Vec3f(0.24f, 0.31f, 0.18f), Vec3f(0.36f, 0.51f, 0.3f)),
       buildCupHandle});
  out.push_back({container("bowl", "quarter-ellipse shell on a flat foot", bowlParameters(), true,
                           Vec3f(0.3f, 0.3f, 0.12f), Vec3f(0.4f, 0.4f, 0.18f)),
                 buildBowl});
  out.push_back(
      {container("bottle", "body, conical shoulder and an open neck; 0.02 m walls",
                 {number("body_radius", "m", 0.06, 0.08, 0.07),
                  number("neck_radius", "outer; the opening is 0.02 m less, m", 0.05, 0.058, 0.05),
                  number("height", "m", 0.26, 0.34, 0.3),
                  number("shoulder_start", "shoulder bottom / height", 0.5, 0.65, 0.6),
                  number("neck_start", "neck bottom / height", 0.75, 0.85, 0.8)},
                 true, Vec3f(0.12f, 0.12f, 0.26f), Vec3f(0.16f, 0.16f, 0.34f)),
       buildBottle});
  out.push_back(
      {container("bucket", "tapered pail widening upwards",
                 {number("bottom_radius", "m", 0.09, 0.12, 0.1),
                  number("top_radius", "m", 0.13, 0.17, 0.15),
                  number("height", "m", 0.2, 0.3, 0.25), number("wall", "m", 0.02, 0.025, 0.02)},
                 true, Vec3f(0.26f, 0.26f, 0.2f), Vec3f(0.34f, 0.34f, 0.3f)),
       buildBucket});
  out.push_back({container("vase", "smooth belly, narrow neck, flared lip; 0.02 m walls",
                           {number("base_radius", "m", 0.07, 0.09, 0.08),
                            number("belly_radius", "m", 0.12, 0.15, 0.13),
                            number("neck_radius",
                                   "outer; >= 0.07 keeps the neck as wide as the "
                                   "pour_cup nozzle, m",
                                   0.07, 0.09, 0.08),
                            number("lip_radius", "m", 0.09, 0.11, 0.1),
                            number("height", "m", 0.3, 0.4, 0.35)},
                           true, Vec3f(0.24f, 0.24f, 0.3f), Vec3f(0.3f, 0.3f, 0.4f)),
                 buildVase});
  out.push_back(
      {container("plate", "nearly flat dish with a low sloped rim; 0.02 m thick",
                 {number("radius", "m", 0.14, 0.2, 0.16),
                  number("rim_height", "outer rim above the floor, m", 0.025, 0.04, 0.03),
                  number("flat_fraction", "flat bottom radius / radius", 0.55, 0.7, 0.65)},
                 false, Vec3f(0.28f, 0.28f, 0.04f), Vec3f(0.4f, 0.4f, 0.06f)),
       buildPlate});
  out.push_back({container("dome", "the bowl upside down: fluid runs off its top", bowlParameters(),
                           false, Vec3f(0.3f, 0.3f, 0.12f), Vec3f(0.4f, 0.4f, 0.18f)),
                 buildDome});
  out.push_back({container("funnel", "cone on an open spout: fluid runs through",
                           {number("top_radius", "m", 0.13, 0.17, 0.15),
                            number("spout_radius", "outer, m", 0.05, 0.06, 0.055),
                            number("height", "m", 0.2, 0.3, 0.25),
                            number("spout_fraction", "spout length / height", 0.3, 0.45, 0.35)},
                           false, Vec3f(0.26f, 0.26f, 0.2f), Vec3f(0.34f, 0.34f, 0.3f)),
                 buildFunnel});
  out.push_back({container("tube", "pipe open at both ends, standing up",
                           {number("radius", "outer, m", 0.08, 0.15, 0.12),
                            number("height", "m", 0.15, 0.3, 0.2)},
                           false, Vec3f(0.16f, 0.16f, 0.15f), Vec3f(0.3f, 0.3f, 0.3f)),
                 buildTube});
  out.push_back({container("board", "board sloping down towards -x on a block",
                           {number("length", "along the slope, m", 0.5, 0.7, 0.6),
                            number("width", "m", 0.25, 0.35, 0.3),
                            number("thickness", "m", 0.02, 0.03, 0.025),
                            number("slope_deg", "degrees from horizontal", 15, 35, 25)},
                           false, Vec3f(0.42f, 0.25f, 0.14f), Vec3f(0.69f, 0.35f, 0.43f)),
                 buildBoard});
  out.push_back({container("ring", "torus lying flat: fluid falls through its hole",
                           {number("radius", "path radius, m", 0.1, 0.14, 0.12),
                            number("tube_radius", "m", 0.015, 0.03, 0.02)},
                           false, Vec3f(0.23f, 0.23f, 0.03f), Vec3f(0.34f, 0.34f, 0.06f)),
                 buildRing});
  return out;
}

}  // namespace il::scenes::detail
