#pragma once
/// @file
/// @brief Strict JSON parsing for every JSON file the project reads (scenes, dataset specs
/// and folders, signatures, weights, D2 descriptors).

#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il {

/// @brief Parses `text`, refusing what nlohmann accepts silently: a key repeated in one
/// object (the last one would win) is an error, not a choice.
/// @tparam Json nlohmann::json or nlohmann::ordered_json.
/// @param source file name (and line) for messages.
/// @throw IoError "<source>: not valid JSON (...)" for a syntax error or a number beyond
///        double range, and "<source>: <json path>: duplicate key" for a repeated key.
template <typename Json = nlohmann::json>
Json parseJson(std::string_view text, const std::string& source);

/// @brief The values of a JSON Lines text (one document per line, blank lines skipped), each
/// parsed as parseJson does. @throw IoError "<source>:<line>: ..." for a bad line.
template <typename Json = nlohmann::json>
std::vector<Json> parseJsonLines(std::string_view text, const std::string& source) {
  std::vector<Json> out;
  std::size_t number = 0;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    ++number;
    if (line.find_first_not_of(" \t\r") != std::string_view::npos)
      out.push_back(parseJson<Json>(line, source + ":" + std::to_string(number)));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return out;
}

/// @brief The values of a JSON Lines file (parseJsonLines); none when the file does not
/// exist (a dataset folder before its first item). @throw IoError as readFile and
/// parseJsonLines.
template <typename Json = nlohmann::json>
std::vector<Json> readJsonLinesFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};
  return parseJsonLines<Json>(readFile(path), path.string());
}

/// @brief `j[key]`. @throw IoError "<source>: /<key> is required" when `j` is not an object
/// holding `key`.
template <typename Json>
const Json& requiredKey(const Json& j, const char* key, const std::string& source) {
  if (!j.is_object() || !j.contains(key)) throw IoError(source + ": /" + key + " is required");
  return j[key];
}

/// @brief Checks a document's `format` and `version` keys.
/// @throw IoError "<source>: /format must be "<format>" version <version>" otherwise.
template <typename Json>
void requireFormat(const Json& j, const char* format, int version, const std::string& source) {
  if (requiredKey(j, "format", source) != format || requiredKey(j, "version", source) != version)
    throw IoError(source + ": /format must be \"" + format + "\" version " +
                  std::to_string(version));
}

/// @brief What a document of this project is, by its keys, for the message a file of the
/// wrong kind gets: "a scene" (drivers), "a dataset spec" (template), "a signature" (its
/// format name); "" for anything else.
template <typename Json>
std::string jsonDocumentKind(const Json& j) {
  if (!j.is_object()) return "";
  if (j.contains("format") && j["format"] == "interaction-landscape-signature") {
    return "a signature";
  }
  if (j.contains("template")) return "a dataset spec";
  if (j.contains("drivers")) return "a scene";
  return "";
}

namespace detail {

/// One open object or array while parsing: its keys so far, or its current element.
struct JsonFrame {
  bool array = false;
  std::set<std::string, std::less<>> keys;
  std::string key;
  long index = -1;
};

inline std::string jsonPathOf(const std::vector<JsonFrame>& frames) {
  std::string path;
  for (const JsonFrame& f : frames) path += "/" + (f.array ? std::to_string(f.index) : f.key);
  return path;
}

}  // namespace detail

template <typename Json>
Json parseJson(std::string_view text, const std::string& source) {
  std::vector<detail::JsonFrame> frames;
  std::string duplicate;  // JSON path of the first repeated key
  // The callback sees every event in order; an array element starts with its `value`, or
  // with its object_start / array_start event.
  const typename Json::parser_callback_t check = [&](int, typename Json::parse_event_t event,
                                                     Json& parsed) {
    using Event = typename Json::parse_event_t;
    const auto nextElement = [&] {
      if (!frames.empty() && frames.back().array) ++frames.back().index;
    };
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        nextElement();
        frames.emplace_back();
        frames.back().array = event == Event::array_start;
        break;
      case Event::object_end:
      case Event::array_end:
        frames.pop_back();
        break;
      case Event::key: {
        detail::JsonFrame& f = frames.back();
        f.key = parsed.template get<std::string>();
        if (!f.keys.insert(f.key).second && duplicate.empty())
          duplicate = detail::jsonPathOf(frames);
        break;
      }
      case Event::value:
        nextElement();
        break;
    }
    return true;
  };
  Json j;
  try {
    j = Json::parse(text.begin(), text.end(), check);
  } catch (const typename Json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw IoError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!duplicate.empty()) throw IoError(source + ": " + duplicate + ": duplicate key");
  return j;
}

}  // namespace il
