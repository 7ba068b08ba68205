// Small helpers shared by the HIL guest programs (plain mains, statically linked, no gtest:
// they run in a busybox initramfs and on any Linux PC with vcan0).
#pragma once

#include <sched.h>
#include <sys/mman.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ogpoe/hal/linux_clock.hpp"

namespace ogpoe::hil {

/// Counts failed checks and prints each one; main() returns failures() != 0.
class Checker {
 public:
  explicit Checker(const char* prog) noexcept : prog_(prog) {}
  bool check(bool ok, const char* what) noexcept {
    std::printf("%s: %s %s\n", prog_, ok ? "ok  " : "FAIL", what);
    std::fflush(stdout);
    if (!ok) ++failures_;
    return ok;
  }
  int failures() const noexcept { return failures_; }
  int exit_code() const noexcept { return failures_ == 0 ? 0 : 1; }

 private:
  const char* prog_;
  int failures_ = 0;
};

/// mlockall + SCHED_FIFO, as the runtime does; reports whether both worked (functional
/// check only: no latency is asserted under emulation).
inline bool go_realtime(Checker& c, int priority) noexcept {
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  sched_param sp{};
  sp.sched_priority = priority;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  c.check(locked, "mlockall(MCL_CURRENT|MCL_FUTURE)");
  c.check(fifo && sched_getscheduler(0) == SCHED_FIFO, "SCHED_FIFO set");
  return locked && fifo;
}

inline const char* arg_value(int argc, char** argv, const char* name, const char* dflt) noexcept {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return dflt;
}

inline bool has_flag(int argc, char** argv, const char* name) noexcept {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return true;
  return false;
}

}  // namespace ogpoe::hil
