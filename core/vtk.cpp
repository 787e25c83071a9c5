#include "il/core/vtk.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <limits>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il::vtk {

namespace {

// Legacy VTK binary data is big-endian whatever the host; values are converted in chunks
// so that a million-particle frame is not one write call per float.
template <typename T>
class BigEndianWriter {
 public:
  explicit BigEndianWriter(std::ostream& out) : out_(out) {}
  ~BigEndianWriter() { flush(); }
  BigEndianWriter(const BigEndianWriter&) = delete;
  BigEndianWriter& operator=(const BigEndianWriter&) = delete;

  void put(T value) {
    auto bits = std::bit_cast<std::uint32_t>(value);
    if constexpr (std::endian::native == std::endian::little) bits = swap(bits);
    buffer_[size_++] = bits;
    if (size_ == buffer_.size()) flush();
  }
  void flush() {
    out_.write(reinterpret_cast<const char*>(buffer_.data()),
               static_cast<std::streamsize>(size_ * sizeof(std::uint32_t)));
    size_ = 0;
  }

 private:
  static_assert(sizeof(T) == 4, "legacy VTK writer handles 32-bit values only");
  static std::uint32_t swap(std::uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  }
  std::ostream& out_;
  std::array<std::uint32_t, 4096> buffer_{};
  std::size_t size_ = 0;
};

void header(std::ostream& out, const char* dataset) {
  out << "# vtk DataFile Version 3.0\ninteraction landscapes\nBINARY\nDATASET " << dataset << "\n";
}

void writePointsBlock(std::ostream& out, std::span<const Vec3f> points) {
  out << "POINTS " << points.size() << " float\n";
  {
    BigEndianWriter<float> w(out);
    for (const Vec3f& p : points) {
      w.put(p.x());
      w.put(p.y());
      w.put(p.z());
    }
  }
  out << "\n";
}

void checkFields(const std::filesystem::path& path, const std::vector<Field>& fields,
                 std::size_t count, const char* what) {
  for (const Field& field : fields) {
    const std::string where = path.string() + ": field '" + field.name + "'";
    // Legacy VTK separates tokens by whitespace, so a name with a blank would shift the
    // header and ParaView would misread the rest of the file.
    if (field.name.empty() || field.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw DataError(where + ": a VTK field name must be non-empty and without blanks");
    }
    if (field.components != 1 && field.components != 3) {
      throw DataError(where + ": has " + std::to_string(field.components) +
                      " components, VTK writer takes 1 (scalar) or 3 (vector)");
    }
    const std::size_t expected = count * static_cast<std::size_t>(field.components);
    if (field.values.size() != expected) {
      throw DataError(where + ": has " + std::to_string(field.values.size()) +
                      " values, expected " + std::to_string(expected) + " (" +
                      std::to_string(count) + " " + what + " x " +
                      std::to_string(field.components) + ")");
    }
  }
}

// Fields go into one FIELD block per section: VTK's legacy readers load every FIELD array
// by default, whereas of several SCALARS sections they load only the first unless told to.
void writeFields(std::ostream& out, const std::vector<Field>& fields, std::size_t count,
                 const char* section) {
  if (fields.empty()) return;
  out << section << " " << count << "\nFIELD FieldData " << fields.size() << "\n";
  for (const Field& field : fields) {
    out << field.name << " " << field.components << " " << count << " float\n";
    {
      BigEndianWriter<float> w(out);
      for (const float v : field.values) w.put(v);
    }
    out << "\n";
  }
}

void checkCount(const std::filesystem::path& path, std::size_t count, const char* what) {
  // Legacy VTK connectivity is 32-bit signed.
  if (count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw DataError(path.string() + ": too many " + what + " for a legacy VTK file");
  }
}

}  // namespace

void writeMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
               const std::vector<Field>& pointFields) {
  const std::size_t n = mesh.vertexCount();
  checkCount(path, 4 * mesh.triangleCount(), "triangles");
  checkCount(path, 3 * n, "vertices");
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (const std::uint32_t index : mesh.triangles[t]) {
      if (index >= n) {
        throw DataError(path.string() + ": triangle " + std::to_string(t) + " refers to vertex " +
                        std::to_string(index) + " of " + std::to_string(n));
      }
    }
  }
  checkFields(path, pointFields, n, "points");

  writeFileAtomically(path, [&](std::ostream& out) {
    header(out, "POLYDATA");
    writePointsBlock(out, mesh.vertices);
    out << "POLYGONS " << mesh.triangleCount() << " " << 4 * mesh.triangleCount() << "\n";
    {
      BigEndianWriter<std::int32_t> w(out);
      for (const auto& tri : mesh.triangles) {
        w.put(3);
        for (const std::uint32_t index : tri) w.put(static_cast<std::int32_t>(index));
      }
    }
    out << "\n";
    writeFields(out, pointFields, n, "POINT_DATA");
  });
}

void writePoints(const std::filesystem::path& path, std::span<const Vec3f> points,
                 const std::vector<Field>& pointFields) {
  checkCount(path, 3 * points.size(), "points");
  checkFields(path, pointFields, points.size(), "points");

  writeFileAtomically(path, [&](std::ostream& out) {
    header(out, "POLYDATA");
    writePointsBlock(out, points);
    // One VTK_VERTEX per point: without cells ParaView loads the points but draws nothing.
    out << "VERTICES " << points.size() << " " << 2 * points.size() << "\n";
    {
      BigEndianWriter<std::int32_t> w(out);
      for (std::size_t i = 0; i < points.size(); ++i) {
        w.put(1);
        w.put(static_cast<std::int32_t>(i));
      }
    }
    out << "\n";
    writeFields(out, pointFields, points.size(), "POINT_DATA");
  });
}

void writePolylines(const std::filesystem::path& path, std::span<const Vec3f> points,
                    std::span<const std::uint32_t> offsets, const std::vector<Field>& pointFields,
                    const std::vector<Field>& lineFields) {
  const std::string target = path.string();
  if (offsets.empty() || offsets.front() != 0 || offsets.back() != points.size()) {
    throw DataError(target + ": polyline offsets must start at 0 and end at the point count (" +
                    std::to_string(points.size()) + ")");
  }
  if (!std::is_sorted(offsets.begin(), offsets.end())) {
    throw DataError(target + ": polyline offsets must not decrease");
  }
  const std::size_t lineCount = offsets.size() - 1;
  checkCount(path, 3 * points.size(), "points");
  checkCount(path, points.size() + lineCount, "polyline entries");
  checkFields(path, pointFields, points.size(), "points");
  checkFields(path, lineFields, lineCount, "lines");

  writeFileAtomically(path, [&](std::ostream& out) {
    header(out, "POLYDATA");
    writePointsBlock(out, points);
    out << "LINES " << lineCount << " " << points.size() + lineCount << "\n";
    {
      BigEndianWriter<std::int32_t> w(out);
      for (std::size_t k = 0; k < lineCount; ++k) {
        w.put(static_cast<std::int32_t>(offsets[k + 1] - offsets[k]));
        for (std::uint32_t i = offsets[k]; i < offsets[k + 1]; ++i) {
          w.put(static_cast<std::int32_t>(i));
        }
      }
    }
    out << "\n";
    writeFields(out, pointFields, points.size(), "POINT_DATA");
    writeFields(out, lineFields, lineCount, "CELL_DATA");
  });
}

void writeBoxes(const std::filesystem::path& path, std::span<const Aabb> boxes,
                const std::vector<Field>& cellFields) {
  checkCount(path, 9 * boxes.size(), "boxes");
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    // An empty Eigen box has min = +FLT_MAX and max = -FLT_MAX: drawn, it would fill the view.
    if (boxes[b].isEmpty() || !boxes[b].min().allFinite() || !boxes[b].max().allFinite()) {
      throw DataError(path.string() + ": box " + std::to_string(b) + " is empty or not finite");
    }
  }
  checkFields(path, cellFields, boxes.size(), "boxes");

  writeFileAtomically(path, [&](std::ostream& out) {
    header(out, "UNSTRUCTURED_GRID");
    out << "POINTS " << 8 * boxes.size() << " float\n";
    {
      // VTK_VOXEL corner order: x varies fastest, then y, then z.
      BigEndianWriter<float> w(out);
      for (const Aabb& box : boxes) {
        const Vec3f& lo = box.min();
        const Vec3f& hi = box.max();
        for (int k = 0; k < 8; ++k) {
          w.put((k & 1) ? hi.x() : lo.x());
          w.put((k & 2) ? hi.y() : lo.y());
          w.put((k & 4) ? hi.z() : lo.z());
        }
      }
    }
    out << "\nCELLS " << boxes.size() << " " << 9 * boxes.size() << "\n";
    {
      BigEndianWriter<std::int32_t> w(out);
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        w.put(8);
        for (int k = 0; k < 8; ++k) w.put(static_cast<std::int32_t>(8 * b + k));
      }
    }
    out << "\nCELL_TYPES " << boxes.size() << "\n";
    {
      constexpr std::int32_t kVtkVoxel = 11;
      BigEndianWriter<std::int32_t> w(out);
      for (std::size_t b = 0; b < boxes.size(); ++b) w.put(kVtkVoxel);
    }
    out << "\n";
    writeFields(out, cellFields, boxes.size(), "CELL_DATA");
  });
}

std::vector<Field> idFields(std::span<const std::uint64_t> ids) {
  const bool large = std::any_of(ids.begin(), ids.end(), [](std::uint64_t i) { return i >> 24; });
  Field low{"id", 1, {}}, high{"id_high", 1, {}};
  low.values.reserve(ids.size());
  for (const std::uint64_t i : ids) {
    low.values.push_back(float(large ? (i & 0xffffff) : i));
    if (large) high.values.push_back(float(i >> 24));
  }
  std::vector<Field> out{std::move(low)};
  if (large) out.push_back(std::move(high));
  return out;
}

void writeParticles(const std::filesystem::path& path, std::span<const std::uint64_t> ids,
                    std::span<const Vec3f> positions, std::span<const Vec3f> velocities) {
  Field velocity{"velocity", 3, {}};
  velocity.values.reserve(3 * velocities.size());
  for (const Vec3f& v : velocities)
    velocity.values.insert(velocity.values.end(), {v.x(), v.y(), v.z()});
  std::vector<Field> fields{std::move(velocity)};
  for (Field& f : idFields(ids)) fields.push_back(std::move(f));
  writePoints(path, positions, fields);
}

std::optional<std::size_t> FrameSchedule::due(double seconds) {
  if (!(fps_ > 0)) return std::nullopt;
  bool passed = false;
  while (double(next_) / fps_ <= seconds + 1e-9) {
    ++next_;
    passed = true;
  }
  if (!passed) return std::nullopt;
  return next_ - 1;
}

FrameSeries::FrameSeries(std::filesystem::path directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {}

std::filesystem::path FrameSeries::framePath(std::size_t index) const {
  std::filesystem::create_directories(directory_);
  char name[32];
  std::snprintf(name, sizeof name, "_%06zu.vtk", index);
  return directory_ / (stem_ + name);
}

void FrameSeries::add(std::size_t index, double seconds) {
  files_.emplace_back(framePath(index).filename().string(), seconds);
  // One frame per line; nlohmann writes the names (escaped) and the times (shortest form
  // that reads back the same double).
  std::string text = "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n";
  for (std::size_t i = 0; i < files_.size(); ++i) {
    text += "    " +
            nlohmann::json({{"name", files_[i].first}, {"time", files_[i].second}}).dump() +
            (i + 1 < files_.size() ? ",\n" : "\n");
  }
  writeTextAtomically(indexPath(), text + "  ]\n}\n");
}

}  // namespace il::vtk
