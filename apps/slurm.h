#pragma once
/// @file
/// @brief Datasets on a Slurm cluster (docs/cluster.md): `landscape dataset ... --slurm N`
/// submits the shards as a job array plus a dependent finish job; `dataset finish` (what
/// that job runs) merges the shards, or resubmits those a task left unfinished; `dataset
/// status` shows where a dataset stands. Internal to the `landscape` tool.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace il::apps {

/// Resources and limits of a Slurm submission.
struct SlurmOptions {
  std::size_t tasks = 0;                 ///< shards, one array task each (`--slurm N`)
  int cpus_per_task = 2;                 ///< `--cpus-per-task`; the task runs with as many threads
  std::string time;                      ///< `--time` of each task ("" = the partition's default)
  std::string partition;                 ///< `--partition` ("" = the cluster's default)
  int max_resubmits = 2;                 ///< rounds of resubmitting unfinished shards
  std::vector<std::string> sbatch_args;  ///< further sbatch options, e.g. --account=lab
};

/// @brief Plans and submits: writes DATASET/slurm/{plan.json,task.sh,finish.sh}, submits
/// the shards not finished yet as one array job and `finish` with `afterany` on it, and
/// prints the job ids. `command` is the `dataset` command line a task runs (without
/// `-o`, `--shard`, `--threads`), `items` the dataset's item count.
/// @throw ConfigError for bad options or a folder planned otherwise; RuntimeFailure when
///        sbatch is missing or refuses (its message included).
void submitDatasetToSlurm(const std::filesystem::path& dataset,
                          const std::vector<std::string>& command, std::size_t items,
                          const SlurmOptions& options);

/// @brief `landscape dataset finish DATASET`: merges the shards into DATASET when every
/// shard is complete; otherwise resubmits the unfinished ones (with a new finish job) while
/// resubmissions are left.
/// @throw RuntimeFailure naming the unfinished shards and their logs when none are left.
void finishSlurmDataset(const std::filesystem::path& dataset);

/// @brief `landscape dataset status FOLDER...`: a Slurm dataset's shards (FOLDER/slurm),
/// or each folder as the shard its dataset.json names; done, failed (with reasons),
/// remaining, who writes it now, and the time left at the measured item time.
void printDatasetStatus(const std::vector<std::filesystem::path>& folders);

}  // namespace il::apps
