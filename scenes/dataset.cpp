// Dataset inputs: spec files, object globs, labels CSV, the item order and each item's scene.
// Running, resuming and merging are in dataset_items.cpp.
#include "il/scenes/dataset.h"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/core/json.h"
#include "il/core/random.h"
#include "il/scenes/json_reader.h"

namespace il::scenes {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kBuiltinPrefix = "builtin:";

bool isBuiltin(const std::string& s) {
  return s.starts_with(kBuiltinPrefix);
}

std::vector<std::string> splitPath(const std::string& pattern) {
  std::vector<std::string> parts;
  std::string part;
  for (char c : pattern) {
    if (c == '/') {
      if (!part.empty()) parts.push_back(part);
      part.clear();
    } else {
      part += c;
    }
  }
  if (!part.empty()) parts.push_back(part);
  return parts;
}

bool hasGlobChar(std::string_view s) {
  return s.find_first_of("*?[") != std::string_view::npos;
}

/// Walks `dir` matching components[i...]; `shown` is the path as it will be reported.
void walk(const fs::path& dir, const std::string& shown, const std::vector<std::string>& comps,
          std::size_t i, std::set<std::string>& out) {
  const bool last = i + 1 == comps.size();
  const std::string& comp = comps[i];
  std::error_code ec;
  const auto join = [&](const std::string& name) {
    return shown.empty() ? name : shown + "/" + name;
  };
  if (comp == "**") {
    if (!last) walk(dir, shown, comps, i + 1, out);  // zero folders
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.starts_with('.')) continue;
      const fs::file_status st = e.symlink_status(ec);
      if (fs::is_directory(st)) {
        walk(e.path(), join(name), comps, i, out);
      } else if (last && fs::is_regular_file(e.status(ec))) {
        out.insert(join(name));
      }
    }
    return;
  }
  if (!hasGlobChar(comp)) {
    const fs::path child = dir / comp;
    if (last) {
      if (fs::is_regular_file(child, ec)) out.insert(join(comp));
    } else if (fs::is_directory(child, ec)) {
      walk(child, join(comp), comps, i + 1, out);
    }
    return;
  }
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (fnmatch(comp.c_str(), name.c_str(), FNM_PERIOD) != 0) continue;
    if (last) {
      if (fs::is_regular_file(e.status(ec))) out.insert(join(name));
    } else if (fs::is_directory(e.status(ec))) {
      walk(e.path(), join(name), comps, i + 1, out);
    }
  }
}

std::string defaultLabel(const DatasetObject& o) {
  if (isBuiltin(o.object)) {
    const std::string family = o.object.substr(kBuiltinPrefix.size());
    return family.substr(0, family.find('?'));
  }
  return o.resolved.parent_path().filename().string();
}

DatasetObject makeObject(const std::string& given, const fs::path& resolvedPath) {
  DatasetObject o;
  o.object = given;
  if (!isBuiltin(given)) o.resolved = fs::absolute(resolvedPath).lexically_normal();
  o.label = defaultLabel(o);
  return o;
}

/// Splits one CSV line into fields (double quotes group, "" is a literal quote).
std::vector<std::string> csvFields(const std::string& line, const std::string& where) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (quoted) throw ConfigError(where + ": unterminated double quote");
  for (auto& f : fields) {
    const auto b = f.find_first_not_of(" \t");
    const auto e = f.find_last_not_of(" \t");
    f = b == std::string::npos ? std::string() : f.substr(b, e - b + 1);
  }
  return fields;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string sanitize(const std::string& object) {
  std::string s = isBuiltin(object) ? object.substr(kBuiltinPrefix.size()) : object;
  if (!isBuiltin(object)) {
    const fs::path p(s);
    // Parent folder and stem: short, and usually what tells two files apart.
    s = (p.parent_path().filename() / p.stem()).string();
  }
  std::string out;
  for (char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.';
    if (!ok) c = '_';
    if (c == '_' && (out.empty() || out.back() == '_')) continue;
    out += c;
  }
  while (!out.empty() && (out.back() == '_' || out.back() == '.')) out.pop_back();
  if (out.size() > 48) out = out.substr(out.size() - 48);
  return out.empty() ? "object" : out;
}

std::string hashText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// The shortest of %.15g / %.17g that reads back as `v`: 0.04, not 0.040000000000000001.
std::string shortText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  if (std::strtod(buf, nullptr) == v) return buf;
  return hashText(v);
}

}  // namespace

void DatasetSpec::validate(const std::string& path) const {
  if (objects.empty()) throw ConfigError(path + "/objects: no objects");
  // One object may run under several templates (sit on a bed, lie on it): the pair is the
  // identity; the item ids differ by their ordinal.
  std::set<std::pair<std::string, std::string>> seen;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!seen.insert({objects[i].object, templateOf(objects[i]).string()}).second) {
      throw ConfigError(path + "/objects/" + std::to_string(i) + ": '" + objects[i].object +
                        "' is listed twice with template " + templateOf(objects[i]).string());
    }
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    if (!names.insert(variants[i].name()).second) {
      throw ConfigError(path + "/variants/" + std::to_string(i) + ": '" + variants[i].name() +
                        "' is listed twice");
    }
  }
  placement.validate(path);
}

std::vector<fs::path> DatasetSpec::templates() const {
  std::vector<fs::path> out{template_scene};
  for (const DatasetObject& o : objects) {
    const fs::path& t = templateOf(o);
    if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  }
  return out;
}

landscape::SignatureSettings signatureSettings(const Scene& scene,
                                               const std::optional<landscape::FieldMode>& mode) {
  landscape::SignatureSettings s =
      landscape::signatureSettings(scene.sensors, scene.capture, scene.encoder);
  if (mode) s.field_mode = *mode;
  return s;
}

void checkTemplatesComparable(const DatasetSpec& spec, const std::vector<Scene>& templates) {
  if (templates.empty()) return;
  const std::string where = spec.source.empty() ? std::string("dataset") : spec.source.string();
  std::map<std::string, const Scene*> byName;
  for (const Scene& t : templates) {
    const auto [it, fresh] = byName.emplace(t.name, &t);
    // Equal hashes are one scene under two spellings of its path: no ambiguity.
    if (!fresh && it->second->hash != t.hash) {
      throw ConfigError(where + ": templates " + it->second->source.string() + " and " +
                        t.source.string() + " are both named '" + t.name +
                        "' (items name their template by it): rename one");
    }
  }
  if (spec.allow_mixed_settings) return;
  // Compared key by key here rather than through landscape::checkComparable so that the
  // message names the scene-file key a user edits; the list is SignatureSettings' fields
  // (the test IncomparableTemplatesAreRefusedNamingBoth covers each one).
  const landscape::SignatureSettings a = signatureSettings(templates[0], spec.field_mode);
  for (std::size_t k = 1; k < templates.size(); ++k) {
    const landscape::SignatureSettings b = signatureSettings(templates[k], spec.field_mode);
    std::vector<std::tuple<std::string, std::string, std::string>> diffs;
    const auto cmp = [&](const std::string& key, auto x, auto y) {
      if (x != y)
        diffs.emplace_back(key, shortText(static_cast<double>(x)),
                           shortText(static_cast<double>(y)));
    };
    cmp("/landscape/sensors/sample_distance", a.sample_distance, b.sample_distance);
    cmp("/landscape/sensors/max_depth", a.max_depth, b.max_depth);
    cmp("/landscape/encoder/field_resolution", a.field_resolution, b.field_resolution);
    if (a.field_mode != b.field_mode) {
      diffs.emplace_back("/landscape/encoder/field_mode",
                         std::string(landscape::fieldModeName(a.field_mode)),
                         std::string(landscape::fieldModeName(b.field_mode)));
    }
    cmp("/landscape/encoder/bins", a.bins, b.bins);
    cmp("/landscape/encoder/time_spans", a.time_spans, b.time_spans);
    for (int i = 0; i < landscape::kScaledAttributeCount; ++i) {
      cmp("/landscape/encoder/scales/" +
              std::string(landscape::attributeName(landscape::Attribute(i))),
          a.scales[i], b.scales[i]);
    }
    cmp("/capture/dt_seconds", a.capture_dt_seconds, b.capture_dt_seconds);
    if (diffs.empty()) continue;
    const auto& [key, x, y] = diffs.front();
    throw ConfigError(where + ": templates " + templates[0].source.string() + " and " +
                      templates[k].source.string() +
                      " give signatures that are not comparable: " + key + " is " + x + " vs " + y +
                      (diffs.size() > 1
                           ? " (and " + std::to_string(diffs.size() - 1) + " more keys)"
                           : std::string()) +
                      "; make them agree or set \"allow_mixed_settings\": true "
                      "(--allow-mixed-settings)");
  }
}

bool isGlobPattern(const std::string& text) {
  return !isBuiltin(text) && hasGlobChar(text);  // builtin:cup?seed=1 is a spec, not a glob
}

std::vector<std::string> globFiles(const std::string& pattern, const fs::path& base) {
  const std::vector<std::string> comps = splitPath(pattern);
  std::set<std::string> out;
  if (comps.empty()) return {};
  // Literal components are walked as written, so reported paths keep the user's spelling.
  const bool absolute = pattern.starts_with('/');
  walk(absolute ? fs::path("/") : base, "", comps, 0, out);
  if (absolute) {
    std::set<std::string> rooted;
    for (const auto& p : out) rooted.insert("/" + p);
    out.swap(rooted);
  }
  return {out.begin(), out.end()};  // std::set: sorted by byte order, no duplicates
}

std::vector<DatasetObject> expandObjects(const std::string& argument, const fs::path& base) {
  if (isBuiltin(argument)) return {makeObject(argument, {})};
  if (!isGlobPattern(argument)) return {makeObject(argument, base / argument)};
  const auto files = globFiles(argument, base);
  if (files.empty()) throw ConfigError("objects '" + argument + "': no file matches");
  std::vector<DatasetObject> out;
  for (const auto& f : files) {
    out.push_back(makeObject(f, fs::path(f).is_absolute() ? fs::path(f) : base / f));
  }
  return out;
}

namespace {

/// Labels find their objects by canonical path (symlinks resolved as far as the path
/// exists). A path the system refuses (a name longer than NAME_MAX) keeps its lexical form,
/// so that it names no object instead of escaping as a std::filesystem::filesystem_error.
std::string labelKey(const fs::path& path) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(path, ec);
  return (ec ? path.lexically_normal() : canonical).generic_string();
}

}  // namespace

std::size_t applyLabels(const fs::path& csv, std::vector<DatasetObject>& objects) {
  const std::string text = readFile(csv);
  const fs::path dir = fs::absolute(csv).parent_path();
  std::map<std::string, std::pair<std::string, std::size_t>> labels;  // key -> label, line
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line.starts_with('#')) continue;
    const std::string where = csv.string() + ":" + std::to_string(number);
    const auto fields = csvFields(line, where);
    if (labels.empty() && fields.size() == 2 && lower(fields[0]) == "object" &&
        lower(fields[1]) == "label") {
      continue;  // header
    }
    if (fields.size() != 2) {
      throw ConfigError(where + ": expected 2 fields 'object,label', found " +
                        std::to_string(fields.size()));
    }
    if (fields[0].empty()) throw ConfigError(where + ": the object field is empty");
    if (fields[1].empty()) throw ConfigError(where + ": the label of '" + fields[0] + "' is empty");
    const std::string key = isBuiltin(fields[0]) ? fields[0] : labelKey(dir / fields[0]);
    const auto [it, inserted] = labels.emplace(key, std::make_pair(fields[1], number));
    if (!inserted && it->second.first != fields[1]) {
      throw ConfigError(where + ": '" + fields[0] + "' is labelled '" + fields[1] + "' but line " +
                        std::to_string(it->second.second) + " says '" + it->second.first + "'");
    }
  }
  std::set<std::string> used;
  for (DatasetObject& o : objects) {
    const std::string key = isBuiltin(o.object) ? o.object : labelKey(o.resolved);
    const auto it = labels.find(key);
    if (it == labels.end()) continue;
    o.label = it->second.first;
    used.insert(key);
  }
  return labels.size() - used.size();
}

ShardSpec ShardSpec::parse(const std::string& text, const std::string& where) {
  ShardSpec s;
  const auto slash = text.find('/');
  const auto bad = [&] {
    return ConfigError(where + " is '" + text + "' (expected i/n with 0 <= i < n, e.g. 0/4)");
  };
  if (slash == std::string::npos) throw bad();
  try {
    std::size_t used = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    s.index = std::stoul(a, &used);
    if (used != a.size()) throw bad();
    s.count = std::stoul(b, &used);
    if (used != b.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (s.count == 0 || s.index >= s.count) throw bad();
  return s;
}

std::vector<DatasetItem> datasetItems(const DatasetSpec& spec) {
  const std::vector<Arrangement> variants =
      spec.variants.empty() ? std::vector<Arrangement>{Arrangement{}} : spec.variants;
  std::vector<DatasetItem> items;
  for (std::size_t o = 0; o < spec.objects.size(); ++o) {
    const std::string& object = spec.objects[o].object;
    const std::uint64_t seed = Rng::mix(spec.seed, Hasher().update(object).value());
    for (const Arrangement& v : variants) {
      DatasetItem item;
      item.ordinal = items.size();
      item.object_index = o;
      item.variant = v;
      item.seed = seed;
      char ordinal[16];
      std::snprintf(ordinal, sizeof ordinal, "%05zu", item.ordinal);
      // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of operator+.
      item.id = ordinal;
      item.id += '_';
      item.id += sanitize(object);
      if (!v.name().empty()) {
        item.id += '_';
        item.id += v.name();
      }
      items.push_back(std::move(item));
    }
  }
  return items;
}

Scene itemScene(const Scene& templ, const DatasetSpec& spec, const DatasetObject& object,
                const Arrangement& variant) {
  Scene s = templ;
  MeshSpec mesh;
  mesh.mesh = object.object;
  mesh.units = spec.placement.units;
  mesh.resolved = object.resolved;
  Hasher content;
  if (isBuiltin(object.object)) {
    content.update(object.object);
  } else {
    std::error_code ec;  // a name the system refuses (too long) is a missing file
    if (!fs::exists(object.resolved, ec)) {
      throw IoError(object.resolved.string() + ": no such object file");
    }
    content.updateFile(object.resolved);
  }
  const TriangleMesh templateObject = templ.object.load();
  const Aabb bounds = templateObject.bounds();
  std::optional<Eigen::Vector2d> anchor;  // bounds: placementTransform's own centre
  if (spec.placement.anchor != Anchor::Bounds) {
    anchor = anchorPoint(templateObject, spec.placement.anchor);
  }
  mesh.transform = placementTransform(mesh.load(), bounds, spec.placement, variant, anchor);
  s.object = mesh;
  orbitDrivers(s.drivers, variant.orbit_deg, anchor ? anchor->x() : bounds.center().x(),
               anchor ? anchor->y() : bounds.center().y(), templ.source.string());
  if (spec.field_mode) s.encoder.field_mode = *spec.field_mode;

  Hasher h;
  h.update("il.dataset.item/1\n").update(templ.hash).update("\n").update(object.object);
  h.update("\n").update(content.hex()).update("\n").update(variant.name()).update("\n");
  h.update(landscape::fieldModeName(s.encoder.field_mode)).update("\n");
  for (double v : mesh.transform.translate) h.update(hashText(v) + " ");
  for (double v : mesh.transform.rotate_deg) h.update(hashText(v) + " ");
  h.update(hashText(mesh.transform.scale)).update("\n").update(spec.placement.units);
  s.hash = h.hex();
  return s;
}

landscape::Signature ItemRunner::signature(const DatasetItem& item, std::uint64_t seed,
                                           const std::function<void(Scene&)>& change) {
  const DatasetObject& object = spec_.objects.at(item.object_index);
  const std::filesystem::path& path = spec_.templateOf(object);
  auto templ = templates_.find(path);
  if (templ == templates_.end()) templ = templates_.emplace(path, loadScene(path, drivers_)).first;
  Scene scene = itemScene(templ->second, spec_, object, item.variant);
  if (change) change(scene);
  RunOptions o;
  o.seed = seed;
  return runScene(scene, o).signature;
}

DatasetSpec loadDatasetSpec(const fs::path& path) {
  std::error_code ec;  // a name the system refuses (too long) is a missing file
  if (!fs::exists(path, ec)) throw IoError(path.string() + ": no such dataset spec file");
  const std::string file = path.string();
  const nlohmann::json j = parseJson(readFile(path), file);
  const fs::path dir = fs::absolute(path).parent_path();
  DatasetSpec spec;
  spec.source = path;
  ObjectReader root(j, "", file);
  spec.name = path.stem().string();
  root.optional("name", spec.name);
  std::string description;  // for readers of the file only
  root.optional("description", description);
  const auto resolveTemplate = [&](const std::string& templ) {
    return fs::exists(dir / templ, ec) ? fs::absolute(dir / templ).lexically_normal()
                                       : fs::absolute(resolveScenePath(templ)).lexically_normal();
  };
  spec.template_scene = resolveTemplate(root.required<std::string>("template"));
  root.optional("seed", spec.seed);
  root.optional("allow_mixed_settings", spec.allow_mixed_settings);
  root.optional("merge_bins", spec.merge_bins);
  if (spec.merge_bins < 1) {
    throw ConfigError(file + ": /merge_bins is " + std::to_string(spec.merge_bins) +
                      " (valid: an integer >= 1 that divides the templates' bins)");
  }
  std::string up(upAxisName(spec.placement.up)), fit(fitRuleName(spec.placement.fit));
  root.optional("up", up);
  spec.placement.up = upAxisFromName(up, file + ": /up");
  root.optional("fit", fit);
  spec.placement.fit = fitRuleFromName(fit, file + ": /fit");
  root.optional("units", spec.placement.units);
  std::string anchor(anchorName(spec.placement.anchor));
  root.optional("anchor", anchor);
  spec.placement.anchor = anchorFromName(anchor, file + ": /anchor");
  if (root.has("field_mode")) {
    std::string mode;
    root.optional("field_mode", mode);
    try {
      spec.field_mode = landscape::fieldModeFromName(mode);
    } catch (const ConfigError& e) {
      root.fail("field_mode", e.what());
    }
  }

  const auto entries = root.array("objects");
  if (entries.empty()) root.fail("objects", "must hold at least one object");
  std::vector<std::pair<std::size_t, std::string>> explicitLabels;  // object index, label
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const std::string where = "/objects/" + std::to_string(i);
    const nlohmann::json& e = *entries[i];
    std::vector<DatasetObject> expanded;
    std::optional<std::string> label;
    fs::path objectTemplate;
    try {
      if (e.is_string()) {
        expanded = expandObjects(e.get<std::string>(), dir);
      } else {
        ObjectReader r(e, where, file);
        if (r.has("object") == r.has("glob"))
          r.fail("object", "or 'glob' is required (one of them)");
        if (r.has("object")) {
          const auto object = r.required<std::string>("object");
          if (isGlobPattern(object)) r.fail("object", "holds glob characters: use 'glob'");
          expanded = expandObjects(object, dir);
        } else {
          expanded = expandObjects(r.required<std::string>("glob"), dir);
        }
        if (r.has("label")) label = r.required<std::string>("label");
        if (r.has("template"))
          objectTemplate = resolveTemplate(r.required<std::string>("template"));
        r.finish();
      }
    } catch (const ConfigError& err) {
      const std::string what = err.what();
      if (what.starts_with(file)) throw;
      throw ConfigError(file + ": " + where + ": " + what);
    }
    for (auto& o : expanded) {
      // The dataset's own template is stored as "none of its own", so that naming it
      // explicitly and leaving it out give the same dataset.
      if (objectTemplate != spec.template_scene) o.template_scene = objectTemplate;
      if (label) explicitLabels.emplace_back(spec.objects.size(), *label);
      spec.objects.push_back(std::move(o));
    }
  }
  if (root.has("labels")) {
    const auto csv = root.required<std::string>("labels");
    applyLabels(dir / csv, spec.objects);
  }
  for (const auto& [index, label] : explicitLabels) spec.objects[index].label = label;

  const auto variants = root.array("variants");
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::string where = file + ": /variants/" + std::to_string(i);
    const nlohmann::json& v = *variants[i];
    if (v.is_string()) {
      spec.variants.push_back(Arrangement::parse(v.get<std::string>(), where));
      continue;
    }
    if (!v.is_object()) throw ConfigError(where + " must be a variant name or an object");
    // A generator: each key's angles in turn, keys in the fixed order below.
    for (const char* key : {"rotate_deg", "tilt_x_deg", "tilt_y_deg", "orbit_deg"}) {
      if (!v.contains(key)) continue;
      const nlohmann::json& list = v.at(key);
      if (!list.is_array()) throw ConfigError(where + "/" + key + " must be an array of degrees");
      for (std::size_t k = 0; k < list.size(); ++k) {
        const std::string at = where + "/" + key + "/" + std::to_string(k);
        if (!list[k].is_number_integer()) throw ConfigError(at + " must be whole degrees");
        spec.variants.push_back(Arrangement::fromKey(key, list[k].get<int>(), at));
      }
    }
    for (const auto& [key, value] : v.items()) {
      if (key != "rotate_deg" && key != "tilt_x_deg" && key != "tilt_y_deg" && key != "orbit_deg") {
        throw ConfigError(where + "/" + key +
                          ": unknown key (known here: orbit_deg, rotate_deg, tilt_x_deg, "
                          "tilt_y_deg)");
      }
    }
  }
  root.finish();
  spec.validate(file + ": ");
  return spec;
}

}  // namespace il::scenes
