// The calling thread below the bake's others (Linux: nice and the real-time priority are per
// thread, and threads it starts inherit them).
#pragma once
#include <errno.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace rad {

// niceIncrement added to the thread's nice value (at most 19); under a real-time policy
// (`chrt`, where nice has no effect), `rtSteps` real-time priorities lower instead, or, below
// the lowest, the normal policy at nice 19.
inline void lowerThisThread(int niceIncrement, int rtSteps = 1) {
  const pid_t tid = pid_t(syscall(SYS_gettid));
  const int policy = sched_getscheduler(0);
  if (policy == SCHED_RR || policy == SCHED_FIFO) {
    sched_param sp{};
    sched_getparam(0, &sp);
    if (sp.sched_priority - rtSteps >= sched_get_priority_min(policy)) {
      sp.sched_priority -= rtSteps;
      sched_setscheduler(0, policy, &sp);
      return;
    }
    sp.sched_priority = 0;
    sched_setscheduler(0, SCHED_OTHER, &sp);
    niceIncrement = 19;
  }
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (errno == 0) setpriority(PRIO_PROCESS, tid, now + niceIncrement > 19 ? 19 : now + niceIncrement);
}

}  // namespace rad
