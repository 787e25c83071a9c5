// Dataset folders and their analysis: the library calls of `landscape retrieve`, `embed` and
// `predict` (apps/cmd_analysis.cpp), with results as numpy arrays.
#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "il/analysis/distance_matrix.h"
#include "il/analysis/embedding.h"
#include "il/analysis/prediction.h"
#include "il/analysis/retrieval.h"
#include "il/core/error.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/dataset_folder.h"

namespace il::python {
namespace {

using analysis::DistanceMatrix;

template <typename T>
py::array_t<T> vectorArray(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<double> matrixArray(const DistanceMatrix& d) {
  const auto n = static_cast<py::ssize_t>(d.size());
  py::array_t<double> out({n, n});
  std::copy(d.values().begin(), d.values().end(), out.mutable_data());
  return out;
}

/// A square float64 matrix from Python as a DistanceMatrix (validated by the callee).
DistanceMatrix matrixFrom(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2 || a.shape(0) != a.shape(1)) {
    throw DataError("distance matrix must be square (n, n)");
  }
  DistanceMatrix d(static_cast<std::size_t>(a.shape(0)));
  const auto v = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (py::ssize_t j = 0; j < a.shape(1); ++j) d(i, j) = v(i, j);
  }
  return d;
}

/// Retrieval results (evaluate_retrieval, Dataset.retrieval).
struct Retrieval {
  analysis::RetrievalEvaluation value;
};

/// Classical MDS of a distance matrix (classical_mds, Dataset.embedding).
struct Embedding {
  analysis::Embedding value;
};

/// Leave-one-out prediction from k = 1..N spans (Dataset.prediction).
struct Prediction {
  std::vector<analysis::SpanPredictionResult> value;
};

py::dict classDict(const analysis::ClassRetrieval& c) {
  py::dict d;
  d["items"] = c.items;
  d["queries"] = c.queries;
  d["map"] = c.map;
  d["precision_at"] = vectorArray(c.precision_at);
  return d;
}

py::dict ratioDict(const analysis::ClassDistanceRatio& c) {
  py::dict d;
  d["items"] = c.items;
  d["internal_mean"] = c.internal_mean;
  d["external_mean"] = c.external_mean;
  d["ratio"] = c.ratio;
  return d;
}

py::dict classRatios(const DistanceMatrix& d, const std::vector<std::string>& labels) {
  const analysis::DistanceRatios r = analysis::classDistanceRatios(d, labels);
  py::dict out;
  for (const auto& c : r.classes) out[py::str(c.label)] = ratioDict(c);
  out["all"] = ratioDict(r.overall);
  return out;
}

/// A dataset folder with its signatures, read once, and the signatures as the analyses
/// compare them (`merge_bins` adjacent bins summed; by default the dataset's own, as the CLI).
class Dataset {
 public:
  Dataset(const std::filesystem::path& dir, std::optional<int> mergeBins)
      : folder_(scenes::readDatasetFolder(dir)) {
    signatures_ = scenes::readDatasetSignatures(folder_);
    mergeBins_ = mergeBins.value_or(folder_.merge_bins);
    if (mergeBins_ < 1)
      throw ConfigError("merge_bins must be >= 1, got " + std::to_string(mergeBins_));
    for (const auto& s : signatures_) compared_.push_back(landscape::mergeBins(s, mergeBins_));
  }

  const scenes::DatasetFolder& folder() const { return folder_; }
  const std::vector<landscape::Signature>& signatures() const { return signatures_; }
  const std::vector<landscape::Signature>& compared() const { return compared_; }
  int mergeBins() const { return mergeBins_; }

  DistanceMatrix distances(py::handle weights, int span) const {
    const landscape::AttributeWeights w = weightsFrom(weights);
    py::gil_scoped_release release;
    return analysis::signatureDistanceMatrix(compared_, w, span, folder_.items);
  }

  /// `landscape retrieve --query`: the k nearest items of an item id, a signature file or a
  /// Signature, as (item, label, distance) nearest first.
  py::list nearest(py::handle query, std::size_t k, py::handle weights) const {
    const landscape::AttributeWeights w = weightsFrom(weights);
    std::size_t self = std::numeric_limits<std::size_t>::max();
    landscape::Signature q;
    std::string name;
    if (py::isinstance<PySignature>(query)) {
      q = landscape::mergeBins(query.cast<const PySignature&>().value, mergeBins_);
      name = "<Signature>";
    } else {
      name = toPath(query).string();
      const auto found = std::find(folder_.items.begin(), folder_.items.end(), name);
      if (found != folder_.items.end()) {
        self = static_cast<std::size_t>(found - folder_.items.begin());
        q = compared_[self];
      } else if (std::filesystem::exists(name)) {
        q = landscape::mergeBins(landscape::readSignature(name), mergeBins_);
      } else {
        throw ConfigError("query: '" + name + "' is neither an item of " + folder_.dir.string() +
                          " nor a file");
      }
    }
    std::vector<double> d(signatures_.size());
    for (std::size_t j = 0; j < d.size(); ++j) {
      try {
        d[j] = landscape::distance(q, compared_[j], w);
      } catch (const IncompatibleError& e) {
        throw IncompatibleError("query '" + name + "' vs item '" + folder_.items[j] +
                                "': " + e.what());
      }
    }
    py::list out;
    for (const auto& nb : analysis::nearestNeighbours(d, k, self)) {
      out.append(py::make_tuple(folder_.items[nb.index], folder_.labels[nb.index], nb.distance));
    }
    return out;
  }

 private:
  scenes::DatasetFolder folder_;
  std::vector<landscape::Signature> signatures_, compared_;
  int mergeBins_ = 1;
};

std::vector<std::string> pathStrings(const std::vector<std::filesystem::path>& paths) {
  std::vector<std::string> out;
  for (const auto& p : paths) out.push_back(p.string());
  return out;
}

void bindResults(py::module_& m) {
  py::class_<Retrieval>(m, "Retrieval",
                        "Leave-one-out retrieval: every item queries all others "
                        "(docs/analysis.md).")
      .def_property_readonly(
          "map", [](const Retrieval& r) { return r.value.map; },
          "Mean average precision over the evaluated queries (NaN if none).")
      .def_property_readonly("recall_levels",
                             [](const Retrieval& r) { return vectorArray(r.value.recall_levels); })
      .def_property_readonly(
          "precision_at", [](const Retrieval& r) { return vectorArray(r.value.precision_at); },
          "Interpolated precision at each recall level, averaged over queries.")
      .def_property_readonly(
          "average_precision",
          [](const Retrieval& r) { return vectorArray(r.value.average_precision); },
          "Per item; NaN for items not evaluated (no other item of their class).")
      .def_property_readonly("queries", [](const Retrieval& r) { return r.value.queries; })
      .def_property_readonly(
          "classes",
          [](const Retrieval& r) {
            py::dict out;
            for (const auto& c : r.value.classes) out[py::str(c.label)] = classDict(c);
            return out;
          },
          "label -> {items, queries, map, precision_at}, sorted by label.");

  py::class_<Embedding>(m, "Embedding", "Classical (Torgerson) MDS of a distance matrix.")
      .def_property_readonly(
          "coordinates",
          [](const Embedding& e) {
            const Eigen::MatrixXd& c = e.value.coordinates;
            py::array_t<double> out({c.rows(), c.cols()});
            auto o = out.mutable_unchecked<2>();
            for (Eigen::Index i = 0; i < c.rows(); ++i) {
              for (Eigen::Index j = 0; j < c.cols(); ++j) o(i, j) = c(i, j);
            }
            return out;
          },
          "(n, dims): row i is item i.")
      .def_property_readonly("eigenvalues",
                             [](const Embedding& e) { return vectorArray(e.value.eigenvalues); })
      .def_property_readonly(
          "explained", [](const Embedding& e) { return e.value.explained; },
          "Share of the eigenvalue mass the axes show.");

  py::class_<Prediction>(m, "Prediction",
                         "Leave-one-out prediction from the first k time spans, k = 1..N.")
      .def_property_readonly("spans",
                             [](const Prediction& p) {
                               std::vector<int> k;
                               for (const auto& r : p.value) k.push_back(r.spans);
                               return vectorArray(k);
                             })
      .def_property_readonly("map",
                             [](const Prediction& p) {
                               std::vector<double> v;
                               for (const auto& r : p.value) v.push_back(r.retrieval.map);
                               return vectorArray(v);
                             })
      .def_property_readonly("accuracy",
                             [](const Prediction& p) {
                               std::vector<double> v;
                               for (const auto& r : p.value) v.push_back(r.accuracy);
                               return vectorArray(v);
                             })
      .def_property_readonly("recall_levels",
                             [](const Prediction& p) {
                               return p.value.empty()
                                          ? vectorArray(std::vector<double>{})
                                          : vectorArray(p.value[0].retrieval.recall_levels);
                             })
      .def_property_readonly(
          "precision_at",
          [](const Prediction& p) {
            const auto levels = p.value.empty() ? 0 : p.value[0].retrieval.precision_at.size();
            py::array_t<double> out(
                {static_cast<py::ssize_t>(p.value.size()), static_cast<py::ssize_t>(levels)});
            auto o = out.mutable_unchecked<2>();
            for (std::size_t k = 0; k < p.value.size(); ++k) {
              for (std::size_t l = 0; l < levels; ++l)
                o(k, l) = p.value[k].retrieval.precision_at[l];
            }
            return out;
          },
          "(N, recall levels): precision-recall of prefix k as a query.")
      .def_property_readonly(
          "predicted",
          [](const Prediction& p) {
            std::vector<std::vector<std::string>> v;
            for (const auto& r : p.value) v.push_back(r.predicted);
            return v;
          },
          "Per k, the label predicted for each item ('' for unlabelled items).");
}

}  // namespace

void bindDataset(py::module_& m) {
  bindResults(m);

  py::class_<Dataset>(m, "Dataset",
                      "A dataset folder (docs/dataset_format.md): its done items, labels and "
                      "signatures, and the analyses of retrieve, embed and predict.")
      .def(py::init([](py::handle path, std::optional<int> mergeBins) {
             const std::filesystem::path dir = toPath(path);
             py::gil_scoped_release release;
             return std::make_unique<Dataset>(dir, mergeBins);
           }),
           py::arg("path"), py::arg("merge_bins") = py::none())
      .def_property_readonly(
          "merge_bins", [](const Dataset& d) { return d.mergeBins(); },
          "Adjacent histogram bins the analyses sum (--merge-bins; the dataset's own by default).")
      .def_property_readonly("path", [](const Dataset& d) { return d.folder().dir.string(); })
      .def_property_readonly("items", [](const Dataset& d) { return d.folder().items; })
      .def_property_readonly("labels", [](const Dataset& d) { return d.folder().labels; })
      .def_property_readonly("signature_paths",
                             [](const Dataset& d) { return pathStrings(d.folder().signatures); })
      .def_property_readonly(
          "mesh_paths", [](const Dataset& d) { return pathStrings(d.folder().meshes); },
          "object.ply of each item ('' where the index names none).")
      .def_property_readonly(
          "failed", [](const Dataset& d) { return d.folder().failed.size(); },
          "Items whose run failed (not in items).")
      .def_property_readonly("signatures",
                             [](const Dataset& d) {
                               py::list out;
                               for (const auto& s : d.signatures()) {
                                 out.append(PySignature{s, std::nullopt});
                               }
                               return out;
                             })
      .def("__len__", [](const Dataset& d) { return d.folder().size(); })
      .def(
          "distance_matrix",
          [](const Dataset& d, py::handle weights, int span) {
            return matrixArray(d.distances(weights, span));
          },
          py::arg("weights") = py::none(), py::arg("span") = -1,
          "(n, n) float64 signature distances, as `landscape embed` writes distances.csv.")
      .def(
          "retrieval",
          [](const Dataset& d, py::handle weights) {
            const DistanceMatrix dm = d.distances(weights, -1);
            py::gil_scoped_release release;
            return Retrieval{analysis::evaluateRetrieval(dm, d.folder().labels)};
          },
          py::arg("weights") = py::none(),
          "What `landscape retrieve` reports (map.csv, pr_curve.csv).")
      .def(
          "embedding",
          [](const Dataset& d, int dims, py::handle weights) {
            const DistanceMatrix dm = d.distances(weights, -1);
            py::gil_scoped_release release;
            return Embedding{analysis::classicalMds(dm, dims)};
          },
          py::arg("dims") = 2, py::arg("weights") = py::none(),
          "Classical MDS, as `landscape embed` computes embedding.csv.")
      .def(
          "class_ratios",
          [](const Dataset& d, py::handle weights) {
            return classRatios(d.distances(weights, -1), d.folder().labels);
          },
          py::arg("weights") = py::none(),
          "label -> {items, internal_mean, external_mean, ratio}, plus 'all' (class_ratio.csv).")
      .def(
          "prediction",
          [](const Dataset& d, py::handle weights, int neighbours) {
            analysis::PredictionOptions o;
            o.weights = weightsFrom(weights);
            o.neighbours = neighbours;
            o.validate("predict");
            py::gil_scoped_release release;
            return Prediction{
                analysis::evaluatePrediction(d.compared(), d.folder().labels, o, d.folder().items)};
          },
          py::arg("weights") = py::none(), py::arg("neighbours") = 1,
          "What `landscape predict` reports (predict.csv).")
      .def("nearest", &Dataset::nearest, py::arg("query"), py::arg("k") = 5,
           py::arg("weights") = py::none(),
           "`landscape retrieve --query`: [(item, label, distance)], nearest first; the query is "
           "an item id, a signature file or a Signature.");

  m.def(
      "evaluate_retrieval",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& matrix,
         const std::vector<std::string>& labels) {
        return Retrieval{analysis::evaluateRetrieval(matrixFrom(matrix), labels)};
      },
      py::arg("matrix"), py::arg("labels"), "Retrieval evaluation of any (n, n) distance matrix.");
  m.def(
      "classical_mds",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& matrix, int dims) {
        return Embedding{analysis::classicalMds(matrixFrom(matrix), dims)};
      },
      py::arg("matrix"), py::arg("dims") = 2, "Classical MDS of any (n, n) distance matrix.");
}

}  // namespace il::python
