#include "il/landscape/field_export.h"

#include <map>
#include <string>

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include "il/core/atomic_file.h"
#include "il/core/vtk.h"

namespace il::landscape {

void writeFieldsVdb(const std::filesystem::path& path, const SensorField& field,
                    const std::vector<SensorCellData>& fields, int fieldResolution) {
  openvdb::initialize();
  const std::vector<Sensor>& sensors = field.sensors();
  const int maxDepth = field.maxDepth();
  const Vec3f spaceMin = field.space().box.min();
  const Vec3f spaceExtent = field.space().box.sizes();

  struct LevelGrids {
    openvdb::Vec3SGrid::Ptr velocity;
    std::array<openvdb::FloatGrid::Ptr, kAttributeCount> attributes;
  };
  std::map<int, LevelGrids> levels;

  for (const SensorCellData& data : fields) {
    if (data.sensor < 0) continue;
    const Sensor& sensor = sensors[data.sensor];
    auto [it, inserted] = levels.try_emplace(sensor.level);
    LevelGrids& grids = it->second;
    if (inserted) {
      // Voxel size at this level: sensor extent / resolution, per axis. VDB places voxel
      // centres at integer index coordinates, so shift by half a voxel.
      const Vec3f voxel = spaceExtent / static_cast<float>((1 << sensor.level) * fieldResolution);
      auto transform = openvdb::math::Transform::createLinearTransform(1.0);
      transform->postScale(openvdb::Vec3d(voxel.x(), voxel.y(), voxel.z()));
      transform->postTranslate(openvdb::Vec3d(spaceMin.x() + 0.5 * voxel.x(),
                                              spaceMin.y() + 0.5 * voxel.y(),
                                              spaceMin.z() + 0.5 * voxel.z()));
      const std::string suffix = "_L" + std::to_string(sensor.level);
      grids.velocity = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f));
      grids.velocity->setName("velocity" + suffix);
      grids.velocity->setTransform(transform);
      grids.velocity->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
      for (int a = 0; a < kAttributeCount; ++a) {
        grids.attributes[a] = openvdb::FloatGrid::create(0.f);
        grids.attributes[a]->setName(std::string(attributeName(Attribute(a))) + suffix);
        grids.attributes[a]->setTransform(transform->copy());
      }
    }
    // Index origin of this sensor in level cells: finest origin / cells-per-sensor * res.
    const int shift = maxDepth - sensor.level;
    const openvdb::Coord base((sensor.origin.x() >> shift) * fieldResolution,
                              (sensor.origin.y() >> shift) * fieldResolution,
                              (sensor.origin.z() >> shift) * fieldResolution);
    auto velocity = grids.velocity->getAccessor();
    for (std::size_t n = 0; n < data.cells.size(); ++n) {
      const int c = data.cells[n];
      const openvdb::Coord ijk =
          base + openvdb::Coord(c % fieldResolution, (c / fieldResolution) % fieldResolution,
                                c / (fieldResolution * fieldResolution));
      const Vec3f& u = data.vectors[n];
      velocity.setValue(ijk, openvdb::Vec3s(u.x(), u.y(), u.z()));
      for (int a = 0; a < kAttributeCount; ++a) {
        grids.attributes[a]->tree().setValue(ijk, data.attributes[n][a]);
      }
    }
  }

  openvdb::GridPtrVec grids;
  for (auto& [level, g] : levels) {
    grids.push_back(g.velocity);
    for (auto& a : g.attributes) grids.push_back(a);
  }
  writeFileAtomically(path, [&](std::ostream& os) { openvdb::io::Stream(os).write(grids); });
}

void writeFieldsVtk(const std::filesystem::path& path, const SensorField& field,
                    const std::vector<SensorCellData>& fields, int fieldResolution) {
  const std::vector<Sensor>& sensors = field.sensors();
  std::vector<Aabb> boxes;
  vtk::Field velocity{"velocity", 3, {}}, samples{"samples", 1, {}}, weight{"weight", 1, {}};
  vtk::Field level{"level", 1, {}}, sensorIndex{"sensor", 1, {}};
  std::vector<vtk::Field> attributes;
  for (int a = 0; a < kAttributeCount; ++a) {
    attributes.push_back({std::string(attributeName(Attribute(a))), 1, {}});
  }
  const int res = fieldResolution;
  for (const SensorCellData& data : fields) {
    if (data.sensor < 0 || static_cast<std::size_t>(data.sensor) >= sensors.size()) continue;
    const Sensor& sensor = sensors[data.sensor];
    const Vec3f cell = sensor.extent() / static_cast<float>(res);
    for (std::size_t n = 0; n < data.cells.size(); ++n) {
      const int c = data.cells[n];  // x fastest, as the encoder numbers them
      const Vec3f lo =
          sensor.box.min() +
          cell.cwiseProduct(Vec3f(float(c % res), float((c / res) % res), float(c / (res * res))));
      boxes.emplace_back(lo, lo + cell);
      const Vec3f& u = data.vectors[n];
      velocity.values.insert(velocity.values.end(), {u.x(), u.y(), u.z()});
      for (int a = 0; a < kAttributeCount; ++a)
        attributes[a].values.push_back(data.attributes[n][a]);
      samples.values.push_back(n < data.counts.size() ? float(data.counts[n]) : 0.f);
      weight.values.push_back(n < data.weights.size() ? data.weights[n] : 0.f);
      level.values.push_back(float(sensor.level));
      sensorIndex.values.push_back(float(data.sensor));
    }
  }
  std::vector<vtk::Field> cellFields{std::move(velocity)};
  for (vtk::Field& f : attributes) cellFields.push_back(std::move(f));
  for (vtk::Field* f : {&samples, &weight, &level, &sensorIndex})
    cellFields.push_back(std::move(*f));
  vtk::writeBoxes(path, boxes, cellFields);
}

}  // namespace il::landscape
