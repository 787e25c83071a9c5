#include "il/scenes/dataset_status.h"

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/folder_lock.h"
#include "il/core/json.h"

namespace il::scenes {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

std::string text(const Json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

}  // namespace

std::size_t shardItemCount(std::size_t items, std::size_t index, std::size_t count) {
  if (count == 0 || index >= items) return 0;
  return (items - index + count - 1) / count;
}

ShardStatus readShardStatus(const fs::path& folder, std::size_t index, std::size_t count,
                            std::size_t items) {
  ShardStatus s;
  s.folder = folder;
  s.index = index;
  s.count = count;
  const fs::path manifest = folder / "dataset.json";
  std::error_code ec;
  if (fs::exists(manifest, ec)) {
    const Json m = parseJson(readFile(manifest), manifest.string());
    try {
      const std::size_t total = m.at("items").get<std::size_t>();
      const std::size_t i = m.at("shard").at("index").get<std::size_t>();
      const std::size_t n = m.at("shard").at("count").get<std::size_t>();
      if (i != index || n != count)
        throw ConfigError(manifest.string() + ": shard " + std::to_string(i) + "/" +
                          std::to_string(n) + ", expected " + std::to_string(index) + "/" +
                          std::to_string(count));
      if (items != 0 && total != items)
        throw ConfigError(manifest.string() + ": " + std::to_string(total) + " items, expected " +
                          std::to_string(items));
      items = total;
    } catch (const Json::exception& e) {
      throw IoError(manifest.string() + ": no valid /items or /shard (" + e.what() + ")");
    }
  }
  s.expected = shardItemCount(items, index, count);
  for (const Json& line : readJsonLinesFile(folder / "index.jsonl")) {
    const std::string status = text(line, "status");
    if (status == "done") {
      ++s.done;
    } else if (status == "failed") {
      ++s.failed;
      s.failures.emplace_back(text(line, "item"), text(line, "error"));
    } else {
      throw IoError((folder / "index.jsonl").string() + ": a line with status '" + status + "'");
    }
  }
  if (s.done + s.failed > s.expected)
    throw IoError((folder / "index.jsonl").string() + ": " + std::to_string(s.done + s.failed) +
                  " items listed, but the shard has " + std::to_string(s.expected));
  for (const Json& line : readJsonLinesFile(folder / "timings.jsonl")) {
    if (text(line, "status") != "done" || !line.contains("seconds")) continue;
    const Json& seconds = line["seconds"];
    if (seconds.contains("item") && seconds["item"].is_number()) {
      s.item_seconds += seconds["item"].get<double>();
      ++s.items_timed;
    }
  }
  if (fs::is_directory(folder, ec)) s.writer = FolderLock::holder(folder);
  return s;
}

ShardStatus readShardStatus(const fs::path& folder) {
  const fs::path manifest = folder / "dataset.json";
  std::error_code ec;
  if (!fs::exists(manifest, ec))
    throw IoError(folder.string() + ": not a dataset folder (no dataset.json)");
  const Json m = parseJson(readFile(manifest), manifest.string());
  try {
    return readShardStatus(folder, m.at("shard").at("index").get<std::size_t>(),
                           m.at("shard").at("count").get<std::size_t>(),
                           m.at("items").get<std::size_t>());
  } catch (const Json::exception& e) {
    throw IoError(manifest.string() + ": no valid /items or /shard (" + e.what() + ")");
  }
}

double meanItemSeconds(const std::vector<ShardStatus>& shards) {
  double seconds = 0.0;
  std::size_t n = 0;
  for (const auto& s : shards) {
    seconds += s.item_seconds;
    n += s.items_timed;
  }
  return n ? seconds / double(n) : 0.0;
}

}  // namespace il::scenes
