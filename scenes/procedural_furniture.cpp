/// @file
/// @brief Furniture families for the sitting, lying and walking scenes: chair, bench, bed,
/// floor. Seats face +x (backs and headboards at -x), as the legacy chair does.

#include <cmath>
#include <numbers>

#include "il/scenes/procedural_parts.h"

namespace il::scenes::detail {
namespace {

/// The chair; at the default parameters the same floats, in the same order, as makeChair().
TriangleMesh buildChair(const Params& p) {
  const float seatHeight = p.f("seat_height"), width = p.f("seat_width"), depth = p.f("seat_depth"),
              backHeight = p.f("back_height");
  const float seatThickness = 0.05f, leg = 0.05f, backThickness = 0.05f;
  TriangleMesh m =
      makeBox(Vec3f(depth, width, seatThickness), Vec3f(0, 0, seatHeight - 0.5f * seatThickness));
  const float ox = 0.5f * (depth - leg), oy = 0.5f * (width - leg);
  const float legZ = 0.5f * (seatHeight - seatThickness), legLength = seatHeight - seatThickness;
  const std::string& legs = p.choice("legs");
  if (legs == "4") {
    for (int i = 0; i < 4; ++i) {
      const Vec3f c((i & 1) ? ox : -ox, (i & 2) ? oy : -oy, legZ);
      m.append(makeBox(Vec3f(leg, leg, legLength), c));
    }
  } else if (legs == "3") {
    // Two legs under the back corners, one under the middle of the front edge.
    for (const Vec3f& c : {Vec3f(-ox, -oy, legZ), Vec3f(-ox, oy, legZ), Vec3f(ox, 0, legZ)}) {
      m.append(makeBox(Vec3f(leg, leg, legLength), c));
    }
  } else {
    // Pedestal: a round foot inside the seat's footprint and a column up to the seat.
    const double foot = 0.4 * std::min(depth, width), footHeight = 0.03;
    m.append(tube(Vec3d(0, 0, 0), Vec3d(0, 0, footHeight), foot, 32));
    m.append(tube(Vec3d(0, 0, footHeight), Vec3d(0, 0, legLength), 0.03, 24));
  }
  m.append(makeBox(Vec3f(backThickness, width, backHeight),
                   Vec3f(-0.5f * (depth - backThickness), 0, seatHeight + 0.5f * backHeight)));
  return m;
}

TriangleMesh buildBench(const Params& p) {
  const double length = p.value("length"), depth = p.value("depth"),
               seatHeight = p.value("seat_height");
  const double seatThickness = 0.05;
  TriangleMesh m = makeBox(Vec3d(depth, length, seatThickness).cast<float>(),
                           Vec3d(0, 0, seatHeight - 0.5 * seatThickness).cast<float>());
  const double legLength = seatHeight - seatThickness, legZ = 0.5 * legLength;
  if (p.choice("legs") == "posts") {
    const double post = 0.06, ox = 0.5 * depth - 0.05, oy = 0.5 * length - 0.08;
    for (int i = 0; i < 4; ++i) {
      m.append(makeBox(Vec3d(post, post, legLength).cast<float>(),
                       Vec3d((i & 1) ? ox : -ox, (i & 2) ? oy : -oy, legZ).cast<float>()));
    }
  } else {
    // Two slab legs across the depth, a little in from the ends.
    const double panel = 0.04, oy = 0.5 * length - 0.12;
    for (double y : {-oy, oy}) {
      m.append(makeBox(Vec3d(depth - 0.04, panel, legLength).cast<float>(),
                       Vec3d(0, y, legZ).cast<float>()));
    }
  }
  if (p.choice("back") == "yes") {
    const double back = p.value("back_height"), thickness = 0.04;
    m.append(makeBox(Vec3d(thickness, length, back).cast<float>(),
                     Vec3d(-0.5 * (depth - thickness), 0, seatHeight + 0.5 * back).cast<float>()));
  }
  placeCanonically(m);
  return m;
}

TriangleMesh buildBed(const Params& p) {
  const double length = p.value("length"), width = p.value("width"), top = p.value("height"),
               headboard = p.value("headboard_height");
  const bool footboard = p.choice("footboard") == "yes";
  const double board = 0.05, legHeight = 0.1, mattress = 0.2, inset = 0.03;
  const double x0 = -0.5 * length + board, x1 = 0.5 * length - (footboard ? board : 0.0);
  const auto box = [&](double xa, double xb, double ya, double yb, double za, double zb) {
    return makeBox(Vec3d(xb - xa, yb - ya, zb - za).cast<float>(),
                   Vec3d(0.5 * (xa + xb), 0.5 * (ya + yb), 0.5 * (za + zb)).cast<float>());
  };
  const double hw = 0.5 * width;
  TriangleMesh m = box(-0.5 * length, x0, -hw, hw, 0.0, headboard);  // headboard
  m.append(box(x0, x1, -hw, hw, legHeight, top - mattress));         // frame
  m.append(box(x0 + inset, x1 - inset, -hw + inset, hw - inset, top - mattress, top));
  const double leg = 0.08;
  for (int i = 0; i < 4; ++i) {
    const double xa = (i & 1) ? x1 - leg : x0, ya = (i & 2) ? hw - leg : -hw;
    m.append(box(xa, xa + leg, ya, ya + leg, 0.0, legHeight));
  }
  if (footboard) m.append(box(x1, 0.5 * length, -hw, hw, 0.0, top + 0.1));
  placeCanonically(m);
  return m;
}

TriangleMesh buildFloor(const Params& p) {
  const float t = p.f("thickness");
  return makeBox(Vec3f(p.f("size_x"), p.f("size_y"), t), Vec3f(0, 0, 0.5f * t));
}

}  // namespace

std::vector<FamilyEntry> furnitureFamilies() {
  std::vector<FamilyEntry> out;
  out.push_back({{"chair",
                  "seat, back and legs (4, 3 or a pedestal) of overlapping parts; back at -x",
                  {number("seat_height", "top of the seat above the floor, m", 0.38, 0.52, 0.45),
                   number("seat_width", "extent along y, m", 0.4, 0.6, 0.5),
                   number("seat_depth", "extent along x, m", 0.4, 0.55, 0.5),
                   number("back_height", "backrest above the seat, m", 0.3, 0.6, 0.45),
                   choice("legs", "leg arrangement", {"4", "3", "pedestal"}, 0)},
                  false,
                  false,
                  Vec3f(0.4f, 0.4f, 0.68f),
                  Vec3f(0.55f, 0.6f, 1.12f)},
                 buildChair});
  out.push_back(
      {{"bench",
        "a long seat on posts or slab legs, with or without a back (at -x)",
        {number("length", "extent along y, m", 1.0, 1.5, 1.2),
         number("depth", "extent along x, m", 0.35, 0.5, 0.4),
         number("seat_height", "top of the seat above the floor, m", 0.4, 0.5, 0.45),
         choice("back", "whether it has a backrest", {"no", "yes"}, 0),
         number("back_height", "backrest above the seat (with back=yes), m", 0.25, 0.45, 0.35),
         choice("legs", "four posts or two slabs", {"posts", "panels"}, 0)},
        false,
        false,
        Vec3f(0.35f, 1.0f, 0.4f),
        Vec3f(0.5f, 1.5f, 0.95f)},
       buildBench});
  out.push_back(
      {{"bed",
        "mattress on a frame with legs, headboard at -x, optional footboard",
        {number("length", "extent along x including the boards, m", 1.9, 2.2, 2.0),
         number("width", "extent along y, m", 0.9, 1.6, 1.0),
         number("height", "top of the mattress above the floor, m", 0.4, 0.6, 0.5),
         number("headboard_height", "top of the headboard above the floor, m", 0.7, 1.1, 0.9),
         choice("footboard", "whether it has a footboard", {"no", "yes"}, 0)},
        false,
        false,
        Vec3f(1.9f, 0.9f, 0.7f),
        Vec3f(2.2f, 1.6f, 1.1f)},
       buildBed});
  out.push_back({{"floor",
                  "a thin slab to walk on (its top at z = thickness)",
                  {number("size_x", "m", 2.5, 4.0, 3.0), number("size_y", "m", 2.5, 4.0, 3.0),
                   number("thickness", "m", 0.03, 0.08, 0.05)},
                  false,
                  false,
                  Vec3f(2.5f, 2.5f, 0.03f),
                  Vec3f(4.0f, 4.0f, 0.08f)},
                 buildFloor});
  return out;
}

}  // namespace il::scenes::detail
