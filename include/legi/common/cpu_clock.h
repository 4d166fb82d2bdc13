// The CPU time of the calling thread, for the per-stage accounts a trial keeps (result.json
// cpu_ms). A trial runs on one thread, so its stages add up to the thread's time.
#pragma once

#include <time.h>

namespace legi {

// millisecond of CPU the calling thread has used
inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// adds the CPU time of its scope to a counter (millisecond)
class CpuScope {
 public:
  explicit CpuScope(double* counter_ms) : counter_(counter_ms), start_(ThreadCpuMs()) {}
  ~CpuScope() { *counter_ += ThreadCpuMs() - start_; }
  CpuScope(const CpuScope&) = delete;
  CpuScope& operator=(const CpuScope&) = delete;

 private:
  double* counter_;
  double start_;
};

}  // namespace legi
