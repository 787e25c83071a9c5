#include "il/apps/slurm.h"

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "il/apps/command.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/json.h"
#include "il/scenes/dataset.h"
#include "il/scenes/dataset_status.h"

// Why a finish job rather than Slurm's own requeue: `--requeue` covers pre-emption and node
// failure only, while a task can also be cancelled, run out of time or die; a job that runs
// after the array whatever happened (`afterany`) can look at what the shards hold, which is
// the only truth that matters (an item is done when its folder says so). Each shard resumes
// where it stopped, so a resubmitted task never redoes a finished item.
namespace il::apps {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

/// `text` as one word for sh: single-quoted, embedded quotes closed and escaped.
std::string shellQuoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

fs::path slurmDir(const fs::path& dataset) {
  return dataset / "slurm";
}
fs::path shardDir(const fs::path& dataset, std::size_t i) {
  return slurmDir(dataset) / "shards" / ("shard_" + std::to_string(i));
}

Json readPlan(const fs::path& dataset) {
  const fs::path file = slurmDir(dataset) / "plan.json";
  const Json plan = parseJson(readFile(file), file.string());
  if (!plan.is_object() || plan.value("format", "") != "il.slurm_plan" ||
      !plan.contains("shards") || !plan.contains("items") || !plan["shards"].is_number_unsigned() ||
      !plan["items"].is_number_unsigned())
    throw IoError(file.string() + ": not a Slurm plan of landscape dataset --slurm");
  return plan;
}

void writePlan(const fs::path& dataset, const Json& plan) {
  writeTextAtomically(slurmDir(dataset) / "plan.json", plan.dump(2) + "\n");
}

std::vector<scenes::ShardStatus> planShards(const fs::path& dataset, const Json& plan) {
  const auto n = plan["shards"].get<std::size_t>(), items = plan["items"].get<std::size_t>();
  std::vector<scenes::ShardStatus> shards;
  for (std::size_t i = 0; i < n; ++i)
    shards.push_back(scenes::readShardStatus(shardDir(dataset, i), i, n, items));
  return shards;
}

/// Runs sbatch with `args`; returns the job id (`--parsable` prints "id" or "id;cluster").
std::string sbatch(const std::vector<std::string>& args) {
  std::string command = "sbatch --parsable";
  for (const auto& a : args) command.append(" ").append(shellQuoted(a));
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw RuntimeFailure("dataset --slurm: cannot run sbatch");
  std::string out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  const int status = pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  if (status != 0) {
    const bool missing = WIFEXITED(status) && WEXITSTATUS(status) == 127;
    throw RuntimeFailure(missing ? "dataset --slurm: sbatch not found on PATH (run this on a "
                                   "Slurm login node, or see docs/cluster.md)"
                                 : "dataset --slurm: sbatch refused: " + out);
  }
  const std::string id = out.substr(0, out.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw RuntimeFailure("dataset --slurm: sbatch printed '" + out + "', not a job id");
  return id;
}

/// Submits `shards` as an array of task.sh and finish.sh after it; records both in the plan.
void submitRound(const fs::path& dataset, Json& plan, const std::vector<std::size_t>& shards) {
  std::string list;
  for (std::size_t i : shards) list.append(list.empty() ? "" : ",").append(std::to_string(i));
  const fs::path dir = slurmDir(dataset);
  const std::string array = sbatch({"--array=" + list, (dir / "task.sh").string()});
  const std::string finish = sbatch(
      {"--dependency=afterany:" + array, "--kill-on-invalid-dep=no", (dir / "finish.sh").string()});
  plan["submissions"].push_back({{"array", array}, {"shards", shards}, {"finish", finish}});
  writePlan(dataset, plan);
  std::cout << "submitted shards " << list << " of " << plan["shards"].get<std::size_t>()
            << " as array job " << array << ", merge and resubmission as job " << finish
            << " (after it); follow with `landscape dataset status " << dataset.string() << "`\n";
}

std::string script(const std::vector<std::string>& directives, const std::string& command) {
  std::string s = "#!/bin/sh\n# Written by `landscape dataset --slurm` (docs/cluster.md).\n";
  for (const auto& d : directives) s += "#SBATCH " + d + "\n";
  return s + command + "\n";
}

}  // namespace

void submitDatasetToSlurm(const fs::path& datasetGiven, const std::vector<std::string>& command,
                          std::size_t items, const SlurmOptions& o) {
  if (o.tasks == 0) throw ConfigError("--slurm: the number of tasks must be at least 1");
  if (o.cpus_per_task < 1) throw ConfigError("--cpus-per-task must be at least 1");
  if (o.max_resubmits < 0) throw ConfigError("--max-resubmits must be 0 or more");
  fs::path dataset = fs::absolute(datasetGiven).lexically_normal();
  if (!dataset.has_filename()) dataset = dataset.parent_path();  // "ds/" is the folder ds
  std::error_code ec;
  if (fs::exists(dataset / "dataset.json", ec))
    throw ConfigError("dataset --slurm: " + dataset.string() +
                      " already holds a merged dataset; nothing to submit");
  Json plan = {{"format", "il.slurm_plan"},
               {"version", 1},
               {"items", items},
               {"shards", o.tasks},
               {"max_resubmits", o.max_resubmits},
               {"resubmits", 0},
               {"submissions", Json::array()}};
  if (fs::exists(slurmDir(dataset) / "plan.json", ec)) {
    const Json old = readPlan(dataset);
    if (old["shards"] != plan["shards"] || old["items"] != plan["items"])
      throw ConfigError("dataset --slurm: " + dataset.string() + " was planned as " +
                        old["items"].dump() + " items in " + old["shards"].dump() +
                        " shards; give the same --slurm or another folder");
    plan["submissions"] = old["submissions"];  // a new round; resubmissions start again
  }
  const fs::path dir = slurmDir(dataset);
  fs::create_directories(dir / "logs");
  fs::create_directories(dir / "shards");

  const std::string landscape = fs::read_symlink("/proc/self/exe").string();
  const auto directives = [&](int cpus, const std::string& log) {
    std::vector<std::string> d = {
        "--job-name=il-" + dataset.filename().string(), "--chdir=" + fs::current_path().string(),
        "--cpus-per-task=" + std::to_string(cpus), "--output=" + (dir / "logs" / log).string()};
    if (!o.time.empty()) d.push_back("--time=" + o.time);
    if (!o.partition.empty()) d.push_back("--partition=" + o.partition);
    d.insert(d.end(), o.sbatch_args.begin(), o.sbatch_args.end());
    return d;
  };
  std::vector<std::string> task = directives(o.cpus_per_task, "task_%A_%a.log");
  task.push_back("--requeue");  // pre-empted tasks go back to the queue at once
  std::string run = "exec " + shellQuoted(landscape) + " dataset";
  for (const auto& a : command) run.append(" ").append(shellQuoted(a));
  run += " --shard \"$SLURM_ARRAY_TASK_ID/" + std::to_string(o.tasks) + "\" -o " +
         shellQuoted((dir / "shards").string() + "/shard_") + "\"$SLURM_ARRAY_TASK_ID\"" +
         " --threads \"${SLURM_CPUS_PER_TASK:-1}\"";
  writeTextAtomically(dir / "task.sh", script(task, run));
  // The finish job merges (copies files) or resubmits: one CPU.
  writeTextAtomically(
      dir / "finish.sh",
      script(directives(1, "finish_%j.log"), "exec " + shellQuoted(landscape) + " dataset finish " +
                                                 shellQuoted(dataset.string())));
  fs::permissions(dir / "task.sh", fs::perms::owner_exec, fs::perm_options::add);
  fs::permissions(dir / "finish.sh", fs::perms::owner_exec, fs::perm_options::add);

  std::vector<std::size_t> todo;
  for (const auto& s : planShards(dataset, plan))
    if (!s.complete()) todo.push_back(s.index);
  writePlan(dataset, plan);
  if (todo.empty()) {
    std::cout << "every shard of " << dataset.string() << " is complete; merging\n";
    finishSlurmDataset(dataset);
    return;
  }
  submitRound(dataset, plan, todo);
}

void finishSlurmDataset(const fs::path& datasetGiven) {
  const fs::path dataset = fs::absolute(datasetGiven).lexically_normal();
  Json plan = readPlan(dataset);
  std::error_code ec;
  if (fs::exists(dataset / "dataset.json", ec)) {
    std::cout << dataset.string() << " is merged already\n";
    return;
  }
  const auto shards = planShards(dataset, plan);
  std::vector<std::size_t> todo;
  std::string unfinished;
  for (const auto& s : shards) {
    if (s.complete()) continue;
    todo.push_back(s.index);
    unfinished.append(unfinished.empty() ? "" : ", ")
        .append(std::to_string(s.index) + " (" + std::to_string(s.remaining()) +
                (s.remaining() == 1 ? " item left)" : " items left)"));
  }
  if (todo.empty()) {
    std::vector<fs::path> folders;
    for (const auto& s : shards) folders.push_back(s.folder);
    const scenes::DatasetSummary m = scenes::mergeDatasets(folders, dataset);
    std::cout << "merged " << folders.size() << " shards into " << dataset.string() << ": "
              << m.records.size() << " items (" << m.done << " done, " << m.failed << " failed)\n";
    return;
  }
  const int used = plan.value("resubmits", 0), allowed = plan.value("max_resubmits", 0);
  if (used >= allowed) {
    throw RuntimeFailure("dataset finish: shard(s) " + unfinished + " of " + dataset.string() +
                         " are unfinished after " + std::to_string(used) + " resubmissions; see " +
                         (slurmDir(dataset) / "logs").string() +
                         ", then run `landscape dataset --slurm` again to resume them");
  }
  plan["resubmits"] = used + 1;
  std::cout << (todo.size() == 1 ? "shard " : "shards ") << unfinished
            << " unfinished; resubmitting (" << used + 1 << " of " << allowed << ")\n";
  submitRound(dataset, plan, todo);
}

void printDatasetStatus(const std::vector<fs::path>& folders) {
  std::vector<scenes::ShardStatus> shards;
  bool parallel = folders.size() > 1;
  std::string slurmLine;
  for (const auto& folder : folders) {
    std::error_code ec;
    if (fs::exists(slurmDir(folder) / "plan.json", ec)) {
      const Json plan = readPlan(folder);
      const auto part = planShards(folder, plan);
      shards.insert(shards.end(), part.begin(), part.end());
      parallel = true;
      if (!plan["submissions"].empty()) {
        const Json& last = plan["submissions"].back();
        slurmLine =
            "slurm: last submission array job " + last["array"].get<std::string>() +
            ", finish job " + last["finish"].get<std::string>() + "; resubmissions " +
            plan["resubmits"].dump() + " of " + plan["max_resubmits"].dump() +
            (fs::exists(folder / "dataset.json", ec) ? "; merged into " + folder.string() : "");
      }
    } else {
      shards.push_back(scenes::readShardStatus(folder));
    }
  }
  std::size_t expected = 0, done = 0, failed = 0, remaining = 0, longest = 0;
  for (const auto& s : shards) {
    expected += s.expected;
    done += s.done;
    failed += s.failed;
    remaining += s.remaining();
    longest = std::max(longest, s.remaining());
  }
  const double mean = scenes::meanItemSeconds(shards);
  std::cout << expected << " items in " << shards.size() << " shard"
            << (shards.size() == 1 ? "" : "s") << ": " << done << " done, " << failed << " failed, "
            << remaining << " remaining";
  if (remaining > 0 && mean > 0.0) {
    // Shards of a cluster (or several local processes) run side by side: the longest
    // queue sets the time left.
    const double left = mean * double(parallel ? longest : remaining);
    std::cout << "; about " << formatSeconds(left) << " left at " << formatSeconds(mean)
              << " per item" << (parallel ? " with every shard running" : "");
  }
  std::cout << "\n";
  for (const auto& s : shards) {
    std::cout << "  shard " << s.index << "/" << s.count << "  " << s.done << " done, " << s.failed
              << " failed, " << s.remaining() << " remaining"
              << (s.writer ? "  (running: " + *s.writer + ")" : "") << "  " << s.folder.string()
              << "\n";
    for (const auto& [item, error] : s.failures)
      std::cout << "    failed " << item << ": " << error << "\n";
  }
  if (!slurmLine.empty()) std::cout << slurmLine << "\n";
}

}  // namespace il::apps
