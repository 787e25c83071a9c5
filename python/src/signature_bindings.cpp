// Signature, distance, distance_detail, ATTRIBUTES: the same library calls as
// `landscape info` and `landscape compare [--detail]` (apps/cmd_run.cpp).
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "il/analysis/weight_fitting.h"
#include "il/core/error.h"
#include "il/landscape/signature_io.h"

namespace il::python {
namespace {

using landscape::kAttributeCount;

std::string attributeName(int a) {
  return std::string(landscape::attributeName(landscape::Attribute(a)));
}

/// A part of the signature's JSON form as Python objects, so that dict keys are the file's.
py::object jsonPart(const landscape::Signature& sig, const char* key) {
  const py::object loads = py::module_::import("json").attr("loads");
  return loads(landscape::signatureToJson(sig))[key];
}

/// Histograms as (attribute, span, bin) float64, read-only (a copy of the signature's).
py::array histograms(const landscape::Signature& sig) {
  const std::size_t spans = sig.spans.size();
  const std::size_t bins = sig.settings.bins > 0 ? static_cast<std::size_t>(sig.settings.bins) : 0;
  py::array_t<double> out({static_cast<std::size_t>(kAttributeCount), spans, bins});
  auto h = out.mutable_unchecked<3>();
  for (int a = 0; a < kAttributeCount; ++a) {
    for (std::size_t k = 0; k < spans; ++k) {
      const auto& values = sig.spans[k].histograms[a];
      for (std::size_t b = 0; b < bins; ++b) h(a, k, b) = b < values.size() ? values[b] : 0.0;
    }
  }
  out.attr("flags").attr("writeable") = false;
  return out;
}

template <typename T, typename Get>
py::array perSpan(const landscape::Signature& sig, Get get) {
  py::array_t<T> out(sig.spans.size());
  auto v = out.template mutable_unchecked<1>();
  for (std::size_t k = 0; k < sig.spans.size(); ++k) v(k) = get(sig.spans[k]);
  out.attr("flags").attr("writeable") = false;
  return out;
}

py::object runInfo(const PySignature& s) {
  if (!s.run) return py::none();
  const RunInfo& r = *s.run;
  py::dict timings;
  timings["sensors"] = r.timings.sensors;
  timings["capture"] = r.timings.capture;
  timings["encode"] = r.timings.encode;
  timings["write"] = r.timings.write;
  py::dict info;
  info["timings_seconds"] = timings;
  info["samples"] = r.samples;
  info["recorder_bytes"] = r.recorder_bytes;
  return info;
}

void save(const PySignature& s, py::handle path, const std::optional<std::string>& format) {
  const std::filesystem::path file = toPath(path);
  std::string chosen;
  if (format) {
    chosen = *format;
    if (chosen != "json" && chosen != "binary") {
      throw ConfigError("Signature.save: format must be 'json' or 'binary', got '" + chosen + "'");
    }
  } else if (file.string().ends_with(".json")) {
    chosen = "json";
  } else if (file.string().ends_with(".sig")) {
    chosen = "binary";
  } else {
    throw ConfigError(file.string() +
                      ": name a .sig.json (JSON) or .sig (binary) file, or pass format=");
  }
  py::gil_scoped_release release;
  if (chosen == "json") {
    landscape::writeSignatureJson(file, s.value);
  } else {
    landscape::writeSignatureBinary(file, s.value);
  }
}

/// The histograms compared, after the same checks as `landscape compare` (comparability,
/// span range).
const landscape::SpanHistograms& comparedSpan(const landscape::Signature& sig, int span) {
  return span < 0 ? sig.full() : sig.spans[span];
}

}  // namespace

landscape::AttributeWeights weightsFrom(py::handle obj) {
  landscape::AttributeWeights w;
  if (obj.is_none()) return w;
  if (isPathLike(obj)) return analysis::readWeightsFile(toPath(obj));
  if (py::isinstance<py::dict>(obj)) {
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(obj)) {
      const std::string name = py::str(key);
      const landscape::Attribute a = landscape::attributeFromName(name);
      w.w[static_cast<int>(a)] = value.cast<double>();
    }
  } else {
    const auto values = obj.cast<std::vector<double>>();
    if (values.size() != static_cast<std::size_t>(kAttributeCount)) {
      throw ConfigError("weights: a sequence must hold 6 values (ATTRIBUTES order), got " +
                        std::to_string(values.size()));
    }
    for (int a = 0; a < kAttributeCount; ++a) w.w[a] = values[a];
  }
  w.validate("weights");
  return w;
}

void bindSignature(py::module_& m) {
  py::tuple names(kAttributeCount);
  py::dict defaults;
  const landscape::AttributeWeights defaultWeights;
  for (int a = 0; a < kAttributeCount; ++a) {
    names[a] = attributeName(a);
    defaults[py::str(attributeName(a))] = defaultWeights.w[a];
  }
  m.attr("ATTRIBUTES") = names;
  m.attr("DEFAULT_WEIGHTS") = defaults;

  py::class_<PySignature>(m, "Signature",
                          "An interaction signature: six attribute histograms per time-span "
                          "prefix, with the settings that make two of them comparable.")
      .def_static(
          "load",
          [](py::handle path) {
            const std::filesystem::path file = toPath(path);
            py::gil_scoped_release release;
            return PySignature{landscape::readSignature(file), std::nullopt};
          },
          py::arg("path"), "Reads a .sig.json or .sig file (the format is told by its content).")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            return PySignature{landscape::signatureFromJson(text, source), std::nullopt};
          },
          py::arg("text"), py::arg("source") = "<string>",
          "Parses the JSON form; `source` names it in error messages.")
      .def("save", &save, py::arg("path"), py::arg("format") = py::none(),
           "Writes the signature atomically: JSON for a name ending in .json, binary for .sig, "
           "or as format='json' / 'binary' says.")
      .def(
          "to_json", [](const PySignature& s) { return landscape::signatureToJson(s.value); },
          "The JSON form (the bytes of a .sig.json file).")
      .def_property_readonly("name", [](const PySignature& s) { return s.value.scene_name; })
      .def_property_readonly("hash", [](const PySignature& s) { return s.value.scene_hash; })
      .def_property_readonly("seed", [](const PySignature& s) { return s.value.seed; })
      .def_property_readonly("format_version",
                             [](const PySignature& s) { return s.value.format_version; })
      .def_property_readonly(
          "settings", [](const PySignature& s) { return jsonPart(s.value, "settings"); },
          "The comparability settings as a dict (keys as in the file).")
      .def_property_readonly(
          "stats", [](const PySignature& s) { return jsonPart(s.value, "stats"); },
          "sensors, surface_samples, particles, frames, begin_time_seconds.")
      .def_property_readonly(
          "histograms", [](const PySignature& s) { return histograms(s.value); },
          "float64 array (attribute, span, bin), read-only; span -1 is the full capture.")
      .def_property_readonly(
          "span_end_times",
          [](const PySignature& s) {
            return perSpan<double>(s.value, [](const auto& sp) { return sp.end_time_seconds; });
          },
          "End time (s) of each time-span prefix.")
      .def_property_readonly(
          "span_samples",
          [](const PySignature& s) {
            return perSpan<std::uint64_t>(s.value, [](const auto& sp) { return sp.samples; });
          },
          "Trajectory samples in each prefix.")
      .def_property_readonly(
          "span_active_sensors",
          [](const PySignature& s) {
            return perSpan<std::uint64_t>(s.value,
                                          [](const auto& sp) { return sp.active_sensors; });
          },
          "Sensors that saw a sample in each prefix.")
      .def_property_readonly(
          "run", &runInfo,
          "For a signature made by run_scene / run_pipeline: {'timings_seconds': {...}, "
          "'samples', 'recorder_bytes'}; None for one read from a file.")
      .def(
          "__eq__",
          [](const PySignature& a, const PySignature& b) {
            return landscape::signatureToJson(a.value) == landscape::signatureToJson(b.value);
          },
          py::is_operator())
      .def("__repr__",
           [](const PySignature& s) {
             return "<Signature " + s.value.scene_name + " seed " + std::to_string(s.value.seed) +
                    ", " + std::to_string(s.value.spans.size()) + " spans x " +
                    std::to_string(s.value.settings.bins) + " bins>";
           })
      .def(py::pickle(
          [](const PySignature& s) { return landscape::signatureToJson(s.value); },
          [](const std::string& text) {
            return PySignature{landscape::signatureFromJson(text, "<pickle>"), std::nullopt};
          }));

  m.def(
      "distance",
      [](const PySignature& a, const PySignature& b, py::object weights, int span) {
        return landscape::distance(a.value, b.value, weightsFrom(weights), span);
      },
      py::arg("a"), py::arg("b"), py::arg("weights") = py::none(), py::arg("span") = -1,
      "d = sum_a w_a D_B(h_a, k_a) / 6, as `landscape compare` prints it. weights: None "
      "(defaults), a dict naming some attributes, six values, or a weights.json path. span: "
      "time-span prefix index, -1 for the full capture.");
  m.def(
      "distance_detail",
      [](const PySignature& a, const PySignature& b, int span) {
        // The same checks as `landscape compare --detail`, which prints the distance first.
        landscape::distance(a.value, b.value, {}, span);
        const auto& ha = comparedSpan(a.value, span);
        const auto& hb = comparedSpan(b.value, span);
        py::dict out;
        for (int i = 0; i < kAttributeCount; ++i) {
          out[py::str(attributeName(i))] =
              landscape::bhattacharyyaDistance(ha.histograms[i], hb.histograms[i]);
        }
        return out;
      },
      py::arg("a"), py::arg("b"), py::arg("span") = -1,
      "Each attribute's Bhattacharyya distance D_B (unweighted), as `landscape compare "
      "--detail` lists them.");
}

}  // namespace il::python
