#include "legi/batch/slurm.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>

#include "legi/batch/batch.h"
#include "legi/common/error.h"

namespace legi::batch {
namespace fs = std::filesystem;

namespace {

// one word for bash, whatever it holds
std::string Quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./=:,+@%") == std::string::npos) {
    return s;
  }
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string Words(const std::vector<std::string>& words) {
  std::string o;
  for (const auto& w : words) o += " " + Quoted(w);
  return o;
}

std::string Header(const SlurmOptions& o, const std::string& name, const std::string& log) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "#SBATCH --job-name=" << Quoted(name) << "\n"
    << "#SBATCH --output=" << Quoted(log) << "\n"
    << "#SBATCH --open-mode=append\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << Quoted(o.partition) << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  return s.str();
}

// the user's own sbatch options, after the job's (a later line overrides an earlier one)
std::string UserLines(const SlurmOptions& o) {
  std::string s;
  for (const auto& a : o.sbatch_args) s += "#SBATCH " + a + "\n";
  return s;
}

std::string ArrayScript(const SlurmOptions& o) {
  std::ostringstream s;
  s << Header(o, "legipulate-" + o.command, o.out + "/slurm/task-%A_%a.out")
    << "#SBATCH --array=0-" << o.tasks - 1 << "\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n"
    << "#SBATCH --requeue\n"
    << UserLines(o)
    << "# Written by `legipulate slurm`. Task i of " << o.tasks << " runs the shard i/" << o.tasks
    << " of the " << o.command << ",\n"
    << "# resumed into the shared folder: a task requeued or run again skips the trials already\n"
    << "# published there and takes over those its killed run held. One trial process per CPU;\n"
    << "# no report of its own (the merge job writes the folder's).\n"
    << Quoted(o.executable) << " " << o.command << Words(o.task_args) << " --out "
    << Quoted(o.out) << " --shard \"${SLURM_ARRAY_TASK_ID}/" << o.tasks << "\""
    << " --resume --no-report --jobs \"${SLURM_CPUS_PER_TASK:-1}\"\n"
    << "rc=$?\n"
    << "# 1: this shard's trials miss an expectation, which only the merged report can judge\n"
    << "[ \"$rc\" -le 1 ] || exit \"$rc\"\n";
  return s.str();
}

std::string MergeScript(const SlurmOptions& o) {
  std::ostringstream s;
  s << Header(o, "legipulate-merge", o.out + "/slurm/merge-%j.out")
    << "#SBATCH --cpus-per-task=1\n"
    << UserLines(o)
    << "# Written by `legipulate slurm`; runs after every task of the array has ended\n"
    << "# (afterany). Runs no trial: summarises the shared folder as the " << o.command << "\n"
    << "# unsharded would (results.json, trials.csv" << (o.command == "sweep" ? ", sweep.json" : "")
    << "), and exits 1 on a missed expectation\n"
    << "# or a trial that no task published.\n"
    << "exec " << Quoted(o.executable) << " " << o.command << Words(o.merge_args) << " --out "
    << Quoted(o.out) << " --resume --collect\n";
  return s.str();
}

void WriteScript(const std::string& path, const std::string& text) {
  WriteFileAtomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

// sbatch --parsable's job id ("123" or "123;cluster"); "" with the message on stderr on failure
std::string Submit(const SlurmOptions& o, const std::vector<std::string>& args) {
  // stdout only: sbatch's warnings and a site's submit filter speak on stderr, which passes
  std::string cmd = Quoted(o.sbatch) + " --parsable" + Words(args);
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return "";
  std::string out;
  char buf[512];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  out = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);  // last line
  const std::string id = out.substr(0, out.find(';'));
  if (status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    std::fprintf(stderr, "legipulate: %s failed: %s\n", cmd.c_str(), out.c_str());
    return "";
  }
  return id;
}

}  // namespace

void CheckSlurmTime(const std::string& text) {
  static const std::regex kTime(R"((\d+-)?\d{1,2}:[0-5]\d:[0-5]\d)");
  if (!std::regex_match(text, kTime)) {
    throw InputError("--time", "", "expected HH:MM:SS or D-HH:MM:SS, got '" + text + "'");
  }
}

int RunSlurm(const SlurmOptions& o) {
  if (o.command != "batch" && o.command != "sweep") {
    throw InputError("slurm", "", "expected batch or sweep, got '" + o.command + "'");
  }
  if (o.tasks < 1) throw InputError("--tasks", "", "must be at least 1");
  if (o.cpus_per_task < 1) throw InputError("--cpus-per-task", "", "must be at least 1");
  if (!o.time.empty()) CheckSlurmTime(o.time);
  for (const auto& a : o.sbatch_args) {
    if (a.size() < 2 || a[0] != '-' || a.find('\n') != std::string::npos) {
      throw InputError("--sbatch-arg", "", "expected an sbatch option such as --qos=low, got '" +
                                               a + "' (give it as --sbatch-arg=--qos=low)");
    }
    for (const char* own : {"--array", "-a", "--output", "-o", "--error", "-e", "--dependency",
                            "-d", "--open-mode", "--cpus-per-task", "-c"}) {
      const std::string name = a.substr(0, a.find('='));
      if (name == own || (own[1] != '-' && a.rfind(own, 0) == 0 && name.size() > 1 &&
                          name[1] != '-')) {
        throw InputError("--sbatch-arg", "", "'" + a + "': the job sets " + own +
                                                 " itself (--tasks, --cpus-per-task, --out)");
      }
    }
  }
  if (o.out.find('%') != std::string::npos) {
    throw InputError("--out", "", "'" + o.out + "': a % would be read by Slurm as a pattern in "
                                                "the log files' names");
  }
  const std::string array = o.out + "/slurm/array.sh", merge = o.out + "/slurm/merge.sh";
  WriteScript(array, ArrayScript(o));
  WriteScript(merge, MergeScript(o));
  std::printf("wrote %s (%d tasks, %d CPU%s each) and %s\n", array.c_str(), o.tasks,
              o.cpus_per_task, o.cpus_per_task == 1 ? "" : "s", merge.c_str());
  if (!o.submit) {
    std::printf("submit with:\n  array=$(%s --parsable %s)\n  %s --dependency=afterany:${array%%%%;*} "
                "%s\n",
                o.sbatch.c_str(), Quoted(array).c_str(), o.sbatch.c_str(), Quoted(merge).c_str());
    std::printf("watch with: %s status %s\n", Quoted(o.executable).c_str(), Quoted(o.out).c_str());
    return 0;
  }
  const std::string array_id = Submit(o, {array});
  if (array_id.empty()) return 1;
  const std::string merge_id = Submit(o, {"--dependency=afterany:" + array_id, merge});
  if (merge_id.empty()) {
    std::fprintf(stderr, "legipulate: the array job %s is submitted; submit the merge with: %s "
                         "--dependency=afterany:%s %s\n",
                 array_id.c_str(), o.sbatch.c_str(), array_id.c_str(), Quoted(merge).c_str());
    return 1;
  }
  std::printf("submitted array job %s (tasks 0-%d) and merge job %s (after the array)\n",
              array_id.c_str(), o.tasks - 1, merge_id.c_str());
  std::printf("watch with: %s status %s\n", Quoted(o.executable).c_str(), Quoted(o.out).c_str());
  return 0;
}

}  // namespace legi::batch
