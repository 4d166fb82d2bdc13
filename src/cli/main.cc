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
#include "legi/optimize/generate.h"
#include "legi/optimize/optimize.h"
#include "legi/perception/perceive.h"
#include "legi/rosbag/bag.h"
#include "legi/scenario/fields.h"
#include "options.h"

namespace {

using legi::cli::Commands;
using legi::cli::MergeArgs;
using legi::cli::PerceiveArgs;
using legi::cli::RunArgs;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

std::string SelfPath() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("legipulate") : p.string();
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
    legi::cli::AddBatchOptions(&sub, &bo, &unused, false);
  } else {
    legi::cli::AddSweepOptions(&sub, &so, &unused, false);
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
    if (bo.bags) slo.task_args.push_back("--bags");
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
    const nlohmann::json diff =
        nlohmann::json::diff((*p)["scenario"], legi::scenario::EffectiveScenario(s));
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
        long long seed, std::string out, const std::string& video, const std::string& log,
        const std::string& bag, const std::string& behaviours) {
  legi::experiment::TrialOptions o;
  if (!behaviours.empty()) {
    if (!std::filesystem::is_regular_file(behaviours)) {
      throw legi::InputError(behaviours, "--behaviours", "no such file");
    }
    o.behaviours = Absolute(behaviours);
  }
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
  o.bag = bag;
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

// the subcommand given, run; its exit code
int RunCommand(Commands& c) {
  if (*c.run) {
    const RunArgs& a = c.run_args;
    return Run(a.file, a.from, a.trial, a.seed_opt->count() > 0, a.seed, a.out, a.video, a.log,
               a.bag, a.behaviours);
  }
  if (*c.batch) {
    if (!c.shard.empty()) {
      std::tie(c.bo.shard_index, c.bo.shard_count) = legi::batch::ParseShard(c.shard);
    }
    c.bo.executable = SelfPath();
    return legi::batch::RunBatch(c.bo);
  }
  if (*c.sweep) {
    if (!c.sweep_shard.empty()) {
      std::tie(c.so.shard_index, c.so.shard_count) = legi::batch::ParseShard(c.sweep_shard);
    }
    c.so.executable = SelfPath();
    return legi::batch::RunSweep(c.so);
  }
  if (*c.merge) {
    const MergeArgs& m = c.merge_args;
    return legi::batch::Merge(m.inputs, m.out, m.baseline, m.junit);
  }
  if (*c.slurm) return Slurm(c.slo, c.slurm->remaining());
  if (*c.status) {
    nlohmann::json j = legi::batch::BatchStatus(c.status_args.dir);
    std::fputs((c.status_args.json ? j.dump(2) + "\n"
                                   : legi::batch::StatusText(c.status_args.dir, j)).c_str(),
               stdout);
    return kExitOk;
  }
  if (*c.bag_info) {
    std::fputs(legi::rosbag::SummaryText(legi::rosbag::Summarise(c.bag_info_args.file)).c_str(),
               stdout);
    return kExitOk;
  }
  if (*c.generate) {
    const auto files = legi::optimize::WriteBenchmark(c.generate_args);
    std::printf("wrote %zu scenarios under %s\n", files.size(), c.generate_args.out.c_str());
    return kExitOk;
  }
  if (*c.optimize) {
    c.optimize_args.executable = SelfPath();
    return legi::optimize::RunOptimize(c.optimize_args);
  }
  if (*c.perceive) {
    const PerceiveArgs& p = c.perceive_args;
    return Perceive(p.scenario, p.cloud, p.pose, p.workspace, p.out, p.save, p.repeat);
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"legipulate: obstacle legipulation with a simulated hexapod (MuJoCo)"};
  app.set_version_flag("--version", std::string("legipulate ") + legi::Version() +
                                        " (data: " + legi::ProjectRoot() + ")");
  app.require_subcommand(1);
  Commands commands;
  legi::cli::AddCommands(&app, &commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    return RunCommand(commands);
  } catch (const legi::InputError& e) {
    std::fprintf(stderr, "legipulate: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "legipulate: error: %s\n", e.what());
    return kExitFailed;
  }
}
