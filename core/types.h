#pragma once
/// @file
/// @brief Math types shared by every module (Eigen, single precision for particle data).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace il {

using Vec3f = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;
using Vec3i = Eigen::Vector3i;
using Mat3f = Eigen::Matrix3f;
using Quatf = Eigen::Quaternionf;
using Affine3f = Eigen::Affine3f;
/// Axis-aligned box in world units; `Aabb()` is empty (min > max).
using Aabb = Eigen::AlignedBox3f;

}  // namespace il
