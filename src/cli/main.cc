// legipulate: the command line (thin; everything it does is in the libraries).
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "legi/batch/batch.h"
#include "legi/batch/slurm.h"
#include "legi/batch/status.h"
#include "legi/batch/sweep.h"
#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/common/provenance.h"
#include "legi/experiment/perceive.h"
#include "legi/experiment/trial.h"
#include "legi/perception/perceive.h"
#include "legi/scenario/fields.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

std::string SelfPath() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("legipulate") : p.string();
}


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

// batch's options; `full`: also those a Slurm job sets itself (--jobs, --out, --shard,
// --resume, --collect)
void AddBatchOptions(CLI::App* c, legi::batch::BatchOptions* bo, std::string* shard, bool full) {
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
}

void AddSweepOptions(CLI::App* c, legi::batch::SweepOptions* so, std::string* shard, bool full) {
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

std::string Absolute(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

// `legipulate slurm`: the batch's or sweep's arguments parsed and checked as the command itself
// would (a bad scenario or option: exit 2, nothing written), then the job written
int Slurm(legi::batch::SlurmOptions slo, std::vector<std::string> extras) {
  for (const std::string& a : extras) {
    for (const char* own : {"--jobs", "--out", "--shard", "--resume", "--collect", "--no-report"}) {
      if (a == own || a.rfind(std::string(own) + "=", 0) == 0) {
        throw legi::InputError(own, "", std::string("set by the job itself (") +
                                            (a.rfind("--jobs", 0) == 0 ? "--cpus-per-task"
                                                                       : "--out, --shard i/K") +
                                            "); give it to slurm, not to " + slo.command);
      }
    }
  }
  CLI::App sub{"legipulate " + slo.command};
  legi::batch::BatchOptions bo;
  legi::batch::SweepOptions so;
  std::string unused;
  if (slo.command == "batch") {
    AddBatchOptions(&sub, &bo, &unused, false);
  } else {
    AddSweepOptions(&sub, &so, &unused, false);
  }
  std::reverse(extras.begin(), extras.end());  // CLI11 takes the arguments last first
  try {
    sub.parse(extras);
  } catch (const CLI::ParseError& e) {
    throw legi::InputError("slurm " + slo.command, "", e.what());
  }
  slo.out = Absolute(slo.out);
  slo.executable = SelfPath();
  auto with = [](std::vector<std::string>* args, const char* option, const std::string& value) {
    args->push_back(option);
    args->push_back(value);
  };
  // an option of both batch and sweep, passed on as given
  auto passed_on = [&](const char* option) {
    if (sub.get_option(option)->count()) {
      with(&slo.task_args, option, sub.get_option(option)->as<std::string>());
    }
  };
  if (slo.command == "batch") {
    for (auto& in : bo.inputs) slo.task_args.push_back(Absolute(in));
    passed_on("--trials");
    passed_on("--trial-timeout");
    slo.merge_args = slo.task_args;
    if (!bo.baseline.empty()) with(&slo.merge_args, "--baseline", Absolute(bo.baseline));
    if (!bo.junit.empty()) with(&slo.merge_args, "--junit", Absolute(bo.junit));
    bo.out = slo.out;
    bo.resume = true;
    bo.validate_only = true;
    bo.prepare = true;  // batch.json now, for `status` before the first task
    bo.executable = slo.executable;
    legi::batch::RunBatch(bo);
  } else {
    slo.task_args.push_back(Absolute(so.scenario));
    for (const auto& v : so.vary) with(&slo.task_args, "--vary", v);
    passed_on("--trials");
    passed_on("--trial-timeout");
    passed_on("--expect");
    slo.merge_args = slo.task_args;
    so.out = slo.out;
    so.resume = true;
    so.validate_only = true;
    so.prepare = true;
    so.executable = slo.executable;
    legi::batch::RunSweep(so);
  }
  return legi::batch::RunSlurm(slo);
}

// `run --from RECORD`: the scenario, trial and seed of a result.json's own provenance, refused
// when a model file the record was made with has changed since
legi::scenario::Scenario FromRecord(const std::string& record, legi::experiment::TrialOptions* o) {
  std::ifstream in(record);
  if (!in) throw legi::InputError(record, "", "no such file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw legi::InputError(record, "", std::string("not JSON: ") + e.what());
  }
  const nlohmann::json* p = j.is_object() && j.contains("provenance") ? &j["provenance"] : nullptr;
  if (!p || !p->is_object() || !p->contains("scenario_text") || !(*p)["scenario_text"].is_string() ||
      !p->contains("models") || !(*p)["models"].is_object()) {
    throw legi::InputError(record, "provenance", "missing: the record is older than provenance");
  }
  for (const char* key : {"trial", "seed"}) {
    if (!j.contains(key) || !j[key].is_number_unsigned()) {
      throw legi::InputError(record, key, "missing or not a count");
    }
  }
  o->trial = j["trial"].get<int>();
  o->seed_given = true;
  o->seed = j["seed"].get<uint64_t>();
  for (const auto& [role, path] : legi::experiment::TrialModelFiles(*o)) {
    const nlohmann::json& m = (*p)["models"];
    const std::string key = "provenance.models." + role + ".sha256";
    if (!m.contains(role) || !m[role].contains("sha256") || !m[role]["sha256"].is_string()) {
      throw legi::InputError(record, key, "missing");
    }
    const std::string now = legi::Sha256OfFile(path);
    if (m[role]["sha256"].get<std::string>() != now) {
      throw legi::InputError(record, key,
                             "the record was made with another " + path + " (" +
                                 m[role]["sha256"].get<std::string>().substr(0, 12) + "..., now " +
                                 now.substr(0, 12) + "...): it would not run the same trial");
    }
  }
  const std::string file = p->value("scenario_file", record);
  legi::scenario::Scenario s =
      legi::scenario::ParseScenario((*p)["scenario_text"].get<std::string>(), file);
  // the same text, read by a build whose defaults differ, is another scenario
  if (p->contains("scenario")) {
    const nlohmann::json diff = nlohmann::json::diff((*p)["scenario"], legi::scenario::EffectiveScenario(s));
    if (!diff.empty()) {
      const std::string at = diff[0].value("path", "");
      const nlohmann::json::json_pointer ptr(at);
      const nlohmann::json& then = (*p)["scenario"];
      const std::string was = then.contains(ptr) ? then[ptr].dump() : "absent";
      const std::string now = diff[0].contains("value") ? diff[0]["value"].dump() : "absent";
      std::string key = at.substr(1);
      std::replace(key.begin(), key.end(), '/', '.');
      throw legi::InputError(record, "provenance.scenario." + key,
                             "this build reads the scenario otherwise (" + was + " then, " + now +
                                 " now): it would not run the same trial");
    }
  }
  return s;
}

int Run(const std::string& file, const std::string& from, int trial, bool seed_given,
        long long seed, std::string out, const std::string& video, const std::string& log) {
  legi::experiment::TrialOptions o;
  legi::scenario::Scenario s;
  if (!from.empty()) {
    s = FromRecord(from, &o);
  } else {
    if (file.empty()) throw legi::InputError("run", "scenario", "give a scenario file or --from");
    s = legi::scenario::LoadScenario(file);
    o.trial = trial;
    o.seed_given = seed_given;
    o.seed = static_cast<uint64_t>(seed);
  }
  o.log_dir = log;
  o.video = video;
  // without --out the record goes to results/run/<scenario>/<trial>, and the line says where
  if (out.empty()) out = "results/run/" + s.name + "/" + std::to_string(o.trial);
  legi::experiment::TrialRecord r = legi::experiment::RunTrial(s, o);
  nlohmann::json j = r.ToJson();
  std::filesystem::create_directories(out);
  legi::batch::WriteFileAtomic(out + "/result.json", j.dump(2) + "\n");
  std::printf("%s trial %d seed %llu: %s (expected %s)%s%s; wrote %s/result.json\n",
              r.scenario.c_str(), r.trial, static_cast<unsigned long long>(r.seed),
              legi::scenario::OutcomeName(r.outcome), legi::scenario::OutcomeName(r.expected_outcome),
              r.note.empty() ? "" : " - ",
              r.note.c_str(), out.c_str());
  // as batch: 1 when the trial missed the scenario's expected outcome
  return r.success ? kExitOk : kExitFailed;
}

// `legipulate perceive`: the pipeline on a scenario's first frame or on a recorded cloud
int Perceive(const std::string& p_scenario, const std::string& p_cloud, const std::string& p_pose,
             const std::string& p_workspace, const std::string& p_out, const std::string& p_save,
             int p_repeat) {
  if (p_scenario.empty() && p_cloud.empty()) {
    throw legi::InputError("perceive", "", "give --scenario or --cloud");
  }
  legi::perception::Detection d;
  if (!p_cloud.empty()) {
    // what the cloud was placed and cropped with, said beside the result
    legi::perception::PcdPlacement used;
    d = legi::perception::PerceivePcd(p_cloud, p_pose, p_workspace, {}, p_save, &used, p_repeat);
    const legi::perception::CameraPose& pose = used.camera_pose;
    const legi::perception::Workspace& w = used.workspace;
    std::fprintf(stderr,
                 "perceive: camera pose %.3f %.3f %.3f m, roll %.1f pitch %.1f yaw %.1f deg "
                 "(the camera's body frame, x forward y left z up, in the robot's body "
                 "frame)%s\n"
                 "perceive: workspace x %.3f..%.3f y %.3f..%.3f z %.3f..%.3f m (body "
                 "frame)%s\n",
                 pose.x_m, pose.y_m, pose.z_m, pose.roll_rad * 180 / M_PI,
                 pose.pitch_rad * 180 / M_PI, pose.yaw_rad * 180 / M_PI,
                 p_pose.empty() ? " [Weaver's D435 mount]" : "", w.x_min_m, w.x_max_m,
                 w.y_min_m, w.y_max_m, w.z_min_m, w.z_max_m,
                 p_workspace.empty() ? " [the default]" : "");
  } else {
    if (!p_pose.empty()) {
      throw legi::InputError("--camera-pose", "", "only with --cloud (a scenario has its camera)");
    }
    d = legi::experiment::PerceiveScenario(legi::scenario::LoadScenario(p_scenario),
                                           p_workspace, p_save, p_repeat);
  }
  for (const std::string& w : d.warnings) std::fprintf(stderr, "perceive: warning: %s\n", w.c_str());
  std::string text = d.ToJson().dump(2) + "\n";
  if (p_out.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    legi::batch::WriteFileAtomic(p_out, text);
    std::printf("%s\n", d.detected ? "detected" : ("not detected: " + d.failure).c_str());
  }
  return kExitOk;
}

// `legipulate slurm`'s own options; the batch's or sweep's come after them (Slurm())
CLI::App* AddSlurm(CLI::App* app, legi::batch::SlurmOptions* slo) {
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"legipulate: obstacle legipulation with a simulated hexapod (MuJoCo)"};
  app.set_version_flag("--version", std::string("legipulate ") + legi::Version() +
                                        " (data: " + legi::ProjectRoot() + ")");
  app.require_subcommand(1);

  // run
  CLI::App* run = app.add_subcommand("run", "Run one trial of a scenario; writes DIR/result.json");
  std::string run_file, run_out, run_video, run_log;
  int run_trial = 0;
  long long run_seed = 0;
  std::string run_from;
  CLI::Option* scenario_opt = run->add_option("scenario", run_file, "Scenario YAML file");
  CLI::Option* trial_opt = run->add_option("--trial", run_trial, "Trial index K (seed = scenario seed + K)")
      ->check(AtLeast(0))->capture_default_str();
  CLI::Option* seed_opt = run->add_option("--seed", run_seed, "Seed (overrides seed + K)")
                              ->check(AtLeast(0));
  run->add_option("--from", run_from,
                  "Run again the trial a result.json records (its scenario text, trial and seed); "
                  "refused when a model file has changed since")
      ->excludes(scenario_opt)->excludes(trial_opt)->excludes(seed_opt);
  run->add_option("--out", run_out,
                  "Output folder for result.json (default: results/run/SCENARIO/K)");
  run->add_option("--video", run_video, "Write an H.264 MP4 of the run");
  run->add_option("--log", run_log, "Write DIR/timeseries.csv (one row per control cycle)");

  // batch
  CLI::App* batch = app.add_subcommand("batch", "Run every trial of scenarios, J at a time");
  legi::batch::BatchOptions bo;
  std::string shard;
  AddBatchOptions(batch, &bo, &shard, true);

  // sweep
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run a scenario at every combination of values of some of its keys");
  legi::batch::SweepOptions so;
  std::string sweep_shard;
  AddSweepOptions(sweep, &so, &sweep_shard, true);

  // slurm
  legi::batch::SlurmOptions slo;
  CLI::App* slurm = AddSlurm(&app, &slo);

  // status
  CLI::App* status = app.add_subcommand(
      "status", "How far a batch, sweep or job array is (readable while it runs)");
  std::string st_dir;
  bool st_json = false;
  status->add_option("folder", st_dir, "The batch's or sweep's --out folder")->required();
  status->add_flag("--json", st_json, "Print it as JSON");

  // merge
  CLI::App* merge = app.add_subcommand("merge", "Merge batch folders (shards) into one report");
  std::vector<std::string> m_inputs;
  std::string m_out, m_baseline, m_junit;
  merge->add_option("folders", m_inputs, "Batch output folders")->required();
  merge->add_option("--out", m_out, "Output folder for results.json and trials.csv")->required();
  merge->add_option("--baseline", m_baseline, "results.json to compare success rates with");
  merge->add_option("--junit", m_junit, "Write a JUnit XML report");

  // perceive
  CLI::App* perceive = app.add_subcommand("perceive", "Run the perception pipeline alone");
  std::string p_scenario, p_cloud, p_pose, p_workspace, p_out, p_save;
  int p_repeat = 1;
  auto* p_s = perceive->add_option("--scenario", p_scenario, "Scenario YAML (first depth frame)");
  auto* p_c = perceive->add_option("--cloud", p_cloud, "Recorded .pcd (camera optical frame)");
  p_s->excludes(p_c);
  perceive->add_option("--camera-pose", p_pose, "\"x y z roll pitch yaw\" (m, deg), body frame");
  perceive->add_option("--workspace", p_workspace, "\"xmin xmax ymin ymax zmin zmax\" (m)");
  perceive->add_option("--out", p_out, "Output JSON file");
  perceive->add_option("--save-cloud", p_save, "Write the input cloud as DIR/input.pcd");
  perceive->add_option("--repeat", p_repeat,
                       "Run the pipeline N times on the same input; the JSON is the first run's, "
                       "with the median stage times of the other N - 1 in `warm` (a frame's cost "
                       "when perception runs on every frame)")
      ->check(AtLeast(1))->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (*run) {
      return Run(run_file, run_from, run_trial, seed_opt->count() > 0, run_seed, run_out,
                 run_video, run_log);
    }
    if (*batch) {
      if (!shard.empty()) std::tie(bo.shard_index, bo.shard_count) = legi::batch::ParseShard(shard);
      bo.executable = SelfPath();
      return legi::batch::RunBatch(bo);
    }
    if (*sweep) {
      if (!sweep_shard.empty()) {
        std::tie(so.shard_index, so.shard_count) = legi::batch::ParseShard(sweep_shard);
      }
      so.executable = SelfPath();
      return legi::batch::RunSweep(so);
    }
    if (*merge) return legi::batch::Merge(m_inputs, m_out, m_baseline, m_junit);
    if (*slurm) return Slurm(slo, slurm->remaining());
    if (*status) {
      nlohmann::json j = legi::batch::BatchStatus(st_dir);
      std::fputs((st_json ? j.dump(2) + "\n" : legi::batch::StatusText(st_dir, j)).c_str(), stdout);
      return kExitOk;
    }
    if (*perceive) {
      return Perceive(p_scenario, p_cloud, p_pose, p_workspace, p_out, p_save, p_repeat);
    }
  } catch (const legi::InputError& e) {
    std::fprintf(stderr, "legipulate: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "legipulate: error: %s\n", e.what());
    return kExitFailed;
  }
  return kExitOk;
}
