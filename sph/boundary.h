#pragma once
/// @file
/// @brief Boundary particles sampled from triangle meshes (Akinci et al. 2012), rigid and
/// possibly moving.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "il/core/closest_point.h"
#include "il/core/mesh.h"
#include "il/sph/kernels.h"

namespace il::sph {

/// @brief Closed box mesh (12 triangles, outward winding; `flipWinding` inverts it) for
/// tanks and domain boundaries.
TriangleMesh makeBoxMesh(const Aabb& box, bool flipWinding = false);

/// @brief Samples a triangle mesh's surface with points about `spacingMetres` apart.
///
/// Works on any mesh, triangle soups included (no connectivity or winding is used):
/// every vertex; every edge at ceil(length / spacing) equal segments; every triangle's
/// interior on a square grid of that spacing laid in its plane along its longest edge.
/// Points closer than 0.5 spacing to an earlier point are then merged (shared edges of
/// neighbouring triangles, duplicate vertices, overlapping triangles), in input order,
/// so the result is deterministic. Degenerate triangles contribute only their edges.
/// @throw ConfigError when spacing is not positive.
std::vector<Vec3f> sampleBoundaryParticles(const TriangleMesh& mesh, float spacingMetres);

/// @brief Boundary particle volumes of Akinci et al. 2012, V_b = 1 / sum_k W_bk, the sum over
/// the boundary particles k of the same sample set (b itself included).
///
/// The density contribution of a boundary particle is then rho0 V_b W_ib (their Psi_b =
/// rho0 V_b), which compensates for irregular or oversampled boundaries.
std::vector<float> computeBoundaryVolumes(std::span<const Vec3f> points, const Kernel& kernel);

/// @brief One rigid boundary: a mesh sampled into boundary particles (Akinci et al. 2012,
/// "Versatile rigid-fluid coupling for incompressible SPH", ACM TOG 31(4)).
///
/// Particles and volumes are stored in the object frame; a rigid transform
/// `worldFromObject` and a velocity place them in the world. Kinematic motion: the
/// boundary moves as the user sets it, the fluid does not push it. The velocity of a
/// boundary point x is linear + angular x (x - worldFromObject.translation()).
class BoundaryObject {
 public:
  /// `withParticles` false: no boundary particles (the distance boundary model, which
  /// uses only the mesh and its closest-point queries).
  /// @throw DataError when the mesh is unusable (see TriangleMesh::validate).
  BoundaryObject(std::string name, const TriangleMesh& meshInObject, float spacingMetres,
                 const Kernel& kernel, bool withParticles = true);

  const std::string& name() const { return name_; }
  std::size_t size() const { return local_.size(); }
  std::span<const Vec3f> localPositions() const { return local_; }
  /// Volumes V_b in m^3 (invariant under rigid motion).
  std::span<const float> volumes() const { return volume_; }
  /// Index of the mesh triangle closest to each boundary particle: the triangles a fluid
  /// particle's boundary neighbours stand for (the leak guard tests crossings against them).
  std::span<const std::uint32_t> sampleTriangles() const { return triangle_; }
  const TriangleMesh& mesh() const { return mesh_; }
  /// The mesh's bounding box in the object frame.
  const Aabb& bounds() const { return bounds_; }
  /// Closest-point queries on the mesh, in the object frame.
  const SurfaceQuery& surface() const { return *surface_; }

  const Affine3f& worldFromObject() const { return worldFromObject_; }
  const Vec3f& linearVelocity() const { return linear_; }
  const Vec3f& angularVelocity() const { return angular_; }
  /// @brief Sets the pose and velocities (m/s, rad/s) used from the next step on.
  void setMotion(const Affine3f& worldFromObject, const Vec3f& linearVelocityMetresPerSecond,
                 const Vec3f& angularVelocityRadiansPerSecond);
  /// True when the object has a non-identity pose or a non-zero velocity.
  bool isMoving() const { return moving_; }
  Vec3f velocityAt(const Vec3f& worldPoint) const {
    return linear_ + angular_.cross(worldPoint - worldFromObject_.translation());
  }

 private:
  std::string name_;
  TriangleMesh mesh_;
  std::unique_ptr<SurfaceQuery> surface_;
  Aabb bounds_;
  std::vector<Vec3f> local_;
  std::vector<float> volume_;
  std::vector<std::uint32_t> triangle_;
  Affine3f worldFromObject_ = Affine3f::Identity();
  Vec3f linear_ = Vec3f::Zero(), angular_ = Vec3f::Zero();
  bool moving_ = false;
};

}  // namespace il::sph
