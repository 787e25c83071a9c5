#include "il/scenes/json_reader.h"

namespace il::scenes {

ObjectReader::ObjectReader(const nlohmann::json& j, std::string path, const std::string& file)
    : j_(j), path_(std::move(path)), file_(file) {
  if (!j_.is_object()) {
    throw ConfigError(file_ + ": " + (path_.empty() ? "/" : path_) + " must be an object");
  }
}

ObjectReader ObjectReader::object(const std::string& key) {
  used_.insert(key);
  static const nlohmann::json kEmpty = nlohmann::json::object();
  if (!j_.contains(key)) return ObjectReader(kEmpty, childPath(key), file_);
  if (!j_.at(key).is_object()) fail(key, "must be an object");
  return ObjectReader(j_.at(key), childPath(key), file_);
}

std::vector<const nlohmann::json*> ObjectReader::array(const std::string& key) {
  used_.insert(key);
  std::vector<const nlohmann::json*> out;
  if (!j_.contains(key)) return out;
  if (!j_.at(key).is_array()) fail(key, "must be an array");
  for (const auto& e : j_.at(key)) out.push_back(&e);
  return out;
}

const nlohmann::json& ObjectReader::raw(const std::string& key) {
  used_.insert(key);
  if (!j_.contains(key)) fail(key, "is required");
  return j_.at(key);
}

void ObjectReader::finish() const {
  for (const auto& [key, value] : j_.items()) {
    if (used_.count(key)) continue;
    std::string known;
    for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(file_ + ": " + childPath(key) + ": unknown key (known here: " + known + ")");
  }
}

void ObjectReader::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(file_ + ": " + childPath(key) + " " + what);
}

}  // namespace il::scenes
