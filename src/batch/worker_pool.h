// The batch's worker processes: one `legipulate run` per trial, J at a time (private to
// src/batch; worker_pool.cc).
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "legi/batch/batch.h"
#include "legi/batch/shared_folder.h"
#include "legi/scenario/scenario.h"

namespace legi::batch::internal {

// one trial to run, and its place in the batch folder
struct Job {
  const scenario::Scenario* scenario;
  int trial;
  TrialSlot slot;
  int interrupted = 0;  // times its worker was killed from outside (and run again)
};

// Runs the trials, o.jobs workers at a time, each claimed before it runs and published when it
// is done (shared_folder.h); the trials another live process holds wait, and are taken over
// when their holder is gone. Every trial's record (its worker's, or one saying why it has
// none) is appended to `records`. Returns 0, or 128 + the signal that stopped the batch (its
// workers killed, their trials given up); an InputError when a worker found bad input.
int RunJobs(const BatchOptions& o, const std::vector<Job*>& todo,
            std::vector<nlohmann::json>* records);

}  // namespace legi::batch::internal
