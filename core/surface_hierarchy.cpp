#include "il/core/surface_hierarchy.h"

#include <algorithm>
#include <limits>

namespace il::detail {

namespace {

/// Binary hierarchy built first, then collapsed into the 4-wide one.
struct BinaryNode {
  Aabb box;
  std::uint32_t left = 0, right = 0;   // inner node: children
  std::uint32_t first = 0, count = 0;  // leaf: triangles order[first, first + count)
};

class HierarchyBuilder {
 public:
  HierarchyBuilder(const TriangleMesh& mesh, std::vector<std::uint32_t>& order)
      : mesh_(mesh), order_(order), centroids_(mesh.triangleCount()) {
    for (const std::uint32_t t : order_) {
      const auto& tri = mesh.triangles[t];
      centroids_[t] = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.f;
    }
    binary_.reserve(2 * order_.size() / kLeafSize + 2);
    buildBinary(0, static_cast<std::uint32_t>(order_.size()));
  }

  void emit(Hierarchy& out) {
    out.packets.reserve(binary_.size() / 2 + 1);
    out.nodes.reserve(binary_.size() / 3 + 1);
    out.nodes.emplace_back();
    if (binary_[0].count > 0) {
      // A mesh of at most four triangles: the root holds one leaf.
      fillWide(out, 0, {0});
    } else {
      collapse(out, 0, 0);
    }
  }

 private:
  std::uint32_t buildBinary(std::uint32_t begin, std::uint32_t end, int depth = 0) {
    const auto index = static_cast<std::uint32_t>(binary_.size());
    binary_.emplace_back();
    Aabb box;
    Aabb centroidBox;
    for (std::uint32_t i = begin; i < end; ++i) {
      for (const std::uint32_t v : mesh_.triangles[order_[i]]) box.extend(mesh_.vertices[v]);
      centroidBox.extend(centroids_[order_[i]]);
    }
    binary_[index].box = box;
    if (end - begin <= kLeafSize) {
      binary_[index].first = begin;
      binary_[index].count = end - begin;
      return index;
    }
    std::uint32_t mid = depth < kSahDepth ? sahSplit(begin, end, centroidBox) : begin;
    if (mid == begin) mid = medianSplit(begin, end, centroidBox);
    const std::uint32_t left = buildBinary(begin, mid, depth + 1);
    const std::uint32_t right = buildBinary(mid, end, depth + 1);
    binary_[index].left = left;
    binary_[index].right = right;
    return index;
  }

  /// Binned surface-area split: tighter boxes than a median split, so fewer subtrees come
  /// within the current best distance. Returns `begin` when no plane separates anything.
  std::uint32_t sahSplit(std::uint32_t begin, std::uint32_t end, const Aabb& centroidBox) {
    constexpr int kBins = 16;
    const auto area = [](const Aabb& b) {
      if (b.isEmpty()) return 0.f;
      const Vec3f d = b.sizes();
      return d.x() * d.y() + d.y() * d.z() + d.z() * d.x();
    };
    float bestCost = std::numeric_limits<float>::infinity();
    int bestAxis = -1;
    int bestPlane = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const float lo = centroidBox.min()[axis];
      const float extent = centroidBox.max()[axis] - lo;
      if (!(extent > 0.f)) continue;
      std::array<Aabb, kBins> boxes;
      std::array<std::uint32_t, kBins> counts{};
      for (std::uint32_t i = begin; i < end; ++i) {
        const int bin = binOf(centroids_[order_[i]][axis], lo, extent, kBins);
        ++counts[bin];
        for (const std::uint32_t v : mesh_.triangles[order_[i]])
          boxes[bin].extend(mesh_.vertices[v]);
      }
      // Sweep from the right, then from the left: cost of a plane after bin k.
      std::array<float, kBins> rightCost{};
      Aabb right;
      std::uint32_t rightCount = 0;
      for (int k = kBins - 1; k > 0; --k) {
        right.extend(boxes[k]);
        rightCount += counts[k];
        rightCost[k - 1] = area(right) * static_cast<float>(rightCount);
      }
      Aabb left;
      std::uint32_t leftCount = 0;
      for (int k = 0; k < kBins - 1; ++k) {
        left.extend(boxes[k]);
        leftCount += counts[k];
        if (leftCount == 0 || leftCount == end - begin) continue;
        const float cost = area(left) * static_cast<float>(leftCount) + rightCost[k];
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = axis;
          bestPlane = k;
        }
      }
    }
    if (bestAxis < 0) return begin;
    const float lo = centroidBox.min()[bestAxis];
    const float extent = centroidBox.max()[bestAxis] - lo;
    const auto split =
        std::partition(order_.begin() + begin, order_.begin() + end, [&](std::uint32_t t) {
          return binOf(centroids_[t][bestAxis], lo, extent, kBins) <= bestPlane;
        });
    return static_cast<std::uint32_t>(split - order_.begin());
  }

  static int binOf(float x, float lo, float extent, int bins) {
    const int bin = static_cast<int>(static_cast<float>(bins) * ((x - lo) / extent));
    return std::clamp(bin, 0, bins - 1);
  }

  /// Median split along the widest centroid axis: always halves, which bounds the depth.
  /// The index tie-break keeps the tree independent of the nth_element implementation.
  std::uint32_t medianSplit(std::uint32_t begin, std::uint32_t end, const Aabb& centroidBox) {
    int axis = 0;
    centroidBox.sizes().maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](std::uint32_t l, std::uint32_t r) {
                       const float cl = centroids_[l][axis];
                       const float cr = centroids_[r][axis];
                       return cl < cr || (cl == cr && l < r);
                     });
    return mid;
  }

  /// Fills wide node `wide` from binary inner node `b`: its children, opened up (largest
  /// box first) until there are four, so a wide node replaces about two binary levels.
  void collapse(Hierarchy& out, std::uint32_t wide, std::uint32_t b) {
    std::vector<std::uint32_t> children = {binary_[b].left, binary_[b].right};
    while (children.size() < 4) {
      std::size_t open = children.size();
      float largest = -1.f;
      for (std::size_t k = 0; k < children.size(); ++k) {
        const BinaryNode& c = binary_[children[k]];
        const float extent = c.box.sizes().sum();
        if (c.count == 0 && extent > largest) {
          largest = extent;
          open = k;
        }
      }
      if (open == children.size()) break;  // all leaves
      const BinaryNode& c = binary_[children[open]];
      children[open] = c.left;
      children.push_back(c.right);
    }
    fillWide(out, wide, children);
  }

  void fillWide(Hierarchy& out, std::uint32_t wide, const std::vector<std::uint32_t>& children) {
    constexpr float inf = std::numeric_limits<float>::infinity();
    WideNode node;
    node.loX = node.loY = node.loZ = F4::Constant(inf);
    node.hiX = node.hiY = node.hiZ = F4::Constant(-inf);
    node.child.fill(std::numeric_limits<std::int32_t>::min());  // unused; its box is empty
    for (std::size_t k = 0; k < children.size(); ++k) {
      const BinaryNode& c = binary_[children[k]];
      node.loX[k] = c.box.min().x();
      node.loY[k] = c.box.min().y();
      node.loZ[k] = c.box.min().z();
      node.hiX[k] = c.box.max().x();
      node.hiY[k] = c.box.max().y();
      node.hiZ[k] = c.box.max().z();
      if (c.count > 0) {
        node.child[k] = ~static_cast<std::int32_t>(out.packets.size());
        out.packets.push_back(makePacket(c));
      } else {
        node.child[k] = static_cast<std::int32_t>(out.nodes.size());
        out.nodes.emplace_back();
      }
    }
    out.nodes[wide] = node;
    for (std::size_t k = 0; k < children.size(); ++k) {
      if (node.child[k] >= 0) collapse(out, static_cast<std::uint32_t>(node.child[k]), children[k]);
    }
  }

  Packet makePacket(const BinaryNode& leaf) const {
    Packet p;
    for (std::uint32_t lane = 0; lane < 4; ++lane) {
      const std::uint32_t t = order_[leaf.first + std::min(lane, leaf.count - 1)];
      const auto& tri = mesh_.triangles[t];
      const Vec3f& a = mesh_.vertices[tri[0]];
      const Vec3f& b = mesh_.vertices[tri[1]];
      const Vec3f& c = mesh_.vertices[tri[2]];
      const Vec3f n = mesh_.faceNormal(t);
      p.ax[lane] = a.x(), p.ay[lane] = a.y(), p.az[lane] = a.z();
      p.bx[lane] = b.x(), p.by[lane] = b.y(), p.bz[lane] = b.z();
      p.cx[lane] = c.x(), p.cy[lane] = c.y(), p.cz[lane] = c.z();
      p.nx[lane] = n.x(), p.ny[lane] = n.y(), p.nz[lane] = n.z();
      p.source[lane] = t;
    }
    p.count = leaf.count;
    return p;
  }

  const TriangleMesh& mesh_;
  std::vector<std::uint32_t>& order_;
  std::vector<Vec3f> centroids_;
  std::vector<BinaryNode> binary_;
};

}  // namespace

Hierarchy buildSurfaceHierarchy(const TriangleMesh& mesh, std::vector<std::uint32_t>& order) {
  Hierarchy out;
  HierarchyBuilder builder(mesh, order);
  builder.emit(out);
  return out;
}

}  // namespace il::detail
