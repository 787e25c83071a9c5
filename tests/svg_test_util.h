#pragma once
// A minimal XML reader for the SVG plots' tests: enough to check that the writers emit
// well-formed documents, and readPlot's checks that every plot must pass.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "il/core/atomic_file.h"

namespace il::testing {

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  ///< character data directly inside, entities kept as written
  int parent = -1;   ///< index into Document::elements
  std::vector<int> children;
};

struct Document {
  std::vector<Element> elements;  ///< in document order; elements[0] is the root
  std::string error;              ///< empty when the document is well-formed

  /// Indices of the elements called `name` with an ancestor `<g class="group">` (any
  /// ancestor when group is empty).
  std::vector<int> find(const std::string& name, const std::string& group = "") const {
    std::vector<int> found;
    for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
      if (elements[i].name != name) continue;
      bool inGroup = group.empty();
      for (int p = elements[i].parent; p >= 0 && !inGroup; p = elements[p].parent) {
        const auto cls = elements[p].attributes.find("class");
        inGroup =
            elements[p].name == "g" && cls != elements[p].attributes.end() && cls->second == group;
      }
      if (inGroup) found.push_back(i);
    }
    return found;
  }
  std::size_t count(const std::string& name, const std::string& group = "") const {
    return find(name, group).size();
  }
  /// Concatenated text of every <text> element, one per line.
  std::string texts() const {
    std::string all;
    for (const Element& e : elements) {
      if (e.name == "text") all += e.text + "\n";
    }
    return all;
  }
};

inline bool isNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
         c == '.';
}

/// Character data and attribute values: no raw '<', every '&' starts a known entity, no
/// control character XML 1.0 forbids.
inline std::string checkCharacterData(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '<') return "raw '<' in '" + s + "'";
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return "control character in '" + s + "'";
    if (c == '&') {
      const std::size_t end = s.find(';', i);
      const std::string entity = end == std::string::npos ? "" : s.substr(i, end - i + 1);
      if (entity != "&lt;" && entity != "&gt;" && entity != "&amp;" && entity != "&quot;" &&
          entity != "&apos;") {
        return "bad entity in '" + s + "'";
      }
    }
  }
  return "";
}

inline Document parseXml(const std::string& xml) {
  Document doc;
  std::vector<int> open;  // the tag stack
  std::size_t i = 0;
  auto fail = [&](const std::string& why) {
    doc.error = why + " at byte " + std::to_string(i);
    return doc;
  };
  auto skipSpace = [&] {
    while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i]))) ++i;
  };
  auto readName = [&] {
    const std::size_t start = i;
    while (i < xml.size() && isNameChar(xml[i])) ++i;
    return xml.substr(start, i - start);
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      const std::size_t end = std::min(xml.find('<', i), xml.size());
      const std::string text = xml.substr(i, end - i);
      if (const std::string why = checkCharacterData(text); !why.empty()) return fail(why);
      if (open.empty() && text.find_first_not_of(" \t\r\n") != std::string::npos) {
        return fail("text outside the root element");
      }
      if (!open.empty()) doc.elements[open.back()].text += text;
      i = end;
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0 || xml.compare(i, 2, "<?") == 0) {
      const bool comment = xml[i + 1] == '!';
      const std::size_t end = xml.find(comment ? "-->" : "?>", i);
      if (end == std::string::npos) return fail("unterminated comment or declaration");
      i = end + (comment ? 3 : 2);
      continue;
    }
    if (xml.compare(i, 2, "</") == 0) {
      i += 2;
      const std::string name = readName();
      skipSpace();
      if (i >= xml.size() || xml[i] != '>') return fail("bad end tag </" + name);
      ++i;
      if (open.empty() || doc.elements[open.back()].name != name) {
        return fail("</" + name + "> closes " +
                    (open.empty() ? "nothing" : "<" + doc.elements[open.back()].name + ">"));
      }
      open.pop_back();
      continue;
    }
    ++i;  // '<'
    Element e;
    e.name = readName();
    if (e.name.empty()) return fail("empty tag name");
    if (open.empty() && !doc.elements.empty()) return fail("second root element <" + e.name);
    bool selfClosing = false;
    while (true) {
      skipSpace();
      if (i >= xml.size()) return fail("unterminated tag <" + e.name);
      if (xml[i] == '>') {
        ++i;
        break;
      }
      if (xml.compare(i, 2, "/>") == 0) {
        i += 2;
        selfClosing = true;
        break;
      }
      const std::string key = readName();
      if (key.empty()) return fail("bad attribute in <" + e.name);
      skipSpace();
      if (i >= xml.size() || xml[i] != '=') return fail("attribute " + key + " without value");
      ++i;
      skipSpace();
      if (i >= xml.size() || (xml[i] != '"' && xml[i] != '\'')) return fail("unquoted " + key);
      const char quote = xml[i++];
      const std::size_t end = xml.find(quote, i);
      if (end == std::string::npos) return fail("unterminated value of " + key);
      const std::string value = xml.substr(i, end - i);
      if (const std::string why = checkCharacterData(value); !why.empty()) return fail(why);
      if (!e.attributes.emplace(key, value).second) return fail("repeated attribute " + key);
      i = end + 1;
    }
    e.parent = open.empty() ? -1 : open.back();
    doc.elements.push_back(std::move(e));
    const int index = static_cast<int>(doc.elements.size()) - 1;
    if (doc.elements[index].parent >= 0)
      doc.elements[doc.elements[index].parent].children.push_back(index);
    if (!selfClosing) open.push_back(index);
  }
  if (!open.empty()) return fail("<" + doc.elements[open.back()].name + "> never closed");
  if (doc.elements.empty()) return fail("no element");
  return doc;
}

inline std::vector<double> numbersIn(const std::string& s) {
  std::vector<double> v;
  const char* p = s.c_str();
  while (*p) {
    char* end = nullptr;
    const double x = std::strtod(p, &end);
    if (end == p) {
      ++p;
    } else {
      v.push_back(x);
      p = end;
    }
  }
  return v;
}

/// Reads `path` and checks everything every plot must satisfy: one <svg> root with the SVG
/// namespace and a viewBox equal to its size; no NaN or infinity in any attribute; every
/// position, and every rectangle as a whole, inside the page.
inline Document readPlot(const std::filesystem::path& path) {
  const Document doc = parseXml(readFile(path));
  EXPECT_EQ(doc.error, "") << path;
  if (!doc.error.empty()) return doc;
  const Element& root = doc.elements[0];
  EXPECT_EQ(root.name, "svg");
  EXPECT_EQ(root.attributes.count("xmlns"), 1u);
  if (root.attributes.count("xmlns")) {
    EXPECT_EQ(root.attributes.at("xmlns"), "http://www.w3.org/2000/svg");
  }
  const double width =
      std::atof(root.attributes.count("width") ? root.attributes.at("width").c_str() : "0");
  const double height =
      std::atof(root.attributes.count("height") ? root.attributes.at("height").c_str() : "0");
  EXPECT_GT(width, 0.0);
  EXPECT_GT(height, 0.0);
  EXPECT_EQ(root.attributes.count("viewBox") ? numbersIn(root.attributes.at("viewBox"))
                                             : std::vector<double>{},
            (std::vector<double>{0, 0, width, height}));

  for (const Element& e : doc.elements) {
    for (const auto& [key, value] : e.attributes) {
      std::string lower = value;
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      EXPECT_EQ(lower.find("nan"), std::string::npos)
          << "<" << e.name << " " << key << "=" << value;
      EXPECT_EQ(lower.find("inf"), std::string::npos)
          << "<" << e.name << " " << key << "=" << value;
    }
    auto number = [&](const char* key) {
      const auto it = e.attributes.find(key);
      return it == e.attributes.end() || it->second.back() == '%'
                 ? std::numeric_limits<double>::quiet_NaN()
                 : std::atof(it->second.c_str());
    };
    auto inside = [&](double v, double limit, const char* what) {
      if (std::isnan(v)) return;  // attribute absent
      EXPECT_GE(v, 0.0) << "<" << e.name << "> " << what;
      EXPECT_LE(v, limit) << "<" << e.name << "> " << what;
    };
    for (const char* key : {"x", "x1", "x2", "cx"}) inside(number(key), width, key);
    for (const char* key : {"y", "y1", "y2", "cy"}) inside(number(key), height, key);
    if (e.name == "rect") {
      EXPECT_FALSE(number("width") < 0.0 || number("height") < 0.0) << "negative rect size";
      inside(number("x") + number("width"), width, "x + width");
      inside(number("y") + number("height"), height, "y + height");
    }
    if (e.name == "polyline") {
      const auto xy = numbersIn(e.attributes.at("points"));
      EXPECT_EQ(xy.size() % 2, 0u);
      for (std::size_t k = 0; k + 1 < xy.size(); k += 2) {
        inside(xy[k], width, "points x");
        inside(xy[k + 1], height, "points y");
      }
    }
  }
  return doc;
}

/// Number of points of the k-th polyline among `polylines`.
inline std::size_t pointCount(const Document& doc, int polyline) {
  return numbersIn(doc.elements[polyline].attributes.at("points")).size() / 2;
}

}  // namespace il::testing
