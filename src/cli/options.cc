// The command line's subcommands and their options (options.h).
#include "options.h"

#include <string>

namespace legi::cli {
namespace {

// A whole number of at least `min`, said in words (CLI11's own range check prints the type's
// limits, "0 not in range 1 to 2147483647").
CLI::Validator AtLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        try {
          size_t used = 0;
          long long v = std::stoll(text, &used);
          if (used == text.size() && v >= min) return "";
        } catch (const std::exception&) {
        }
        return "'" + text + "' is not a whole number of at least " + std::to_string(min);
      },
      min > 0 ? "INT>=" + std::to_string(min) : "INT>=0");
}

// A number above zero, said in words.
CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          size_t used = 0;
          double v = std::stod(text, &used);
          if (used == text.size() && v > 0) return "";
        } catch (const std::exception&) {
        }
        return "'" + text + "' is not a number above zero";
      },
      "NUMBER>0");
}

// `legipulate slurm`'s own options; the batch's or sweep's come after them (Slurm())
CLI::App* AddSlurm(CLI::App* app, batch::SlurmOptions* slo) {
  CLI::App* slurm = app->add_subcommand(
      "slurm", "Write (and with --submit, submit) a batch or sweep as a Slurm job array and a "
               "merge job after it");
  slurm->allow_extras();
  slurm->add_option("command", slo->command, "batch or sweep, then its arguments")
      ->required()
      ->check(CLI::IsMember({"batch", "sweep"}));
  slurm->add_option("--tasks", slo->tasks, "Array tasks: task i runs the shard i/K")
      ->required()->check(AtLeast(1));
  slurm->add_option("--out", slo->out, "The shared output folder (on a filesystem every node sees)")
      ->required();
  slurm->add_option("--partition", slo->partition, "Slurm partition");
  slurm->add_option("--time", slo->time, "Time limit of each job, HH:MM:SS or D-HH:MM:SS");
  slurm->add_option("--cpus-per-task", slo->cpus_per_task, "CPUs of each task: its --jobs")
      ->check(AtLeast(1))->capture_default_str();
  slurm->add_option("--sbatch-arg", slo->sbatch_args,
                    "Another sbatch option for both jobs (--sbatch-arg=--qos=low); repeatable")
      ->allow_extra_args(false);
  slurm->add_flag("--submit", slo->submit, "Submit both with sbatch and print their job ids");
  return slurm;
}

// the subcommands and their options, one each
CLI::App* AddRun(CLI::App* app, RunArgs* a) {
  CLI::App* run = app->add_subcommand("run", "Run one trial of a scenario; writes DIR/result.json");
  CLI::Option* scenario_opt = run->add_option("scenario", a->file, "Scenario YAML file");
  CLI::Option* trial_opt =
      run->add_option("--trial", a->trial, "Trial index K (seed = scenario seed + K)")
          ->check(AtLeast(0))
          ->capture_default_str();
  a->seed_opt = run->add_option("--seed", a->seed, "Seed (overrides seed + K)")->check(AtLeast(0));
  run->add_option("--from", a->from,
                  "Run again the trial a result.json records (its scenario text, trial and seed); "
                  "refused when a model file has changed since")
      ->excludes(scenario_opt)->excludes(trial_opt)->excludes(a->seed_opt);
  run->add_option("--out", a->out,
                  "Output folder for result.json (default: results/run/SCENARIO/K)");
  run->add_option("--video", a->video, "Write an H.264 MP4 of the run");
  run->add_option("--log", a->log, "Write DIR/timeseries.csv (one row per control cycle)");
  run->add_option("--behaviours", a->behaviours,
                  "The behaviours file (default: models/behaviours.yaml; `optimize` writes one)");
  run->add_option("--bag", a->bag,
                  "Write a ROS 1 bag of the run as it runs (joint states, TF, depth, markers, "
                  "events; README: Bags)");
  return run;
}

CLI::App* AddBagInfo(CLI::App* app, BagInfoArgs* a) {
  CLI::App* info = app->add_subcommand(
      "bag-info", "What a bag holds: its topics, their types and message counts, its time span");
  info->add_option("bag", a->file, "A ROS 1 bag (run --bag)")->required();
  return info;
}

CLI::App* AddStatus(CLI::App* app, StatusArgs* a) {
  CLI::App* status = app->add_subcommand(
      "status", "How far a batch, sweep or job array is (readable while it runs)");
  status->add_option("folder", a->dir, "The batch's or sweep's --out folder")->required();
  status->add_flag("--json", a->json, "Print it as JSON");
  return status;
}

CLI::App* AddMerge(CLI::App* app, MergeArgs* a) {
  CLI::App* merge = app->add_subcommand("merge", "Merge batch folders (shards) into one report");
  merge->add_option("folders", a->inputs, "Batch output folders")->required();
  merge->add_option("--out", a->out, "Output folder for results.json and trials.csv")->required();
  merge->add_option("--baseline", a->baseline, "results.json to compare success rates with");
  merge->add_option("--junit", a->junit, "Write a JUnit XML report");
  return merge;
}

CLI::App* AddPerceive(CLI::App* app, PerceiveArgs* a) {
  CLI::App* perceive = app->add_subcommand("perceive", "Run the perception pipeline alone");
  auto* p_s = perceive->add_option("--scenario", a->scenario, "Scenario YAML (first depth frame)");
  auto* p_c = perceive->add_option("--cloud", a->cloud, "Recorded .pcd (camera optical frame)");
  p_s->excludes(p_c);
  perceive->add_option("--camera-pose", a->pose, "\"x y z roll pitch yaw\" (m, deg), body frame");
  perceive->add_option("--workspace", a->workspace, "\"xmin xmax ymin ymax zmin zmax\" (m)");
  perceive->add_option("--out", a->out, "Output JSON file");
  perceive->add_option("--save-cloud", a->save, "Write the input cloud as DIR/input.pcd");
  perceive->add_option("--repeat", a->repeat,
                       "Run the pipeline N times on the same input; the JSON is the first run's, "
                       "with the median stage times of the other N - 1 in `warm` (a frame's cost "
                       "when perception runs on every frame)")
      ->check(AtLeast(1))->capture_default_str();
  return perceive;
}

CLI::App* AddGenerate(CLI::App* app, optimize::GenerateOptions* g) {
  CLI::App* gen = app->add_subcommand(
      "generate", "Write a benchmark of generated obstacles as scenario files (docs/benchmark.md)");
  gen->add_option("--count", g->count, "Scenarios to write")->required()->check(AtLeast(1));
  gen->add_option("--seed", g->seed, "The benchmark's seed: the same seed writes the same files")
      ->check(AtLeast(0))->capture_default_str();
  gen->add_option("--out", g->out, "Output folder")->required();
  gen->add_option("--split", g->split, "train=F: the first F of the files in DIR/train, the rest "
                                       "in DIR/test");
  return gen;
}

CLI::App* AddOptimize(CLI::App* app, optimize::OptimizeOptions* o) {
  CLI::App* opt = app->add_subcommand(
      "optimize", "Search a behaviour's figures with CMA-ES on training scenarios "
                  "(docs/benchmark.md); writes DIR/best.yaml and DIR/history.json");
  opt->add_option("behaviour", o->behaviour, "A behaviour of models/behaviours.yaml")->required();
  opt->add_option("--scenarios", o->scenarios, "The training scenarios: a folder or a file")
      ->required();
  opt->add_option("--vary", o->vary,
                  "KEY=LO:HI: a dotted key of the behaviour (points.final.offset[0], "
                  "tip_speed_m_s, key_point) and its range; repeatable")
      ->required()->allow_extra_args(false);
  opt->add_option("--generations", o->generations, "Generations after generation 0 (the behaviour "
                                                   "as it is)")->check(AtLeast(1))->capture_default_str();
  opt->add_option("--population", o->population, "Candidates per generation (cmaes: 5 or more)")
      ->check(AtLeast(1))->capture_default_str();
  opt->add_option("--trials", o->trials, "Trials of each training scenario per candidate (the "
                                         "same seeds every generation)")
      ->check(AtLeast(1))->capture_default_str();
  opt->add_option("--jobs", o->jobs, "Parallel worker processes")->check(AtLeast(1))->capture_default_str();
  opt->add_option("--out", o->out, "Output folder")->capture_default_str();
  opt->add_flag("--resume", o->resume, "Go on with the optimisation the output folder holds");
  opt->add_option("--seed", o->seed, "The search's seed")->check(AtLeast(0))->capture_default_str();
  opt->add_option("--algorithm", o->algorithm, "cmaes or xnes (pagmo2)")->capture_default_str();
  opt->add_option("--sigma", o->sigma0, "The first step, a fraction of each range")
      ->capture_default_str();
  opt->add_option("--trial-timeout", o->trial_timeout_s, "Seconds before a trial is killed")
      ->check(Positive())->capture_default_str();
  return opt;
}

}  // namespace

void AddBatchOptions(CLI::App* c, batch::BatchOptions* bo, std::string* shard, bool full) {
  c->add_option("scenarios", bo->inputs, "Scenario files or folders")->required();
  c->add_option("--trials", bo->trials, "Trials per scenario (default: the scenario's)")
      ->check(AtLeast(1));
  if (full) {
    c->add_option("--jobs", bo->jobs, "Parallel worker processes")
        ->check(AtLeast(1))->capture_default_str();
    c->add_option("--out", bo->out, "Output folder")->capture_default_str();
    c->add_option("--shard", *shard, "Run only trials with index % N == K (K/N)");
    c->add_flag("--resume", bo->resume, "Skip trials already in the output folder");
    c->add_flag("--add", bo->add,
                "With --resume: run other scenarios or trial counts than the folder's into it as "
                "well (without it they are refused); its reports keep every trial it holds")
        ->needs("--resume");
    c->add_flag("--collect", bo->collect,
                "Run no trial: summarise the trials the output folder holds (a job array's merge "
                "step); a missing trial makes the exit code 1");
    c->add_flag("--no-report", bo->no_report,
                "Run the trials only, no results.json or trials.csv (a job array's tasks)");
  }
  c->add_option("--baseline", bo->baseline, "results.json to compare success rates with");
  c->add_option("--junit", bo->junit, "Write a JUnit XML report");
  c->add_option("--trial-timeout", bo->trial_timeout_s, "Seconds before a trial is killed")
      ->check(Positive())->capture_default_str();
  c->add_flag("--bags", bo->bags, "Write a ROS 1 bag of each trial into its folder (trial.bag)");
}

void AddSweepOptions(CLI::App* c, batch::SweepOptions* so, std::string* shard, bool full) {
  c->add_option("scenario", so->scenario, "Base scenario YAML file")->required();
  c->add_option("--vary", so->vary,
                "KEY=VALUES: a dotted key of the scenario (objects.0.mass_kg, surface) and "
                "its values, a,b,c or start:stop:step (stop included when on the grid); "
                "repeat for the cartesian product")
      ->required()
      ->allow_extra_args(false);
  c->add_option("--trials", so->trials, "Trials per variant (default: the scenario's)")
      ->check(AtLeast(1));
  c->add_option("--expect", so->expect,
                "OUTCOME[:MIN_RATE]: judge every variant against this expectation (default: "
                "none; the variants' outcomes are reported, and only a protective shutdown, a "
                "fall or a trial in error fails the sweep)");
  if (full) {
    c->add_option("--jobs", so->jobs, "Parallel worker processes")
        ->check(AtLeast(1))->capture_default_str();
    c->add_option("--out", so->out, "Output folder (variants/, trials/, results.json, "
                                    "trials.csv, sweep.json)")->capture_default_str();
    c->add_flag("--resume", so->resume, "Skip trials already in the output folder");
    c->add_option("--shard", *shard, "Run only trials with index % N == K (K/N)");
    c->add_flag("--collect", so->collect,
                "Run no trial: summarise the trials the output folder holds (a job array's merge "
                "step); a missing trial makes the exit code 1");
    c->add_flag("--no-report", so->no_report,
                "Run the trials only, no results.json, trials.csv or sweep.json (a job array's "
                "tasks)");
  }
  c->add_option("--trial-timeout", so->trial_timeout_s, "Seconds before a trial is killed")
      ->check(Positive())->capture_default_str();
}

void AddCommands(CLI::App* app, Commands* c) {
  c->run = AddRun(app, &c->run_args);
  c->batch = app->add_subcommand("batch", "Run every trial of scenarios, J at a time");
  AddBatchOptions(c->batch, &c->bo, &c->shard, true);
  c->sweep = app->add_subcommand(
      "sweep", "Run a scenario at every combination of values of some of its keys");
  AddSweepOptions(c->sweep, &c->so, &c->sweep_shard, true);
  c->slurm = AddSlurm(app, &c->slo);
  c->status = AddStatus(app, &c->status_args);
  c->merge = AddMerge(app, &c->merge_args);
  c->perceive = AddPerceive(app, &c->perceive_args);
  c->bag_info = AddBagInfo(app, &c->bag_info_args);
  c->generate = AddGenerate(app, &c->generate_args);
  c->optimize = AddOptimize(app, &c->optimize_args);
}

}  // namespace legi::cli
