#pragma once
/// @file
/// @brief The dataset page: one self-contained HTML file (`landscape report`) that shows a
/// dataset's items with their previews and labels, each item's nearest neighbours, the MDS
/// embedding, the distance heat map, precision-recall curves and per-class figures. It needs
/// no network and no other file: pictures are inlined as data URIs, plots as inline SVG.

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "il/analysis/distance_matrix.h"
#include "il/core/progress.h"

namespace il::analysis {

/// One item of the page.
struct ReportItem {
  std::string name, label;            ///< label "" when unlabelled
  std::filesystem::path preview;      ///< a PNG shown as the item's thumbnail; empty: none
  std::vector<std::string> warnings;  ///< shown under the item's name (item.json `warnings`)
};

/// An item that failed, listed with its reason.
struct ReportFailure {
  std::string name, label, error;
};

/// What the page shows. `distances` is over `items`, in their order.
struct ReportInput {
  std::string title;  ///< the dataset's name
  /// Facts printed under the title as "key: value" (templates, seed, descriptor, ...).
  std::vector<std::pair<std::string, std::string>> facts;
  std::vector<ReportItem> items;
  std::vector<ReportFailure> failed;
  DistanceMatrix distances;
  std::size_t neighbours = 5;  ///< nearest neighbours listed per item
  int thumbnail_width = 240;   ///< previews are shrunk to at most this many pixels wide

  /// @throw ConfigError for no items, a matrix of another size, neighbours or
  ///        thumbnail_width of 0.
  void validate() const;
};

/// @brief The page's HTML. Deterministic: the same input gives the same bytes (no dates).
/// Retrieval figures and class ratios appear when the labels name two classes or more
/// (the page says why not otherwise). A preview that is missing or unreadable shows as a
/// note in its item's row, not an error: the rest of the page is still worth having.
/// `progress` hears stage "thumbnails" after each item's preview.
std::string datasetReportHtml(const ReportInput& in, const ProgressFn& progress = {});

}  // namespace il::analysis
