// The legipulate program as a user runs it: exit codes, messages, files, determinism.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include <fcntl.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "test_util.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

using legi::test::Legipulate;
using legi::test::Result;

std::string TempDir(const std::string& name) { return legi::test::TempDir("legi_cli", name); }

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

json Comparable(const json& j) { return legi::test::ComparableResults(j); }

TEST(Cli, HelpAndVersion) {
  Result h = Legipulate("--help");
  EXPECT_EQ(h.code, 0);
  for (const char* word : {"run", "batch", "perceive"}) EXPECT_NE(h.output.find(word), std::string::npos);
  Result v = Legipulate("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("legipulate 0."), std::string::npos) << v.output;
}

TEST(Cli, RunWritesAResultRecord) {
  std::string out = TempDir("run");
  Result r = Legipulate("run " + legi::test::Source("scenarios/paper/object2_carpet.yaml") +
                        " --trial 2 --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  json j = ReadJson(out + "/result.json");
  for (const char* key : {"scenario", "trial", "seed", "expected_outcome", "outcome", "success",
                          "detected", "leg", "key_point_m", "key_point_truth_m",
                          "key_point_error_m", "objects_start", "objects_final", "corridor",
                          "tip_rms_error_m", "tip_max_error_m", "peak_abs_effort",
                          "overload_triggered", "shutdown", "robot_fell", "perception_hz",
                          "sim_time_s", "wall_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["scenario"], "object2_carpet");
  EXPECT_EQ(j["trial"], 2);
  EXPECT_EQ(j["seed"], 3);  // scenario seed 1 + trial 2
  EXPECT_EQ(j["peak_abs_effort"].size(), 30u);
  // where the CPU went: every stage there, none negative, the parts adding up to the total
  {
    const json& cpu = j["cpu_ms"];
    double parts = 0;
    for (const char* stage : {"setup", "physics", "control", "camera_render", "camera_noise",
                              "camera_other", "perception", "recording", "other"}) {
      ASSERT_TRUE(cpu.contains(stage)) << stage;
      if (std::string(stage) != "other" && std::string(stage) != "camera_other") {
        EXPECT_GE(cpu[stage].get<double>(), 0.0) << stage;
      }
      parts += cpu[stage].get<double>();
    }
    EXPECT_NEAR(parts, cpu["total"].get<double>(), 1e-6);
    EXPECT_GT(cpu["physics"].get<double>(), 100.0) << "20 s of 1 ms steps";
    EXPECT_GT(cpu["perception"].get<double>(), 0.0);
    EXPECT_GT(cpu["control"].get<double>(), 0.0);
    // no log or video asked for
    EXPECT_EQ(cpu["recording"].get<double>(), 0.0);
    // the thread's time: at most the wall time (one thread), give or take the clocks' grain
    EXPECT_LE(cpu["total"].get<double>(), 1000 * j["wall_time_s"].get<double>() + 50);
  }
  // the monitor's view of the same: whole register counts of 4.5 mA, near the true peak
  ASSERT_EQ(j["peak_abs_reading"].size(), 30u);
  std::string hardest;
  double hardest_effort = 0;
  for (const auto& [joint, reading] : j["peak_abs_reading"].items()) {
    const double counts = reading.get<double>() / 4.5;
    EXPECT_NEAR(counts, std::round(counts), 1e-9) << joint;
    if (j["peak_abs_effort"][joint].get<double>() > hardest_effort) {
      hardest_effort = j["peak_abs_effort"][joint].get<double>();
      hardest = joint;
    }
  }
  EXPECT_NEAR(j["peak_abs_reading"][hardest].get<double>(), hardest_effort, 0.2 * hardest_effort)
      << hardest;
  // the objects by name, x and y in metres and the yaw in radians; the bare triples of an
  // earlier version are gone
  for (const char* field : {"objects_start", "objects_final"}) {
    ASSERT_EQ(j[field].size(), 1u) << field;
    const json& o = j[field][0];
    EXPECT_EQ(o["name"], "box") << field;
    for (const char* k : {"x_m", "y_m", "yaw_rad"}) EXPECT_TRUE(o[k].is_number()) << field << k;
  }
  EXPECT_FALSE(j.contains("object_start_m"));
  EXPECT_FALSE(j.contains("object_final_m"));
  EXPECT_NEAR(j["objects_start"][0]["x_m"].get<double>(), 0.36, 0.05);  // scenario: 360 mm ahead
  EXPECT_FALSE(j["robot_fell"].get<bool>());
  EXPECT_FALSE(j["shutdown"].get<bool>());
  // the one-line summary names the outcome
  EXPECT_NE(r.output.find(j["outcome"].get<std::string>()), std::string::npos) << r.output;
}

// `run` keeps batch's contract: 1 when the trial misses the scenario's expected outcome, with
// the record written all the same; without --out the record goes to results/run/NAME/K under
// the working folder, and the summary line says where.
TEST(Cli, RunExitsOneOnAMissedExpectationAndSaysWhereItWrote) {
  std::string work = TempDir("run_default");
  fs::create_directories(work);
  // a copy of Object 2 that expects the monitor to trip: the 0.39 kg box is pushed aside
  legi::test::WriteEdited(legi::test::Source("scenarios/paper/object2_carpet.yaml"),
                          work + "/expects_abort.yaml", "outcome: cleared",
                          "outcome: overload_abort");
  Result r = Legipulate("run expects_abort.yaml", "cd " + work + " &&");
  EXPECT_EQ(r.code, 1) << r.output;
  const std::string record = work + "/results/run/object2_carpet/0/result.json";
  ASSERT_TRUE(fs::exists(record)) << r.output;
  EXPECT_EQ(ReadJson(record)["outcome"], "cleared");
  EXPECT_NE(r.output.find("results/run/object2_carpet/0/result.json"), std::string::npos)
      << r.output;
  fs::remove_all(work);
}

// An unknown behaviour is bad input that lists the known ones and names the behaviours file it
// read by its full path, as a bad surface names surfaces.yaml (which checkout's models/ it read).
TEST(Cli, AnUnknownBehaviourListsTheKnownOnes) {
  std::string work = TempDir("behaviour");
  fs::create_directories(work);
  legi::test::WriteEdited(legi::test::Source("scenarios/paper/object2_carpet.yaml"),
                          work + "/typo.yaml", "behaviour: push_aside", "behaviour: push_asid");
  Result r = Legipulate("run " + work + "/typo.yaml --out " + work + "/out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(std::string("'push_asid' is not in ") + LEGI_SOURCE_DIR +
                          "/models/behaviours.yaml (did you mean push_aside?) (known: "),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("push_aside"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(work + "/out/result.json"));
  // a batch finds it before it writes anything
  Result b = Legipulate("batch " + work + "/typo.yaml --trials 1 --out " + work + "/batch");
  EXPECT_EQ(b.code, 2) << b.output;
  EXPECT_NE(b.output.find("'push_asid' is not in"), std::string::npos) << b.output;
  EXPECT_FALSE(fs::exists(work + "/batch")) << "a batch with bad input wrote its folder";
  fs::remove_all(work);
}

// Options' defaults in --help, and a count below one said in words (not the type's limits).
TEST(Cli, HelpShowsDefaultsAndCountsAreCheckedInWords) {
  Result h = Legipulate("batch --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("--jobs INT:INT>=1=1"), std::string::npos) << h.output;
  EXPECT_NE(h.output.find("--out TEXT=results/batch"), std::string::npos) << h.output;
  EXPECT_NE(Legipulate("run --help").output.find("--trial INT:INT>=0=0"), std::string::npos);
  Result z = Legipulate("batch " + legi::test::Source("scenarios/paper") + " --trials 0");
  EXPECT_EQ(z.code, 2);
  EXPECT_NE(z.output.find("'0' is not a whole number of at least 1"), std::string::npos)
      << z.output;
  EXPECT_EQ(z.output.find("2147483647"), std::string::npos) << z.output;
}

TEST(Cli, BadInputExitsTwoWithOneLineAndNoFiles) {
  std::string dir = TempDir("bad");
  fs::create_directories(dir);
  std::string bad = dir + "/bad.yaml";
  std::ofstream(bad) << "name: bad\nobjects:\n  - {name: b, shape: box, size_mm: [1, 2, 3], "
                        "mass_kg: -2, position_mm: [400, 0]}\n";
  for (const std::string& cmd : {"run " + bad + " --out " + dir + "/r",
                                 "batch " + bad + " --out " + dir + "/b"}) {
    Result r = Legipulate(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(bad), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("objects[0].mass_kg"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir + "/r"));
  EXPECT_FALSE(fs::exists(dir + "/b"));
  EXPECT_EQ(Legipulate("run /nonexistent.yaml").code, 2);
  EXPECT_EQ(Legipulate("batch " + legi::test::Source("scenarios/paper") + " --shard 3/2").code, 2);
  EXPECT_EQ(Legipulate("run").code, 2);
  EXPECT_EQ(Legipulate("frobnicate").code, 2);
}

TEST(Cli, BatchIsTheSameWithOneOrTwoJobs) {
  std::string a = TempDir("jobs1"), b = TempDir("jobs2");
  std::string scen = legi::test::Source("scenarios/paper/object2_marble.yaml") + " " +
                     legi::test::Source("scenarios/paper/object1_carpet.yaml");
  Result r1 = Legipulate("batch " + scen + " --trials 3 --jobs 1 --out " + a);
  Result r2 = Legipulate("batch " + scen + " --trials 3 --jobs 2 --out " + b);
  ASSERT_NE(r1.code, 2) << r1.output;
  EXPECT_EQ(r1.code, r2.code);
  json ja = ReadJson(a + "/results.json"), jb = ReadJson(b + "/results.json");
  EXPECT_EQ(ja["trials"].size(), 6u);
  EXPECT_EQ(Comparable(ja), Comparable(jb));
  ASSERT_TRUE(fs::exists(a + "/trials.csv"));
  {
    // the columns a user sorts and filters by, and a row's manipulating-leg peak is its record's
    std::ifstream csv(a + "/trials.csv");
    std::string header, row;
    std::getline(csv, header);
    std::getline(csv, row);
    EXPECT_NE(header.find(",attempts,first_attempt_outcome,manipulating_leg_peak_effort"),
              std::string::npos) << header;
    const json& t = ja["trials"][0];
    double peak = 0;
    for (const auto& [joint, v] : t["peak_abs_effort"].items()) {
      if (joint.rfind(t["leg"].get<std::string>() + "_", 0) == 0) peak = std::max(peak, v.get<double>());
    }
    const std::string last = row.substr(row.rfind(',') + 1);
    EXPECT_NEAR(std::stod(last), peak, 1e-3 * peak) << row;
    EXPECT_NE(row.find("," + t["first_attempt_outcome"].get<std::string>() + ","), std::string::npos)
        << row;
  }
  EXPECT_EQ(ja["version"], 1);
  for (const char* k : {"legipulate", "mujoco", "gl_renderer", "compiler", "cpu"}) {
    EXPECT_TRUE(ja["environment"].contains(k)) << k;
  }
  for (const auto& s : ja["scenarios"]) {
    for (const char* k : {"name", "file", "trials", "successes", "success_rate", "wilson95",
                          "expected_outcome", "min_success_rate", "outcomes"}) {
      EXPECT_TRUE(s.contains(k)) << k;
    }
  }
}

TEST(Cli, ShardsAndResumeAddUpToTheWholeBatch) {
  std::string whole = TempDir("whole"), parts = TempDir("parts");
  std::string scen = legi::test::Source("scenarios/paper/object2_concrete.yaml");
  Legipulate("batch " + scen + " --trials 4 --out " + whole);
  // shard 0 of 2, then shard 1 of 2 resumed into the same folder, then everything resumed
  Legipulate("batch " + scen + " --trials 4 --shard 0/2 --out " + parts);
  json s0 = ReadJson(parts + "/results.json");
  EXPECT_EQ(s0["trials"].size(), 2u);
  EXPECT_EQ(s0["trials_run"], 2);
  EXPECT_EQ(s0["trials_resumed"], 0);
  EXPECT_TRUE(s0["environment"]["gl_renderer"].is_string()) << s0["environment"];
  for (const auto& t : s0["trials"]) EXPECT_EQ(t["trial"].get<int>() % 2, 0);
  Legipulate("batch " + scen + " --trials 4 --shard 1/2 --resume --out " + parts);
  Result all = Legipulate("batch " + scen + " --trials 4 --resume --out " + parts);
  EXPECT_NE(all.code, 2) << all.output;
  const json resumed = ReadJson(parts + "/results.json");
  EXPECT_EQ(Comparable(ReadJson(whole + "/results.json")), Comparable(resumed));
  // everything was there: nothing run, the trials' own time still summed
  EXPECT_EQ(resumed["trials_resumed"], 4);
  EXPECT_EQ(resumed["trials_run"], 0);
  double sum = 0;
  for (const auto& t : resumed["trials"]) sum += t["wall_time_s"].get<double>();
  EXPECT_DOUBLE_EQ(resumed["trial_wall_time_s"].get<double>(), sum);
  EXPECT_GT(sum, 1.0);
  // shards run apart (one folder each) and merged give the same report
  std::string d0 = TempDir("shard0"), d1 = TempDir("shard1"), merged = TempDir("merged");
  Legipulate("batch " + scen + " --trials 4 --shard 0/2 --out " + d0);
  Legipulate("batch " + scen + " --trials 4 --shard 1/2 --out " + d1);
  Result m = Legipulate("merge " + d0 + " " + d1 + " --out " + merged);
  EXPECT_NE(m.code, 2) << m.output;
  EXPECT_EQ(Comparable(ReadJson(whole + "/results.json")), Comparable(ReadJson(merged + "/results.json")));
  EXPECT_EQ(Legipulate("merge " + d0 + "/nothing --out " + merged + "2").code, 2);
  EXPECT_FALSE(fs::exists(merged + "2"));
  // a finished batch is not overwritten without --resume
  Result again = Legipulate("batch " + scen + " --trials 4 --out " + whole);
  EXPECT_EQ(again.code, 2) << again.output;
}

// --resume with fewer scenarios or other trial counts than the folder holds is refused, saying
// what differs; with --add the batch runs them and its reports keep every trial the folder holds
TEST(Cli, AResumedFolderKeepsAllItsTrials) {
  const std::string out = TempDir("resume_keeps");
  const std::string a = legi::test::Source("scenarios/extra/nothing.yaml");
  const std::string b = legi::test::Source("scenarios/extra/out_of_reach.yaml");
  Result first = Legipulate("batch " + a + " " + b + " --trials 1 --jobs 2 --out " + out);
  ASSERT_NE(first.code, 2) << first.output;
  const json before = ReadJson(out + "/results.json");
  ASSERT_EQ(before["trials"].size(), 2u);
  const std::string manifest = legi::test::ReadText(out + "/batch.json");

  for (const std::string& args : {"batch " + a + " --trials 1 --resume --out " + out,
                                  "batch " + a + " " + b + " --trials 2 --resume --out " + out}) {
    Result narrowed = Legipulate(args);
    EXPECT_EQ(narrowed.code, 2) << narrowed.output;
    EXPECT_NE(narrowed.output.find(out + "/batch.json"), std::string::npos) << narrowed.output;
    EXPECT_NE(narrowed.output.find("--add"), std::string::npos) << narrowed.output;
    EXPECT_EQ(ReadJson(out + "/results.json"), before);
    EXPECT_EQ(legi::test::ReadText(out + "/batch.json"), manifest);
  }
  Result left_out = Legipulate("batch " + a + " --trials 1 --resume --out " + out);
  EXPECT_NE(left_out.output.find("not given now: " + before["scenarios"][1]["name"].get<std::string>()),
            std::string::npos) << left_out.output;

  // added: nothing runs again, and both scenarios stay in every report
  Result added = Legipulate("batch " + a + " --trials 1 --resume --add --out " + out);
  EXPECT_NE(added.code, 2) << added.output;
  const json after = ReadJson(out + "/results.json");
  EXPECT_EQ(after["trials_run"], 0);
  EXPECT_EQ(after["trials"], before["trials"]);
  EXPECT_EQ(after["scenarios"].size(), 2u);
  EXPECT_EQ(legi::test::ReadText(out + "/batch.json"), manifest);
  Result status = Legipulate("status " + out);
  EXPECT_EQ(status.code, 0) << status.output;
  EXPECT_NE(status.output.find("2/2"), std::string::npos) << status.output;
  fs::remove_all(out);
}

// A built checkout copied elsewhere reads its own models/, not those of the tree it was
// configured in: the program looks for its data above itself first
TEST(Cli, AMovedCheckoutReadsItsOwnModels) {
  const std::string copy = TempDir("moved_checkout");
  fs::create_directories(copy + "/build");
  fs::copy(legi::test::Source("models"), copy + "/models", fs::copy_options::recursive);
  fs::create_directories(copy + "/scenarios/paper");
  fs::copy_file(legi::test::Source("scenarios/paper/object1_carpet.yaml"),
                copy + "/scenarios/paper/object1_carpet.yaml");
  fs::copy_file(std::string(LEGI_BINARY_DIR) + "/legipulate", copy + "/build/legipulate");
  const std::string bin = "env -u LEGI_ROOT " + copy + "/build/legipulate";
  Result v = legi::test::Shell(bin + " --version");
  EXPECT_NE(v.output.find("(data: " + fs::canonical(copy).string() + ")"), std::string::npos)
      << v.output;
  // an edit of the copy's surfaces.yaml is the one it reads and names
  legi::test::WriteEdited(copy + "/models/surfaces.yaml", copy + "/models/surfaces.yaml",
                          "carpet:", "carpet_worn:");
  Result edited = legi::test::Shell(bin + " run " + copy + "/scenarios/paper/object1_carpet.yaml "
                                    "--out " + copy + "/out");
  EXPECT_EQ(edited.code, 2) << edited.output;
  EXPECT_NE(edited.output.find(fs::canonical(copy).string() + "/models/surfaces.yaml"),
            std::string::npos) << edited.output;
  EXPECT_NE(edited.output.find("carpet_worn"), std::string::npos) << edited.output;
  fs::remove_all(copy);
}

// result.json files the batch in `out` has written so far (one per finished trial)
int FinishedTrials(const std::string& out) {
  int n = 0;
  if (!fs::exists(out + "/trials")) return 0;
  for (const auto& e : fs::recursive_directory_iterator(out + "/trials")) {
    n += e.path().filename() == "result.json";
  }
  return n;
}

TEST(Cli, BatchKilledMidWayResumesToTheUninterruptedResult) {
  std::string whole = TempDir("kill_whole"), killed = TempDir("kill_resumed");
  std::string scen = legi::test::Source("scenarios/paper/object1_carpet.yaml");
  const int trials = 6;
  Legipulate("batch " + scen + " --trials " + std::to_string(trials) + " --jobs 2 --out " + whole);
  // the same batch in its own process group, killed with SIGKILL (workers too) once two trials
  // are done: nothing gets to clean up
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    std::string bin = std::string(LEGI_BINARY_DIR) + "/legipulate";
    std::string n = std::to_string(trials);
    int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(bin.c_str(), bin.c_str(), "batch", scen.c_str(), "--trials", n.c_str(), "--jobs", "2",
          "--out", killed.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  auto start = std::chrono::steady_clock::now();
  while (FinishedTrials(killed) < 2 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(300)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int done_before_kill = FinishedTrials(killed);
  kill(-pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the batch finished before it could be killed";
  ASSERT_GE(done_before_kill, 2);
  EXPECT_LT(FinishedTrials(killed), trials) << "killed too late to test anything";
  EXPECT_FALSE(fs::exists(killed + "/results.json"));
  // resumed: the finished trials are kept, the rest run, none twice
  Result r = Legipulate("batch " + scen + " --trials " + std::to_string(trials) +
                        " --jobs 2 --resume --out " + killed);
  EXPECT_NE(r.code, 2) << r.output;
  json j = ReadJson(killed + "/results.json");
  ASSERT_EQ(j["trials"].size(), static_cast<size_t>(trials));
  std::set<int> seen;
  for (const auto& t : j["trials"]) EXPECT_TRUE(seen.insert(t["trial"].get<int>()).second);
  EXPECT_EQ(Comparable(ReadJson(whole + "/results.json")), Comparable(j));
}

// the pids of a process's children (Linux /proc)
std::vector<pid_t> Children(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  std::vector<pid_t> out;
  pid_t c;
  while (in >> c) out.push_back(c);
  return out;
}

TEST(Cli, ACrashedOrHungTrialIsAnErrorAndTheBatchGoesOn) {
  const std::string scen = legi::test::Source("scenarios/paper/object1_carpet.yaml");
  // hung: a time limit no trial can meet
  std::string hung = TempDir("hung");
  Result h = Legipulate("batch " + scen + " --trials 2 --jobs 2 --trial-timeout 0.5 --out " + hung);
  EXPECT_EQ(h.code, 1) << h.output;
  json jh = ReadJson(hung + "/results.json");
  ASSERT_EQ(jh["trials"].size(), 2u);
  for (const auto& t : jh["trials"]) {
    EXPECT_EQ(t["outcome"], "error");
    EXPECT_NE(t["note"].get<std::string>().find("timed out"), std::string::npos) << t;
  }
  // crashed: the first trial's worker gets SIGSEGV from outside; the batch records it and
  // runs the other two
  std::string crashed = TempDir("crashed");
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::string bin = std::string(LEGI_BINARY_DIR) + "/legipulate";
    int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    // under AddressSanitizer the worker would catch the SIGSEGV itself and exit 1 with its
    // report; the batch is to see a worker killed by the signal, as in a release build
    const char* asan = getenv("ASAN_OPTIONS");
    std::string options = std::string(asan ? asan : "") + (asan && *asan ? ":" : "") +
                          "handle_segv=0";
    setenv("ASAN_OPTIONS", options.c_str(), 1);
    execl(bin.c_str(), bin.c_str(), "batch", scen.c_str(), "--trials", "3", "--jobs", "1",
          "--out", crashed.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  auto start = std::chrono::steady_clock::now();
  std::vector<pid_t> workers;
  while ((workers = Children(pid)).empty() &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(workers.size(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(workers[0], SIGSEGV);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // an error trial misses the expectation
  json jc = ReadJson(crashed + "/results.json");
  ASSERT_EQ(jc["trials"].size(), 3u);
  int errors = 0;
  for (const auto& t : jc["trials"]) {
    if (t["outcome"] == "error") {
      ++errors;
      EXPECT_EQ(t["trial"], 0);
      EXPECT_NE(t["note"].get<std::string>().find("crashed (signal 11)"), std::string::npos) << t;
    } else {
      EXPECT_EQ(t["outcome"], "cleared");
    }
  }
  EXPECT_EQ(errors, 1);
}

// a copy of models/ with one file changed: text `from` replaced by `to` (or the file cut to
// `to` when from is empty)
std::string ModelsWith(const std::string& name, const std::string& file, const std::string& from,
                       const std::string& to) {
  std::string root = TempDir("root_" + name);
  fs::create_directories(root);
  fs::copy(legi::test::Source("models"), root + "/models", fs::copy_options::recursive);
  std::string path = root + "/models/" + file;
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (from.empty()) {
    text = text.substr(0, text.size() / 3);
  } else {
    size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << file << ": " << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  std::ofstream(path, std::ios::trunc) << text;
  return root;
}

TEST(Cli, BadModelAndReferenceFilesExitTwoNamingTheFile) {
  struct Case {
    std::string name, file, from, to, says;
  };
  const std::vector<Case> cases = {
      {"surfaces", "surfaces.yaml", "object_friction: 0.7", "object_friction: -0.7",
       "surfaces.carpet.object_friction"},
      {"servos", "weaver/servos.yaml", "reading_latency_cycles: 1", "reading_latency: 1",
       "servo.reading_latency: unknown key"},
      {"behaviours", "behaviours.yaml", "push_aside:", "push_aside: [", "line"},
      {"urdf_cut", "weaver/weaver.urdf", "", "", "not a valid URDF"},
      {"mjcf_cut", "weaver/weaver.xml", "", "", "cannot read MJCF"},
      {"mjcf_joint", "weaver/weaver.xml", "name=\"AL_tibia_joint\"", "name=\"AL_knee_joint\"",
       "AL_tibia_joint"},
  };
  const std::string scen = legi::test::Source("scenarios/paper/object2_carpet.yaml");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::string root = ModelsWith(c.name, c.file, c.from, c.to);
    std::string out = root + "/out";
    Result r = Legipulate("run " + scen + " --out " + out, "LEGI_ROOT=" + root);
    const std::string& text = r.output;
    EXPECT_EQ(r.code, 2) << text;
    EXPECT_NE(text.find(root + "/models/" + c.file), std::string::npos) << text;
    EXPECT_NE(text.find(c.says), std::string::npos) << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
    EXPECT_FALSE(fs::exists(out));
  }
  // a baseline that is not one
  std::string dir = TempDir("bad_baseline");
  fs::create_directories(dir);
  std::ofstream(dir + "/not_json.json") << "{not json";
  std::ofstream(dir + "/no_list.json") << "{\"scenarios\": 3}";
  for (const std::string f : {"not_json.json", "no_list.json"}) {
    Result r = Legipulate("batch " + scen + " --trials 1 --baseline " + dir + "/" + f +
                          " --out " + dir + "/out");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(dir + "/" + f), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/out"));
  }
  // clouds that are not
  std::ofstream(dir + "/garbage.pcd") << "garbage\n";
  std::ofstream(dir + "/short.pcd") << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                       "COUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA ascii\n"
                                       "1 2 3\n4 5\n";
  for (const std::string f : {"garbage.pcd", "short.pcd"}) {
    Result r = Legipulate("perceive --cloud " + dir + "/" + f + " --out " + dir + "/p.json");
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(dir + "/" + f), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/p.json"));
  }
}

// `cmake --install` puts the program in P/bin and its data in P/share/legipulate; run from
// another folder, with no LEGI_ROOT, the installed program reads its own copy of the models
TEST(Cli, TheInstalledProgramRunsAPaperScenarioFromAnotherFolder) {
  const std::string prefix = TempDir("installed"), elsewhere = TempDir("elsewhere");
  fs::create_directories(elsewhere);
  Result install = legi::test::Shell("cmake --install " + std::string(LEGI_BINARY_DIR) +
                                     " --prefix " + prefix);
  ASSERT_EQ(install.code, 0) << install.output;
  const std::string bin = prefix + "/bin/legipulate", share = prefix + "/share/legipulate";
  ASSERT_TRUE(fs::exists(bin));
  for (const char* f : {"models/weaver/weaver.xml", "models/surfaces.yaml",
                        "scenarios/paper/object1_carpet.yaml", "docs/scenario.md",
                        "tools/plot_results.py"}) {
    EXPECT_TRUE(fs::exists(share + "/" + f)) << f;
  }
  Result run = legi::test::Shell("cd " + elsewhere + " && env -u LEGI_ROOT " + bin + " run " +
                                 share + "/scenarios/paper/object1_carpet.yaml --out out");
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(fs::exists(elsewhere + "/out/result.json")) << run.output;
  // its own copy: a surfaces file broken there is the one it names
  std::ofstream(share + "/models/surfaces.yaml") << "surfaces: [\n";
  Result broken = legi::test::Shell("cd " + elsewhere + " && env -u LEGI_ROOT " + bin + " run " +
                                    share + "/scenarios/paper/object1_carpet.yaml --out out2");
  EXPECT_EQ(broken.code, 2) << broken.output;
  EXPECT_NE(broken.output.find(fs::canonical(share).string() + "/models/surfaces.yaml"),
            std::string::npos)
      << broken.output;
}

// the shipped capture of bottles on carpet, its camera 0.47 m above the floor and pitched 35 deg
// down: placed with the camera's height above the floor as its z, the default workspace (z up to
// 0.10 m in a body frame 0.215 m above the floor) cuts the 0.21 m bottle and perceive says so;
// placed as on the robot (camera 0.255 m above the body origin, the floor 0.215 m below it) the
// bottle is whole and nothing is said. The pose and workspace used are printed either way.
TEST(Cli, PerceiveSaysItsPoseAndWorkspaceAndWarnsOfACutObject) {
  const std::string pcd = legi::test::Source("tests/data/real/milk_cartoon_all_small_clorox.pcd");
  std::string out = TempDir("perceive_cut");
  fs::create_directories(out);
  Result cut = Legipulate("perceive --cloud " + pcd + " --camera-pose \"0 0 0.47 0 35 0\" --out " +
                          out + "/cut.json");
  ASSERT_EQ(cut.code, 0) << cut.output;
  EXPECT_NE(cut.output.find("perceive: camera pose 0.000 0.000 0.470 m, roll 0.0 pitch 35.0"),
            std::string::npos) << cut.output;
  EXPECT_NE(cut.output.find("perceive: workspace x 0.200..0.650 y -0.350..0.350 z -0.300..0.100 m"),
            std::string::npos) << cut.output;
  EXPECT_NE(cut.output.find("warning: the box reaches the workspace's z_max (0.100 m)"),
            std::string::npos) << cut.output;
  json jc = ReadJson(out + "/cut.json");
  ASSERT_EQ(jc["warnings"].size(), 1u) << jc["warnings"];
  EXPECT_LT(jc["bbox"]["size_m"][2].get<double>(), 0.15) << "the crop cut the bottle";
  Result whole = Legipulate("perceive --cloud " + pcd + " --camera-pose \"0 0 0.255 0 35 0\" --out " +
                            out + "/whole.json");
  ASSERT_EQ(whole.code, 0) << whole.output;
  EXPECT_EQ(whole.output.find("warning"), std::string::npos) << whole.output;
  json jw = ReadJson(out + "/whole.json");
  EXPECT_TRUE(jw["warnings"].empty());
  EXPECT_NEAR(jw["bbox"]["size_m"][2].get<double>(), 0.21, 0.02) << "the whole bottle";
}

TEST(Cli, PerceiveOnAScenarioAndOnARecordedCloud) {
  std::string out = TempDir("perceive");
  fs::create_directories(out);
  // the scenario's first frame: the paper's box, where the simulation put it (trial 0)
  Result r = Legipulate("perceive --scenario " +
                        legi::test::Source("scenarios/paper/object2_carpet.yaml") + " --out " +
                        out + "/p.json --save-cloud " + out + "/cloud");
  ASSERT_EQ(r.code, 0) << r.output;
  json j = ReadJson(out + "/p.json");
  EXPECT_TRUE(j["detected"].get<bool>());
  for (const char* k : {"bbox", "key_points_m", "stage_ms", "points"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["key_points_m"].size(), 5u);
  ASSERT_EQ(j["key_points"].size(), 5u);
  EXPECT_EQ(j["key_points"][0]["point"], 1);
  EXPECT_EQ(j["key_points"][0]["name"], "front_top_centre");
  EXPECT_EQ(j["key_points"][4]["name"], "left_back_centre");
  EXPECT_EQ(j["key_points"][2]["position_m"], j["key_points_m"][2]);
  EXPECT_EQ(j["bbox"]["size_named_m"]["x"], j["bbox"]["size_m"][0]);
  EXPECT_EQ(j["bbox"]["size_named_m"]["y"], j["bbox"]["size_m"][1]);
  EXPECT_EQ(j["bbox"]["size_named_m"]["z"], j["bbox"]["size_m"][2]);
  EXPECT_NEAR(j["bbox"]["center_m"][0].get<double>(), 0.36, 0.02);
  EXPECT_NEAR(j["bbox"]["center_m"][1].get<double>(), -0.03, 0.02);
  EXPECT_TRUE(fs::exists(out + "/cloud/input.pcd"));
  // the saved cloud goes back in through --cloud with the robot's camera pose
  Result c = Legipulate("perceive --cloud " + out + "/cloud/input.pcd --camera-pose \"0.19 0 0.2 0 60 0\"");
  ASSERT_EQ(c.code, 0) << c.output;
  size_t brace = c.output.find('{');
  ASSERT_NE(brace, std::string::npos) << c.output;
  json k = json::parse(c.output.substr(brace));
  EXPECT_TRUE(k["detected"].get<bool>());
  EXPECT_NEAR(k["bbox"]["center_m"][0].get<double>(), j["bbox"]["center_m"][0].get<double>(), 0.01);
  // bad input: exit 2, nothing written
  EXPECT_EQ(Legipulate("perceive --cloud /nonexistent.pcd --out " + out + "/x.json").code, 2);
  EXPECT_EQ(Legipulate("perceive --cloud " + out + "/cloud/input.pcd --camera-pose \"1 2\" --out " +
                       out + "/y.json").code, 2);
  EXPECT_FALSE(fs::exists(out + "/x.json"));
  EXPECT_FALSE(fs::exists(out + "/y.json"));
  EXPECT_EQ(Legipulate("perceive").code, 2);
}

TEST(Cli, BaselineRegressionIsAnExactTestOnTheCounts) {
  std::string dir = TempDir("baseline");
  fs::create_directories(dir);
  // a scenario whose expectation cannot be met: nothing in front, "cleared" expected
  std::string scen = dir + "/empty.yaml";
  std::ofstream(scen) << "name: empty\nobjects: []\nexpect: {outcome: cleared, min_success_rate: 0}\n";
  auto baseline = [&](int successes, int trials, const std::string& name) {
    std::string path = dir + "/baseline_" + name + ".json";
    std::ofstream(path) << json{{"version", 1},
                                {"scenarios",
                                 {{{"name", "empty"}, {"successes", successes}, {"trials", trials}}}}}
                               .dump();
    return path;
  };
  // 0 of 2 against 20 of 20: P(K <= 0 | 2, 0.97) = 0.0009, a regression
  Result high = Legipulate("batch " + scen + " --trials 2 --out " + dir + "/a --baseline " +
                           baseline(20, 20, "high"));
  EXPECT_EQ(high.code, 1) << high.output;
  json a = ReadJson(dir + "/a/results.json");
  EXPECT_NE(a["scenarios"][0].value("failure", "").find("baseline"), std::string::npos);
  EXPECT_NEAR(a["scenarios"][0]["baseline_test"]["p_value"].get<double>(), 0.03 * 0.03, 1e-12);
  // the same result against a baseline of 4 of 20: P(K <= 0 | 2, 0.2) = 0.64, no regression
  // (exit 0, since the scenario asks for a success rate of 0 only)
  Result low = Legipulate("batch " + scen + " --trials 2 --out " + dir + "/b --baseline " +
                          baseline(4, 20, "low"));
  EXPECT_EQ(low.code, 0) << low.output;
  // a baseline that is not JSON, or without its counts: bad input, naming the key
  std::ofstream(dir + "/bad.json") << "not json";
  EXPECT_EQ(Legipulate("batch " + scen + " --trials 1 --out " + dir + "/c --baseline " + dir +
                       "/bad.json").code, 2);
  EXPECT_FALSE(fs::exists(dir + "/c"));
  std::ofstream(dir + "/nocount.json") << R"({"scenarios": [{"name": "empty", "trials": 20}]})";
  Result nocount = Legipulate("batch " + scen + " --trials 1 --out " + dir + "/d --baseline " +
                              dir + "/nocount.json");
  EXPECT_EQ(nocount.code, 2);
  EXPECT_NE(nocount.output.find("scenarios[0].successes"), std::string::npos) << nocount.output;
  EXPECT_FALSE(fs::exists(dir + "/d"));
}

TEST(Cli, JunitReportHasACasePerScenario) {
  std::string out = TempDir("junit");
  Legipulate("batch " + legi::test::Source("scenarios/paper/object2_marble.yaml") +
             " --trials 1 --out " + out + " --junit " + out + "/junit.xml");
  std::ifstream in(out + "/junit.xml");
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find("<testsuite"), std::string::npos);
  EXPECT_NE(xml.find("name=\"object2_marble\""), std::string::npos);
}

}  // namespace

namespace {

// a record says where it came from, and run --from runs its trial again: the same record, the
// clock aside; a model file changed since is refused
TEST(Cli, RunFromARecordReproducesItAndRefusesChangedModels) {
  const std::string dir = TempDir("from");
  Result a = Legipulate("run " + legi::test::Source("scenarios/paper/object2_marble.yaml") +
                        " --trial 1 --out " + dir + "/a");
  ASSERT_EQ(a.code, 0) << a.output;
  json ra = ReadJson(dir + "/a/result.json");
  const json& p = ra["provenance"];
  EXPECT_EQ(p["git_commit"].get<std::string>().size() == 40 || p["git_commit"] == "unknown", true)
      << p["git_commit"];
  for (const char* role : {"mjcf", "urdf", "servos", "surfaces", "behaviours"}) {
    EXPECT_EQ(p["models"][role]["sha256"].get<std::string>().size(), 64u) << role;
  }
  EXPECT_EQ(p["scenario_sha256"].get<std::string>().size(), 64u);

  Result b = Legipulate("run --from " + dir + "/a/result.json --out " + dir + "/b");
  ASSERT_EQ(b.code, 0) << b.output;
  json rb = ReadJson(dir + "/b/result.json");
  for (const char* clock : {"wall_time_s", "perception_hz", "cpu_ms"}) {
    ra.erase(clock);
    rb.erase(clock);
  }
  EXPECT_EQ(ra, rb) << "the same trial again";

  // the record made with another surfaces file: refused, naming the record and the key
  json changed = ReadJson(dir + "/a/result.json");
  changed["provenance"]["models"]["surfaces"]["sha256"] = std::string(64, '0');
  std::ofstream(dir + "/changed.json") << changed.dump();
  Result c = Legipulate("run --from " + dir + "/changed.json --out " + dir + "/c");
  EXPECT_EQ(c.code, 2) << c.output;
  EXPECT_NE(c.output.find("provenance.models.surfaces.sha256"), std::string::npos) << c.output;
  EXPECT_FALSE(fs::exists(dir + "/c"));
  // a record whose effective scenario this build would not read from its text (a default
  // changed since): refused, naming the key
  json other = ReadJson(dir + "/a/result.json");
  EXPECT_EQ(other["provenance"]["scenario"]["perception"]["voxel_grid"]["leaf_m"], 0.01);
  other["provenance"]["scenario"]["perception"]["voxel_grid"]["leaf_m"] = 0.02;
  std::ofstream(dir + "/other.json") << other.dump();
  Result e = Legipulate("run --from " + dir + "/other.json --out " + dir + "/e");
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("provenance.scenario.perception.voxel_grid.leaf_m"), std::string::npos)
      << e.output;
  EXPECT_FALSE(fs::exists(dir + "/e"));
  // a record without provenance, and --from with a scenario: bad input
  changed.erase("provenance");
  std::ofstream(dir + "/old.json") << changed.dump();
  EXPECT_EQ(Legipulate("run --from " + dir + "/old.json --out " + dir + "/d").code, 2);
  EXPECT_EQ(Legipulate("run --from " + dir + "/a/result.json " +
                       legi::test::Source("scenarios/paper/object2_marble.yaml")).code, 2);
  EXPECT_FALSE(fs::exists(dir + "/d"));
}

}  // namespace
