#include "ogpoe/hal/linux_clock.hpp"

#include <cerrno>
#include <ctime>

namespace ogpoe::hal {

std::uint64_t LinuxClock::now_ns() const noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

IoStatus LinuxClock::sleep_until_ns(std::uint64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000ULL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000ULL);
  int rc = 0;
  do {
    rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  } while (rc == EINTR);
  return rc == 0 ? IoStatus::Ok : IoStatus::Error;
}

}  // namespace ogpoe::hal
