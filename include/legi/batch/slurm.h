// A batch or a sweep as a Slurm job array: K tasks, task i running the shard i/K resumed into one
// shared folder (shared_folder.h), then a merge job after the array that summarises the folder as
// the unsharded batch or sweep would (`--collect`).
#pragma once

#include <string>
#include <vector>

namespace legi::batch {

struct SlurmOptions {
  std::string command;                 // "batch" or "sweep"
  // the batch's or sweep's own arguments (scenarios, --trials, --vary...), paths made absolute;
  // --out, --shard, --resume, --jobs and --collect are the job's
  std::vector<std::string> task_args;
  std::vector<std::string> merge_args;  // the same, plus what only the merge step uses (--junit,
                                        // --baseline)
  int tasks = 1;
  std::string out;                     // the shared folder, absolute
  std::string partition, time;         // "" for Slurm's defaults
  int cpus_per_task = 1;
  std::vector<std::string> sbatch_args;  // more #SBATCH lines, for both jobs
  bool submit = false;
  std::string executable;              // the legipulate binary, absolute
  std::string sbatch = "sbatch";
};

// "HH:MM:SS" or "D-HH:MM:SS"; throws legi::InputError naming --time otherwise.
void CheckSlurmTime(const std::string& text);

// Writes OUT/slurm/array.sh and OUT/slurm/merge.sh, then submits both (the merge job with
// --dependency=afterany on the array) when `submit`, or prints the sbatch commands. Returns 0, or
// 1 when sbatch fails (its message on stderr). Throws legi::InputError for bad options.
int RunSlurm(const SlurmOptions& options);

}  // namespace legi::batch
