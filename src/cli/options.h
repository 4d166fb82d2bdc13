// The command line's subcommands and their options (options.cc); what they do is in main.cc.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "legi/batch/batch.h"
#include "legi/batch/slurm.h"
#include "legi/batch/sweep.h"
#include "legi/optimize/generate.h"
#include "legi/optimize/optimize.h"

namespace legi::cli {

// `run`'s arguments
struct RunArgs {
  std::string file, from, out, video, log, bag, behaviours;
  int trial = 0;
  long long seed = 0;
  CLI::Option* seed_opt = nullptr;  // given: the seed overrides the scenario's
};

// `bag-info`'s arguments
struct BagInfoArgs {
  std::string file;
};

// `status`'s arguments
struct StatusArgs {
  std::string dir;
  bool json = false;
};

// `merge`'s arguments
struct MergeArgs {
  std::vector<std::string> inputs;
  std::string out, baseline, junit;
};

// `perceive`'s arguments
struct PerceiveArgs {
  std::string scenario, cloud, pose, workspace, out, save;
  int repeat = 1;
};

// Every subcommand, and what its options are read into (CLI11 keeps pointers to them: a
// Commands does not move once its options are added).
struct Commands {
  CLI::App *run = nullptr, *batch = nullptr, *sweep = nullptr, *slurm = nullptr,
           *status = nullptr, *merge = nullptr, *perceive = nullptr, *bag_info = nullptr,
           *generate = nullptr, *optimize = nullptr;
  RunArgs run_args;
  batch::BatchOptions bo;
  std::string shard;
  batch::SweepOptions so;
  std::string sweep_shard;
  batch::SlurmOptions slo;
  StatusArgs status_args;
  MergeArgs merge_args;
  PerceiveArgs perceive_args;
  BagInfoArgs bag_info_args;
  optimize::GenerateOptions generate_args;
  optimize::OptimizeOptions optimize_args;
};

// the subcommands, in the order of the help
void AddCommands(CLI::App* app, Commands* c);

// batch's options; `full`: also those a Slurm job sets itself (--jobs, --out, --shard,
// --resume, --collect)
void AddBatchOptions(CLI::App* c, batch::BatchOptions* bo, std::string* shard, bool full);
// sweep's options, as batch's
void AddSweepOptions(CLI::App* c, batch::SweepOptions* so, std::string* shard, bool full);

}  // namespace legi::cli
