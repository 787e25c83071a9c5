#pragma once
/// @file
/// @brief Where the generation of a dataset stands: per shard folder, the items done, failed
/// (with reasons) and remaining, and the measured item time, read from the folder alone
/// (dataset.json, index.jsonl, timings.jsonl) while a run may still be writing it.
/// `landscape dataset status` prints it; `landscape dataset finish` decides from it which
/// Slurm shards to resubmit (docs/cluster.md).

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace il::scenes {

/// One shard folder's progress.
struct ShardStatus {
  std::filesystem::path folder;
  std::size_t index = 0, count = 1;  ///< shard index / count
  std::size_t expected = 0;          ///< items of the shard
  std::size_t done = 0, failed = 0;
  std::vector<std::pair<std::string, std::string>> failures;  ///< item, one-line reason
  double item_seconds = 0.0;    ///< total wall time of the items this folder's runs ran
  std::size_t items_timed = 0;  ///< how many items that total covers
  /// The holder's line of the folder's lock when a process writes it now (FolderLock).
  std::optional<std::string> writer;

  std::size_t remaining() const { return expected - done - failed; }
  bool complete() const { return remaining() == 0; }
};

/// Items of shard `index` of `count` in a dataset of `items`: ordinals o < items with
/// o % count == index.
std::size_t shardItemCount(std::size_t items, std::size_t index, std::size_t count);

/// @brief Reads a shard folder. A folder that does not exist yet, or has no dataset.json
/// (its run has not started), has every item remaining; `items` and the shard then come
/// from the caller (a Slurm plan).
/// @param items total (unsharded) item count, used when the folder has no dataset.json
///        (0: not known, only dataset.json's count applies).
/// @throw IoError naming the file and line when dataset.json, index.jsonl or timings.jsonl
///        exist but are malformed; ConfigError when dataset.json's shard differs from
///        `index`/`count`, or its item count from `items` (when given, non-zero).
ShardStatus readShardStatus(const std::filesystem::path& folder, std::size_t index,
                            std::size_t count, std::size_t items);

/// @brief Reads a folder as its own dataset.json describes it (a local run, with or
/// without --shard).
/// @throw IoError when the folder has no dataset.json, or as readShardStatus.
ShardStatus readShardStatus(const std::filesystem::path& folder);

/// Mean seconds per item over the shards' timed items; 0 when none is timed.
double meanItemSeconds(const std::vector<ShardStatus>& shards);

}  // namespace il::scenes
