/// @file
/// @brief Vehicle families for the wind-tunnel dataset: car (sedan, van, sports), plane and
/// bicycle, at the wind_car scene's scale (about 1 m long, nose towards -x).

#include <cmath>
#include <numbers>

#include "il/scenes/procedural_parts.h"

namespace il::scenes::detail {
namespace {

constexpr double kPi = std::numbers::pi;

/// Proportions of one car style, in metres at length 1.0 m and width 0.42 m.
struct CarStyle {
  float bodyLength, bodyWidth, bodyHeight, bodyZ;
  float cabinLength, cabinWidth, cabinHeight, cabinX, cabinZ;
  float wheelRadius, wheelWidth, wheelX, wheelY;
};

// The sedan is the legacy makeCar(), constant for constant.
constexpr CarStyle kSedan{1.0f,  0.42f, 0.18f, 0.17f, 0.5f,  0.36f, 0.15f,
                          0.05f, 0.33f, 0.08f, 0.06f, 0.32f, 0.2f};
constexpr CarStyle kVan{1.0f,  0.42f,  0.2f,  0.18f, 0.8f,  0.4f, 0.22f,
                        0.08f, 0.385f, 0.08f, 0.06f, 0.34f, 0.2f};
constexpr CarStyle kSports{1.0f,  0.44f,  0.13f,  0.135f, 0.38f, 0.34f, 0.1f,
                           0.08f, 0.245f, 0.075f, 0.07f,  0.33f, 0.205f};

TriangleMesh buildCar(const Params& p) {
  const std::string& name = p.choice("style");
  const CarStyle& s = name == "van" ? kVan : name == "sports" ? kSports : kSedan;
  // Scale factors that are exactly 1 at the defaults, so that the default sedan repeats
  // makeCar()'s floats bit for bit.
  const float sx = p.f("length") / 1.0f, sy = p.f("width") / 0.42f, sz = p.f("height_scale");
  TriangleMesh m = makeBox(Vec3f(s.bodyLength * sx, s.bodyWidth * sy, s.bodyHeight * sz),
                           Vec3f(0, 0, s.bodyZ * sz));  // body
  m.append(makeBox(Vec3f(s.cabinLength * sx, s.cabinWidth * sy, s.cabinHeight * sz),
                   Vec3f(s.cabinX * sx, 0, s.cabinZ * sz)));  // cabin
  const float wheelRadius = s.wheelRadius * sz, wheelWidth = s.wheelWidth * sy;
  const float wx = s.wheelX * sx, wy = s.wheelY * sy;
  for (int i = 0; i < 4; ++i) {
    TriangleMesh wheel = makeCylinder(wheelRadius, wheelWidth, 24);
    // The cylinder runs along z from 0; turn it to run along y, centred on its axle.
    Affine3f place = Affine3f::Identity();
    place.translate(Vec3f((i & 1) ? wx : -wx, (i & 2) ? wy : -wy, wheelRadius));
    place.rotate(Eigen::AngleAxisf(0.5f * std::numbers::pi_v<float>, Vec3f::UnitX()));
    place.translate(Vec3f(0, 0, -0.5f * wheelWidth));
    wheel.transform(place);
    m.append(wheel);
  }
  return m;
}

/// A tapered slab from a root section at y = rootY to a tip section at y = tipY; each
/// section is (leading-edge x, chord, thickness), centred at height z.
TriangleMesh slab(double rootY, double tipY, const Vec3d& root, const Vec3d& tip, double z) {
  std::array<Vec3d, 8> c;
  const bool tipIsPlusY = tipY > rootY;
  for (int i = 0; i < 8; ++i) {
    const bool plusY = (i & 2) != 0;
    const Vec3d& sec = (plusY == tipIsPlusY) ? tip : root;
    const double y = (plusY == tipIsPlusY) ? tipY : rootY;
    c[static_cast<std::size_t>(i)] =
        Vec3d(sec.x() + ((i & 1) ? sec.y() : 0.0), y, z + ((i & 4) ? 0.5 : -0.5) * sec.z());
  }
  return hexahedron(c);
}

TriangleMesh buildPlane(const Params& p) {
  const double length = p.value("length"), radius = p.value("fuselage_radius");
  // Fuselage: a solid of revolution, round nose, cylindrical middle, tapered tail, built
  // along z and turned to lie along x with the nose at -x.
  std::vector<Vec2d> profile{{0, 0}};
  const int nose = 6;
  for (int k = 1; k <= nose; ++k) {
    const double t = static_cast<double>(k) / nose;
    profile.emplace_back(radius * std::sin(0.5 * kPi * t),
                         0.15 * length * (1 - std::cos(0.5 * kPi * t)));
  }
  profile.emplace_back(radius, 0.6 * length);
  profile.emplace_back(0.35 * radius, 0.98 * length);
  profile.emplace_back(0, length);
  TriangleMesh m = lathe(profile, 32);
  const float half = static_cast<float>(0.5 * length);
  for (Vec3f& v : m.vertices) v = Vec3f(v.z() - half, v.y(), -v.x());  // a quarter turn about y

  const double chord = p.value("wing_chord"), span = 0.5 * p.value("wingspan");
  const double lead = -0.5 * length + p.value("wing_position") * length;
  const double sweep = std::tan(p.value("sweep_deg") * kPi / 180.0) * span;
  const Vec3d root(lead, chord, 0.035), tip(lead + sweep, 0.45 * chord, 0.025);
  const double wingZ = -0.3 * radius;
  m.append(slab(0.0, span, root, tip, wingZ));
  m.append(slab(0.0, -span, root, tip, wingZ));

  const double tailChord = 0.6 * chord, tailSpan = 0.5 * p.value("tail_span");
  const double tailLead = 0.5 * length - tailChord - 0.03;
  const Vec3d tailRoot(tailLead, tailChord, 0.025),
      tailTip(tailLead + 0.5 * tailChord, 0.5 * tailChord, 0.02);
  m.append(slab(0.0, tailSpan, tailRoot, tailTip, 0.2 * radius));
  m.append(slab(0.0, -tailSpan, tailRoot, tailTip, 0.2 * radius));

  // Vertical fin: a slab in the x-z plane, its foot inside the tapering tail.
  const double finFoot = 0.3 * radius, finTop = radius + p.value("fin_height");
  std::array<Vec3d, 8> fin;
  for (int i = 0; i < 8; ++i) {
    const bool top = (i & 4) != 0;
    const double x0 = top ? tailLead + 0.7 * tailChord : tailLead - 0.2 * tailChord;
    const double c = top ? 0.5 * tailChord : 1.2 * tailChord;
    fin[static_cast<std::size_t>(i)] =
        Vec3d(x0 + ((i & 1) ? c : 0.0), (i & 2) ? 0.0125 : -0.0125, top ? finTop : finFoot);
  }
  m.append(hexahedron(fin));
  placeCanonically(m);
  return m;
}

TriangleMesh buildBicycle(const Params& p) {
  const double wheel = p.value("wheel_radius"), base = p.value("wheelbase"),
               frame = p.value("frame_size"), r = p.value("tube_radius"),
               tyre = p.value("tyre_radius");
  const Vec3d rear(0.5 * base, 0, wheel), front(-0.5 * base, 0, wheel);
  TriangleMesh m;
  for (const Vec3d& axle : {rear, front}) {
    m.append(torusArc(axle, Vec3d::UnitY(), Vec3d::UnitX(), wheel - tyre, tyre, 2 * kPi, 48, 12));
    m.append(tube(axle - Vec3d(0, 0.04, 0), axle + Vec3d(0, 0.04, 0), 0.025, 16));
    for (int k = 0; k < 8; ++k) {  // spokes from the hub into the tyre
      const double a = kPi * k / 4;
      const Vec3d dir(std::cos(a), 0, std::sin(a));
      m.append(tube(axle, axle + (wheel - tyre) * dir, 0.011, 8));
    }
  }
  const auto along = [](double deg) {
    return Vec3d(std::cos(deg * kPi / 180), 0, std::sin(deg * kPi / 180));
  };
  const Vec3d seatDir = along(73), headDirUp = along(72);  // both lean back (towards +x)
  const Vec3d bracket(0.5 * base - 0.42 * base, 0, 0.8 * wheel);
  const Vec3d seatTop = bracket + frame * seatDir;
  const Vec3d headBottom = front + 1.15 * wheel * headDirUp;
  const Vec3d headTop = headBottom + 0.1 * headDirUp;
  const Vec3d side(0, 0.04, 0), near(0, 0.02, 0);
  m.append(tube(bracket, seatTop, r));                                      // seat tube
  m.append(tube(seatTop - 0.03 * seatDir, headTop - 0.02 * headDirUp, r));  // top tube
  m.append(tube(bracket, headBottom + 0.02 * headDirUp, r));                // down tube
  m.append(tube(headBottom, headTop, r + 0.004));                           // head tube
  for (double sign : {-1.0, 1.0}) {
    m.append(tube(bracket + sign * near, rear + sign * side, r));                   // chain stay
    m.append(tube(seatTop - 0.04 * seatDir + sign * near, rear + sign * side, r));  // seat stay
    m.append(tube(headBottom + sign * near, front + sign * side, r));               // fork
  }
  const Vec3d saddle = seatTop + 0.08 * seatDir;
  m.append(tube(seatTop, saddle, r));  // seat post
  m.append(makeBox(Vec3f(0.22f, 0.12f, 0.04f),
                   Vec3d(saddle.x() - 0.03, 0, saddle.z() + 0.02).cast<float>()));
  const Vec3d stem = headTop + 0.06 * headDirUp - Vec3d(0.04, 0, 0);
  m.append(tube(headTop, stem, r));
  const double bar = 0.5 * p.value("handlebar_width");
  m.append(tube(stem - Vec3d(0, bar, 0), stem + Vec3d(0, bar, 0), r));
  placeCanonically(m);
  return m;
}

}  // namespace

std::vector<FamilyEntry> vehicleFamilies() {
  std::vector<FamilyEntry> out;
  out.push_back(
      {{"car",
        "body, cabin and four wheels (the legacy car is the default sedan)",
        {choice("style", "proportions", {"sedan", "van", "sports"}, 0),
         number("length", "body length, m", 0.9, 1.1, 1.0),
         number("width", "scales the widths (0.42 is the sedan body), m", 0.38, 0.46, 0.42),
         number("height_scale", "scales every height", 0.9, 1.1, 1.0)},
        false,
        false,
        Vec3f(0.9f, 0.41f, 0.26f),
        Vec3f(1.1f, 0.53f, 0.55f)},
       buildCar});
  out.push_back(
      {{"plane",
        "fuselage, tapered wings, tailplane and fin",
        {number("length", "fuselage length, m", 0.9, 1.1, 1.0),
         number("fuselage_radius", "m", 0.05, 0.07, 0.06), number("wingspan", "m", 0.7, 0.9, 0.8),
         number("wing_chord", "at the root, m", 0.15, 0.22, 0.18),
         number("wing_position", "root leading edge from the nose / length", 0.35, 0.45, 0.4),
         number("sweep_deg", "leading-edge sweep, degrees", 0, 25, 10),
         number("tail_span", "m", 0.25, 0.35, 0.3),
         number("fin_height", "fin above the fuselage, m", 0.12, 0.18, 0.15)},
        false,
        false,
        Vec3f(0.9f, 0.7f, 0.22f),
        Vec3f(1.1f, 0.9f, 0.33f)},
       buildPlane});
  out.push_back({{"bicycle",
                  "torus wheels with spokes, tube frame, handlebar and saddle",
                  {number("wheel_radius", "outer radius of the tyre, m", 0.18, 0.24, 0.2),
                   number("wheelbase", "axle to axle, m", 0.55, 0.7, 0.6),
                   number("frame_size", "seat tube length, m", 0.3, 0.4, 0.35),
                   number("tube_radius", "frame tubes (>= 0.01: 2r thick), m", 0.012, 0.016, 0.014),
                   number("tyre_radius", "m", 0.015, 0.022, 0.018),
                   number("handlebar_width", "m", 0.38, 0.5, 0.44)},
                  true,
                  false,
                  Vec3f(0.9f, 0.38f, 0.54f),
                  Vec3f(1.19f, 0.5f, 0.7f)},
                 buildBicycle});
  return out;
}

}  // namespace il::scenes::detail
