#include "il/scenes/dataset_folder.h"

#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/json.h"
#include "il/landscape/signature_io.h"

namespace il::scenes {

namespace fs = std::filesystem;

DatasetFolder readDatasetFolder(const fs::path& dir) {
  DatasetFolder ds;
  ds.dir = dir;
  const fs::path indexPath = dir / "index.jsonl";
  std::ifstream in(indexPath);
  if (!in) throw IoError(indexPath.string() + ": cannot open (is " + dir.string() + " a dataset?)");
  std::map<std::string, std::size_t> seen;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = indexPath.string() + ":" + std::to_string(number);
    const nlohmann::json j = parseJson(line, where);
    if (!j.is_object()) throw IoError(where + ": must be a JSON object");
    auto text = [&](const char* key) {
      if (!j.contains(key)) throw IoError(where + ": /" + key + " is required");
      if (!j[key].is_string()) throw IoError(where + ": /" + key + " must be a string");
      return j[key].get<std::string>();
    };
    const std::string status = text("status");
    const std::string item = text("item");
    if (status == "failed") {
      auto optional = [&](const char* key) {
        return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
      };
      ds.failed.push_back({item, optional("label"), optional("error")});
      continue;
    }
    if (status != "done") {
      throw IoError(where + ": /status must be \"done\" or \"failed\", got \"" + status + "\"");
    }
    if (item.empty()) throw IoError(where + ": /item must not be empty");
    if (auto [it, fresh] = seen.emplace(item, number); !fresh) {
      throw IoError(where + ": /item \"" + item + "\" repeats line " + std::to_string(it->second));
    }
    ds.items.push_back(item);
    ds.labels.push_back(text("label"));
    ds.signatures.push_back(dir / text("signature"));
    const std::string mesh = j.contains("mesh") ? text("mesh") : std::string();
    ds.meshes.push_back(mesh.empty() ? fs::path() : dir / mesh);
  }
  if (ds.items.empty()) throw DataError(indexPath.string() + ": no item has status \"done\"");
  const fs::path manifestPath = dir / "dataset.json";
  std::error_code ec;
  if (fs::is_regular_file(manifestPath, ec)) {
    const nlohmann::json m = parseJson(readFile(manifestPath), manifestPath.string());
    const nlohmann::json* merge =
        m.contains("analysis") && m["analysis"].is_object() && m["analysis"].contains("merge_bins")
            ? &m["analysis"]["merge_bins"]
            : nullptr;
    if (merge) {
      if (!merge->is_number_integer() || merge->get<long long>() < 1 ||
          merge->get<long long>() > 1024) {
        throw IoError(manifestPath.string() +
                      ": /analysis/merge_bins must be an integer in [1, 1024]");
      }
      ds.merge_bins = merge->get<int>();
    }
  }
  return ds;
}

std::vector<landscape::Signature> readDatasetSignatures(const DatasetFolder& folder,
                                                        const ProgressFn& progress) {
  std::vector<landscape::Signature> sigs;
  sigs.reserve(folder.items.size());
  for (const auto& p : folder.signatures) {
    sigs.push_back(landscape::readSignature(p));
    report(progress, "reading signatures", double(sigs.size()) / double(folder.items.size()));
  }
  return sigs;
}

}  // namespace il::scenes
