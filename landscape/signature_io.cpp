#include "il/landscape/signature_io.h"

#include <bit>
#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/core/json.h"

namespace il::landscape {
namespace {

using nlohmann::json;

constexpr char kMagic[8] = {'I', 'L', 'S', 'I', 'G', '\0', '\0', '\0'};
static_assert(std::endian::native == std::endian::little,
              "binary signatures are little-endian; add byte swapping for this platform");
/// Version of the binary container: 2 appends an FNV-1a checksum of every byte before it.
constexpr std::uint32_t kBinaryVersion = 2;

json settingsToJson(const SignatureSettings& s) {
  json scales = json::object();
  for (int i = 0; i < kScaledAttributeCount; ++i) {
    scales[std::string(attributeName(Attribute(i)))] = s.scales[i];
  }
  return {{"field_resolution", s.field_resolution},
          {"field_mode", std::string(fieldModeName(s.field_mode))},
          {"bins", s.bins},
          {"time_spans", s.time_spans},
          {"scales", scales},
          {"attribute_map", "v/(v+scale); orientation (o+1)/2"},
          {"sample_distance", s.sample_distance},
          {"max_depth", s.max_depth},
          {"capture_dt_seconds", s.capture_dt_seconds}};
}

json toJson(const Signature& sig, bool withHistograms) {
  json spans = json::array();
  for (const SpanHistograms& span : sig.spans) {
    json js = {{"end_time_seconds", span.end_time_seconds},
               {"samples", span.samples},
               {"active_sensors", span.active_sensors}};
    if (withHistograms) {
      json h = json::object();
      for (int a = 0; a < kAttributeCount; ++a) {
        h[std::string(attributeName(Attribute(a)))] = span.histograms[a];
      }
      js["histograms"] = h;
    }
    spans.push_back(js);
  }
  json attributes = json::array();
  for (int a = 0; a < kAttributeCount; ++a) attributes.push_back(attributeName(Attribute(a)));
  return {{"format", "interaction-landscape-signature"},
          {"format_version", sig.format_version},
          {"scene", {{"name", sig.scene_name}, {"hash", sig.scene_hash}}},
          {"seed", sig.seed},
          {"settings", settingsToJson(sig.settings)},
          {"stats",
           {{"sensors", sig.stats.sensors},
            {"surface_samples", sig.stats.surface_samples},
            {"particles", sig.stats.particles},
            {"frames", sig.stats.frames},
            {"begin_time_seconds", sig.stats.begin_time_seconds}}},
          {"attributes", attributes},
          {"spans", spans}};
}

/// Typed field access that names the JSON path on failure.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  const json& at(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path + "/" + key, "is missing");
    return j.at(key);
  }
  template <typename T>
  T get(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    try {
      return v.get<T>();
    } catch (const json::exception&) {
      fail(path + "/" + key, "has the wrong type (" + std::string(v.type_name()) + ")");
    }
  }
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw IoError(source_ + ": " + path + " " + what);
  }

 private:
  std::string source_;
};

Signature fromJson(const json& j, const std::string& source, bool withHistograms) {
  Reader r(source);
  if (r.get<std::string>(j, "format", "") != "interaction-landscape-signature") {
    r.fail("/format", "is not 'interaction-landscape-signature'");
  }
  Signature sig;
  sig.format_version = r.get<int>(j, "format_version", "");
  if (sig.format_version != Signature::kFormatVersion) {
    r.fail("/format_version", "is " + std::to_string(sig.format_version) +
                                  "; this build reads version " +
                                  std::to_string(Signature::kFormatVersion));
  }
  const json& scene = r.at(j, "scene", "");
  sig.scene_name = r.get<std::string>(scene, "name", "/scene");
  sig.scene_hash = r.get<std::string>(scene, "hash", "/scene");
  sig.seed = r.get<std::uint64_t>(j, "seed", "");

  const json& s = r.at(j, "settings", "");
  SignatureSettings& st = sig.settings;
  st.field_resolution = r.get<int>(s, "field_resolution", "/settings");
  try {
    st.field_mode = fieldModeFromName(r.get<std::string>(s, "field_mode", "/settings"));
  } catch (const ConfigError& e) {
    r.fail("/settings/field_mode", e.what());
  }
  st.bins = r.get<int>(s, "bins", "/settings");
  st.time_spans = r.get<int>(s, "time_spans", "/settings");
  const json& scales = r.at(s, "scales", "/settings");
  for (int i = 0; i < kScaledAttributeCount; ++i) {
    st.scales[i] =
        r.get<double>(scales, std::string(attributeName(Attribute(i))), "/settings/scales");
  }
  st.sample_distance = r.get<double>(s, "sample_distance", "/settings");
  st.max_depth = r.get<int>(s, "max_depth", "/settings");
  st.capture_dt_seconds = r.get<double>(s, "capture_dt_seconds", "/settings");
  if (st.bins < 1 || st.time_spans < 1) r.fail("/settings", "has bins or time_spans < 1");

  const json& stats = r.at(j, "stats", "");
  sig.stats.sensors = r.get<std::uint64_t>(stats, "sensors", "/stats");
  sig.stats.surface_samples = r.get<std::uint64_t>(stats, "surface_samples", "/stats");
  sig.stats.particles = r.get<std::uint64_t>(stats, "particles", "/stats");
  sig.stats.frames = r.get<std::uint64_t>(stats, "frames", "/stats");
  sig.stats.begin_time_seconds = r.get<double>(stats, "begin_time_seconds", "/stats");

  const json& spans = r.at(j, "spans", "");
  if (!spans.is_array() || spans.size() != static_cast<std::size_t>(st.time_spans)) {
    r.fail("/spans", "must be an array of settings.time_spans entries");
  }
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const std::string path = "/spans/" + std::to_string(k);
    SpanHistograms span;
    span.end_time_seconds = r.get<double>(spans[k], "end_time_seconds", path);
    span.samples = r.get<std::uint64_t>(spans[k], "samples", path);
    span.active_sensors = r.get<std::uint64_t>(spans[k], "active_sensors", path);
    if (withHistograms) {
      const json& h = r.at(spans[k], "histograms", path);
      for (int a = 0; a < kAttributeCount; ++a) {
        const std::string name(attributeName(Attribute(a)));
        span.histograms[a] = r.get<std::vector<double>>(h, name, path + "/histograms");
        if (span.histograms[a].size() != static_cast<std::size_t>(st.bins)) {
          r.fail(path + "/histograms/" + name, "must have settings.bins values");
        }
      }
    }
    sig.spans.push_back(std::move(span));
  }
  return sig;
}

}  // namespace

std::string signatureToJson(const Signature& sig) {
  return toJson(sig, true).dump(1) + "\n";
}

Signature signatureFromJson(const std::string& text, const std::string& source) {
  const json j = parseJson(text, source);
  if (const std::string kind = jsonDocumentKind(j); !kind.empty() && kind != "a signature") {
    throw IoError(source + ": " + kind + ", not a signature (`landscape " +
                  (kind == "a scene" ? "run" : "dataset") + "` makes signatures from it)");
  }
  Signature sig = fromJson(j, source, true);
  validateSignature(sig, source);
  return sig;
}

void writeSignatureJson(const std::filesystem::path& path, const Signature& sig) {
  writeTextAtomically(path, signatureToJson(sig));
}

void writeSignatureBinary(const std::filesystem::path& path, const Signature& sig) {
  const std::string header = toJson(sig, false).dump();
  std::string bytes(kMagic, sizeof kMagic);
  const auto append = [&](const void* p, std::size_t n) {
    bytes.append(static_cast<const char*>(p), n);
  };
  const std::uint32_t length = static_cast<std::uint32_t>(header.size());
  append(&kBinaryVersion, sizeof kBinaryVersion);
  append(&length, sizeof length);
  bytes += header;
  for (const SpanHistograms& span : sig.spans) {
    for (const auto& h : span.histograms) append(h.data(), h.size() * sizeof(double));
  }
  const std::uint64_t checksum = Hasher().update(bytes).value();
  append(&checksum, sizeof checksum);
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

Signature readSignature(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string bytes = readFile(path);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    // Neither the binary container nor a JSON object: say so rather than quote the parser.
    const std::size_t first = bytes.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || bytes[first] != '{') {
      throw IoError(source + ": not a signature (no binary signature header, no JSON object)");
    }
    return signatureFromJson(bytes, source);
  }
  std::uint32_t version = 0, length = 0;
  if (bytes.size() < 16) throw IoError(source + ": truncated binary signature header");
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&length, bytes.data() + 12, 4);
  // Version 1 files (before the checksum) are still read; nothing verifies their bytes.
  if (version != 1 && version != kBinaryVersion) {
    throw IoError(source + ": binary signature version " + std::to_string(version) +
                  "; this build reads versions 1 and " + std::to_string(kBinaryVersion));
  }
  const std::size_t checksumBytes = version >= 2 ? 8 : 0;
  if (bytes.size() < 16ull + length + checksumBytes) {
    throw IoError(source + ": truncated binary signature");
  }
  if (checksumBytes > 0) {
    std::uint64_t stored = 0;
    std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
    if (stored != Hasher().update(bytes.data(), bytes.size() - 8).value()) {
      throw IoError(source +
                    ": binary signature checksum mismatch (the file is damaged or was changed "
                    "after it was written)");
    }
  }
  Signature sig =
      fromJson(parseJson(std::string_view(bytes).substr(16, length), source), source, false);
  const std::size_t bins = static_cast<std::size_t>(sig.settings.bins);
  const std::size_t expected =
      16ull + length + sig.spans.size() * kAttributeCount * bins * 8 + checksumBytes;
  if (bytes.size() != expected) {
    throw IoError(source + ": binary signature has " + std::to_string(bytes.size()) +
                  " bytes, expected " + std::to_string(expected));
  }
  const char* cursor = bytes.data() + 16 + length;
  for (SpanHistograms& span : sig.spans) {
    for (auto& h : span.histograms) {
      h.resize(bins);
      std::memcpy(h.data(), cursor, bins * sizeof(double));
      cursor += bins * sizeof(double);
    }
  }
  validateSignature(sig, source);
  return sig;
}

}  // namespace il::landscape
