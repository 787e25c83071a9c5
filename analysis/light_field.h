#pragma once
/// @file
/// @brief The light field descriptor (LFD; Chen, Tian, Shen, Ouhyoung: "On Visual Similarity
/// Based 3D Model Retrieval", Eurographics 2003), the view-based geometry baseline the paper
/// compares its signatures with.
///
/// A light field is the set of silhouettes of a shape seen from the 20 vertices of a
/// dodecahedron around it, orthographically; a view and its opposite give mirrored
/// silhouettes, so 10 images hold a light field. Each silhouette is described by the
/// magnitudes of its Zernike moments up to order 10 (36 values; Chen et al. count 35) and the
/// first 10 Fourier magnitudes of its centroid distance (the largest silhouette radius in 64
/// angular bins around the silhouette's centroid, normalised by the mean radius: a sampled
/// stand-in for Chen et al.'s traced contour, which fails on silhouettes of several parts).
/// Both are invariant to in-plane rotation and mirroring. Two light fields are compared by
/// the smallest sum, over the 60 rotations of the dodecahedron, of the L1 distances of
/// corresponding images; two shapes by the smallest such distance over every pair of their
/// `light_fields` light fields, each on a differently rotated dodecahedron (the first
/// unrotated, the others fixed random rotations drawn from `seed`), which makes the
/// descriptor close to rotation invariant. Shapes are centred at their surface centroid and
/// scaled to a unit bounding sphere first.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/types.h"

namespace il::analysis {

/// Options of computeLfd.
struct LfdOptions {
  int image_size = 256;    ///< silhouette width and height in pixels (Chen et al.: 256)
  int light_fields = 10;   ///< rotated dodecahedra per shape (Chen et al.: 10)
  std::uint64_t seed = 1;  ///< draws the rotations of light fields 2..n
  /// @throw ConfigError naming `path` and the value.
  void validate(const std::string& path = "lfd") const;
};

/// Values per silhouette: 36 Zernike magnitudes, 10 Fourier magnitudes.
constexpr int kLfdZernike = 36, kLfdFourier = 10, kLfdFeatures = kLfdZernike + kLfdFourier;
/// Silhouettes per light field.
constexpr int kLfdViews = 10;

/// An LFD: light_fields x 10 views x 46 features, in that order.
struct LightFieldDescriptor {
  LfdOptions options;
  std::vector<float> features;

  const float* view(int lightField, int view) const {
    return features.data() + (std::size_t(lightField) * kLfdViews + view) * kLfdFeatures;
  }
};

/// The 10 view directions of the unrotated light field (one of each opposite pair of the
/// dodecahedron's vertices, unit length).
const std::array<Vec3d, kLfdViews>& lfdViewDirections();

/// @brief The 60 rotations of the dodecahedron as permutations of its 10 view pairs: entry
/// [g][k] is the view that rotation g takes view k to (or its opposite).
const std::vector<std::array<int, kLfdViews>>& lfdRotationPermutations();

/// @brief The binary silhouette of `mesh` seen along `direction` (orthographic), `size` x
/// `size` pixels, row-major (1 = covered): the shape as normalised by computeLfd, the unit
/// sphere filling the image. Exposed for tests and pictures.
std::vector<std::uint8_t> lfdSilhouette(const TriangleMesh& normalisedMesh, const Vec3d& direction,
                                        int size);

/// @brief The LFD of a mesh. Deterministic at any thread count.
/// @throw ConfigError for bad options; DataError for a mesh without area.
LightFieldDescriptor computeLfd(const TriangleMesh& mesh, const LfdOptions& options = {});

/// @brief The smallest light-field distance (see the file comment); 0 for a shape and itself,
/// symmetric.
/// @throw IncompatibleError when the image sizes or light-field counts differ.
double lfdDistance(const LightFieldDescriptor& a, const LightFieldDescriptor& b);

/// JSON text of a descriptor (deterministic; floats round-trip exactly).
std::string lightFieldToJson(const LightFieldDescriptor& d, const std::string& sourceHash);
/// @brief Parses lightFieldToJson output. @param sourceHash receives the stored source hash.
/// @throw IoError naming `source` and the key.
LightFieldDescriptor lightFieldFromJson(const std::string& text, const std::string& source,
                                        std::string* sourceHash = nullptr);

}  // namespace il::analysis
