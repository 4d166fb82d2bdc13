// One results folder, many writers: the trials of a batch written by several processes at once
// (the tasks of a Slurm job array on several nodes over a shared filesystem, a task started twice
// by mistake, a task requeued after it was killed), none lost, none written twice, none
// half-written, whatever is killed when.
//
// A trial k of scenario S lives in DIR/trials/S/:
//   k/                    the published trial: its result.json and log.txt, complete. It appears
//                         at once, by rename(2) of the folder it was run in, so a reader sees the
//                         whole trial or none of it. A rename onto an existing folder fails, so
//                         the first copy published stays and a second one is thrown away (the
//                         same trial on the same seed: the same record).
//   .k.claim.G            who runs it (host, boot, pid namespace, pid, the pid's start time,
//                         the Slurm task), made with O_CREAT|O_EXCL, so that of two processes
//                         only one gets it, and touched every 5 s while the trial runs. G
//                         counts the claims made: a claim whose holder is gone (on this host,
//                         boot and pid namespace: its pid no longer runs with that start time,
//                         or is a zombie; a stopped one, and one elsewhere: not touched for
//                         stale_after_s) is taken over by creating G+1, O_EXCL again, so that
//                         one taker wins. A holder that gives the trial up (SIGTERM:
//                         preemption, scancel, requeue) marks its claim released, which any
//                         taker takes over at once; the claims are removed once the trial is
//                         published.
//   .k.run.HOST.PID/      the folder the trial runs in (the worker's --out); what a killed
//                         holder leaves there is removed by the one that takes its claim over.
// The dot names keep all but published trials out of every reader's way (resume, merge,
// status). O_EXCL and rename are atomic on local filesystems and on NFSv3 and later.
//
// A holder judged gone while it is in fact alive but silent for stale_after_s (stopped, a node
// paused that long) finds at its publish that its claim was taken over, and drops its copy: the
// trial then runs twice but is published once, by the taker. Left open: the publish and the look
// at the claim before it are two steps, so a take-over between them (a pause of exactly that
// moment) publishes the silent holder's copy; and a silent holder's timeout counts the time it
// was stopped.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace legi::batch {

// This process as a claim names it.
struct Holder {
  std::string host;     // gethostname(2)
  std::string boot_id;  // /proc/sys/kernel/random/boot_id: a pid means nothing after a reboot
  std::string pid_ns;   // /proc/self/ns/pid: nor in another container
  long pid = 0;
  unsigned long long start_ticks = 0;  // the pid's start time (/proc/PID/stat), against pid reuse
  std::string task;     // SLURM_JOB_ID, and the array task when there is one; "" outside Slurm
  nlohmann::json ToJson() const;
};
const Holder& Me();

// The trial record in a trial folder; false when there is none or it is not a record.
bool ReadRecord(const std::string& path, nlohmann::json* out);

class TrialSlot {
 public:
  // `scenario_dir`: DIR/trials/<scenario>
  TrialSlot(std::string scenario_dir, int trial, double stale_after_s = 120);

  const std::string& Final() const { return final_; }  // DIR/trials/<scenario>/<k>
  const std::string& Staging() const { return staging_; }  // where this process runs it
  // true, with the record, when the trial is published
  bool Published(nlohmann::json* record) const;
  // true when this process now holds the trial: a new claim, or a stale one taken over (its
  // holder's run folder removed); false while another live process holds it
  bool Claim();
  // the holder of the newest claim, when there is one and it is not stale ("" otherwise)
  std::string LiveHolder() const;
  void Heartbeat() const;  // touches this process's claim
  // Publishes Staging() as Final() and removes the claims. false when a copy was published
  // first, or when this process's claim was taken over meanwhile (this one is removed: the
  // taker's stands). A folder at Final() without a result.json (a killed run of an older
  // legipulate, which ran trials in place) is moved aside first.
  bool Publish();
  // Gives the trial up: removes this process's run folder and marks its claim released.
  void Release();

 private:
  std::string ClaimPath(int generation) const;
  bool StillHeld() const;  // this process's claim is the newest and still names it
  // claims made so far: they are made one after the other and only removed all together, so
  // the newest is Generations() - 1
  int Generations() const;
  bool Stale(const std::string& claim_path) const;
  std::string dir_, final_, staging_;
  int trial_;
  double stale_after_s_;
  int generation_ = -1;  // of the claim this process holds; -1: none
};

}  // namespace legi::batch
