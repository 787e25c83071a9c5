#pragma once
/// @file
/// @brief Writes the encoder's per-sensor vector fields as OpenVDB grids for ParaView/Houdini.

#include <filesystem>
#include <vector>

#include "il/landscape/encoder.h"
#include "il/landscape/sensor_field.h"

namespace il::landscape {

/// @brief One `.vdb` file with, per octree level L that has active sensors, a Vec3f grid
/// "velocity_L<L>" (the cell vectors u) and a float grid per attribute "<name>_L<L>" (raw,
/// unmapped values). All sensors of a level share a cell size, so each level is a uniform
/// grid whose transform places voxel (i, j, k) at its world cell; sensors of different
/// levels cannot share one grid without resampling, hence one grid per level.
/// Written atomically. @throw IoError naming the file.
void writeFieldsVdb(const std::filesystem::path& path, const SensorField& field,
                    const std::vector<SensorCellData>& fields, int fieldResolution);

/// @brief The same cells for ParaView, which opens no .vdb in Debian's build: a legacy VTK
/// UNSTRUCTURED_GRID of one voxel per active cell (at its world box, whatever the level),
/// with cell fields "velocity" (u), each raw attribute by name, "samples" (count), "weight"
/// (histogram weight), "level" and "sensor". Threshold on "level" shows one octree level.
/// Written atomically. @throw IoError naming the file.
void writeFieldsVtk(const std::filesystem::path& path, const SensorField& field,
                    const std::vector<SensorCellData>& fields, int fieldResolution);

}  // namespace il::landscape
