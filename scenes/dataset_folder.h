#pragma once
/// @file
/// @brief Reading a finished dataset folder (docs/dataset_format.md) for analysis: its done
/// items with their labels, signature and mesh files. The `retrieve`, `embed` and `predict`
/// commands and the Python module's Dataset read folders through this one reader.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "il/core/progress.h"
#include "il/landscape/signature.h"

namespace il::scenes {

/// An item whose line in `index.jsonl` says "failed".
struct FailedItem {
  std::string item, label, error;  ///< label and error "" when the line has none
};

/// @brief The done items of a dataset folder, in index order (parallel vectors).
struct DatasetFolder {
  std::filesystem::path dir;                      ///< the folder as given
  std::vector<std::string> items;                 ///< item ids (`index.jsonl` key `item`), unique
  std::vector<std::string> labels;                ///< class labels, "" when unlabelled
  std::vector<std::filesystem::path> signatures;  ///< `dir / signature` of each item
  std::vector<std::filesystem::path> meshes;      ///< `dir / mesh`, empty when the line has none
  std::vector<FailedItem> failed;                 ///< lines with status "failed", not kept above
  /// dataset.json's `analysis/merge_bins` (DatasetSpec::merge_bins); 1 without one.
  int merge_bins = 1;

  std::size_t size() const { return items.size(); }
};

/// @brief Reads `dir/index.jsonl`. Keys the analysis does not use are ignored, so that the
/// index may grow new keys without breaking its readers; failed items are counted, not kept.
/// @throw IoError naming `index.jsonl` and the line when the file cannot be opened, a line
///        is not a JSON object, `status`, `item`, `label` or `signature` is missing or not a
///        string, a status is neither "done" nor "failed", or an item is empty or repeats;
///        DataError when no item is done.
DatasetFolder readDatasetFolder(const std::filesystem::path& dir);

/// @brief Reads the signature of every done item, in item order (landscape::readSignature);
/// `progress` hears stage "reading signatures" after each.
/// @throw IoError naming the signature file that cannot be read.
std::vector<landscape::Signature> readDatasetSignatures(const DatasetFolder& folder,
                                                        const ProgressFn& progress = {});

}  // namespace il::scenes
